//! `probesim experiment`'s option checks, end to end.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `probesim ARGS --out DIR` and checks that it is a usage error (exit 2) whose message
/// holds every `expected` text, and that nothing was written to DIR.
fn assert_usage_error_before_output(args: &[&str], dir: &Path, expected: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_probesim"))
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .expect("the probesim binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: expected '{e}' in: {stderr}");
    }
    assert!(!dir.exists(), "{args:?} wrote output before failing");
}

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
        let mut all = vec!["experiment", "joint", "--body", "cylinder", "--runs", "1", "--segment-s", "0.5"];
        all.extend_from_slice(args);
        assert_usage_error_before_output(&all, &dir, &[expected]);
    }
}

/// `--sponge-file` problems stop before any output, with exit 2 and the file named: a file that
/// does not exist, a scene with rigid bodies, a body too small for the path, a flat cloth, and
/// sponge counts the experiment does not take.
#[test]
fn bad_sponge_files_are_usage_errors_naming_the_file_before_any_output() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("experiment-bad-sponge-file");
    let _ = std::fs::remove_dir_all(&dir);
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let file = |name: &str| assets.join(name).display().to_string();
    let (missing, scene, small, cloth) = (
        file("bodies/no_such_sponge.yaml"),
        file("scenes/sponge.yaml"),
        file("bodies/sponge_coarse.yaml"),
        file("bodies/cloth.yaml"),
    );
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["cartesian", "--body", "sponge", "--sponge-file", &missing], vec![&missing, "cannot read"]),
        (vec!["cartesian", "--body", "sponge", "--sponge-file", &scene], vec![&scene, "6 rigid bodies", "table"]),
        (
            vec!["joint", "--body", "sponge", "--sponge-file", &small],
            vec![&small, "spans 0.100 × 0.100 m", "at least 0.185 × 0.145 m", "`scale`"],
        ),
        (vec!["sinusoid", "--body", "sponge", "--sponge-file", &cloth], vec![&cloth, "'cloth' is flat"]),
        (vec!["mesh-sweep", "--sponge-file", &small], vec!["two or more sponge files (got 1)"]),
        (
            vec!["cartesian", "--body", "sponge", "--sponge-file", &small, "--sponge-file", &small],
            vec!["cartesian takes one sponge file (got 2)"],
        ),
        (vec!["joint", "--body", "cylinder", "--sponge-file", &small], vec!["run it with body sponge"]),
    ];
    for (args, expected) in cases {
        let mut all = vec!["experiment"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["--runs", "1", "--segment-s", "0.5"]);
        assert_usage_error_before_output(&all, &dir, &expected);
    }
}

/// `probesim reproduce --thesis-files DIR` must name a folder holding both thesis sponge files;
/// otherwise it stops at once (exit 2, the missing file named), not after minutes of runs.
#[test]
fn reproduce_thesis_files_without_the_sponge_files_is_a_usage_error_before_any_run() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reproduce-bad-thesis-files");
    let _ = std::fs::remove_dir_all(&dir);
    let empty = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-thesis-files-here");
    std::fs::create_dir_all(&empty).expect("temporary folder");
    let empty_text = empty.display().to_string();
    let missing = empty.join("sponge_default.yaml").display().to_string();
    assert_usage_error_before_output(
        &["reproduce", "--runs", "1", "--segment-s", "0.5", "--thesis-files", &empty_text],
        &dir,
        &[&missing, "sponge_moreV.yaml"],
    );
}

/// `--controller` picks the law of every condition of a sweep: a mesh sweep of two small ADF
/// lattices with the adaptive law writes that law into `summary.json`, for the sweep and for
/// every run.
#[test]
fn sweep_with_controller_adaptive_runs_the_adaptive_law_in_every_condition() {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("experiment-sweep-controller");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("temporary folder");
    let lattice = |nodes: usize| {
        let path = tmp.join(format!("lattice_{nodes}.yaml"));
        let text = format!(
            "soft bodies: [BODY sponge]\nBODY sponge:\n  name: sponge\n  mass: 0.4\n  lattice:\n    \
             size: {{x: 0.2, y: 0.2, z: 0.04}}\n    nodes: {{x: {nodes}, y: {nodes}, z: 3}}\n  \
             config: {{kLST: 0.7, kMT: 0.0001}}\n"
        );
        std::fs::write(&path, text).expect("lattice file");
        path.display().to_string()
    };
    let (a, b) = (lattice(5), lattice(6));
    let out_dir = tmp.join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_probesim"))
        .args(["experiment", "mesh-sweep", "--controller", "adaptive", "--runs", "1", "--segment-s", "0.5"])
        .args(["--sponge-file", &a, "--sponge-file", &b, "--out"])
        .arg(&out_dir)
        .output()
        .expect("the probesim binary runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let path = out_dir.join("mesh-sweep/summary.json");
    let text = std::fs::read_to_string(&path).expect("summary.json written");
    let json: serde_json::Value = serde_json::from_str(&text).expect("summary.json parses");
    assert_eq!(json["controller"], "adaptive");
    let conditions = json["conditions"].as_array().expect("conditions");
    assert_eq!(conditions.len(), 2);
    for c in conditions {
        let runs = c["runs"].as_array().expect("runs");
        assert_eq!(runs.len(), 1);
        assert!(runs.iter().all(|r| r["controller"] == "adaptive"), "{}", c["runs"]);
    }
}
