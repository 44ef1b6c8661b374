//! Comparing a candidate results directory with a baseline: which cells
//! got more or less accurate, slower or faster, better or worse covered.
//!
//! load both directories ([`load`]) → per cell present on both sides, one
//! row per metric with its test ([`metrics`], [`hypothesis`]) → Holm's
//! correction over the family and criterion's rule ([`verdict`]) →
//! compare.csv and compare.md ([`output`]). docs/compare.md has the
//! choices and formulas.
//!
//! Cells on one side only are rows with verdict only-base or only-cand;
//! none is dropped. Only the verdict path sets the exit status 1: a
//! failure to load is [`CompareError::Input`] (exit 2) or
//! [`CompareError::Io`] (exit 3).

pub mod hypothesis;
pub mod load;
pub mod metrics;
pub mod output;
pub mod proposals;
pub mod runnoise;
pub mod verdict;

use load::ResultsDir;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// Why two directories cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// Bad input: a missing directory or file, a malformed table,
    /// directories of different experiments (exit 2).
    #[error("{0}")]
    Input(String),
    /// Reading or writing failed (exit 3).
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// The settings of a comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Family-wise significance level (Holm): 0.05 by default.
    pub alpha: f64,
    /// Noise threshold on the relative change |cand − base|/|base|: 0.05
    /// (Google Benchmark compare.py's +5%) by default.
    pub noise: f64,
    /// The noise threshold for time per ray: 0.10 by default, a floor on
    /// the size of a time change worth reporting; the noise between runs
    /// is the time test's business ([`runnoise`]; docs/compare.md, "The
    /// time test: noise between runs").
    pub time_noise: f64,
    /// Smallest change of the relative error metrics (rmse, bias), in
    /// units of the truth, that counts: 1e-6 by default. Deterministic
    /// cells whose error is at rounding level (float32 profiles ~1e-7,
    /// f64 ~1e-16) otherwise turn a last-digit difference (another libm,
    /// a refined reference) into a relative change of 100%.
    pub error_floor: f64,
    /// Compare time per ray (off for baselines from another machine).
    pub time: bool,
    /// Compare cells matched on their base label that ran under
    /// different profiles (`--across-profiles`); without it such a pair
    /// is bad input.
    pub across_profiles: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            alpha: 0.05,
            noise: 0.05,
            time_noise: 0.10,
            error_floor: 1e-6,
            time: true,
            across_profiles: false,
        }
    }
}

impl Options {
    /// Checks the settings; the message names the bad one.
    pub fn check(&self) -> Result<(), String> {
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(format!(
                "--alpha {}: expected a significance level in (0, 1), e.g. 0.05",
                self.alpha
            ));
        }
        for (flag, v) in [
            ("--noise", self.noise),
            ("--time-noise", self.time_noise),
            ("--error-floor", self.error_floor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "{flag} {v}: expected a relative threshold >= 0, e.g. 0.05"
                ));
            }
        }
        Ok(())
    }
}

/// The outcome of one metric's comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Verdict {
    Regressed,
    Improved,
    Unchanged,
    OnlyBase,
    OnlyCand,
}

impl Verdict {
    /// The name in compare.csv.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Regressed => "regressed",
            Verdict::Improved => "improved",
            Verdict::Unchanged => "unchanged",
            Verdict::OnlyBase => "only-base",
            Verdict::OnlyCand => "only-cand",
        }
    }
}

/// Which test produced a row's p-value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Not tested (see the row's note).
    None,
    /// Two-sided Mann–Whitney U.
    MannWhitney,
    /// Two-sided Welch's t.
    Welch,
    /// Two-sided pooled two-proportion z test.
    TwoProportion,
    /// Time per ray under the between-run noise model ([`runnoise`]).
    RunNoise,
    /// Zero variance on both sides: compared exactly.
    Exact,
}

impl Test {
    /// The name in compare.csv.
    pub fn name(self) -> &'static str {
        match self {
            Test::None => "",
            Test::MannWhitney => "mann-whitney",
            Test::Welch => "welch",
            Test::TwoProportion => "two-proportion",
            Test::RunNoise => "run-noise",
            Test::Exact => "exact",
        }
    }
}

/// Whether the candidate's value is worse than the base's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Worse,
    Better,
    /// Neither (equal values, or coverage that moved but is not further
    /// below nominal on either side).
    Neutral,
}

