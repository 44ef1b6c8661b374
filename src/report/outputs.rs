//! The registry of output files: every file a run, a study or a
//! comparison can write into a results directory, declared once — its
//! name, its columns, what one row is, when it is written, how `merge`
//! combines the shards' copies, and whether the report and compare need
//! it. The driver, `merge`, the report's loader, compare and
//! docs/columns.md all read this table, so they cannot drift apart.
//!
//! A new output file is one [`OutputFile`] constant plus its entry in
//! [`FILES`] (and, for a CSV file, its column list in
//! [`super::columns`]); merge, the docs and the file-set tests follow
//! from the row. docs/columns.md, "Adding an output file", says the same.

use super::columns::{self, Column};

/// What one row of the file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rows {
    /// One row (or a block of rows) per cell, in cell order.
    PerCell,
    /// One row per trial, in (cell, trial) order.
    PerTrial,
    /// One row per (scene, physics) reference, sorted.
    PerReference,
    /// One row per study design point and measure.
    PerStudyRow,
    /// One row per compared cell × metric.
    PerComparisonRow,
    /// Not a table (JSON, Markdown, HTML).
    Document,
}

/// When the file is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// By every run of an experiment with cells.
    Run,
    /// By a run with `--raw`.
    Raw,
    /// By a run in which some configuration has a stop rule.
    StopRule,
    /// By a run of an experiment with `[[stability]]` notes.
    Stability,
    /// By an isolation study (`[stoprule]`).
    Study,
    /// By the canonical transmittance study (`[canonical]`).
    Canonical,
    /// By every run, study and merge.
    Always,
    /// By `mediabench compare` (and `run --baseline`) into the candidate.
    Compare,
    /// By every run, report and merge of a directory holding the proposed
    /// changes' cells (`GROUP-base` and `GROUP-X` labels,
    /// experiments/proposals.toml).
    Proposals,
}

/// The kind of run, as far as which files it writes is concerned.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunKind {
    /// A stop-rule isolation study (`[stoprule]`).
    pub study: bool,
    /// The canonical transmittance study (`[canonical]`).
    pub canonical: bool,
    pub raw: bool,
    pub stop_rule: bool,
    pub stability: bool,
}

impl When {
    /// True when a run of `kind` writes the file.
    pub fn applies(self, kind: &RunKind) -> bool {
        match self {
            When::Run => !kind.study && !kind.canonical,
            When::Raw => !kind.study && !kind.canonical && kind.raw,
            When::StopRule => !kind.study && !kind.canonical && kind.stop_rule,
            When::Stability => !kind.study && !kind.canonical && kind.stability,
            When::Study => kind.study,
            When::Canonical => kind.canonical,
            When::Always => true,
            When::Compare | When::Proposals => false,
        }
    }

    fn text(self) -> &'static str {
        match self {
            When::Run => "every run",
            When::Raw => "runs with `--raw`",
            When::StopRule => "runs in which some configuration has a stop rule",
            When::Stability => "runs of experiments with `[[stability]]` notes",
            When::Study => "isolation studies (`[stoprule]`)",
            When::Canonical => "the canonical transmittance study (`[canonical]`)",
            When::Always => "every run, study and merge",
            When::Compare => "`mediabench compare` and `run --baseline`, into the candidate",
            When::Proposals => "runs, reports and merges of directories with proposals cells (`GROUP-base`, `GROUP-X`; experiments/proposals.toml)",
        }
    }
}

/// How `merge` combines the shards' copies of a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Merge {
    /// The shards' per-cell blocks interleaved back into cell order
    /// (shard I of N holds cells I−1, I−1+N, …).
    Interleave,
    /// The sorted union of the shards' rows.
    SortedUnion,
    /// Written again by merge from the shards' (the manifest) or from the
    /// merged files (the report).
    Rebuilt,
    /// Never in a shard: studies refuse `--shard`, compare runs on whole
    /// runs.
    NotSharded,
}

impl Merge {
    fn text(self) -> &'static str {
        match self {
            Merge::Interleave => "per-cell blocks interleaved into cell order",
            Merge::SortedUnion => "sorted union of the shards' rows",
            Merge::Rebuilt => "written again by merge",
            Merge::NotSharded => "never sharded",
        }
    }
}

/// Whether a reader needs the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Need {
    /// Missing is bad input.
    Required,
    /// Read when present.
    Optional,
    /// Not read.
    Unused,
}

impl Need {
    fn text(self) -> &'static str {
        match self {
            Need::Required => "required",
            Need::Optional => "when present",
            Need::Unused => "no",
        }
    }
}

/// One output file.
#[derive(Clone, Copy, Debug)]
pub struct OutputFile {
    pub name: &'static str,
    /// Its columns (CSV files); empty for documents.
    pub columns: &'static [Column],
    /// What it holds, for docs/columns.md.
    pub what: &'static str,
    pub rows: Rows,
    pub written: When,
    pub merge: Merge,
    /// True when the same experiment and seed give the same bytes
    /// whatever the threads or shards (a merge of shards equals the
    /// unsharded run's file byte for byte).
    pub deterministic: bool,
    /// Whether the report of a run (or a study) needs it.
    pub report: Need,
    /// Whether compare reads it.
    pub compare: Need,
}

