//! Bad paths and options are errors naming the file; an unfinished recorder still leaves a valid file.

use std::path::PathBuf;

use record::{RecordError, RecordOptions, Recorder, RunMetadata};

fn meta() -> RunMetadata {
    RunMetadata { scene: "none".into(), files: vec![], seed: None, dt: 0.001, version: "test".into() }
}

#[test]
fn a_missing_folder_is_an_error_naming_the_file() {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-such-folder/run.mcap");
    let err = Recorder::create(&path, &meta(), RecordOptions::default()).err().expect("cannot create");
    assert!(matches!(err, RecordError::Io { .. }));
    assert!(err.to_string().contains("no-such-folder/run.mcap"), "{err}");
}

#[test]
fn a_non_positive_rate_is_an_error_naming_the_option() {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("record-bad-rate.mcap");
    for hz in [0.0, -30.0, f64::NAN, f64::INFINITY] {
        let options = RecordOptions { scene_hz: hz, ..RecordOptions::default() };
        let err = Recorder::create(&path, &meta(), options).err().expect("rejected");
        assert!(err.to_string().contains("--record-hz"), "{err}");
    }
}

#[test]
fn dropping_a_recorder_still_finishes_the_file() {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("record-dropped.mcap");
    let scene = sim_core::scenes::rigid_only().unwrap();
    let mut state = scene.initial_state();
    {
        let mut recorder = Recorder::create(&path, &meta(), RecordOptions::default()).unwrap();
        for _ in 0..10 {
            sim_core::step(&scene.model, &mut state).unwrap();
            recorder.record(&scene.model, &state).unwrap();
        }
    }
    let bytes = std::fs::read(&path).unwrap();
    mcap::read::footer(&bytes).expect("footer present");
    let stats = mcap::Summary::read(&bytes).unwrap().expect("summary present").stats.unwrap();
    // Every step: /tf per moving body and /psm/joint_states; at the first 30 Hz tick only
    // (t = 0): /scene and the static bodies' /tf.
    let bodies = &scene.model.bodies;
    let fixed = bodies.iter().filter(|b| b.kind == sim_core::model::BodyKind::Static).count() as u64;
    let moving = bodies.len() as u64 - fixed;
    assert_eq!(stats.message_count, 10 * moving + 10 + 1 + fixed);
}