impl Direction {
    /// The name in compare.csv.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Worse => "worse",
            Direction::Better => "better",
            Direction::Neutral => "neutral",
        }
    }
}

/// One row of compare.csv: a cell × metric (× channel).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub cell: String,
    /// `rmse`, `bias`, `samples`, `nonfinite`, `time`, `coverage:<measure>`,
    /// or `cell` for a cell that is not comparable.
    pub metric: String,
    /// The channel tested or reported (`r`, `g`, `b`); empty when pooled.
    pub channel: String,
    pub base: Option<f64>,
    pub cand: Option<f64>,
    /// (cand − base)/|base|.
    pub change: Option<f64>,
    pub p_value: Option<f64>,
    pub p_adjusted: Option<f64>,
    pub verdict: Verdict,
    pub test: Test,
    pub effect: Option<f64>,
    pub direction: Option<Direction>,
    pub n_base: Option<u64>,
    pub n_cand: Option<u64>,
    pub note: String,
}

/// A finished comparison.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub base_dir: PathBuf,
    pub cand_dir: PathBuf,
    pub options: Options,
    /// Every row, cells in the candidate's order then base-only cells.
    pub rows: Vec<Row>,
    /// Tests in the Holm family.
    pub family: usize,
    /// Things the reader should know (hosts differ, coverage on one side).
    pub warnings: Vec<String>,
    /// Candidate cell -> baseline cell, for the cells matched on their
    /// base label whose ids differ (they ran under different profiles).
    pub matched: BTreeMap<String, String>,
    /// What each side ran under: the (base, candidate) overrides, as
    /// manifest.json records them (flag -> value).
    pub overrides: (BTreeMap<String, String>, BTreeMap<String, String>),
}

/// A cell's overall verdict: regressed if any metric regressed, else
/// improved if any improved, else only-base/only-cand, else unchanged.
pub fn cell_verdict<'a>(rows: impl Iterator<Item = &'a Row>) -> Verdict {
    rows.map(|r| r.verdict).min().unwrap_or(Verdict::Unchanged)
}

impl Comparison {
    /// True when any row regressed: the gate fails (exit 1).
    pub fn regressed(&self) -> bool {
        self.rows.iter().any(|r| r.verdict == Verdict::Regressed)
    }

    /// Every cell with its overall verdict, in row order.
    pub fn cells(&self) -> Vec<(&str, Verdict)> {
        let mut out: Vec<(&str, Verdict)> = Vec::new();
        let mut start = 0;
        while start < self.rows.len() {
            let cell = &self.rows[start].cell;
            let end = start
                + self.rows[start..]
                    .iter()
                    .take_while(|r| &r.cell == cell)
                    .count();
            out.push((cell, cell_verdict(self.rows[start..end].iter())));
            start = end;
        }
        out
    }
}

