//! `probesim experiment`'s option checks, end to end.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn bad_gains_filter_and_servo_are_usage_errors_before_any_output() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("experiment-bad-gains");
    let _ = std::fs::remove_dir_all(&dir);
    let cases: [(&[&str], &str); 5] = [
        (&["--kp", "-0.001"], "'kp': must be in [0, 0.1] m/N, got -0.001"),
        (&["--ki", "0.5"], "'ki': must be in [0, 0.1] m/N, got 0.5"),
        (&["--kp", "0", "--ki", "0"], "'kp': kp and ki are both 0"),
        (&["--filter-window", "0"], "'filter_window'"),
        (&["--insertion-stiffness", "0"], "'insertion_stiffness': must be finite and > 0 N/m, got 0"),
    ];
    for (args, expected) in cases {
        let out = Command::new(env!("CARGO_BIN_EXE_probesim"))
            .args(["experiment", "joint", "--body", "cylinder", "--runs", "1", "--segment-s", "0.5"])
            .args(args)
            .arg("--out")
            .arg(&dir)
            .output()
            .expect("the probesim binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!dir.exists(), "{args:?} wrote output before failing");
    }
}
