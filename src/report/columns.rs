//! Every column of every data file, with its unit and meaning. The file
//! headers and docs/columns.md are both generated from these lists (each
//! file's entry in [`super::outputs`] names its list), so the two cannot
//! drift (a test checks the committed docs).

use crate::experiment::Columns;

/// When a column is present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Always.
    Always,
    /// When the experiment has sweeps.
    Sweeps,
    /// When some scene has media-interacting lights.
    Lights,
    /// When some configuration has a stop rule.
    StopRule,
    /// When some configuration is rendered by an engine.
    Engine,
}

impl Group {
    /// True when the group is part of the plan's column set.
    pub fn present(self, c: &Columns) -> bool {
        match self {
            Group::Always => true,
            Group::Sweeps => c.sweeps,
            Group::Lights => c.lights,
            Group::StopRule => c.stop_rule,
            Group::Engine => c.engine,
        }
    }

    /// The note docs/columns.md adds to the column's meaning.
    pub fn note(self) -> &'static str {
        match self {
            Group::Always => "",
            Group::Sweeps => " (only with sweeps)",
            Group::Lights => " (only when some scene has media-interacting lights)",
            Group::StopRule => " (only when some configuration has a stop rule)",
            Group::Engine => " (only when some configuration is rendered by an engine)",
        }
    }
}

/// One column.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    pub name: &'static str,
    pub group: Group,
    pub unit: &'static str,
    pub meaning: &'static str,
}

const fn col(
    name: &'static str,
    group: Group,
    unit: &'static str,
    meaning: &'static str,
) -> Column {
    Column {
        name,
        group,
        unit,
        meaning,
    }
}

use Group::*;