/// Compares the results in `cand` against those in `base`.
pub fn compare(base: &Path, cand: &Path, opts: &Options) -> Result<Comparison, CompareError> {
    opts.check().map_err(CompareError::Input)?;
    // Both directories at once (each load reads its trial-errors.csv
    // through once); the base's error first, as if loaded in turn.
    let (b, c) = rayon::join(|| load::load(base), || load::load(cand));
    let (b, c) = (b?, c?);
    let warnings = check_pair(&b, &c, opts)?;
    let coverage = b.has_coverage && c.has_coverage;

    let partner = partners(&b, &c, opts)?;
    let mut per_cell: Vec<Vec<Row>> = Vec::new();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for (ci, cc) in c.cells.iter().enumerate() {
        match partner[ci] {
            Some(bi) if b.cells[bi].ran() && cc.ran() => {
                pairs.push((bi, ci));
                per_cell.push(Vec::new());
            }
            Some(bi) => per_cell.push(vec![metrics::cell_row(
                &cc.id,
                Some(&b.cells[bi]),
                Some(cc),
            )]),
            None => per_cell.push(vec![metrics::cell_row(&cc.id, None, Some(cc))]),
        }
    }
    let matched: BTreeMap<String, String> = partner
        .iter()
        .enumerate()
        .filter_map(|(ci, p)| p.map(|bi| (ci, bi)))
        .filter(|&(ci, bi)| c.cells[ci].id != b.cells[bi].id)
        .map(|(ci, bi)| (c.cells[ci].id.clone(), b.cells[bi].id.clone()))
        .collect();
    let paired: HashSet<usize> = partner.iter().flatten().copied().collect();
    // The shift between the two runs common to every cell's time, from
    // every cell whose time is tested.
    let time = opts.time.then(|| {
        let sides: Vec<_> = pairs
            .iter()
            .filter_map(|&(bi, ci)| metrics::time_sides(&b.cells[bi], &c.cells[ci]))
            .collect();
        runnoise::drift(&sides)
    });
    // The tests of cells on both sides, one pair of cells' trials in
    // memory at a time (the two sides read in parallel), so that memory
    // holds the cells and one cell's trials, not one per worker.
    let computed: Vec<Vec<Row>> = pairs
        .iter()
        .map(|&(bi, ci)| {
            let (tb, tc) = rayon::join(|| b.with_trials(bi), || c.with_trials(ci));
            Ok(metrics::cell_rows(&tb?, &tc?, time, coverage))
        })
        .collect::<Result<_, CompareError>>()?;
    let mut computed = computed.into_iter();
    for (ci, cc) in c.cells.iter().enumerate() {
        if per_cell[ci].is_empty() {
            per_cell[ci] = computed.next().expect("one per pair");
            // A row names the candidate's cell (compare.csv's base_cell
            // names the baseline's where it differs).
            for r in &mut per_cell[ci] {
                r.cell.clone_from(&cc.id);
            }
        }
        debug_assert!(per_cell[ci].iter().all(|r| r.cell == cc.id));
    }
    let mut rows: Vec<Row> = per_cell.into_iter().flatten().collect();
    for (bi, bc) in b.cells.iter().enumerate() {
        if !paired.contains(&bi) {
            rows.push(metrics::cell_row(&bc.id, Some(bc), None));
        }
    }
    let family = verdict::decide(&mut rows, opts);
    let mut warnings = warnings;
    if opts.time {
        warnings.extend(machine_speed(&b, &c, opts));
    }
    warnings.extend(time_drift(&rows, opts));
    Ok(Comparison {
        base_dir: base.to_path_buf(),
        cand_dir: cand.to_path_buf(),
        options: *opts,
        rows,
        family,
        warnings,
        matched,
        overrides: (b.overrides(), c.overrides()),
    })
}

/// The baseline partner of every candidate cell: the cell with the same
/// id, else the one cell left on each side with the same key (scene and
/// base label, docs/compare.md "Which cells are compared"). Pairs that
/// ran under different profiles are bad input unless `--across-profiles`
/// asks for them.
fn partners(
    b: &ResultsDir,
    c: &ResultsDir,
    opts: &Options,
) -> Result<Vec<Option<usize>>, CompareError> {
    let mut partner: Vec<Option<usize>> = c
        .cells
        .iter()
        .map(|x| b.index.get(&x.id).copied())
        .collect();
    let taken: HashSet<usize> = partner.iter().flatten().copied().collect();
    let mut left: HashMap<&str, Vec<usize>> = HashMap::new();
    for (bi, x) in b.cells.iter().enumerate() {
        if !taken.contains(&bi) {
            left.entry(x.key.as_str()).or_default().push(bi);
        }
    }
    let mut wanted: HashMap<&str, usize> = HashMap::new();
    for (ci, x) in c.cells.iter().enumerate() {
        if partner[ci].is_none() {
            *wanted.entry(x.key.as_str()).or_default() += 1;
        }
    }
    for (ci, x) in c.cells.iter().enumerate() {
        if partner[ci].is_some() || wanted.get(x.key.as_str()) != Some(&1) {
            continue;
        }
        if let Some(&[bi]) = left.get(x.key.as_str()).map(Vec::as_slice) {
            partner[ci] = Some(bi);
        }
    }
    let across: Vec<(usize, usize)> = partner
        .iter()
        .enumerate()
        .filter_map(|(ci, p)| p.map(|bi| (bi, ci)))
        .filter(|&(bi, ci)| b.cells[bi].profile != c.cells[ci].profile)
        .collect();
    if let (Some(&(bi, ci)), false) = (across.first(), opts.across_profiles) {
        return Err(CompareError::Input(format!(
            "{} matching cells ran under different profiles, e.g. `{}` in {} against `{}` in {}: \
             pass --across-profiles to compare them (each change is then reported once, naming both profiles)",
            across.len(),
            b.cells[bi].id,
            b.dir.display(),
            c.cells[ci].id,
            c.dir.display()
        )));
    }
    Ok(partner)
}

