//! The command line: clap definitions only. `main.rs` parses and
//! dispatches; the work is in the library.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "mediabench",
    version,
    about = "Statistical test-and-benchmark harness for POV-Ray's media sampling methods",
    long_about = "mediabench runs POV-Ray's media sampling methods 1, 2 and 3 (as the 3.6 \
documentation describes them, and as POV-Ray 3.6.1, 3.7.0 and 3.8 really run them) over a \
catalogue of one-ray scenes, and measures error against exact references, samples spent, run \
time and the coverage of the chi-squared stop rule.\n\nExit codes: 0 success, 1 regression \
found by compare, 2 bad input, 3 runtime failure."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
// One value per process, parsed once: boxing the largest variant buys nothing.
#[allow(clippy::large_enum_variant)]
pub enum Command {
    /// Run experiments and write CSV tables, charts and a report.
    #[command(
        after_help = "Examples:\n  mediabench run                      # the embedded nightly-quick experiment\n  mediabench run my-scene.toml        # methods 1, 2 and 3 on my own scene\n  mediabench run absemit spot8 --methods 1,3 --set intervals=5 --profile pov-3.7.0\n  mediabench run experiments/nightly.toml --threads 2\n  mediabench run --profile corrected --scenes absemit,grad --trials 64\n  mediabench run --shard 1/4 --out results/shard1\n  mediabench run --baseline results/baseline/nightly-quick --out results/candidate\n  mediabench run povray --engine povray=/opt/pov/bin/povray --out results/povray-changed"
    )]
    Run(RunArgs),
    /// Compare a candidate results directory with a baseline: which cells
    /// regressed or improved in accuracy, bias, samples, time and coverage.
    #[command(
        after_help = "Examples:\n  mediabench compare results/base results/nightly-quick\n  mediabench compare base cand --alpha 0.01 --noise 0.10\n  mediabench compare results/baseline/nightly-quick results/nightly-quick --no-time\n  mediabench compare results/nightly-quick+profile=pov-3.7.0 results/nightly-quick+profile=pov-3.8 --across-profiles\n\nWrites compare.csv and compare.md into CAND_DIR and prints the markdown (docs/compare.md\nhas the tests and thresholds). Exit codes: 0 nothing regressed, 1 a regression, 2 bad input\n(missing directories or files, different experiments), 3 a runtime failure."
    )]
    Compare(CompareArgs),
    /// Replay POV-Ray 3.7's random stream pixel by pixel, as a real render.
    #[command(
        after_help = "Examples:\n  mediabench replay absemit --set method=1 --set samples=1 --pixels 64x64 --out absemit.png\n  mediabench replay spot1soft --profile pov-3.8 --pixels 32x16 --out px.csv\n  mediabench replay my-scene.toml --pov-version 3.1 --pixels 64x64"
    )]
    Replay(ReplayArgs),
    /// Print the effective sampling defaults next to the 3.6 documentation's.
    #[command(
        after_help = "Examples:\n  mediabench defaults\n  mediabench defaults --profile pov-3.7.0 --pov-version 3.1"
    )]
    Defaults(DefaultsArgs),
    /// List catalogue scenes, profiles, switches or experiments.
    #[command(after_help = "Examples:\n  mediabench list scenes\n  mediabench list switches")]
    List {
        /// scenes, profiles, switches, experiments or columns
        what: String,
    },
    /// Show a scene: its definition, what it needs, its plan and reference.
    #[command(
        after_help = "Examples:\n  mediabench show spot8\n  mediabench show my-scene.toml --profile pov-3.7.0 --set intervals=5"
    )]
    Show(ShowArgs),
    /// Merge the shards of a run (`run --shard I/N`) into one results directory.
    #[command(
        after_help = "Examples:\n  mediabench merge results/s1 results/s2 results/s3 --out results/nightly\n\nEvery shard must come from the same experiment, seed, trials and binary; the merged\nsummary.csv, coverage.csv and trial-errors.csv equal those of one unsharded run byte for byte."
    )]
    Merge {
        /// The shard directories, in any order.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the merged results.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the overhead ratio: each method's time per ray against the bare
    /// cost of the same density and source evaluations.
    #[command(
        after_help = "Examples:\n  mediabench bench\n  mediabench bench --blocks 41 --rays 512"
    )]
    Bench {
        /// Timing blocks per configuration (the ratio is their median).
        #[arg(long, default_value_t = 21)]
        blocks: usize,
        /// Rays per block.
        #[arg(long, default_value_t = 256)]
        rays: usize,
    },
    /// Print the exact reference value of scenes, with its error bound.
    #[command(
        after_help = "Examples:\n  mediabench reference\n  mediabench reference absemit spot8 --profile pov-3.6.1"
    )]
    Reference(ReferenceArgs),
    /// Regenerate the charts, report.html and report.md of a results directory from its files.
    #[command(
        after_help = "Examples:\n  mediabench report results/nightly-quick\n  mediabench report results/baseline/nightly-quick\n\nReads summary.csv, timing.csv, references.csv, trial-errors.csv and manifest.json (and\ncoverage.csv, stoprule.csv and compare.csv when present); writes the charts (NAME.svg,\nNAME.png), report.html and report.md into the same directory. `mediabench run` does this at the end of every run."
    )]
    Report(ReportArgs),
    /// Write a scene as a POV-Ray scene file whose every pixel traces the scene's ray.
    #[command(
        after_help = "Examples:\n  mediabench export grad --pov grad.pov --set method=1 --set samples=4,4\n  mediabench export my-scene.toml --pov out.pov --pov-version 3.5\n\nRender it as docs/oracle.md §2 does: povray +Iout.pov +Oout.png +FN16 +W64 +H64 +BS64 -A -D +WT1 +V\nFile_Gamma=1.0. A scene POV-Ray cannot express (value noise, inverse-square lights) is\nrefused with the reason (exit 2); nothing is written then."
    )]
    Export(ExportArgs),
    /// Render scenes with a POV-Ray binary and compare each render with the model's replay.
    #[command(
        after_help = "Examples:\n  mediabench verify --out results/verify\n  mediabench verify grad spot8 --methods 3 --engine povray=/opt/pov/bin/povray --out v\n\nEvery scene (default: the whole catalogue) × method is exported, rendered at the largest\nsize whose draws fit POV-Ray's 32768-entry table, and replayed under the profile (default\npov-3.7.0). Writes verify.csv and verify.html (reference / new / diff images of differing\ncells) into --out. Exit 0 when every renderable cell is bit-exact, 1 otherwise."
    )]
    Verify(VerifyArgs),
}