/// summary.csv: one row per cell, deterministic.
pub const SUMMARY: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col("scene", Always, "", "scene name"),
    col(
        "group",
        Always,
        "",
        "the scene's group: the first of extreme, stiff, lit, thin, discontinuous, atmospheric, smooth among its own tags, else other",
    ),
    col(
        "config",
        Always,
        "",
        "configuration label, BASE@PROFILE: its base label and the profile it ran under",
    ),
    col(
        "sweep_id",
        Sweeps,
        "",
        "sweep the configuration belongs to (SWEEP@PROFILE); empty otherwise",
    ),
    col("sweep_keyword", Sweeps, "", "the keyword the sweep varies"),
    col("sweep_value", Sweeps, "", "its value in this configuration"),
    col("profile", Always, "", "behaviour profile"),
    col("pov_version", Always, "", "the scene's #version (or none)"),
    col(
        "settings",
        Always,
        "",
        "the sampling keywords the configuration sets, as key=value separated by spaces; empty when it runs the profile's defaults",
    ),
    col(
        "method",
        Always,
        "",
        "sampling method: 1, 2 or 3 (POV-Ray's), 4 to 8 (the whole-ray estimators of docs/radiance.md); empty when rejected",
    ),
    col(
        "status",
        Always,
        "",
        "ok, or rejected (the profile rejects the configuration on this scene)",
    ),
    col(
        "message",
        Always,
        "",
        "POV-Ray's (or the harness's) message for a rejected cell",
    ),
    col("trials", Always, "count", "trials run"),
    col(
        "nonfinite",
        Always,
        "count",
        "trials with a non-finite radiance or transmittance (left out of every statistic below)",
    ),
    col(
        "truth_r",
        Always,
        "radiance",
        "reference value, red (green, blue follow)",
    ),
    col("truth_g", Always, "radiance", ""),
    col("truth_b", Always, "radiance", ""),
    col("mean_r", Always, "radiance", "mean estimate"),
    col("mean_g", Always, "radiance", ""),
    col("mean_b", Always, "radiance", ""),
    col("bias_r", Always, "radiance", "mean − truth"),
    col("bias_g", Always, "radiance", ""),
    col("bias_b", Always, "radiance", ""),
    col(
        "bias_ci95_r",
        Always,
        "radiance",
        "half-width of the 95% confidence interval of the bias: t(0.975, n−1)·std/√n",
    ),
    col("bias_ci95_g", Always, "radiance", ""),
    col("bias_ci95_b", Always, "radiance", ""),
    col(
        "rel_bias_r",
        Always,
        "1",
        "bias/truth; empty where the truth channel is 0",
    ),
    col("rel_bias_g", Always, "1", ""),
    col("rel_bias_b", Always, "1", ""),
    col("rel_bias", Always, "1", "mean over channels of |rel_bias|"),
    col(
        "std_r",
        Always,
        "radiance",
        "standard deviation of the estimates (n − 1)",
    ),
    col("std_g", Always, "radiance", ""),
    col("std_b", Always, "radiance", ""),
    col(
        "rmse_r",
        Always,
        "radiance",
        "root mean squared error against the truth",
    ),
    col("rmse_g", Always, "radiance", ""),
    col("rmse_b", Always, "radiance", ""),
    col(
        "rel_rmse_r",
        Always,
        "1",
        "rmse/truth; empty where the truth channel is 0",
    ),
    col("rel_rmse_g", Always, "1", ""),
    col("rel_rmse_b", Always, "1", ""),
    col("rel_rmse", Always, "1", "mean over channels of rel_rmse"),
    col(
        "samples_mean",
        Always,
        "samples/ray",
        "view-ray media samples per ray",
    ),
    col("samples_p50", Always, "samples/ray", "median"),
    col("samples_p95", Always, "samples/ray", "95th percentile"),
    col("samples_max", Always, "samples/ray", "largest"),
    col(
        "intervals_per_ray",
        Always,
        "intervals/ray",
        "media intervals sampled on the view ray",
    ),
    col(
        "density_evals_per_ray",
        Always,
        "evaluations/ray",
        "density-function evaluations (view and shadow rays)",
    ),
    col(
        "light_evals_per_ray",
        Lights,
        "evaluations/ray",
        "light evaluations at lit samples; 0 where nothing scatters, empty for scenes without lights",
    ),
    col(
        "shadow_evals_per_ray",
        Lights,
        "rays/ray",
        "shadow rays whose media were integrated",
    ),
    col(
        "shadow_samples_per_ray",
        Lights,
        "samples/ray",
        "media samples on shadow rays",
    ),
    col(
        "stop_capped_share",
        StopRule,
        "1",
        "share of stop events that ended at the sample cap; empty without a stop rule",
    ),
    col(
        "cov_events",
        StopRule,
        "count",
        "stop events scored for coverage (coverage.csv); empty without a stop rule",
    ),
    col(
        "cov_interval",
        StopRule,
        "1",
        "interval-promise coverage, all channels at once: share of events with |estimate − E[x]| ≤ z·√variance (docs/coverage.md)",
    ),
    col(
        "cov_interval_lo",
        StopRule,
        "1",
        "its 95% Wilson interval, lower end",
    ),
    col(
        "cov_interval_hi",
        StopRule,
        "1",
        "its 95% Wilson interval, upper end",
    ),
    col(
        "cov_variance",
        StopRule,
        "1",
        "variance-promise coverage, all channels at once: share of events whose estimate's true variance at the stopping n is ≤ variance",
    ),
    col(
        "cov_variance_lo",
        StopRule,
        "1",
        "its 95% Wilson interval, lower end",
    ),
    col(
        "cov_variance_hi",
        StopRule,
        "1",
        "its 95% Wilson interval, upper end",
    ),    col(
        "config_base",
        Always,
        "",
        "the base label: the experiment file's label without the profile (`a+b` when configurations coincided after `--profile`); compare matches cells on it",
    ),
    col(
        "engine",
        Engine,
        "",
        "the engine that rendered the cell (`povray`); empty for the model's cells. An engine cell's trials are the pixels of one data render, and its samples, intervals and evaluation columns are empty (POV-Ray reports one media-sample total per image)",
    ),
    col(
        "image",
        Engine,
        "pixels",
        "the data render's size, WxH: its pixels are the cell's trials",
    ),
    col(
        "draws_per_pixel",
        Engine,
        "draws/pixel",
        "POV-Ray's \"Media Samples\" (every media draw of the image, shadow rays included) / pixels",
    ),
    col(
        "shared_trials",
        Engine,
        "count",
        "trials (pixels) whose draws reuse entries of POV-Ray's 32768-entry media random table already used by an earlier pixel; 0 when the render stays within one pass",
    ),
    col(
        "quant_bound",
        Engine,
        "radiance",
        "the 16-bit PNG's quantisation bound per pixel, 1/131070 (half a code): an engine trial's value is known to within it, beside rmse and bias",
    ),
];

