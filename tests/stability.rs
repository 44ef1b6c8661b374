//! The stability suite (experiments/stiff.toml): every method under every
//! profile on stiff and extreme cases. No cell may be a harness defect:
//! whatever goes wrong must be POV-Ray's own behaviour, reproduced
//! faithfully, or a documented limit of the method, and every faithful
//! POV-Ray misbehaviour is named in docs/numerics.md.
mod common;

use std::process::Command;

#[test]
fn the_stiff_suite_has_no_harness_defect() {
    let dir = std::env::temp_dir().join(format!("mediabench-stiff-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let exp = common::fixture("../../experiments/stiff.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_mediabench"))
        .args(["run", exp.to_str().unwrap(), "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut rdr = csv::Reader::from_path(dir.join("stability.csv")).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (cell, status, verdict, behaviour, issues) = (
        col("cell"),
        col("status"),
        col("verdict"),
        col("behaviour"),
        col("issues"),
    );
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/numerics.md"),
    )
    .unwrap();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for r in rdr.records() {
        let r = r.unwrap();
        if &r[status] != "ok" {
            continue;
        }
        *counts.entry(r[verdict].to_string()).or_default() += 1;
        match &r[verdict] {
            "ok" => assert!(r[issues].is_empty(), "{r:?}"),
            "faithful" | "method-limit" => {
                assert!(!r[behaviour].is_empty(), "{}: no behaviour", &r[cell])
            }
            v => panic!("{}: verdict {v}, issues {}", &r[cell], &r[issues]),
        }
    }
    assert!(counts.get("ok").copied().unwrap_or(0) > 100, "{counts:?}");
    // Every note is named in docs/numerics.md by its first words.
    let text = std::fs::read_to_string(&exp).unwrap();
    for line in text.lines().filter(|l| l.starts_with("behaviour = ")) {
        let words: String = line["behaviour = \"".len()..]
            .split_whitespace()
            .take(6)
            .collect::<Vec<_>>()
            .join(" ");
        assert!(
            docs.contains(&words),
            "docs/numerics.md does not name: {words}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