/// A note when the reference workload ran at another speed in the two
/// runs (median over cells of each cell's median CPU ns per reference
/// unit) by more than the time noise threshold: the machine's speed
/// changed between the runs, and the time rows, in reference units,
/// have that change divided out.
fn machine_speed(b: &ResultsDir, c: &ResultsDir, opts: &Options) -> Option<String> {
    let side = |d: &ResultsDir| -> Option<f64> {
        let v: Vec<f64> = d
            .cells
            .iter()
            .filter_map(|x| x.ref_ns.as_ref().filter(|r| !r.is_empty()))
            .map(|r| metrics::median(r))
            .collect();
        (!v.is_empty()).then(|| metrics::median(&v))
    };
    let ratio = side(c)? / side(b)?;
    ((ratio - 1.0).abs() > opts.time_noise).then(|| {
        format!(
            "the reference workload took {ratio:.3}× its base time in the candidate run: the \
             machine ran {} between the runs; the time rows are in reference units, which \
             divide that out",
            if ratio > 1.0 { "slower" } else { "faster" }
        )
    })
}

/// A warning when the median cell's time ratio (cand/base) is beyond the
/// time noise threshold: the whole candidate run was faster or slower.
/// With times in reference units (docs/compare.md, "How time is
/// measured") the machine's speed is divided out, so that is most likely
/// a change to code every cell runs; with times in ns (older files) it
/// may as well be the machine.
fn time_drift(rows: &[Row], opts: &Options) -> Option<String> {
    let mut ratios: Vec<f64> = rows
        .iter()
        .filter(|r| r.metric == "time")
        .filter_map(|r| match (r.base, r.cand) {
            (Some(b), Some(c)) if b > 0.0 && c.is_finite() => Some(c / b),
            _ => None,
        })
        .collect();
    if ratios.len() < 3 {
        return None;
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    ((median - 1.0).abs() > opts.time_noise).then(|| {
        format!(
            "time per ray: the median cell's candidate/base ratio is {median:.3}, beyond the \
             {}% time noise threshold: the whole candidate run was {}, relative to the \
             reference workload where both runs timed it. That is a change to code every cell \
             runs, or (times in ns, without a reference) a change in the machine's speed",
            100.0 * opts.time_noise,
            if median > 1.0 { "slower" } else { "faster" }
        )
    })
}

/// Checks that the two directories belong together; returns warnings.
fn check_pair(b: &ResultsDir, c: &ResultsDir, opts: &Options) -> Result<Vec<String>, CompareError> {
    let mut warnings = Vec::new();
    if let (Some(mb), Some(mc)) = (&b.manifest, &c.manifest) {
        if let (Some(eb), Some(ec)) = (&mb.experiment, &mc.experiment) {
            if eb != ec {
                return Err(CompareError::Input(format!(
                    "{} is experiment `{eb}` but {} is experiment `{ec}`: compare runs of one experiment",
                    b.dir.display(),
                    c.dir.display()
                )));
            }
        }
        if mb.shard != mc.shard {
            let s = |x: &Option<String>| x.clone().unwrap_or_else(|| "the whole run".into());
            return Err(CompareError::Input(format!(
                "{} holds {} but {} holds {}: merge the shards first (mediabench merge)",
                b.dir.display(),
                s(&mb.shard),
                c.dir.display(),
                s(&mc.shard)
            )));
        }
        if opts.time && mb.host != mc.host {
            warnings.push(format!(
                "base ran on {} and candidate on {}: time changes include the machines' difference (--no-time leaves time out)",
                mb.host.as_deref().unwrap_or("an unknown host"),
                mc.host.as_deref().unwrap_or("an unknown host")
            ));
        }
    }
    let keys: HashSet<&str> = c.cells.iter().map(|x| x.key.as_str()).collect();
    if !b
        .cells
        .iter()
        .any(|x| c.get(&x.id).is_some() || keys.contains(x.key.as_str()))
    {
        return Err(CompareError::Input(format!(
            "{} and {} have no cell in common: not runs of one experiment",
            b.dir.display(),
            c.dir.display()
        )));
    }
    if b.has_coverage != c.has_coverage {
        let (with, without) = if b.has_coverage {
            ("base", "candidate")
        } else {
            ("candidate", "base")
        };
        warnings.push(format!(
            "coverage.csv only in the {with}: coverage not compared (the {without} predates it)"
        ));
    }
    Ok(warnings)
}