/// coverage.csv: the stop rule's coverage, long format, one row per
/// (cell, measure, channel) for the cells with a stop rule
/// (docs/coverage.md).
pub const COVERAGE: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col("scene", Always, "", "scene name"),
    col("config", Always, "", "configuration label"),

    col("profile", Always, "", "behaviour profile"),
    col("method", Always, "", "sampling method, 1 or 2"),
    col(
        "confidence",
        Always,
        "1",
        "the configuration's confidence: the nominal coverage of both promises",
    ),
    col(
        "variance",
        Always,
        "radiance²",
        "the configuration's variance keyword (absolute units of an interval estimate)",
    ),
    col(
        "measure",
        Always,
        "",
        "variance (true variance of the estimate at the stopping n ≤ variance) or interval (|estimate − E[x]| ≤ z·√variance)",
    ),
    col("channel", Always, "", "r, g, b, or joint (all three at once)"),
    col(
        "events",
        Always,
        "count",
        "stop events scored: intervals × trials, less the excluded ones",
    ),
    col("covered", Always, "count", "events that kept the promise"),
    col("rate", Always, "1", "covered/events; empty without events"),
    col(
        "wilson_lo",
        Always,
        "1",
        "95% Wilson interval of the rate, lower end",
    ),
    col(
        "wilson_hi",
        Always,
        "1",
        "95% Wilson interval of the rate, upper end",
    ),
    col(
        "excluded_events",
        Always,
        "count",
        "events left out: lit intervals whose samples carry a sampled shadow ray (no exact moments)",
    ),
    col(
        "half_width",
        Always,
        "radiance",
        "z·√variance, z = Φ⁻¹((1 + confidence)/2)",
    ),
    col("n_mean", Always, "samples", "mean stopping n over the events"),
    col("n_p50", Always, "samples", "median stopping n"),
    col("n_p95", Always, "samples", "95th percentile of the stopping n"),
    col("n_max", Always, "samples", "largest stopping n"),
    col(
        "capped_share",
        Always,
        "1",
        "share of events that ended at the sample cap",
    ),
    col(
        "degenerate_share",
        Always,
        "1",
        "share of events that stopped at n = min with Va = 0 (identical values, up to rounding)",
    ),
    col(
        "bias",
        Always,
        "radiance",
        "stopping bias on this channel: mean over events of (estimate − its fixed-n expectation); empty for joint",
    ),
    col(
        "bias_ci95",
        Always,
        "radiance",
        "half-width of the bias's 95% interval, t(0.975, k−1)·sd/√k",
    ),
    col(
        "truth_error",
        Always,
        "1",
        "largest error bound of an interval's E[x], relative to half_width",
    ),
    col(
        "n_opt",
        Always,
        "samples",
        "largest Var[x]/variance over intervals and channels: the fixed n a method-1 estimate needs to keep the variance promise",
    ),
    col(
        "flag",
        Always,
        "",
        "capped when n_opt > max/2 (no rule can keep the promises within max samples); empty otherwise",
    ),
    col(
        "note",
        Always,
        "",
        "excluded intervals or missing moments, when any",
    ),
    col("pov_version", Always, "", "the scene's #version (or none)"),
    col(
        "sweep_id",
        Sweeps,
        "",
        "sweep the configuration belongs to; empty otherwise",
    ),
    col("sweep_keyword", Sweeps, "", "the keyword the sweep varies"),
    col("sweep_value", Sweeps, "", "its value in this configuration"),
    col(
        "config_base",
        Always,
        "",
        "the base label (as in summary.csv)",
    ),
];