pub const SUMMARY: OutputFile = OutputFile {
    name: "summary.csv",
    columns: columns::SUMMARY,
    what: "one row per cell (scene × configuration label)",
    rows: Rows::PerCell,
    written: When::Run,
    merge: Merge::Interleave,
    deterministic: true,
    report: Need::Required,
    compare: Need::Required,
};

pub const TIMING: OutputFile = OutputFile {
    name: "timing.csv",
    columns: columns::TIMING,
    what: "measured times, one row per cell that ran; not deterministic",
    rows: Rows::PerCell,
    written: When::Run,
    merge: Merge::Interleave,
    deterministic: false,
    report: Need::Required,
    compare: Need::Required,
};

pub const REFERENCES: OutputFile = OutputFile {
    name: "references.csv",
    columns: columns::REFERENCES,
    what: "one row per (scene, physics switches) used, sorted",
    rows: Rows::PerReference,
    written: When::Run,
    merge: Merge::SortedUnion,
    deterministic: true,
    report: Need::Required,
    compare: Need::Unused,
};

pub const TRIAL_ERRORS: OutputFile = OutputFile {
    name: "trial-errors.csv",
    columns: columns::TRIAL_ERRORS,
    what: "one row per trial, in (cell, trial) order",
    rows: Rows::PerTrial,
    written: When::Run,
    merge: Merge::Interleave,
    deterministic: true,
    report: Need::Required,
    compare: Need::Required,
};

pub const TRIALS: OutputFile = OutputFile {
    name: "trials.csv",
    columns: columns::TRIALS,
    what: "every trial's estimate and counters, one row per trial",
    rows: Rows::PerTrial,
    written: When::Raw,
    merge: Merge::Interleave,
    deterministic: true,
    report: Need::Unused,
    compare: Need::Unused,
};

pub const COVERAGE: OutputFile = OutputFile {
    name: "coverage.csv",
    columns: columns::COVERAGE,
    what: "one row per (cell with a stop rule, measure, channel), in cell order. Definitions in docs/coverage.md",
    rows: Rows::PerCell,
    written: When::StopRule,
    merge: Merge::Interleave,
    deterministic: true,
    report: Need::Optional,
    compare: Need::Optional,
};

pub const STABILITY: OutputFile = OutputFile {
    name: "stability.csv",
    columns: columns::STABILITY,
    what: "the stability suite's verdict, one row per cell (experiments/stiff.toml)",
    rows: Rows::PerCell,
    written: When::Stability,
    merge: Merge::Interleave,
    deterministic: true,
    report: Need::Optional,
    compare: Need::Unused,
};

pub const STOPRULE: OutputFile = OutputFile {
    name: "stoprule.csv",
    columns: columns::STOPRULE,
    what: "the isolation study (an experiment with a `[stoprule]` table, e.g. experiments/stoprule.toml): one row per (family, n_opt, min, max, confidence, rule, measure), in file order",
    rows: Rows::PerStudyRow,
    written: When::Study,
    merge: Merge::NotSharded,
    deterministic: true,
    report: Need::Required,
    compare: Need::Unused,
};

pub const CANONICAL: OutputFile = OutputFile {
    name: "canonical.csv",
    columns: columns::CANONICAL,
    what: "the canonical transmittance study (an experiment with a `[canonical]` table, e.g. `mediabench run canonical`; docs/canonical.md): one row per (profile, mode, estimator, grid cell), in that order",
    rows: Rows::PerStudyRow,
    written: When::Canonical,
    merge: Merge::NotSharded,
    deterministic: true,
    report: Need::Required,
    compare: Need::Unused,
};

pub const CANONICAL_TIMING: OutputFile = OutputFile {
    name: "canonical-timing.csv",
    columns: columns::CANONICAL_TIMING,
    what: "measured times of the canonical study, one row per canonical.csv row; not deterministic",
    rows: Rows::PerStudyRow,
    written: When::Canonical,
    merge: Merge::NotSharded,
    deterministic: false,
    report: Need::Required,
    compare: Need::Unused,
};

pub const COMPARE: OutputFile = OutputFile {
    name: "compare.csv",
    columns: columns::COMPARE,
    what: "one row per cell × metric, cells in the candidate's order, then cells only in the base; see docs/compare.md",
    rows: Rows::PerComparisonRow,
    written: When::Compare,
    merge: Merge::NotSharded,
    deterministic: false,
    report: Need::Optional,
    compare: Need::Unused,
};

pub const COMPARE_MD: OutputFile = OutputFile {
    name: "compare.md",
    columns: &[],
    what: "the comparison in Markdown: the overrides of both sides, regressed and improved rows, cells on one side only, unchanged cells by name",
    rows: Rows::Document,
    written: When::Compare,
    merge: Merge::NotSharded,
    deterministic: false,
    report: Need::Unused,
    compare: Need::Unused,
};

