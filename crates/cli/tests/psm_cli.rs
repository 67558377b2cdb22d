//! End-to-end tests of `probesim psm fk|ik`, running the built binary.

use serde_json::Value;
use std::process::{Command, Output};

fn probesim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_probesim")).args(args).output().expect("the probesim binary runs")
}

/// Runs a command that must succeed and print exactly one line of JSON.
fn json(args: &[&str]) -> Value {
    let out = probesim(args);
    let stdout = String::from_utf8(out.stdout).expect("UTF-8 output");
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.ends_with('\n') && stdout.trim_end().lines().count() == 1, "{stdout:?}");
    serde_json::from_str(&stdout).expect("valid JSON")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(numbers).collect()
}

fn arg(values: &[f64]) -> Vec<String> {
    values.iter().map(|v| v.to_string()).collect()
}

fn run_with(prefix: &[&str], flag: &str, values: &[f64], suffix: &[&str]) -> Value {
    let values = arg(values);
    let mut args: Vec<&str> = prefix.to_vec();
    args.push(flag);
    args.extend(values.iter().map(String::as_str));
    args.extend_from_slice(suffix);
    json(&args)
}

/// Asserts the command fails with exit code 2, a one-line message and no output.
fn assert_usage_error(args: &[&str]) {
    let out = probesim(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "{args:?} printed {:?}", String::from_utf8_lossy(&out.stdout));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.trim().is_empty(), "{args:?}: no message");
}

/// The same chain of a few float operations inside the binary and here, with values that
/// round-trip exactly through JSON (shortest round-trip printing): ~1e-16 apart; 1e-14 bounds it.
const TOL: f64 = 1e-14;

/// Through IK and back: the IK's round-off is ≲ 1e-13 (see the psm property tests) plus the
/// roll-pitch-yaw extraction below (a few ulps divided by cos(pitch) ≥ 0.5); 1e-10 bounds it.
const ROUND_TRIP_TOL: f64 = 1e-10;

#[test]
fn fk_at_home_puts_the_control_point_on_the_axis_below_the_rcm() {
    let v = json(&["psm", "fk", "--q", "0", "0", "0.1"]);
    let xyz = numbers(&v["xyz"]);
    // q3 − l_RCC + l_tool + l_Pitch2Yaw + l_Yaw2CtrlPnt = 0.1 − 0.4318 + 0.4162 + 0.0091 + 0.0102.
    let depth = 0.1 - 0.4318 + 0.4162 + 0.0091 + 0.0102;
    assert!(xyz[0].abs() < TOL && xyz[1].abs() < TOL && (xyz[2] + depth).abs() < TOL, "{xyz:?}");
    let pose = matrix(&v["pose"]);
    assert_eq!(pose.len(), 4);
    assert_eq!(pose[3], vec![0.0, 0.0, 0.0, 1.0]);
    for (r, x) in xyz.iter().enumerate() {
        assert_eq!(pose[r][3], *x, "xyz is the pose's translation column");
    }
}

#[test]
fn fk_probe_follows_thesis_equations_4_2_to_4_4() {
    let q = [0.2, -0.1, 0.12];
    let v = run_with(&["psm", "fk", "--probe"], "--q", &q, &[]);
    let xyz = numbers(&v["xyz"]);
    let l = 0.4162 + 0.04 - 0.4318 + q[2];
    let expected = [q[0].sin() * q[1].cos() * l, -q[1].sin() * l, -q[0].cos() * q[1].cos() * l];
    for (got, want) in xyz.iter().zip(expected) {
        assert!((got - want).abs() < TOL, "{xyz:?} vs {expected:?}");
    }
}

#[test]
fn probe_ik_inverts_probe_fk() {
    let q = [-0.7, 0.4, 0.2];
    let xyz = numbers(&run_with(&["psm", "fk", "--probe"], "--q", &q, &[])["xyz"]);
    let back = numbers(&run_with(&["psm", "ik", "--probe"], "--xyz", &xyz, &[])["q"]);
    assert_eq!(back.len(), 3);
    for (a, b) in back.iter().zip(q) {
        assert!((a - b).abs() < ROUND_TRIP_TOL, "{back:?} vs {q:?}");
    }
}