/// stoprule.csv: the isolation study (a `[stoprule]` experiment), one row
/// per (family, n_opt, min, max, confidence, rule, measure).
pub const STOPRULE: &[Column] = &[
    col(
        "family",
        Always,
        "",
        "sample-value family: normal N(0,1), exponential(1), lognormal(0,1), bernoulli(0.1)",
    ),
    col(
        "n_opt",
        Always,
        "samples",
        "σ²/variance: the fixed n that meets both promises for normal values",
    ),
    col("min", Always, "samples", "min samples"),
    col("max", Always, "samples", "max samples"),
    col(
        "confidence",
        Always,
        "1",
        "confidence: the nominal coverage",
    ),
    col(
        "rule",
        Always,
        "",
        "the rule's label in the experiment (pov, exact, corrected)",
    ),
    col("trials", Always, "count", "trials (one stop event each)"),
    col(
        "measure",
        Always,
        "",
        "variance (σ²/n ≤ variance) or interval (|mean − μ| ≤ z·√variance)",
    ),
    col("covered", Always, "count", "trials that kept the promise"),
    col("rate", Always, "1", "covered/trials"),
    col(
        "wilson_lo",
        Always,
        "1",
        "95% Wilson interval of the rate, lower end",
    ),
    col(
        "wilson_hi",
        Always,
        "1",
        "95% Wilson interval of the rate, upper end",
    ),
    col("samples_mean", Always, "samples", "mean stopping n"),
    col(
        "capped_share",
        Always,
        "1",
        "share of trials that ended at the sample cap",
    ),
    col("samples_p50", Always, "samples", "median stopping n"),
    col("samples_p95", Always, "samples", "95th percentile"),
    col("samples_max", Always, "samples", "largest"),
    col(
        "degenerate_share",
        Always,
        "1",
        "share that stopped at n = min with Va = 0",
    ),
    col(
        "shortfall",
        Always,
        "1",
        "confidence − rate (positive: below nominal)",
    ),
    col(
        "bias",
        Always,
        "value",
        "mean of (estimate − μ): the stopping bias",
    ),
    col(
        "bias_ci95",
        Always,
        "value",
        "half-width of its 95% interval",
    ),
    col(
        "variance",
        Always,
        "value²",
        "the variance setting, σ²/n_opt",
    ),
    col(
        "flag",
        Always,
        "",
        "capped when n_opt > max/2 (no rule can reach nominal within max samples); empty otherwise",
    ),
];

/// timing.csv: measured times, apart from the deterministic data
/// (`crate::experiment::timing`: each cell's timing stream, never its data
/// trials), and the exact work of that stream.
pub const TIMING: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col(
        "rays",
        Always,
        "count",
        "estimates timed, over every batch (of the cell's timing stream, not its trials)",
    ),
    col("batches", Always, "count", "timing batches"),
    col(
        "ns_per_ray",
        Always,
        "ns",
        "CPU time of the timed estimates / rays",
    ),
    col(
        "ns_per_ray_median",
        Always,
        "ns",
        "median over batches of the batch's CPU time per ray",
    ),
    col(
        "ns_per_ray_min",
        Always,
        "ns",
        "fastest batch's CPU time per ray",
    ),
    col(
        "efficiency",
        Always,
        "1/ns",
        "1/(mean relative MSE over channels × ns_per_ray); empty where undefined",
    ),
    col(
        "batch_ns_per_ray",
        Always,
        "ns",
        "each batch's CPU time per ray, separated by ';'",
    ),
    col(
        "batch_rays",
        Always,
        "count",
        "each batch's rays, separated by ';'",
    ),
    col(
        "batch_ref_ns",
        Always,
        "ns",
        "each batch's reference workload (a fixed loop sharing no code with the sampler, alternated with the rays): CPU time per unit, separated by ';'",
    ),
    col(
        "batch_ref_per_ray",
        Always,
        "ref",
        "each batch's time per ray in reference units: the median over its sub-batches of ns per ray / ns per reference unit, separated by ';' (compare's Mann–Whitney test)",
    ),
    col(
        "cost_rays",
        Always,
        "count",
        "estimates in the timing stream whose work is counted (the cost columns)",
    ),
    col(
        "cost_samples",
        Always,
        "count",
        "view-ray media samples over the cost rays (exact: compare compares it exactly)",
    ),
    col(
        "cost_density_evals",
        Always,
        "count",
        "density evaluations over the cost rays (exact)",
    ),
    col(
        "cost_light_evals",
        Always,
        "count",
        "light evaluations over the cost rays (exact)",
    ),
    col(
        "cost_shadow_evals",
        Always,
        "count",
        "shadow rays integrated over the cost rays (exact)",
    ),
    col(
        "engine_pixels",
        Engine,
        "pixels",
        "an engine cell's two timing renders (values discarded), sized by duration: their pixels, separated by ';'",
    ),
    col(
        "engine_trace_s",
        Engine,
        "s",
        "POV-Ray's \"Trace Time\" of each timing render (1 ms resolution), separated by ';'",
    ),
    col(
        "engine_startup_s",
        Engine,
        "s",
        "POV-Ray's start-up and shutdown per render: wall time less trace time, mean of the two timing renders",
    ),
    col(
        "engine_ns_per_ray",
        Engine,
        "ns",
        "POV-Ray's trace time per ray, start-up removed: the difference of the two renders' trace times over the difference of their pixels",
    ),
    col(
        "engine_harness_s",
        Engine,
        "s",
        "the harness's own time for the timing renders: export, files, PNG decoding and bookkeeping (the cell's time less the render processes)",
    ),
    col(
        "engine_harness_share",
        Engine,
        "1",
        "engine_harness_s / the timing renders' trace time (goal: at most 0.1)",
    ),
];

