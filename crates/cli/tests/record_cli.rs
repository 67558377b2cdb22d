//! End to end: `probesim run --record` stopped by SIGTERM still leaves a finished MCAP file.

#![cfg(unix)]

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn sigterm_stops_a_recorded_run_and_the_file_is_finished() {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("record-cli-sigterm.mcap");
    let _ = std::fs::remove_file(&path);
    let child = Command::new(env!("CARGO_BIN_EXE_probesim"))
        .args(["run", "--duration", "30", "--record"])
        .arg(&path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the probesim binary runs");
    // The file appears when the recorder starts, just before the handler is installed; then let
    // it simulate for about a second (30 s of simulation take far longer than that).
    let started = Instant::now();
    while !path.exists() {
        assert!(started.elapsed() < Duration::from_secs(60), "recording never started");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_secs(1));
    let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().expect("kill runs");
    assert!(killed.success());
    let out = child.wait_with_output().expect("probesim exits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "exit 128 + SIGTERM; stderr: {stderr}");
    assert!(stderr.contains("recording finished"), "{stderr}");

    let bytes = std::fs::read(&path).expect("recording readable");
    mcap::read::footer(&bytes).expect("footer present");
    let summary = mcap::Summary::read(&bytes).expect("summary parses").expect("summary present");
    let stats = summary.stats.expect("statistics present");
    assert!(stats.message_count > 0, "messages recorded");
    // Stopped early: the last message is well before the requested 30 s.
    assert!(stats.message_end_time < 30_000_000_000, "ended at {} ns", stats.message_end_time);
    let topics: Vec<&str> = summary.channels.values().map(|c| c.topic.as_str()).collect();
    for topic in ["/tf", "/scene", "/psm/joint_states", "/psm/tip/wrench"] {
        assert!(topics.contains(&topic), "{topic} missing from {topics:?}");
    }
    let mut messages = 0u64;
    for m in mcap::MessageStream::new(&bytes).expect("valid MCAP") {
        m.expect("valid message");
        messages += 1;
    }
    assert_eq!(messages, stats.message_count);
}
