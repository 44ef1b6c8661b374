//! Live check against the real POV-Ray binary (Debian's 3.7.0.10): render
//! oracle scenes with the oracle's command line and compare them with
//! `mediabench replay` (docs/oracle.md §2, docs/povray-370-observed.md §5).
//!
//! Skips, with a notice on stderr, when `povray` is not on PATH. CI
//! installs it (`.ci/run`).
mod common;

use common::fixture;
use mediabench::replay::{declares_to_set, read_png16};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The povray binary, or None after printing why the test is skipped.
fn povray(test: &str) -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join("povray"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        // libtest captures print! and eprint!; write to the real stderr.
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED {test}: `povray` is not on PATH (apt-get install -y povray)"
        );
    }
    found
}

/// A render: its 16-bit codes and POV-Ray's media statistics.
struct Render {
    codes: Vec<[u16; 3]>,
    media_samples: u64,
    media_intervals: u64,
}

/// A scratch directory for this test process.
fn scratch(name: &str) -> PathBuf {
    common::scratch("live", name)
}

/// Renders `scene.pov` with the oracle command line (README §2):
/// `+WT1 +BS<size> -A -D +FN16 File_Gamma=1.0` and `Declare=` parameters.
fn render(bin: &Path, scene: &str, w: usize, h: usize, declares: &str, tag: &str) -> Render {
    let dir = scratch(tag);
    let scenes = fixture("oracle/scenes");
    let out = dir.join("out.png");
    let bs = w.max(h);
    let mut cmd = Command::new(bin);
    cmd.current_dir(&dir)
        .arg(format!("+L{}", scenes.display()))
        .arg(format!(
            "+I{}",
            scenes.join(format!("{scene}.pov")).display()
        ))
        .arg(format!("+O{}", out.display()))
        .args([
            "+FN16",
            &format!("+W{w}"),
            &format!("+H{h}"),
            &format!("+BS{bs}"),
        ])
        .args([
            "-A",
            "-D",
            "+WT1",
            "+V",
            "File_Gamma=1.0",
            "Display_Gamma=1.0",
        ])
        .args(declares.split_whitespace());
    let output = cmd.output().expect("povray runs");
    let log = String::from_utf8_lossy(&output.stderr).into_owned()
        + &String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "povray failed on {scene} {declares}:\n{log}"
    );
    let stat = |name: &str| -> u64 {
        log.lines()
            .find_map(|l| {
                let i = l.find(name)?;
                l[i + name.len()..].split_whitespace().next()?.parse().ok()
            })
            .unwrap_or_else(|| panic!("no `{name}` in POV-Ray's statistics:\n{log}"))
    };
    let (rw, rh, codes) = read_png16(&out).unwrap();
    assert_eq!((rw, rh), (w, h));
    let r = Render {
        codes,
        media_samples: stat("Media Samples:"),
        media_intervals: stat("Media Intervals:"),
    };
    let _ = std::fs::remove_dir_all(&dir);
    r
}

