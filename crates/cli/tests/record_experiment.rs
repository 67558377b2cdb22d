//! End to end: `probesim experiment --record` writes the control channels, one message per
//! control tick, equal to the CSV of the same run (`--out`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `probesim experiment ARGS --out DIR --record DIR/rec.mcap` in a fresh folder.
fn record_experiment(name: &str, args: &[&str]) -> (PathBuf, std::process::Output) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = Command::new(env!("CARGO_BIN_EXE_probesim"))
        .arg("experiment")
        .args(args)
        .arg("--out")
        .arg(&dir)
        .arg("--record")
        .arg(dir.join("rec.mcap"))
        .output()
        .expect("the probesim binary runs");
    (dir, out)
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("CSV written");
    let mut lines = text.lines();
    let header = lines.next().expect("header").split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().expect("number")).collect()).collect();
    (header, rows)
}

/// The JSON messages of `topic`, in log-time order, with their log times.
fn json_messages(bytes: &[u8], topic: &str) -> Vec<(u64, serde_json::Value)> {
    let mut out: Vec<(u64, serde_json::Value)> = mcap::MessageStream::new(bytes)
        .expect("valid MCAP")
        .map(|m| m.expect("valid message"))
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).expect("JSON message")))
        .collect();
    out.sort_by_key(|(t, _)| *t);
    out
}

/// Whether `json`, a number parsed from the recording, is the CSV value `csv`. Both files print
/// shortest round-trip decimals of the same f64, but serde_json's default (fast) float parser
/// is only correct to about one ulp: 4 ulps of relative slack absorb it, nothing more.
fn same(json: Option<f64>, csv: f64) -> bool {
    json.is_some_and(|j| j == csv || (j - csv).abs() <= 4.0 * f64::EPSILON * j.abs().max(csv.abs()))
}

fn column(header: &[String], row: &[f64], name: &str) -> f64 {
    row[header.iter().position(|h| h == name).expect("column present")]
}

#[test]
fn recorded_experiment_has_one_control_message_per_csv_row_with_the_csv_values() {
    let (dir, out) = record_experiment(
        "record-experiment-joint",
        &["joint", "--body", "cylinder", "--runs", "1", "--segment-s", "0.5"],
    );
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("joint/cylinder/run-0.csv"));
    assert!(rows.len() > 100, "approach plus 2 s of sliding at 100 Hz, got {} rows", rows.len());

    let bytes = std::fs::read(dir.join("rec.mcap")).expect("recording written");
    let summary = mcap::Summary::read(&bytes).expect("summary parses").expect("summary present");
    // Schema names exactly as Foxglove resolves them (its built-in schemas, our JSON schemas).
    let schemas: BTreeMap<&str, (&str, &str)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("every channel has a schema");
            (c.topic.as_str(), (s.name.as_str(), s.encoding.as_str()))
        })
        .collect();
    let expected = [
        ("/tf", ("foxglove.FrameTransform", "protobuf")),
        ("/scene", ("foxglove.SceneUpdate", "protobuf")),
        ("/psm/joint_states", ("probesim.JointState", "jsonschema")),
        ("/psm/tip/wrench", ("probesim.TipWrench", "jsonschema")),
        ("/control/force", ("probesim.ControlForce", "jsonschema")),
        ("/control/tip", ("probesim.ControlTip", "jsonschema")),
    ];
    assert_eq!(schemas, expected.into_iter().collect::<BTreeMap<_, _>>());
    let meta = mcap::read::LinearReader::new(&bytes)
        .expect("valid MCAP")
        .filter_map(|r| match r.expect("valid record") {
            mcap::records::Record::Metadata(m) => Some(m),
            _ => None,
        })
        .find(|m| m.name == "probesim")
        .expect("metadata record");
    assert_eq!(meta.metadata["dt"], "0.001");
    assert!(meta.metadata["scene"].contains("joint: cylinder joint run 0"), "{:?}", meta.metadata);

    let force = json_messages(&bytes, "/control/force");
    let tip = json_messages(&bytes, "/control/tip");
    assert_eq!(force.len(), rows.len(), "one /control/force per control tick");
    assert_eq!(tip.len(), rows.len(), "one /control/tip per control tick");
    for (i, row) in rows.iter().enumerate() {
        let t = column(&header, row, "t");
        let (log_time, f) = &force[i];
        // Stamps are whole nanoseconds of the tick's time (rounded), the CSV t exact.
        assert_eq!(*log_time, (t * 1e9).round() as u64, "row {i}");
        let stamp = f["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000 + f["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(stamp, *log_time, "row {i}");
        for (key, col) in [("filtered", "f_read"), ("target", "f_target"), ("error", "error")] {
            assert!(same(f[key].as_f64(), column(&header, row, col)), "row {i} {key}: {}", f[key]);
        }
        assert!(f["read"].as_f64().is_some_and(f64::is_finite), "row {i} raw force");
        let (_, p) = &tip[i];
        assert_eq!(p["frame_id"], "psm_base");
        for (axis, des, read) in [("x", "x_des", "x_read"), ("y", "y_des", "y_read"), ("z", "z_des", "z_read")] {
            assert!(same(p["desired"][axis].as_f64(), column(&header, row, des)), "row {i} {des}");
            assert!(same(p["read"][axis].as_f64(), column(&header, row, read)), "row {i} {read}");
        }
    }
    // Physics every step: as many joint-state samples as steps from t = 0 to the last tick's
    // step (ticks are 10 steps apart at 100 Hz).
    let joint_states = json_messages(&bytes, "/psm/joint_states");
    assert_eq!(joint_states.len(), rows.len() * 10 + 1);
}

#[test]
fn with_several_runs_only_the_selected_run_is_recorded() {
    let (dir, out) = record_experiment(
        "record-experiment-select",
        &[
            "approach",
            "--body",
            "cylinder",
            "--runs",
            "2",
            "--noise-std",
            "0.02",
            "--record-run",
            "1",
            "--record-hz",
            "10",
        ],
    );
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(dir.join("rec.mcap")).expect("recording written");
    let times: Vec<f64> = json_messages(&bytes, "/control/force").iter().map(|(t, _)| *t as f64 * 1e-9).collect();
    let (header, rows1) = read_csv(&dir.join("approach/cylinder/run-1.csv"));
    let (_, rows0) = read_csv(&dir.join("approach/cylinder/run-0.csv"));
    assert_eq!(times.len(), rows1.len());
    // Each run seeds its sensor noise differently, so run 1's forces differ from run 0's.
    let f1: Vec<f64> = rows1.iter().map(|r| column(&header, r, "f_read")).collect();
    let f0: Vec<f64> = rows0.iter().map(|r| column(&header, r, "f_read")).collect();
    assert_ne!(f0, f1, "runs 0 and 1 must differ for this test to tell them apart");
    let recorded: Vec<Option<f64>> =
        json_messages(&bytes, "/control/force").iter().map(|(_, f)| f["filtered"].as_f64()).collect();
    for (i, (r, f)) in recorded.iter().zip(&f1).enumerate() {
        assert!(same(*r, *f), "tick {i}: {r:?} vs {f}");
    }
}

#[test]
fn record_run_beyond_the_runs_is_a_usage_error() {
    let (_, out) = record_experiment("record-experiment-bad", &["approach", "--runs", "1", "--record-run", "1"]);
    assert_eq!(out.status.code(), Some(2), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--record-run"));
}
