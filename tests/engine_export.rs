//! The export round trip (docs/engine.md §1): every oracle scene, exported
//! by `mediabench export` with the configuration of each of the 60 stored
//! 3.7.0.10 renders, renders exactly those renders again: every pixel's
//! codes and the draw count ("Media Samples") equal.
//!
//! Skips, with a notice on stderr, when `povray` is not on PATH.
mod common;

use common::povray;

use common::fixture;
use mediabench::engine::render;
use mediabench::replay::{declares_to_set, read_png16};

#[test]
fn exported_oracle_scenes_render_the_stored_fixtures_exactly() {
    let Some(bin) = povray("exported_oracle_scenes_render_the_stored_fixtures_exactly") else {
        return;
    };
    let dir = common::scratch("engine-export", "roundtrip");
    let index = std::fs::read_to_string(fixture("oracle/index.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(index.as_bytes());
    let mut n = 0;
    for row in rdr.records() {
        let row = row.unwrap();
        let (file, scene, w, h, declares, samples) = (
            &row[0],
            &row[1],
            row[3].parse::<usize>().unwrap(),
            row[4].parse::<usize>().unwrap(),
            &row[5],
            row[6].parse::<u64>().unwrap(),
        );
        let pov = dir.join(format!("{n}.pov"));
        let mut args = vec![
            "export".to_string(),
            scene.to_string(),
            "--pov".into(),
            pov.display().to_string(),
        ];
        for (k, v) in declares_to_set(declares).unwrap() {
            args.extend(["--set".to_string(), format!("{k}={v}")]);
        }
        let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        common::mediabench_ok(&refs, &dir);
        let out = dir.join(format!("{n}.png"));
        let r = render(&bin, &pov, &out, w, h, &[]).unwrap();
        let (_, _, want) = read_png16(&fixture(&format!("oracle/{file}"))).unwrap();
        let differing = r.codes.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing, 0,
            "{file}: {differing} pixels differ from the stored render"
        );
        assert_eq!(r.codes.len(), want.len(), "{file}");
        assert_eq!(r.media_samples, samples, "{file}: media samples");
        n += 1;
    }
    assert_eq!(n, 60, "the index lists the 60 renders");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_catalogue_scene_exports_or_is_refused_with_its_reason() {
    use mediabench::engine::{export, ExportOptions};
    let mut refused = Vec::new();
    for scene in mediabench::scene::catalogue::all().unwrap() {
        match export(&scene, &ExportOptions::default()) {
            Ok(text) => {
                assert!(text.contains("camera {\n  orthographic"), "{}", scene.name);
                // A function pattern is always scaled into [0, 1] by a power
                // of two, put back in the colour map.
                for f in text.match_indices("function { min(max(") {
                    let rest = &text[f.0..];
                    let body = &rest[..rest.find(" }").unwrap()];
                    let m: f64 = body.rsplit_once(")/").unwrap().1.parse().unwrap();
                    assert_eq!(m.log2().fract(), 0.0, "{}: M = {m}", scene.name);
                }
            }
            Err(r) => refused.push((scene.name.clone(), r.reason)),
        }
    }
    let names: Vec<&str> = refused.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["noise", "noiselit"]);
    for (_, why) in &refused {
        assert!(why.contains("value noise"), "{why}");
    }
}

#[test]
fn a_refused_export_is_bad_input_and_writes_nothing() {
    let dir = common::scratch("engine-export", "refused");
    let pov = dir.join("noise.pov");
    let out = common::mediabench(&["export", "noise", "--pov", pov.to_str().unwrap()], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not renderable by POV-Ray"), "{err}");
    assert!(!pov.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_harness_bound_above_one_goes_into_the_colour_map() {
    // ramp: linear 0.2 + 1.8 z over a box with z in [0, 1] reaches 2, so
    // M = 2: the function is divided by 2 and the colour map's top is 2.
    use mediabench::engine::{export, ExportOptions};
    let s = mediabench::scene::catalogue::get("ramp").unwrap().unwrap();
    let text = export(&s, &ExportOptions::default()).unwrap();
    assert!(
        text.contains(", 0), 2)/2 } color_map { [0 rgb 0] [1 rgb <2, 2, 2>] }"),
        "{text}"
    );
}