#[test]
fn full_ik_without_rpy_returns_the_straight_wrist_configuration() {
    let q = [0.3, -0.25, 0.15];
    let xyz = numbers(&run_with(&["psm", "fk"], "--q", &q, &[])["xyz"]);
    let back = numbers(&run_with(&["psm", "ik"], "--xyz", &xyz, &[])["q"]);
    let expected = [q[0], q[1], q[2], 0.0, 0.0, 0.0];
    assert_eq!(back.len(), 6);
    for (a, b) in back.iter().zip(expected) {
        assert!((a - b).abs() < ROUND_TRIP_TOL, "{back:?} vs {expected:?}");
    }
}

#[test]
fn full_ik_with_rpy_inverts_full_fk() {
    let q = [0.3, -0.25, 0.15, 0.8, -0.6, 0.9];
    let pose = matrix(&run_with(&["psm", "fk"], "--q", &q, &[])["pose"]);
    // R = Rz(yaw)·Ry(pitch)·Rx(roll): R20 = −sin(pitch), R21/R22 and R10/R00 give roll and yaw.
    let pitch = (-pose[2][0]).asin();
    assert!(pitch.cos() > 0.5, "keep away from the roll-pitch-yaw singularity");
    let rpy = [pose[2][1].atan2(pose[2][2]), pitch, pose[1][0].atan2(pose[0][0])];
    let xyz = [pose[0][3], pose[1][3], pose[2][3]];
    let rpy_args = arg(&rpy);
    let mut suffix = vec!["--rpy"];
    suffix.extend(rpy_args.iter().map(String::as_str));
    let back = numbers(&run_with(&["psm", "ik"], "--xyz", &xyz, &suffix)["q"]);
    for (a, b) in back.iter().zip(q) {
        assert!((a - b).abs() < ROUND_TRIP_TOL, "{back:?} vs {q:?}");
    }
}

#[test]
fn wrong_joint_counts_exit_with_2() {
    assert_usage_error(&["psm", "fk", "--q", "0", "0"]);
    assert_usage_error(&["psm", "fk", "--q", "0", "0", "0.1", "0"]);
    assert_usage_error(&["psm", "fk", "--probe", "--q", "0", "0", "0.1", "0", "0", "0"]);
    assert_usage_error(&["psm", "ik", "--xyz", "0", "0"]);
}

#[test]
fn out_of_limit_joints_exit_with_2() {
    assert_usage_error(&["psm", "fk", "--q", "0", "0", "0.3"]);
    assert_usage_error(&["psm", "fk", "--q", "0", "0", "0.1", "0", "1.5", "0"]);
    assert_usage_error(&["psm", "fk", "--probe", "--q", "1.6", "0", "0.1"]);
    assert_usage_error(&["psm", "fk", "--q", "nan", "0", "0.1"]);
}

#[test]
fn unreachable_targets_exit_with_2() {
    // 0.5 m below the RCM: beyond both arms' reach (0.2437 m full, 0.2644 m probe).
    assert_usage_error(&["psm", "ik", "--xyz", "0", "0", "-0.5"]);
    assert_usage_error(&["psm", "ik", "--probe", "--xyz", "0", "0", "-0.5"]);
    // Within 0.0244 m of the RCM the probe's ball cannot go.
    assert_usage_error(&["psm", "ik", "--probe", "--xyz", "0", "0", "-0.01"]);
    // The wrist cannot bend 90°: tool x axis along the shaft.
    assert_usage_error(&["psm", "ik", "--xyz", "0", "0", "-0.15", "--rpy", "0", "1.5707963", "0"]);
    // The probe has no orientation to set.
    assert_usage_error(&["psm", "ik", "--probe", "--xyz", "0", "0", "-0.1", "--rpy", "0", "0", "0"]);
}

#[test]
fn help_shows_examples() {
    for sub in ["fk", "ik"] {
        let out = probesim(&["psm", sub, "--help"]);
        assert!(out.status.success());
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("Examples:") && text.contains(&format!("probesim psm {sub}")), "{text}");
    }
}