/// `mediabench export SCENE --pov OUT.pov`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// A catalogue scene name or a scene file.
    pub scene: String,
    /// The .pov file to write.
    #[arg(long)]
    pub pov: PathBuf,
    /// A sampling keyword, as in POV-Ray (see `run --set`). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The `#version` to write: 3.1, 3.5, 3.7, ... or none.
    #[arg(long = "pov-version", default_value = "3.7")]
    pub pov_version: String,
    /// The orthographic camera's width and height.
    #[arg(long = "camera-size", value_name = "SIZE", default_value_t = 1e-9)]
    pub camera_size: f64,
}

/// `mediabench verify [SCENE...]`.
#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Catalogue scene names or scene files (default: the whole catalogue).
    pub scenes: Vec<String>,
    /// The methods to verify, comma-separated.
    #[arg(long, default_value = "1,2,3")]
    pub methods: String,
    /// The engine: povray or povray=/path/to/binary.
    #[arg(long, default_value = "povray")]
    pub engine: String,
    /// The model's profile to replay with.
    #[arg(long, default_value = "pov-3.7.0")]
    pub profile: String,
    /// The scene's POV-Ray #version.
    #[arg(long = "pov-version", default_value = "3.7")]
    pub pov_version: String,
    /// Further sampling keywords for every cell. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The exported camera's width.
    #[arg(long = "camera-size", value_name = "SIZE", default_value_t = 1e-9)]
    pub camera_size: f64,
    /// Where to write verify.csv, verify.html and the cells' files.
    #[arg(long)]
    pub out: PathBuf,
}