pub const PROPOSALS_MD: OutputFile = OutputFile {
    name: "proposals.md",
    columns: &[],
    what: "the section \"What each proposed change buys\" (docs/proposals.md): every `GROUP-X` cell against its scene's `GROUP-base` cell with compare's tests and Holm over the section; also appended to report.md",
    rows: Rows::Document,
    written: When::Proposals,
    merge: Merge::Rebuilt,
    deterministic: false,
    report: Need::Unused,
    compare: Need::Unused,
};

pub const MANIFEST: OutputFile = OutputFile {
    name: "manifest.json",
    columns: &[],
    what: "what produced the directory: the mediabench version; the build (git commit and dirty flag embedded at compile time, \"unknown\" outside a git checkout, rustc's version, the build id); the experiment's source and hash, the plan hash; every command-line override (`overrides`) and the other options given (`run_options`); the configurations that ran (`configs`: label, profile, `#version`, settings, switch overrides; a one-off run's generated ones); master seed, trials and batches per cell, cells, shard, thread count, host, start and end times, wall time, the time of each phase and the peak resident set size",
    rows: Rows::Document,
    written: When::Always,
    merge: Merge::Rebuilt,
    deterministic: false,
    report: Need::Required,
    compare: Need::Optional,
};

pub const REPORT_HTML: OutputFile = OutputFile {
    name: "report.html",
    columns: &[],
    what: "one self-contained page: the overrides and build, the headline tables, the charts (NAME.svg and NAME.png beside it) inlined, the manifest and links to the files",
    rows: Rows::Document,
    written: When::Always,
    merge: Merge::Rebuilt,
    deterministic: false,
    report: Need::Unused,
    compare: Need::Unused,
};

pub const REPORT_MD: OutputFile = OutputFile {
    name: "report.md",
    columns: &[],
    what: "the overrides, the build and the headline tables in Markdown, for a CI summary",
    rows: Rows::Document,
    written: When::Always,
    merge: Merge::Rebuilt,
    deterministic: false,
    report: Need::Unused,
    compare: Need::Unused,
};

/// Every output file, in the order docs/columns.md lists them.
pub const FILES: &[OutputFile] = &[
    SUMMARY,
    TIMING,
    REFERENCES,
    TRIAL_ERRORS,
    TRIALS,
    COVERAGE,
    STOPRULE,
    CANONICAL,
    CANONICAL_TIMING,
    STABILITY,
    COMPARE,
    COMPARE_MD,
    PROPOSALS_MD,
    MANIFEST,
    REPORT_HTML,
    REPORT_MD,
];

/// The declared file named `name`.
pub fn get(name: &str) -> Option<&'static OutputFile> {
    FILES.iter().find(|f| f.name == name)
}

/// The files a run of `kind` writes (charts aside).
pub fn written_by(kind: &RunKind) -> Vec<&'static OutputFile> {
    FILES.iter().filter(|f| f.written.applies(kind)).collect()
}

/// docs/columns.md's generated part: the file table, then every CSV
/// file's columns.
pub fn markdown() -> String {
    let mut out = String::from(
        "## The files\n\n| file | one row per | written by | merge | deterministic | report needs | compare reads |\n|---|---|---|---|---|---|---|\n",
    );
    for f in FILES {
        let rows = match f.rows {
            Rows::PerCell => "cell",
            Rows::PerTrial => "trial",
            Rows::PerReference => "reference",
            Rows::PerStudyRow => "study point × measure",
            Rows::PerComparisonRow => "cell × metric",
            Rows::Document => "(document)",
        };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} |\n",
            f.name,
            rows,
            f.written.text(),
            f.merge.text(),
            if f.deterministic { "yes" } else { "no" },
            f.report.text(),
            f.compare.text()
        ));
    }
    out.push('\n');
    for f in FILES {
        if f.columns.is_empty() {
            continue;
        }
        out.push_str(&format!(
            "## {}\n\n{}; written by {}; {}.\n\n| column | unit | meaning |\n|---|---|---|\n",
            f.name,
            f.what,
            f.written.text(),
            if f.deterministic {
                "deterministic"
            } else {
                "not deterministic"
            }
        ));
        for c in f.columns {
            let meaning = if c.meaning.is_empty() {
                "as above, this channel"
            } else {
                c.meaning
            };
            out.push_str(&format!(
                "| `{}` | {} | {}{} |\n",
                c.name,
                c.unit,
                meaning.replace('|', "\\|"),
                c.group.note()
            ));
        }
        out.push('\n');
    }
    for f in FILES.iter().filter(|f| f.columns.is_empty()) {
        out.push_str(&format!("- `{}`: {}.\n", f.name, f.what));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_csv_files_have_columns() {
        for (i, f) in FILES.iter().enumerate() {
            assert!(FILES[..i].iter().all(|g| g.name != f.name), "{}", f.name);
            assert_eq!(
                f.name.ends_with(".csv"),
                !f.columns.is_empty(),
                "{}",
                f.name
            );
            if f.rows == Rows::PerCell || f.rows == Rows::PerTrial {
                assert_eq!(
                    f.columns[0].name, "cell",
                    "{}: merge keys on the cell",
                    f.name
                );
            }
        }
    }
}