/// references.csv: the truth of every (scene, physics switches) pair used.
pub const REFERENCES: &[Column] = &[
    col("scene", Always, "", "scene name"),
    col(
        "physics",
        Always,
        "",
        "the physics switches the truth depends on, name=value;…",
    ),
    col(
        "truth_r",
        Always,
        "radiance",
        "reference radiance, red (green, blue follow)",
    ),
    col("truth_g", Always, "radiance", ""),
    col("truth_b", Always, "radiance", ""),
    col(
        "error_r",
        Always,
        "radiance",
        "bound on the reference's absolute error",
    ),
    col("error_g", Always, "radiance", ""),
    col("error_b", Always, "radiance", ""),
    col(
        "transmittance_r",
        Always,
        "1",
        "exact transmittance of the whole segment",
    ),
    col("transmittance_g", Always, "1", ""),
    col("transmittance_b", Always, "1", ""),
    col("how", Always, "", "closed form, quadrature or Monte Carlo"),
];

/// trial-errors.csv: per trial, streamed in (cell, trial) order.
pub const TRIAL_ERRORS: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col("trial", Always, "index", "trial index within the cell"),
    col(
        "sq_err_r",
        Always,
        "radiance²",
        "(estimate − truth)²; empty for a non-finite trial",
    ),
    col("sq_err_g", Always, "radiance²", ""),
    col("sq_err_b", Always, "radiance²", ""),
    col(
        "samples",
        Always,
        "samples",
        "view-ray media samples of the trial",
    ),
];

/// trials.csv (with `--raw`): every trial's estimate and counters.
pub const TRIALS: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col("trial", Always, "index", "trial index within the cell"),
    col("seed", Always, "", "the trial's PRNG seed"),
    col("r", Always, "radiance", "estimate, red"),
    col("g", Always, "radiance", ""),
    col("b", Always, "radiance", ""),
    col("t_r", Always, "1", "estimated transmittance, red"),
    col("t_g", Always, "1", ""),
    col("t_b", Always, "1", ""),
    col("samples", Always, "samples", "view-ray media samples"),
    col(
        "shadow_samples",
        Always,
        "samples",
        "shadow-ray media samples",
    ),
    col("density_evals", Always, "count", "density evaluations"),
    col("light_evals", Always, "count", "light evaluations"),
    col("shadow_evals", Always, "count", "shadow rays integrated"),
    col("draws", Always, "count", "uniform numbers drawn"),
];