/// Runs `mediabench replay` and returns its codes and media sample count.
fn replay(scene: &str, args: &[String], w: usize, h: usize, tag: &str) -> (Vec<[u16; 3]>, u64) {
    let dir = scratch(&format!("{tag}-mb"));
    let out = dir.join("replay.png");
    let output = Command::new(env!("CARGO_BIN_EXE_mediabench"))
        .arg("replay")
        .arg(scene)
        .args(args)
        .arg("--pixels")
        .arg(format!("{w}x{h}"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let samples = stdout
        .lines()
        .find_map(|l| l.strip_prefix("media samples")?.trim().parse().ok())
        .expect("replay prints media samples");
    let (_, _, codes) = read_png16(&out).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    (codes, samples)
}

fn set_args(declares: &str) -> Vec<String> {
    declares_to_set(declares)
        .unwrap()
        .into_iter()
        .flat_map(|(k, v)| ["--set".to_string(), format!("{k}={v}")])
        .collect()
}

/// Every pixel within 1 code; returns how many are bit-exact.
fn assert_match(what: &str, pov: &[[u16; 3]], mine: &[[u16; 3]]) -> usize {
    assert_eq!(pov.len(), mine.len(), "{what}: pixel count");
    let mut exact = 0;
    for (i, (a, b)) in pov.iter().zip(mine).enumerate() {
        let d = (0..3)
            .map(|c| (a[c] as i32 - b[c] as i32).abs())
            .max()
            .unwrap();
        assert!(d <= 1, "{what}: pixel {i}: POV-Ray {a:?}, mediabench {b:?}");
        exact += (d == 0) as usize;
    }
    exact
}

#[test]
fn replay_matches_live_renders() {
    let Some(bin) = povray("replay_matches_live_renders") else {
        return;
    };
    // Four oracle scenes, two or three configurations each; several are
    // not among the stored fixtures. Sizes keep each image's draws
    // <= 32767 (one pass over POV-Ray's table).
    let cases: &[(&str, usize, usize, &str)] = &[
        ("absemit", 64, 64, "Declare=METHOD=1 Declare=SMIN=2 Declare=SMAX=16"),
        ("absemit", 32, 32, "Declare=METHOD=3 Declare=SMIN=4 Declare=JITTER=0.5"),
        ("scatter_point", 64, 32, "Declare=METHOD=2 Declare=SMIN=3 Declare=SMAX=3 Declare=INTERVALS=3 Declare=JITTER=0.5"),
        ("scatter_point", 32, 32, ""),
        ("spot1soft", 64, 16, "Declare=METHOD=1 Declare=SMIN=2 Declare=SMAX=8 Declare=INTERVALS=6 Declare=RATIO=0.5"),
        ("spot1soft", 32, 16, "Declare=METHOD=3 Declare=JITTER=1 Declare=AA_LEVEL=2"),
        ("grad", 32, 32, ""),
        ("grad", 32, 32, "Declare=METHOD=1 Declare=SMIN=2 Declare=SMAX=16 Declare=VARIANCE=1e-4 Declare=CONFIDENCE=0.99"),
    ];
    for (i, (scene, w, h, declares)) in cases.iter().enumerate() {
        let r = render(&bin, scene, *w, *h, declares, &format!("case{i}"));
        let mut args = set_args(declares);
        args.extend([
            "--profile".into(),
            "pov-3.7.0".into(),
            "--pov-version".into(),
            "3.7".into(),
        ]);
        let (mine, samples) = replay(scene, &args, *w, *h, &format!("case{i}"));
        let what = format!("{scene} [{declares}]");
        let exact = assert_match(&what, &r.codes, &mine);
        assert_eq!(samples, r.media_samples, "{what}: media samples");
        let _ = writeln!(
            std::io::stderr(),
            "live {what}: {exact}/{} pixels bit-exact, {samples} media samples",
            mine.len()
        );
    }
}

#[test]
fn spot8_hard_edges_match_with_the_camera_emulated() {
    // Method 3 puts samples exactly on spot8's hard edges, where the
    // pixel's sub-nanometre ray offset decides lit or unlit. With POV-Ray's
    // orthographic camera emulated (`--camera-size 1e-9`) every pixel
    // matches as well.
    let Some(bin) = povray("spot8_hard_edges_match_with_the_camera_emulated") else {
        return;
    };
    let r = render(&bin, "spot8", 12, 8, "", "spot8");
    let args: Vec<String> = ["--profile", "pov-3.7.0", "--camera-size", "1e-9"]
        .map(String::from)
        .to_vec();
    let (mine, samples) = replay("spot8", &args, 12, 8, "spot8");
    assert_match("spot8 m3 camera", &r.codes, &mine);
    assert_eq!(samples, r.media_samples);
}

/// Mean and sample standard deviation.
fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

#[test]
fn spot8_method_3_jitter_matches_at_distribution_level() {
    // Hard light edges under method 3, compared at distribution level
    // (docs/scene-format.md, replay): POV-Ray's 234 pixels of spot8 `m3 s1 j1` (one pass over its
    // random table, so i.i.d.) against 20,000 mediabench trials from its own
    // seeded PRNG. Mean within 3 standard errors, standard deviation within
    // 10%, and a two-sample KS test at α = 0.001 on each channel. With
    // n = 234 the KS test detects a shift of the CDF of about 0.13.
    let Some(bin) = povray("spot8_method_3_jitter_matches_at_distribution_level") else {
        return;
    };
    let declares = "Declare=METHOD=3 Declare=SMIN=1 Declare=SMAX=1 Declare=JITTER=1";
    let r = render(&bin, "spot8", 18, 13, declares, "spot8j");
    assert!(
        r.media_samples <= 32767,
        "{} draws: pixels would reuse the table",
        r.media_samples
    );
    let scene = common::scene("spot8");
    let cfg = common::config(
        mediabench::sampling::ProfileId::Pov370,
        &[("method", "3"), ("samples", "1"), ("jitter", "1")],
    );
    let trials = common::estimates(&common::plan(&scene, &cfg), 20_251_213, 20_000);
    for c in 0..3 {
        let pov: Vec<f64> = r.codes.iter().map(|p| p[c] as f64 / 65535.0).collect();
        let ours: Vec<f64> = trials
            .iter()
            .map(|e| mediabench::replay::quantise16(e.radiance[c]) as f64 / 65535.0)
            .collect();
        let (m1, s1) = mean_std(&pov);
        let (m2, s2) = mean_std(&ours);
        let se = (s1 * s1 / pov.len() as f64 + s2 * s2 / ours.len() as f64).sqrt();
        assert!(
            (m1 - m2).abs() < 3.0 * se,
            "channel {c}: means {m1} vs {m2}, se {se}"
        );
        assert!(
            (s1 / s2 - 1.0).abs() < 0.10,
            "channel {c}: std {s1} vs {s2}"
        );
        let (_, p) = statrs::stats_tests::ks_test::ks_twosample(
            pov,
            ours,
            statrs::stats_tests::ks_test::KSTwoSampleAlternativeMethod::TwoSidedAsymptotic,
            statrs::stats_tests::NaNPolicy::Error,
        )
        .unwrap();
        assert!(p > 0.001, "channel {c}: KS p = {p}");
    }
}

/// `mediabench defaults` parsed into (intervals, samples, method).
fn defaults(version: &str) -> (u64, String, u64) {
    let out = Command::new(env!("CARGO_BIN_EXE_mediabench"))
        .args([
            "defaults",
            "--profile",
            "pov-3.7.0",
            "--pov-version",
            version,
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let get = |k: &str| {
        text.lines()
            .find(|l| l.split_whitespace().next() == Some(k))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap_or_else(|| panic!("no {k} in:\n{text}"))
            .to_string()
    };
    (
        get("intervals").parse().unwrap(),
        get("samples"),
        get("method").parse().unwrap(),
    )
}

#[test]
fn version_defaults_match_the_binary() {
    // version.pov at VER 3.1, 3.5 and 3.7 (docs/povray-370-observed.md §1):
    // replay with the defaults `mediabench defaults` prints must reproduce
    // every pixel, and the render's "Media Intervals" per pixel must be the
    // intervals it prints.
    let Some(bin) = povray("version_defaults_match_the_binary") else {
        return;
    };
    for ver in ["3.1", "3.5", "3.7"] {
        let (w, h) = (32, 32);
        let r = render(
            &bin,
            "version",
            w,
            h,
            &format!("Declare=VER={ver}"),
            &format!("ver{ver}"),
        );
        let (intervals, samples, method) = defaults(ver);
        let px = (w * h) as u64;
        assert_eq!(
            r.media_intervals,
            intervals * px,
            "#version {ver}: intervals"
        );
        if method == 1 {
            let min: u64 = samples.split(',').next().unwrap().parse().unwrap();
            assert_eq!(
                r.media_samples,
                intervals * min * px,
                "#version {ver}: samples"
            );
        }
        let args: Vec<String> = ["--profile", "pov-3.7.0", "--pov-version", ver]
            .map(String::from)
            .to_vec();
        let (mine, n) = replay("version", &args, w, h, &format!("ver{ver}"));
        assert_match(&format!("version {ver}"), &r.codes, &mine);
        assert_eq!(n, r.media_samples, "#version {ver}: media samples");
        let _ = writeln!(std::io::stderr(), "live version {ver}: intervals {intervals}, samples {samples}, method {method}, {n} media samples");
    }
}

#[test]
fn a_frame_past_the_table_replays_and_repeats_its_pixels() {
    // P8 (docs/proposals.md §5): absemit, method 1, samples 1 takes one
    // draw per pixel, so a 200×200 frame takes 40,000 draws and wraps
    // POV-Ray's 32768-entry table: pixel k + 32768 reuses pixel k's draw.
    let Some(bin) = povray("a_frame_past_the_table_replays_and_repeats_its_pixels") else {
        return;
    };
    let declares = "Declare=METHOD=1 Declare=SMIN=1 Declare=SMAX=1";
    let (w, h) = (200, 200);
    let r = render(&bin, "absemit", w, h, declares, "wrap");
    let mut args = set_args(declares);
    args.extend(["--profile", "pov-3.7.0", "--pov-version", "3.7"].map(String::from));
    let (mine, samples) = replay("absemit", &args, w, h, "wrap");
    assert_eq!(r.media_samples, 40_000);
    assert_eq!(samples, r.media_samples);
    let exact = mine.iter().zip(&r.codes).filter(|(a, b)| a == b).count();
    assert_eq!(exact, w * h, "every pixel bit-exact past the wrap");
    // The wrap: pixels 32768.. repeat pixels 0..7232 exactly, in both.
    for k in 0..(w * h - 32768) {
        assert_eq!(r.codes[k + 32768], r.codes[k], "POV-Ray pixel {k}");
        assert_eq!(mine[k + 32768], mine[k], "replay pixel {k}");
    }
    let distinct: std::collections::HashSet<[u16; 3]> = r.codes.iter().copied().collect();
    let _ = writeln!(
        std::io::stderr(),
        "live absemit 200x200 m1 s1: {exact}/40000 bit-exact, 7232 pixels repeat pixels 0..7232, {} distinct values",
        distinct.len()
    );
}