/// `mediabench compare BASE_DIR CAND_DIR`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The baseline results directory.
    #[arg(value_name = "BASE_DIR")]
    pub base: PathBuf,
    /// The candidate results directory; compare.csv and compare.md are
    /// written into it.
    #[arg(value_name = "CAND_DIR")]
    pub cand: PathBuf,
    /// Family-wise significance level (Holm's correction over every cell ×
    /// metric).
    #[arg(long, default_value_t = 0.05)]
    pub alpha: f64,
    /// Noise threshold: a change counts only when |cand − base|/|base|
    /// exceeds it.
    #[arg(long, default_value_t = 0.05)]
    pub noise: f64,
    /// Floor on a time per ray change worth reporting (default 0.10; the
    /// noise between runs is the time test's, docs/compare.md).
    #[arg(long = "time-noise")]
    pub time_noise: Option<f64>,
    /// Smallest change of relative RMSE or relative bias (in units of the
    /// truth) that counts; below it errors are at rounding level.
    #[arg(long = "error-floor", default_value_t = 1e-6)]
    pub error_floor: f64,
    /// Leave time per ray out (for a baseline from another machine).
    #[arg(long = "no-time")]
    pub no_time: bool,
    /// Compare cells matched on their base label that ran under different
    /// profiles (e.g. a `--profile pov-3.7.0` run against a `--profile
    /// pov-3.8` run); without it such a comparison is refused (exit 2).
    #[arg(long = "across-profiles")]
    pub across_profiles: bool,
}

/// Options shared by commands that build one method configuration.
#[derive(Args, Debug, Clone)]
pub struct MethodArgs {
    /// Behaviour profile: doc-3.6, pov-3.6.1, pov-3.7.0, pov-3.8, corrected.
    #[arg(long, default_value = "pov-3.7.0")]
    pub profile: String,
    /// The scene's POV-Ray #version: 3.1, 3.5, 3.7, ... or none.
    #[arg(long = "pov-version", default_value = "3.7")]
    pub pov_version: String,
    /// A sampling keyword, as in POV-Ray: intervals, samples (Min or
    /// Min,Max), method, jitter, aa_level, aa_threshold, ratio, confidence,
    /// variance. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A switch override NAME=VALUE (see `mediabench list switches`).
    /// Repeatable.
    #[arg(long = "switch", value_name = "NAME=VALUE")]
    pub switch: Vec<String>,
}

#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A catalogue scene name or a scene file.
    pub scene: String,
    #[command(flatten)]
    pub method: MethodArgs,
    /// Image size WxH; every pixel traces the scene's ray.
    #[arg(long)]
    pub pixels: String,
    /// Output file: .png (16-bit RGB) or .csv (per-pixel values and codes).
    /// Repeatable.
    #[arg(long)]
    pub out: Vec<PathBuf>,
    /// Emulate the oracle's orthographic camera of this width (e.g. 1e-9):
    /// each pixel's ray is offset as POV-Ray offsets it. Only matters where
    /// samples land exactly on hard light edges (method 3).
    #[arg(long = "camera-size", value_name = "SIZE")]
    pub camera_size: Option<f64>,
}

#[derive(Args, Debug)]
pub struct DefaultsArgs {
    /// Behaviour profile.
    #[arg(long, default_value = "pov-3.7.0")]
    pub profile: String,
    /// The scene's POV-Ray #version: 3.1, 3.5, 3.7, ... or none.
    #[arg(long = "pov-version", default_value = "none")]
    pub pov_version: String,
}

#[derive(Args, Debug)]
pub struct ShowArgs {
    /// A catalogue scene name or a scene file.
    pub scene: String,
    #[command(flatten)]
    pub method: MethodArgs,
    /// Also trace one estimate and print every sample position.
    #[arg(long)]
    pub trace: bool,
}

