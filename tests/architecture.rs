//! The library's module dependencies point one way (ARCHITECTURE.md): each
//! top-level module may use only modules on a lower layer. The test reads
//! every `crate::NAME` in src/ (code and doc links alike) and fails on a
//! use that points sideways or up, and on a module missing from the table.

use std::collections::BTreeMap;
use std::path::Path;

/// Layers from the bottom. A module may depend on any module of a lower
/// layer, never on one of its own layer or above.
const LAYERS: &[&[&str]] = &[
    // Foundations: no dependencies inside the crate (but `error` on `input`).
    &[
        "color", "sum", "seed", "input", "fsutil", "uniform", "progress",
    ],
    &["error"],
    // The scene description: geometry, patterns, media, lights, keywords.
    &["scene"],
    // Estimators of transmittance on one segment (the sampling core's
    // modern view-ray estimators use them).
    &["transmittance"],
    // The sampling core.
    &["sampling"],
    // The truth, per-cell statistics.
    &["reference", "stats"],
    &["coverage", "canonical"],
    &["experiment"],
    &["report", "replay", "bench"],
    &["compare", "merge", "engine"],
    &["driver"],
];

/// The binary's modules (their `crate::` is the binary crate).
const BINARY: &[&str] = &["main", "cli", "commands"];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// (module, used module) → first file:line that uses it.
fn dependencies() -> BTreeMap<(String, String), String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut deps = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let module = top.trim_end_matches(".rs").to_string();
        if module == "lib" || BINARY.contains(&module.as_str()) {
            continue;
        }
        let text = std::fs::read_to_string(&f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let mut names = Vec::new();
            for (i, _) in line.match_indices("crate::") {
                let rest = &line[i + "crate::".len()..];
                if let Some(group) = rest.strip_prefix('{') {
                    // use crate::{a::b, c};
                    let inner = group.split('}').next().unwrap_or("");
                    for item in inner.split(',') {
                        names.push(item.trim().split("::").next().unwrap_or("").to_string());
                    }
                } else {
                    let name: String = rest
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    names.push(name);
                }
            }
            for name in names {
                if name.is_empty() || name == module {
                    continue;
                }
                deps.entry((module.clone(), name))
                    .or_insert_with(|| format!("src/{}:{}", rel.display(), n + 1));
            }
        }
    }
    deps
}

#[test]
fn module_dependencies_point_down_the_layers() {
    let deps = dependencies();
    assert!(
        deps.contains_key(&("sampling".into(), "scene".into())),
        "the scan found no sampling → scene use: it is not reading the sources"
    );
    let mut wrong = Vec::new();
    for ((from, to), at) in &deps {
        match (rank(from), rank(to)) {
            (Some(a), Some(b)) if b < a => {}
            (Some(_), Some(_)) => {
                wrong.push(format!("{at}: `{from}` uses `{to}` (same layer or above)"))
            }
            (None, _) => wrong.push(format!("{at}: module `{from}` is not in LAYERS")),
            (_, None) => wrong.push(format!("{at}: module `{to}` is not in LAYERS")),
        }
    }
    assert!(
        wrong.is_empty(),
        "dependencies against the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn every_library_module_has_a_layer() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(name) = line.strip_prefix("pub mod ") {
            let name = name.trim_end_matches(';');
            assert!(
                rank(name).is_some(),
                "src/lib.rs declares `{name}`, which LAYERS lacks"
            );
        }
    }
}