/// compare.csv: written by `mediabench compare` (and `run --baseline`)
/// into the candidate directory; one row per cell × metric.
pub const COMPARE: &[Column] = &[
    col("cell", Always, "", "scene/label (the candidate's cell)"),
    col(
        "metric",
        Always,
        "",
        "rmse, bias, samples, nonfinite (only when a side has non-finite trials), time (unless --no-time), cost:samples, cost:density_evals, cost:light_evals (the timing stream's exact work, when both timing.csv files count it; light only where a side has any), coverage:M for coverage.csv's measure M (only when both sides have coverage.csv), or cell (a cell that is not comparable: on one side only, run on one side only, or rejected on both)",
    ),
    col(
        "channel",
        Always,
        "",
        "r, g or b: the channel bias was tested on (the most significant) or the coverage row's channel; empty when pooled over channels",
    ),
    col(
        "base",
        Always,
        "(metric)",
        "the baseline's value: rmse √(mean over trials of the mean over channels of sq_err/truth²); bias mean over channels of abs(bias/truth); samples mean view-ray samples per ray; nonfinite share of non-finite trials; time median over batches of the time per ray in reference units (of ns per ray for files without a reference); cost:samples, cost:density_evals, cost:light_evals the timing stream's exact work per ray; coverage covered/events (absolute forms where every truth channel is 0)",
    ),
    col("cand", Always, "(metric)", "the candidate's value, as for base"),
    col(
        "change",
        Always,
        "1",
        "relative change (cand − base)/abs(base); inf from a zero base",
    ),
    col(
        "p_value",
        Always,
        "1",
        "two-sided p-value of the test; for bias the smallest channel p times the number of distinct channels; 0 or 1 for an exact comparison; empty when not tested",
    ),
    col(
        "p_adjusted",
        Always,
        "1",
        "Holm-adjusted p-value over every tested cell × metric of the comparison (exact comparisons keep their 0 or 1)",
    ),
    col(
        "verdict",
        Always,
        "",
        "regressed or improved (p_adjusted < alpha, abs(change) > noise, in the worse or better direction), unchanged, only-base or only-cand",
    ),
    col(
        "test",
        Always,
        "",
        "mann-whitney, welch, two-proportion, run-noise (time per ray under the between-run noise model), exact (zero variance on both sides), or empty when not tested",
    ),
    col(
        "effect",
        Always,
        "1",
        "standardised effect, positive when the candidate is larger: rank-biserial correlation (mann-whitney), Cohen's d (welch), Cohen's h (two-proportion), the z of the cell against its run (run-noise); empty for exact",
    ),
    col(
        "direction",
        Always,
        "",
        "worse, better or neutral: rmse, abs(bias), samples, nonfinite and time are worse when larger, coverage when further below its nominal confidence",
    ),
    col(
        "n_base",
        Always,
        "count",
        "values the base side contributed: finite trials, trials, timing batches or coverage events",
    ),
    col("n_cand", Always, "count", "as n_base, for the candidate"),
    col(
        "note",
        Always,
        "",
        "why a row was not tested or is not comparable, and other remarks",
    ),
    col(
        "base_cell",
        Always,
        "",
        "the baseline's cell where its id differs: the two were matched on their base label and ran under different profiles (`--across-profiles`); empty otherwise",
    ),
];

/// stability.csv: the stability suite's verdict per cell.
pub const STABILITY: &[Column] = &[
    col("cell", Always, "", "scene/label"),
    col("scene", Always, "", "scene name"),
    col("config", Always, "", "configuration label"),
    col("profile", Always, "", "behaviour profile"),
    col("method", Always, "", "sampling method; empty when rejected"),
    col("status", Always, "", "ok, rejected, or failed (no reference: a harness defect)"),
    col("trials", Always, "count", "trials run"),
    col("nonfinite", Always, "count", "trials with a non-finite radiance or transmittance"),
    col("negative", Always, "count", "trials with a negative radiance channel"),
    col("transmittance_out", Always, "count", "trials with a transmittance channel outside [0, 1]"),
    col("budget_hit", Always, "count", "trials cut short by the experiment's max_samples_per_ray"),
    col("rel_rmse", Always, "1", "mean over channels of rmse/truth (finite trials)"),
    col("rel_bias", Always, "1", "mean over channels of |bias|/truth"),
    col("samples_mean", Always, "samples/ray", "view-ray media samples per ray"),
    col("samples_max", Always, "samples/ray", "largest"),
    col("issues", Always, "", "what went wrong, ';'-separated: nonfinite, negative, transmittance, va-nonfinite (the stop rule saw a non-finite variance), large-error (rel_rmse or rel_bias > 0.5: the bias also shows errors whose squares underflow)"),
    col("verdict", Always, "", "ok (no issue), faithful (POV-Ray does the same: a pov-defect note applies), method-limit (the method cannot do better: a method-limit note applies), harness-defect (an issue no note names for the cell, or no reference)"),
    col("behaviour", Always, "", "the note: what POV-Ray, or the method, does there"),
    col("verified", Always, "", "yes when a real POV-Ray render showed it, no when it comes from the spec"),
];

