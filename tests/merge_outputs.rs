//! `merge` writes every file the unsharded run writes: for every embedded
//! experiment that has cells (taken from the embedded set, so that new
//! ones join by themselves), three shards merged give the same file set
//! as one unsharded run, and every deterministic data file of the
//! registry (src/report/outputs.rs) byte for byte.

mod common;
use common::mediabench_ok as ok;
use mediabench::report::outputs;
use std::collections::BTreeSet;
use std::path::Path;

fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn three_shards_merge_into_the_unsharded_run_for_every_embedded_experiment() {
    let d = common::scratch("merge-outputs", "all");
    let mut checked = Vec::new();
    for e in mediabench::experiment::embedded() {
        let exp = mediabench::experiment::load_embedded(e.name)
            .unwrap()
            .unwrap();
        if exp.configs.is_empty() {
            continue; // an isolation study: no cells, never sharded
        }
        // Few trials: the file set and the bytes do not depend on them.
        // stiff keeps its own 16.
        let trials = exp.trials.min(16).to_string();
        let whole = format!("{}-whole", e.name);
        let merged = format!("{}-merged", e.name);
        let mut common_args = vec!["--trials", trials.as_str(), "--threads", "2"];
        if exp.configs.iter().any(|c| c.engine.is_some()) {
            // An engine experiment renders with POV-Ray: a few scenes,
            // no timing renders, and only where the binary is installed.
            if mediabench::engine::find_binary("povray").is_none() {
                use std::io::Write;
                let _ = writeln!(
                    std::io::stderr(),
                    "SKIPPED {}: `povray` is not on PATH",
                    e.name
                );
                continue;
            }
            common_args.extend(["--scenes", "absemit,grad,noise", "--timing-budget", "0"]);
        }
        let mut args = vec!["run", e.name, "--out", whole.as_str()];
        args.extend(common_args.iter().copied());
        ok(&args, &d);
        let mut shards = Vec::new();
        for i in 1..=3 {
            let out = format!("{}-s{i}", e.name);
            let shard = format!("{i}/3");
            let mut args = vec![
                "run",
                e.name,
                "--shard",
                shard.as_str(),
                "--out",
                out.as_str(),
            ];
            args.extend(common_args.iter().copied());
            ok(&args, &d);
            shards.push(out);
        }
        let mut args = vec!["merge"];
        args.extend(shards.iter().map(String::as_str));
        args.extend(["--out", merged.as_str()]);
        ok(&args, &d);

        let (w, m) = (d.join(&whole), d.join(&merged));
        assert_eq!(
            files(&w),
            files(&m),
            "{}: the merged directory's files differ from the unsharded run's",
            e.name
        );
        for f in outputs::FILES.iter().filter(|f| f.deterministic) {
            let (a, b) = (w.join(f.name), m.join(f.name));
            assert_eq!(a.exists(), b.exists(), "{}: {}", e.name, f.name);
            if a.exists() {
                assert!(
                    std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
                    "{}: merged {} differs from the unsharded run's",
                    e.name,
                    f.name
                );
            }
        }
        checked.push(e.name);
    }
    // The embedded experiments with cells today; new ones join the loop.
    for name in [
        "nightly-quick",
        "nightly",
        "stiff",
        "error-vs-time",
        "defaults",
    ] {
        assert!(checked.contains(&name), "{name} not checked: {checked:?}");
    }
    // stiff is the one that writes stability.csv, which merge once dropped.
    assert!(d.join("stiff-merged/stability.csv").is_file());
    std::fs::remove_dir_all(&d).unwrap();
}
