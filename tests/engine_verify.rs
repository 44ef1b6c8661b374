//! `mediabench verify` against the installed POV-Ray, and the gate on a
//! renderer change (docs/engine.md §3, §4).
//!
//! Skips, with a notice on stderr, when `povray` is not on PATH.
mod common;

use common::povray;

use std::collections::BTreeSet;
use std::path::Path;

/// verify.csv as (scene, method) → status.
fn statuses(dir: &Path) -> Vec<(String, String, String)> {
    let text = std::fs::read_to_string(dir.join("verify.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].to_string(), r[1].to_string(), r[2].to_string())
        })
        .collect()
}

const SCENES: &[&str] = &["emit", "absemit", "grad", "spot1soft"];

#[test]
fn the_installed_binary_matches_the_model_and_a_changed_renderer_is_flagged() {
    let Some(bin) =
        povray("the_installed_binary_matches_the_model_and_a_changed_renderer_is_flagged")
    else {
        return;
    };
    let dir = common::scratch("engine-verify", "gate");
    std::fs::create_dir_all(&dir).unwrap();
    // Stock: every cell bit-exact, exit 0.
    let stock = dir.join("stock");
    let mut args: Vec<&str> = vec!["verify"];
    args.extend(SCENES);
    let s = stock.display().to_string();
    args.extend(["--out", &s]);
    let out = common::mediabench(&args, &dir);
    let st = statuses(&stock);
    assert_eq!(st.len(), SCENES.len() * 3);
    assert!(
        st.iter().all(|(_, _, s)| s == "bit-exact"),
        "{st:?}\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(out.status.code(), Some(0));

    // A changed renderer: the same binary behind a wrapper that turns
    // `method 1` into `method 2` in the scene it is given.
    let wrapper = dir.join("povray-m1-is-m2");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\nn=$#\nfor a in \"$@\"; do\n  case \"$a\" in\n    +I*) f=\"${{a#+I}}\"; \
             sed 's/^\\( *\\)method 1$/\\1method 2/' \"$f\" > \"$f.changed.pov\"; a=\"+I$f.changed.pov\";;\n  \
             esac\n  set -- \"$@\" \"$a\"\ndone\nshift $n\nexec {} \"$@\"\n",
            bin.display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    let changed = dir.join("changed");
    let c = changed.display().to_string();
    let engine = format!("povray={}", wrapper.display());
    let mut args: Vec<&str> = vec!["verify"];
    args.extend(SCENES);
    args.extend(["--out", &c, "--engine", &engine]);
    let out = common::mediabench(&args, &dir);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let st = statuses(&changed);
    let flagged: BTreeSet<(String, String)> = st
        .iter()
        .filter(|(_, _, s)| s != "bit-exact")
        .map(|(sc, m, _)| (sc.clone(), m.clone()))
        .collect();
    // Method 1 cells move where the integrand varies along the ray
    // (absemit's attenuation, grad's density, spot1soft's light); emit's
    // constant emission gives every sample the same value, so its
    // method-1 cell cannot tell method 1 from 2. Methods 2 and 3 do not
    // change at all.
    let want: BTreeSet<(String, String)> = [("absemit", "1"), ("grad", "1"), ("spot1soft", "1")]
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    assert_eq!(flagged, want, "{st:?}");
    for (sc, m) in &flagged {
        for img in ["reference.png", "new.png", "diff.png"] {
            assert!(
                changed.join(format!("cells/{sc}__m{m}/{img}")).is_file(),
                "{sc} m{m} {img}"
            );
        }
    }
    let html = std::fs::read_to_string(changed.join("verify.html")).unwrap();
    assert!(html.contains("cells/grad__m1/diff.png"));
    assert!(!html.contains("cells/grad__m2/diff.png"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A render that clips is refused by `verify` as an engine cell of `run`
/// refuses it (docs/engine.md §3, §5): `bright` (radiance near 1e30)
/// reads 65535 everywhere. The cell is a `refused` row with the run's
/// reason, not a compared cell, and it does not make verify exit 1.
#[test]
fn verify_refuses_a_render_that_clips_as_run_does() {
    let Some(_) = povray("verify_refuses_a_render_that_clips_as_run_does") else {
        return;
    };
    let dir = common::scratch("engine-verify", "clip");
    std::fs::create_dir_all(&dir).unwrap();
    let out_dir = dir.join("v");
    let o = out_dir.display().to_string();
    let out = common::mediabench(
        &["verify", "bright", "emit", "--methods", "2", "--out", &o],
        &dir,
    );
    let text = std::fs::read_to_string(out_dir.join("verify.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    let col =
        |r: &csv::StringRecord, k: &str| r[h.iter().position(|x| x == k).unwrap()].to_string();
    let bright = rows.iter().find(|r| &r[0] == "bright").unwrap();
    assert_eq!(col(bright, "status"), "refused", "{text}");
    let reason = col(bright, "reason");
    assert!(
        reason.contains("pixels read 65535: the value would clip at 1"),
        "{reason}"
    );
    assert_eq!(
        col(bright, "max_code_diff"),
        "",
        "a refused cell is not compared"
    );
    let emit = rows.iter().find(|r| &r[0] == "emit").unwrap();
    assert_eq!(col(emit, "status"), "bit-exact", "{text}");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// POV-Ray's intersection tolerances (docs/povray-media.md §2.1, the
/// `min_isect_depth` switch), against the installed binary: `tiny` (a box
/// 1e-9 deep) at methods 1, 2 and 3, and the 1e-4 pairs of
/// tests/fixtures/depth-tolerance (box and sphere, entry and exit, just
/// under and just over 3.7's minimum intersection depth) at method 1.
/// Every cell is bit-exact, draw counts included; POV-Ray takes no draw
/// for tiny and the `-under` halves and draws for the `-over` halves, so
/// both sides of the threshold are rendered.
#[test]
fn containers_within_the_intersection_tolerance_render_no_media_as_the_model_says() {
    let Some(_) =
        povray("containers_within_the_intersection_tolerance_render_no_media_as_the_model_says")
    else {
        return;
    };
    let dir = common::scratch("engine-verify", "tolerance");
    let fixtures = common::fixture("depth-tolerance");
    let mut files: Vec<String> = std::fs::read_dir(&fixtures)
        .unwrap()
        .map(|e| e.unwrap().path().display().to_string())
        .filter(|p| p.ends_with(".toml"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 8);
    let mut rows = Vec::new();
    for (scenes, methods) in [(vec!["tiny".to_string()], "1,2,3"), (files, "1")] {
        let out_dir = dir.join(format!("v{}", rows.len()));
        let o = out_dir.display().to_string();
        let mut args: Vec<&str> = vec!["verify"];
        args.extend(scenes.iter().map(|s| s.as_str()));
        args.extend(["--methods", methods, "--out", &o]);
        let out = common::mediabench(&args, &dir);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(out_dir.join("verify.csv")).unwrap();
        let mut rdr = csv::Reader::from_reader(text.as_bytes());
        let h = rdr.headers().unwrap().clone();
        for r in rdr.records() {
            let r = r.unwrap();
            let col = |k: &str| r[h.iter().position(|x| x == k).unwrap()].to_string();
            rows.push((
                col("scene"),
                col("method"),
                col("status"),
                col("draws_model"),
                col("draws_povray"),
            ));
        }
    }
    assert_eq!(rows.len(), 3 + 8, "{rows:?}");
    for (scene, m, status, model, pov) in &rows {
        assert_eq!(status, "bit-exact", "{scene} m{m}: {rows:?}");
        assert_eq!(model, pov, "{scene} m{m}");
        let none = scene == "tiny" || scene.ends_with("-under");
        assert_eq!(pov == "0", none, "{scene} m{m}: POV-Ray took {pov} draws");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
