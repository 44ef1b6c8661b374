//! Generated documentation stays true to the code.

fn doc(name: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name)).unwrap()
}

#[test]
fn switch_table_is_current() {
    let table = mediabench::sampling::profile::switch_table_markdown();
    assert!(
        doc("docs/switches.md").contains(&table),
        "docs/switches.md is stale: regenerate its table with `mediabench list switches`"
    );
}

#[test]
fn column_tables_are_current() {
    let tables = mediabench::report::columns::markdown();
    assert!(
        doc("docs/columns.md").contains(&tables),
        "docs/columns.md is stale: regenerate its tables with `mediabench list columns`"
    );
}

#[test]
fn every_catalogue_scene_parses_and_has_a_description() {
    let scenes = mediabench::scene::catalogue::all().unwrap();
    assert!(scenes.len() >= 30, "{} scenes", scenes.len());
    for s in &scenes {
        assert!(!s.description.is_empty(), "{}", s.name);
        assert!(!s.tags.is_empty(), "{}", s.name);
    }
}

#[test]
fn every_embedded_experiment_parses() {
    for e in mediabench::experiment::embedded() {
        mediabench::experiment::load_embedded(e.name)
            .unwrap()
            .unwrap_or_else(|err| panic!("{err}"));
    }
}

/// Every file under `dir` (recursively) whose name ends with one of `exts`.
fn files(dir: &std::path::Path, exts: &[&str], out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, exts, out);
        } else if exts.iter().any(|x| p.to_string_lossy().ends_with(x)) {
            out.push(p);
        }
    }
}

/// The citations in `text`: (cited file as written, its § sections). A
/// citation is a word ending in `.md` (letters, digits, `_`, `-`, `.`,
/// `/`), followed by the `§N` marks up to the end of the clause (`)`,
/// `;`, `|`, `"`, a sentence end or the line's end).
fn citations(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    for line in text.lines() {
        let b = line.as_bytes();
        let mut i = 0;
        while let Some(k) = line[i..].find(".md") {
            let end = i + k + 3;
            let word = |c: u8| c.is_ascii_alphanumeric() || b"_-./".contains(&c);
            let mut start = i + k;
            while start > 0 && word(b[start - 1]) {
                start -= 1;
            }
            let name = &line[start..end];
            let followed = b.get(end).copied();
            i = end;
            if name.len() <= 3
                || followed.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_')
                || name.contains("://")
                || line[..start].ends_with("://")
            {
                continue;
            }
            let rest = &line[end..];
            let stop = rest
                .find([')', ';', '|', '"', '`', ']'])
                .unwrap_or(rest.len());
            let stop = rest[..stop]
                .find(". ")
                .map(|s| s.min(stop))
                .unwrap_or(stop)
                .min(rest.find(".md").unwrap_or(rest.len()));
            let mut secs = Vec::new();
            let clause = &rest[..stop];
            for (j, _) in clause.match_indices('§') {
                let num: String = clause[j + '§'.len_utf8()..]
                    .trim_start()
                    .chars()
                    .take_while(|c| c.is_ascii_digit() || *c == '.')
                    .collect();
                let num = num.trim_end_matches('.').to_string();
                if !num.is_empty() {
                    secs.push(num);
                }
            }
            out.push((name.to_string(), secs));
        }
    }
    out
}

/// True when `doc` has a heading numbered `sec` (`## 3. …`, `### 3.1 …`).
fn has_section(doc: &str, sec: &str) -> bool {
    doc.lines().any(|l| {
        let h = l.trim_start_matches('#');
        h.len() < l.len()
            && h.strip_prefix(' ').is_some_and(|h| {
                h.strip_prefix(sec).is_some_and(|r| {
                    r.is_empty()
                        || r.starts_with(". ")
                        || r.starts_with(' ')
                        || r.starts_with('.') && !r[1..].starts_with(|c: char| c.is_ascii_digit())
                })
            })
    })
}

#[test]
fn every_citation_in_src_and_docs_resolves_to_a_file_and_section() {
    // The code and the docs cite the project's own pages only: each
    // `NAME.md §N` must name a file of this repository (a path from the
    // root, e.g. docs/povray-media.md; or, in docs/, a sibling page) with
    // a heading numbered N.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut all = Vec::new();
    files(&root.join("src"), &[".rs"], &mut all);
    files(&root.join("docs"), &[".md"], &mut all);
    all.push(root.join("README.md"));
    all.push(root.join("ARCHITECTURE.md"));
    let mut checked = 0;
    let mut bad = Vec::new();
    for f in &all {
        let text = std::fs::read_to_string(f).unwrap();
        for (name, secs) in citations(&text) {
            // The Markdown files a run writes are outputs, not citations.
            use mediabench::report::layout::{COMPARE_MD, PROPOSALS_MD, REPORT_MD};
            if secs.is_empty() && (name == REPORT_MD || name == COMPARE_MD || name == PROPOSALS_MD)
            {
                continue;
            }
            // From the repository root; a page of docs/ may also cite its
            // sibling pages by name.
            let candidates = [root.join(&name), f.parent().unwrap().join(&name)];
            let Some(target) = candidates.iter().find(|p| p.is_file()) else {
                bad.push(format!("{}: {name}: no such file", f.display()));
                continue;
            };
            let doc = std::fs::read_to_string(target).unwrap();
            for s in &secs {
                if !has_section(&doc, s) {
                    bad.push(format!("{}: {name} §{s}: no such section", f.display()));
                }
            }
            checked += 1;
        }
    }
    assert!(bad.is_empty(), "unresolved citations:\n{}", bad.join("\n"));
    assert!(checked > 50, "only {checked} citations found");
}

#[test]
fn the_citation_reader_finds_files_and_sections() {
    let c = citations("x (povray-media.md §3.1, §6; references.md §1). See chdtri.md §2–§8.");
    assert_eq!(
        c,
        vec![
            (
                "povray-media.md".to_string(),
                vec!["3.1".into(), "6".into()]
            ),
            ("references.md".to_string(), vec!["1".into()]),
            ("chdtri.md".to_string(), vec!["2".into(), "8".into()]),
        ]
    );
    assert!(has_section("## 3. One\n### 3.1 Two\n", "3.1"));
    assert!(has_section("## 3. One\n", "3"));
    assert!(!has_section("## 3. One\n### 3.1 Two\n", "3.2"));
    assert!(!has_section("## 31. One\n", "3"));
}
