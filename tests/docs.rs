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
