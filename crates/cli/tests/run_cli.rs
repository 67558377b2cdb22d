//! `probesim run --scene`: every built-in scene that the usage error offers runs.

use std::process::Command;

fn probesim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_probesim")).args(args).output().expect("the probesim binary runs")
}

#[test]
fn every_scene_the_usage_error_lists_runs_for_its_duration() {
    let out = probesim(&["run", "--scene", "no_such_scene"]);
    assert_eq!(out.status.code(), Some(2), "a bad scene name is a usage error");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let list = stderr.split("(choose ").nth(1).and_then(|s| s.split(')').next()).expect("the error lists the scenes");
    let names: Vec<&str> = list.split(", ").collect();
    assert!(names.contains(&"thesis-sponge"), "{names:?}");
    for name in names {
        let out = probesim(&["run", "--scene", name, "--duration", "0.05"]);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
        assert_eq!(summary["steps"], 50, "{name}");
        assert!(summary["state_hash"].is_string(), "{name}");
    }
}
