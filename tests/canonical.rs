//! The canonical study (docs/canonical.md): the experiment file, the
//! determinism of canonical.csv across thread counts, and a full small run
//! through the driver and the report.

use mediabench::canonical::{study, CanonicalSpec, GridSpec, Mode, Profile};
use mediabench::experiment::Experiment;
use mediabench::report::canonical as output;

fn parse(text: &str) -> Result<Experiment, mediabench::input::InputError> {
    Experiment::parse("t.toml", text, std::path::Path::new("."), "t")
}

#[test]
fn the_embedded_experiment_has_the_default_design() {
    let e = mediabench::experiment::load_embedded("canonical")
        .unwrap()
        .unwrap();
    let c = e.canonical.expect("a [canonical] study");
    assert_eq!(c.profiles, Profile::ALL.to_vec());
    assert_eq!(
        c.estimators.len(),
        mediabench::transmittance::REGISTRY.len()
    );
    assert_eq!(c.grid.res, 9);
    assert_eq!(c.modes, Mode::ALL.to_vec());
    assert_eq!(c.lookups, 16384);
    assert_eq!(study::tasks(&c).len(), 7 * 81 * c.estimators.len() * 2);
}

#[test]
fn explicit_cells_and_bad_keys() {
    let e = parse(
        "[canonical]\nprofiles = [\"gauss\"]\nt = [0.5]\nr = [0.065, 0.2]\nmodes = [\"equal-cost\"]\n",
    )
    .unwrap();
    let c = e.canonical.unwrap();
    let cells = c.grid.cells(Profile::Gauss);
    assert_eq!(cells.len(), 2);
    assert_eq!((cells[1].t_target, cells[1].r), (0.5, 0.2));
    for (text, field) in [
        ("[canonical]\nprofiles = [\"nope\"]\n", "canonical.profiles"),
        (
            "[canonical]\nestimators = [\"delta\"]\n",
            "canonical.estimators",
        ),
        ("[canonical]\nres = 9\nrows = [9]\n", "canonical.rows"),
        ("[canonical]\nt = [1.5]\n", "canonical.t"),
        ("[canonical]\nmodes = [\"fast\"]\n", "canonical.modes"),
        ("trials = 5\n[canonical]\n", "trials"),
        ("[canonical]\nsamples = 3\n", ""),
    ] {
        let err = parse(text).unwrap_err();
        assert!(err.line >= 1, "{text}: {err}");
        assert!(err.field.contains(field), "{text}: field {}", err.field);
    }
}

fn small() -> CanonicalSpec {
    CanonicalSpec {
        profiles: vec![Profile::Gauss, Profile::Scos],
        grid: GridSpec {
            res: 3,
            ..GridSpec::default()
        },
        estimates: 64,
        lookups: 512,
        ..CanonicalSpec::default()
    }
}

/// canonical.csv is byte-identical on one and on three threads;
/// canonical-timing.csv (measured) is apart.
#[test]
fn canonical_csv_does_not_depend_on_threads() {
    let spec = small();
    let root = std::env::temp_dir().join(format!("mb-canonical-{}", std::process::id()));
    let mut texts = Vec::new();
    for threads in [1, 3] {
        let dir = root.join(format!("t{threads}"));
        std::fs::create_dir_all(&dir).unwrap();
        let r = study::run(&spec, 11, threads).unwrap();
        output::write(&dir, &r).unwrap();
        texts.push(std::fs::read(dir.join(output::CANONICAL)).unwrap());
        assert!(dir.join(output::CANONICAL_TIMING).is_file());
    }
    assert_eq!(texts[0], texts[1]);
    let header = String::from_utf8_lossy(&texts[0]);
    assert!(!header.lines().next().unwrap().contains("ns"));
    std::fs::remove_dir_all(&root).unwrap();
}

/// A small canonical experiment through the driver: its files, charts and
/// headline.
#[test]
fn a_small_run_writes_its_files_maps_and_headline() {
    let e = parse(
        "name = \"c\"\nseed = 3\n[canonical]\nprofiles = [\"const\", \"hole\"]\nres = 3\nestimates = 64\nlookups = 256\n",
    )
    .unwrap();
    let out = std::env::temp_dir().join(format!("mb-canonical-run-{}", std::process::id()));
    let o = mediabench::driver::run_canonical(
        e,
        &mediabench::driver::DriverOptions {
            threads: 2,
            out: out.clone(),
            raw: false,
            progress: false,
            shard: None,
            overrides: Default::default(),
            run_options: Default::default(),
            timing_budget: None,
            test_spin: None,
        },
    )
    .unwrap();
    assert_eq!(
        o.rows,
        2 * 9 * mediabench::transmittance::REGISTRY.len() * 2
    );
    for f in [
        "canonical.csv",
        "canonical-timing.csv",
        "manifest.json",
        "report.html",
        "report.md",
        "canonical-equal-cost-hole.png",
        "canonical-one-sample-const.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Canonical transmittance study"), "{md}");
    assert!(md.contains("| hole | thick (T < 0.5), loose r |"), "{md}");
    std::fs::remove_dir_all(&out).unwrap();
}