#[derive(Args, Debug)]
pub struct ReferenceArgs {
    /// Catalogue scene names or scene files; all catalogue scenes if none.
    pub scenes: Vec<String>,
    /// The profile whose physics switches apply.
    #[arg(long, default_value = "pov-3.8")]
    pub profile: String,
}

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A results directory written by `mediabench run` or `mediabench merge`.
    pub dir: PathBuf,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Experiments (files or embedded names) or scenes (scene files or
    /// catalogue names); the embedded nightly-quick experiment if none.
    /// Scenes run once, under the default configurations (methods 1, 2
    /// and 3 at the profile's defaults and the nightly's common settings).
    #[arg(value_name = "EXPERIMENT|SCENE")]
    pub experiments: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Master seed (overrides the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Trials per cell (overrides the experiment's).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Only these scenes (comma-separated names).
    #[arg(long, value_delimiter = ',')]
    pub scenes: Vec<String>,
    /// Only scenes with one of these tags (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub tags: Vec<String>,
    /// One-off runs: only these methods (comma-separated, e.g. 1,3).
    #[arg(long, value_delimiter = ',', value_name = "N,...")]
    pub methods: Vec<String>,
    /// One-off runs: a sampling keyword set in every configuration, as in
    /// POV-Ray (intervals, samples, jitter, aa_level, aa_threshold, ratio,
    /// confidence, variance). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// One-off runs: a switch override NAME=VALUE in every configuration
    /// (see `mediabench list switches`). Repeatable.
    #[arg(long = "switch", value_name = "NAME=VALUE")]
    pub switch: Vec<String>,
    /// One-off runs: the scenes' POV-Ray #version: 3.1, 3.5, 3.7, ... or
    /// none (the default).
    #[arg(long = "pov-version", value_name = "V")]
    pub pov_version: Option<String>,
    /// Substitute this profile in every configuration: labels name it
    /// (`BASE@PROFILE`), and configurations that coincide under it run once.
    #[arg(long)]
    pub profile: Option<String>,
    /// Render with this POV-Ray binary: povray (on PATH) or
    /// povray=/path/to/build. It replaces the binary of every engine
    /// configuration; in an experiment without one, every configuration
    /// is rendered by it (labels `BASE@povray`).
    #[arg(long, value_name = "povray[=PATH]")]
    pub engine: Option<String>,
    /// Output directory (default results/<experiment>, followed by
    /// +KEY=VALUE for every override, e.g. results/nightly-quick+profile=corrected).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write every trial's estimate and counters to trials.csv.
    #[arg(long)]
    pub raw: bool,
    /// Run only the I-th of N deterministic parts of the cells (1-based),
    /// e.g. 2/4; combine the parts with `mediabench merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// After the run, compare its results with this baseline results
    /// directory (as `mediabench compare DIR OUT`); exit 1 on a regression.
    #[arg(long, value_name = "DIR")]
    pub baseline: Option<PathBuf>,
    /// With --baseline: family-wise significance level (default 0.05).
    #[arg(long, requires = "baseline")]
    pub alpha: Option<f64>,
    /// With --baseline: noise threshold on the relative change (default 0.05).
    #[arg(long, requires = "baseline")]
    pub noise: Option<f64>,
    /// With --baseline: floor on a time per ray change (default 0.10).
    #[arg(long = "time-noise", requires = "baseline")]
    pub time_noise: Option<f64>,
    /// With --baseline: smallest change of the relative error metrics that
    /// counts (default 1e-6).
    #[arg(long = "error-floor", requires = "baseline")]
    pub error_floor: Option<f64>,
    /// With --baseline: leave time per ray out of the comparison.
    #[arg(long = "no-time", requires = "baseline")]
    pub no_time: bool,
    /// With --baseline: compare cells that ran under different profiles.
    #[arg(long = "across-profiles", requires = "baseline")]
    pub across_profiles: bool,
    /// CPU seconds the timing phase may spend (replaces the experiment's
    /// `timing_budget`, 2 by default; 0 measures no time).
    #[arg(long = "timing-budget", value_name = "SECONDS")]
    pub timing_budget: Option<f64>,
    /// TEST ONLY: slow one method's timed estimates by spinning for
    /// FRACTION of their cost after each, without counted work (checks
    /// that compare's time test sees a slowdown its exact cost check
    /// cannot). Recorded in manifest.json; never for real measurements.
    #[arg(long = "test-spin", value_name = "METHOD=FRACTION", hide = true)]
    pub test_spin: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
