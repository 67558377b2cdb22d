//! Per-condition summaries of runs and the paired Wilcoxon comparisons between conditions.

use super::run::{Controller, Run};
use super::scene::Body;
use crate::stats::{WilcoxonOptions, wilcoxon_paired};
use serde::Serialize;

/// Summary of the runs of one condition (experiment × body × controller [× frequency]).
#[derive(Debug, Clone, Serialize)]
pub struct ConditionSummary {
    /// Condition key, `experiment/body/controller[/f Hz]`.
    pub condition: String,
    /// Experiment name.
    pub experiment: &'static str,
    /// Body.
    pub body: Body,
    /// Controller.
    pub controller: Controller,
    /// Sinusoid frequency (Hz).
    pub frequency_hz: Option<f64>,
    /// Runs in the condition.
    pub runs: usize,
    /// ∫|F − F*| dt of each run with metrics, by run index (N·s).
    #[serde(rename = "error_integral_Ns")]
    pub error_integral_ns: Vec<f64>,
    /// Mean over runs of the per-run mean |F − F*| (N).
    #[serde(rename = "mean_abs_error_N")]
    pub mean_abs_error_n: Option<f64>,
    /// Root of the mean over runs of the per-run mean square error (N).
    #[serde(rename = "rms_error_N")]
    pub rms_error_n: Option<f64>,
    /// Largest |F − F*| over all runs (N).
    #[serde(rename = "max_abs_error_N")]
    pub max_abs_error_n: Option<f64>,
    /// ∫|F_raw − F*| dt of each run, the unfiltered sensor force (N·s).
    #[serde(rename = "raw_error_integral_Ns")]
    pub raw_error_integral_ns: Vec<f64>,
    /// Mean over runs of the per-run mean |F_raw − F*| (N).
    #[serde(rename = "raw_mean_abs_error_N")]
    pub raw_mean_abs_error_n: Option<f64>,
    /// Largest ground-truth contact force over all runs (N).
    #[serde(rename = "max_contact_force_N")]
    pub max_contact_force_n: f64,
    /// Deepest ball bottom below the local surface over all runs (m).
    pub max_penetration_m: f64,
    /// Mean gain of the force response (sinusoid only).
    pub gain: Option<f64>,
    /// Mean phase lag of the force response (rad, sinusoid only).
    pub phase_lag_rad: Option<f64>,
    /// Runs whose contact force exceeded the limit.
    pub force_limit_exceeded: usize,
    /// Runs in which the probe went through the surface.
    pub penetrated: usize,
    /// Runs that stopped early.
    pub aborted: usize,
    /// Mean wall time per run (s).
    pub wall_s_mean: f64,
}

/// A paired comparison of two conditions' error integrals.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// First condition key.
    pub a: String,
    /// Second condition key.
    pub b: String,
    /// Which force's error integrals are paired: "filtered" (the thesis's force read) or
    /// "raw" (the unfiltered sensor force, for laws that do not see the filter alone).
    pub force: &'static str,
    /// Median over pairs of a's error integral minus b's (N·s); negative: a is better.
    #[serde(rename = "median_difference_Ns")]
    pub median_difference_ns: Option<f64>,
    /// Two-sided Wilcoxon signed-rank p value, if computable.
    pub p_value: Option<f64>,
    /// Why no p value, if none.
    pub note: Option<String>,
}

/// All summaries and comparisons of an experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Experiment name(s).
    pub experiment: String,
    /// Per condition.
    pub conditions: Vec<ConditionSummary>,
    /// Cartesian vs joint (thesis laws) per body, and adaptive vs thesis Cartesian.
    pub comparisons: Vec<Comparison>,
}