/// canonical.csv: the canonical transmittance study, one row per
/// (profile, mode, estimator, grid cell).
pub const CANONICAL: &[Column] = &[
    col("profile", Always, "", "extinction profile: const, lin_inc, lin_dec, cos, gauss, hole, scos (docs/canonical.md)"),
    col("estimator", Always, "", "transmittance estimator (docs/transmittance.md)"),
    col("mode", Always, "", "one-sample (a fixed number of estimates) or equal-cost (estimates until their lookups reach the budget, 16384 by default)"),
    col("row", Always, "", "map row (r axis, 0 = largest r) or position in the explicit r list"),
    col("col", Always, "", "map column (T axis, 0 = T 0.99) or position in the explicit T list"),
    col("t_target", Always, "1", "target transmittance T = e^{−τ}"),
    col("r", Always, "1", "majorant tightness r = I/(μ̄L)"),
    col("unbiased", Always, "", "yes when the estimator is unbiased by construction (track_length only where μ̄ bounds μ)"),
    col("majorant", Always, "1/length", "the constant majorant μ̄ = I/r (L = 1)"),
    col("bounds", Always, "", "yes when μ̄ ≥ max μ over [0, 1]"),
    col("truth", Always, "1", "the true transmittance e^{−I}, I = ∫₀¹ μ (I = τ except for cos)"),
    col("estimates", Always, "count", "finite estimates"),
    col("mean", Always, "1", "mean estimate"),
    col("variance", Always, "1", "sample variance of one estimate (n − 1)"),
    col("se", Always, "1", "standard error of the mean, √(variance/estimates)"),
    col("lookups_per_estimate", Always, "lookups", "σ_t evaluations per estimate"),
    col("var_lookups", Always, "lookups", "variance × lookups per estimate (smaller is better; the published efficiency maps)"),
    col("z", Always, "1", "(mean − truth)/se; ±inf for a deterministic estimator that misses the truth, 0 when it is exact"),
    col("budget_hits", Always, "count", "estimates stopped by the per-estimate lookup budget (biased; 0 at the defaults)"),
    col("nonfinite", Always, "count", "non-finite estimates (left out of the moments)"),
];

/// canonical-timing.csv: measured times of the canonical study.
pub const CANONICAL_TIMING: &[Column] = &[
    col("profile", Always, "", "as in canonical.csv"),
    col("estimator", Always, "", "as in canonical.csv"),
    col("mode", Always, "", "as in canonical.csv"),
    col("row", Always, "", "as in canonical.csv"),
    col("col", Always, "", "as in canonical.csv"),
    col("t_target", Always, "1", "as in canonical.csv"),
    col("r", Always, "1", "as in canonical.csv"),
    col(
        "ns_per_estimate",
        Always,
        "ns",
        "measured wall time per estimate (the cell's estimates on one thread)",
    ),
    col("var_ns", Always, "ns", "variance × ns per estimate"),
];

/// The header names present for `cols`.
pub fn header(list: &[Column], cols: &Columns) -> Vec<&'static str> {
    list.iter()
        .filter(|c| c.group.present(cols))
        .map(|c| c.name)
        .collect()
}

/// docs/columns.md's generated part, from the registry of output files
/// ([`super::outputs`]).
pub fn markdown() -> String {
    super::outputs::markdown()
}
