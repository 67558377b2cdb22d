//! `probesim bench`: one JSON line per scene with the median of the timed blocks, and usage
//! errors for options that would time nothing.

use serde_json::Value;
use std::process::{Command, Output};

fn probesim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_probesim")).args(args).output().expect("the probesim binary runs")
}

#[test]
fn bench_line_reports_the_median_of_its_blocks_and_a_probe_carried_by_the_sponge() {
    let out = probesim(&["bench", "--steps", "40", "--repeats", "3", "--scene", "sponge_5x5x3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).expect("UTF-8");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "one scene, one line: {stdout:?}");
    let line: Value = serde_json::from_str(lines[0]).expect("JSON line");
    assert_eq!(line["scene"], "sponge_5x5x3");
    assert_eq!(line["steps"], 40);
    assert_eq!(line["repeats"], 3);
    let samples: Vec<f64> =
        line["samples_steps_per_s"].as_array().expect("samples").iter().filter_map(Value::as_f64).collect();
    assert_eq!(samples.len(), 3);
    let mut sorted = samples.clone();
    sorted.sort_by(f64::total_cmp);
    let rate = line["steps_per_s"].as_f64().expect("steps_per_s");
    assert_eq!(rate, sorted[1], "the median of three blocks is the middle one");
    assert_eq!(line["steps_per_s_min"].as_f64(), Some(sorted[0]));
    assert_eq!(line["steps_per_s_max"].as_f64(), Some(sorted[2]));
    // The timed steps are steps with contact: after the 500-step warm-up and 120 timed steps
    // the sponge carries the 2 N press (the probe's servo target). 0.05 N is 2.5 % of it, well
    // above the settled scene's residual (it reads 2.000 N) and far below a probe resting on the
    // table, whose soft-body share is 0.
    let soft = line["soft_force_n"].as_f64().expect("soft_force_n");
    assert!((soft - 2.0).abs() < 0.05, "soft-body share of the press: {soft} N");
}

#[test]
fn bench_rejects_options_that_time_nothing() {
    for (args, needle) in [
        (vec!["bench", "--repeats", "0"], "--repeats"),
        (vec!["bench", "--steps", "0"], "--steps"),
        (vec!["bench", "--scene", "no_such_scene"], "sponge_9x9x5"),
    ] {
        let out = probesim(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?} is a usage error");
        assert!(out.stdout.is_empty(), "{args:?} prints no result");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
