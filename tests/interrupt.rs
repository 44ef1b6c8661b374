//! Killing `mediabench run` part-way (SIGINT, SIGKILL) leaves the previous
//! results directory intact and readable with no partial file in it, and a
//! rerun completes. A failure mid-run (the staging directory vanishes) is a
//! runtime failure, exit 3, and also leaves the previous results alone.
mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    common::scratch("int", name)
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_mediabench")
}

/// Every file of a directory with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

fn quick(dir: &Path, out: &str) {
    let st = Command::new(bin())
        .args(["run", "--trials", "16", "--out", out])
        .current_dir(dir)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
}

/// Starts a long run into `out` (the full nightly, many trials).
///
/// The child's SIGINT is set to its default action before the exec: a
/// process started from a background job of a shell without job control
/// (`cmd &` in a script, `nohup`) inherits SIGINT ignored, and the run
/// would then finish whatever the test sends, as `mediabench run` would
/// for its user in the same place.
fn long_run(dir: &Path, out: &str) -> std::process::Child {
    use std::os::unix::process::CommandExt;
    let exp = common::fixture("../../experiments/nightly.toml");
    let mut cmd = Command::new(bin());
    // SAFETY: `signal` is async-signal-safe, as a pre_exec hook requires.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    cmd.args([
        "run",
        exp.to_str().unwrap(),
        "--trials",
        "2000",
        "--out",
        out,
    ])
    .current_dir(dir)
    .stdout(Stdio::null())
    .stderr(Stdio::null())
    .spawn()
    .unwrap()
}

/// Waits until a staging directory for `out` exists (the run has started
/// writing), at most 20 s.
fn wait_for_staging(dir: &Path, out: &str) -> PathBuf {
    let start = Instant::now();
    loop {
        let found = std::fs::read_dir(dir).unwrap().flatten().find(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(&format!(".{out}.staging-"))
        });
        if let Some(e) = found {
            if e.path().join("trial-errors.csv").exists()
                || std::fs::read_dir(e.path())
                    .map(|r| r.count() > 0)
                    .unwrap_or(false)
            {
                return e.path();
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the run never started writing"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn interrupted_run_leaves_previous_results(signal: i32, name: &str) {
    let d = scratch(name);
    quick(&d, "out");
    let before = snapshot(&d.join("out"));
    let mut child = long_run(&d, "out");
    wait_for_staging(&d, "out");
    std::thread::sleep(Duration::from_millis(200));
    // SAFETY: sending a signal to our own child process.
    unsafe {
        libc::kill(child.id() as i32, signal);
    }
    let status = child.wait().unwrap();
    assert!(!status.success(), "the run finished before the signal");
    assert_eq!(
        snapshot(&d.join("out")),
        before,
        "results changed after signal {signal}"
    );
    // A rerun completes and cleans the staging directory left behind.
    quick(&d, "out");
    assert!(d.join("out/summary.csv").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("staging"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sigint_leaves_previous_results_intact() {
    interrupted_run_leaves_previous_results(libc::SIGINT, "sigint");
}

#[test]
fn sigkill_leaves_previous_results_intact() {
    interrupted_run_leaves_previous_results(libc::SIGKILL, "sigkill");
}

#[test]
fn a_failure_mid_run_is_exit_3_and_touches_nothing() {
    let d = scratch("midrun");
    quick(&d, "out");
    let before = snapshot(&d.join("out"));
    let mut child = long_run(&d, "out");
    let staging = wait_for_staging(&d, "out");
    // The run keeps creating files in its staging directory while it is
    // removed, so one pass can meet a file created behind it (ENOTEMPTY):
    // remove until the directory is gone or the run has ended.
    loop {
        match std::fs::remove_dir_all(&staging) {
            Ok(()) => break,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => break,
            Err(_) if child.try_wait().unwrap().is_some() => break,
            Err(_) => continue,
        }
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(3));
    assert_eq!(snapshot(&d.join("out")), before);
    std::fs::remove_dir_all(&d).unwrap();
}
