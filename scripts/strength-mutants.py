#!/usr/bin/env python3
# The hand-made mutants that docs/testing.md uses to show each strength_*
# test failing: one aimed at each test. Usage: strength-mutants.py TREE check|apply
# (apply them to a scratch copy, never to a work tree; then run
# `cargo test --no-fail-fast --test strength_stats --test strength_hypothesis
# --test strength_sampling --test strength_coverage` there).
import sys, os
root = sys.argv[1]; mode = sys.argv[2]  # check | apply
M = [
 ("src/stats/accum.rs", "self.draws += c.draws;", "self.draws -= c.draws;", "every_counter_is_summed_over_trials"),
 ("src/stats/accum.rs", "any(|&x| x < 0.0)", "any(|&x| x <= 0.0)", "negative_radiance_and_transmittance_outside_the_unit_interval_are_counted"),
 ("src/stats/accum.rs", "return [f64::NAN; 3];", "return [0.0; 3];", "add_returns_the_squared_error_per_channel"),
 ("src/stats/accum.rs", "self.m2[ch] += d * (x - self.mean[ch]);", "self.m2[ch] += d * (x + self.mean[ch]);", "moments_per_channel_against_hand_computed_values"),
 ("src/stats/accum.rs", "            } else {\n                f64::NAN\n            }", "            } else {\n                0.0\n            }", "one_trial_has_no_variance"),
 ("src/stats/accum.rs", "            seen += count;\n            if seen >= rank {\n                return v;", "            seen += count;\n            if seen > rank {\n                return v;", "nearest_rank_quantiles"),
 ("src/stats/summary.rs", "mse[c] / (truth[c] * truth[c])", "mse[c] / (truth[c] + truth[c])", "a_summary_against_hand_computed_values"),
 ("src/stats/summary.rs", ".filter(|m| *m > 0.0 && ns_per_ray > 0.0)", ".filter(|m| *m >= 0.0 && ns_per_ray > 0.0)", "an_exact_cell_has_no_efficiency_and_an_undefined_truth_has_no_relative_metrics"),
 ("src/stats/summary.rs", "acc.n.max(1) as f64", "acc.finite.max(1) as f64", "non_finite_trials_stay_out_of_the_moments_but_count_in_work_per_ray"),
 ("src/stats/summary.rs", "mean_defined(rel_bias.iter().map(|v| v.map(f64::abs)))", "mean_defined(rel_bias.into_iter())", "a_negative_bias_has_a_negative_relative_bias_and_a_positive_mean"),
 ("src/compare/hypothesis.rs", "if n == 0 || m == 0 || base", "if n == 0 || base", "mann_whitney_refuses_empty_groups_and_nan"),
 ("src/compare/hypothesis.rs", "(2.0 * exact_upper_tail(n, m, u)).min(1.0)", "2.0 * exact_upper_tail(n, m, u)", "mann_whitney_exact_p_is_capped_at_one_and_its_effect_is_signed"),
 ("src/compare/hypothesis.rs", "n <= EXACT_MAX && m <= EXACT_MAX", "n <= EXACT_MAX && m < EXACT_MAX", "mann_whitney_exact_p_only_up_to_exact_max"),
 ("src/compare/hypothesis.rs", "    if u > deg {", "    if u >= deg {", "exact_tail_edges"),
 ("src/compare/hypothesis.rs", "![m1, s1, m2, s2].iter()", "![m1, s1, m2].iter()", "welch_guards_and_effect"),
 ("src/compare/hypothesis.rs", "    if var <= 0.0 {", "    if var < 0.0 {", "two_proportions_edges_and_effect"),
 ("src/compare/hypothesis.rs", "running = running.max(v);", "running = v;", "holm_ties_and_one_test"),
 ("src/sampling/profile.rs", '                    "per-list" => PhaseMix::PerList,\n', "", "every_listed_value_of_every_switch_is_set_and_read_back"),
 ("src/sampling/profile.rs", "Ok(v) if (1.0..=4.0).contains(&v)", "Ok(v) if (1.0..4.0).contains(&v)", "pov_versions_parse_within_their_range"),
 ("src/sampling/profile.rs", '"true" | "on" | "yes" | "1" =>', '"true" | "on" | "yes" =>', "boolean_spellings_and_the_centered_alias"),
 ("src/sampling/profile.rs", "Ok(v) if v.is_finite() && v > 0.0 => self.sky_depth = v,", "Ok(v) if v > 0.0 => self.sky_depth = v,", "bad_values_are_refused_with_the_allowed_list"),
 ("src/coverage/mod.rs", "n_opt > max as f64 / 2.0", "n_opt >= max as f64 / 2.0", "meta_half_width_is_z_times_the_root_variance"),
 ("src/coverage/mod.rs", "    if confidence >= 1.0 {\n        return f64::INFINITY;", "    if confidence >= 1.0 {\n        return f64::MAX;", "two_sided_z_ends_and_middle"),
 ("src/coverage/mod.rs", "let int_ok = (ev.estimate[c] - t.mean[c]).abs() <= h;", "let int_ok = (ev.estimate[c] - t.mean[c]).abs() < h;", "each_promise_is_scored_per_channel_and_jointly"),
 ("src/coverage/mod.rs", "            seen += count;\n            if seen >= rank {\n                return Some(n);", "            seen += count;\n            if seen > rank {\n                return Some(n);", "stopping_n_statistics_flags_and_exclusions"),
 ("src/coverage/mod.rs", "t * (w.m2 / (k - 1.0) / k).sqrt()", "t * (w.m2 / (k - 1.0)).sqrt()", "the_stopping_bias_and_its_interval"),
 ("src/coverage/mod.rs", "n.saturating_sub(self.min) as f64", "n.saturating_sub(self.min + 1) as f64", "interval_truth_at_a_stopping_n"),
 ("src/coverage/mod.rs", "z2 / (4.0 * n * n)", "z2 / (2.0 * n * n)", "wilson_interval_ends_and_a_middle_case"),
]
texts = {}
for f, old, new, test in M:
    t = texts.setdefault(f, open(os.path.join(root, f)).read())
    c = t.count(old)
    if c != 1:
        print(f"NOT UNIQUE ({c}): {f}: {old!r}"); continue
    texts[f] = t.replace(old, new)
if mode == "apply":
    for f, t in texts.items():
        open(os.path.join(root, f), "w").write(t)
print(len(M), "mutants;", len(set(m[3] for m in M)), "tests")