fn key(run: &Run) -> String {
    match run.frequency_hz {
        Some(f) => format!("{}/{}/{}/{f}Hz", run.experiment, run.body.name(), run.controller.name()),
        None => format!("{}/{}/{}", run.experiment, run.body.name(), run.controller.name()),
    }
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

/// Groups `runs` by condition (in order of first appearance) and compares pairs.
pub fn summarize(experiment: &str, runs: &[Run]) -> Summary {
    let mut keys: Vec<String> = Vec::new();
    for r in runs {
        let k = key(r);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let conditions: Vec<ConditionSummary> = keys
        .iter()
        .map(|k| {
            let group: Vec<&Run> = runs.iter().filter(|r| &key(r) == k).collect();
            let first = group[0];
            let metrics: Vec<_> = group.iter().filter_map(|r| r.metrics.as_ref()).collect();
            let raw: Vec<_> = group.iter().filter_map(|r| r.raw_metrics.as_ref()).collect();
            let responses: Vec<_> = group.iter().filter_map(|r| r.response.as_ref()).collect();
            ConditionSummary {
                condition: k.clone(),
                experiment: first.experiment,
                body: first.body,
                controller: first.controller,
                frequency_hz: first.frequency_hz,
                runs: group.len(),
                error_integral_ns: metrics.iter().map(|m| m.integral_abs_error).collect(),
                mean_abs_error_n: mean(metrics.iter().map(|m| m.mean_abs_error)),
                rms_error_n: mean(metrics.iter().map(|m| m.rms_error * m.rms_error)).map(f64::sqrt),
                max_abs_error_n: metrics.iter().map(|m| m.max_abs_error).reduce(f64::max),
                raw_error_integral_ns: raw.iter().map(|m| m.integral_abs_error).collect(),
                raw_mean_abs_error_n: mean(raw.iter().map(|m| m.mean_abs_error)),
                max_contact_force_n: group.iter().map(|r| r.safety.max_contact_force_n).fold(0.0, f64::max),
                max_penetration_m: group.iter().map(|r| r.safety.max_penetration_m).fold(0.0, f64::max),
                gain: mean(responses.iter().map(|r| r.gain)),
                phase_lag_rad: mean(responses.iter().map(|r| r.phase_lag_rad)),
                force_limit_exceeded: group.iter().filter(|r| r.safety.force_limit_exceeded).count(),
                penetrated: group.iter().filter(|r| r.safety.penetrated).count(),
                aborted: group.iter().filter(|r| r.aborted.is_some()).count(),
                wall_s_mean: mean(group.iter().map(|r| r.wall_s)).unwrap_or(0.0),
            }
        })
        .collect();
    let mut comparisons = Vec::new();
    let find = |body: Body, controller: Controller, frequency: Option<f64>| {
        conditions.iter().find(|c| c.body == body && c.controller == controller && c.frequency_hz == frequency)
    };
    let mut frequencies: Vec<Option<f64>> = vec![None];
    for c in &conditions {
        if c.frequency_hz.is_some() && !frequencies.contains(&c.frequency_hz) {
            frequencies.push(c.frequency_hz);
        }
    }
    for body in Body::ALL {
        for &frequency in &frequencies {
            for (a, b, force) in [
                (Controller::ThesisCartesian, Controller::ThesisJoint, Force::Filtered),
                (Controller::Adaptive, Controller::ThesisCartesian, Force::Filtered),
                // The preview law's gain is in the force it applies, which the N = 10 filter
                // delays by 45 ms: compare both laws on the unfiltered sensor force.
                (Controller::Preview, Controller::ThesisCartesian, Force::Raw),
            ] {
                if let (Some(a), Some(b)) = (find(body, a, frequency), find(body, b, frequency)) {
                    comparisons.push(compare(a, b, force));
                }
            }
        }
    }
    Summary { experiment: experiment.to_string(), conditions, comparisons }
}

#[derive(Clone, Copy)]
enum Force {
    Filtered,
    Raw,
}

fn compare(a: &ConditionSummary, b: &ConditionSummary, force: Force) -> Comparison {
    match force {
        Force::Filtered => {
            compare_series(&a.condition, &b.condition, &a.error_integral_ns, &b.error_integral_ns, "filtered")
        }
        Force::Raw => {
            compare_series(&a.condition, &b.condition, &a.raw_error_integral_ns, &b.raw_error_integral_ns, "raw")
        }
    }
}

/// Paired two-sided Wilcoxon of `x` (condition `a`) against `y` (condition `b`).
pub(crate) fn compare_series(a: &str, b: &str, x: &[f64], y: &[f64], force: &'static str) -> Comparison {
    let (p_value, note) = if x.is_empty() || y.is_empty() {
        (None, Some(format!("no completed runs to pair ({} vs {})", x.len(), y.len())))
    } else if x.len() != y.len() {
        (None, Some(format!("conditions have different numbers of completed runs ({} vs {})", x.len(), y.len())))
    } else {
        match wilcoxon_paired(x, y, &WilcoxonOptions::default()) {
            Ok(r) => (Some(r.p_value), None),
            Err(e) => (None, Some(e.to_string())),
        }
    };
    let median_difference_ns = (x.len() == y.len() && !x.is_empty()).then(|| {
        let mut d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
        d.sort_by(f64::total_cmp);
        let n = d.len();
        if n % 2 == 1 { d[n / 2] } else { 0.5 * (d[n / 2 - 1] + d[n / 2]) }
    });
    Comparison { a: a.to_string(), b: b.to_string(), force, median_difference_ns, p_value, note }
}
