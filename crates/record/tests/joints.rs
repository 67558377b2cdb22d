//! Joint channels on joints with motors and feedback: signs and units as the schemas document.

use std::path::PathBuf;

use record::{JOINT_STATES_TOPIC, RecordOptions, Recorder, RunMetadata, TIP_WRENCH_TOPIC};
use sim_core::prelude::*;

const MASS: f64 = 0.1;
const STIFFNESS: f64 = 1000.0;

/// Records 1 s of a 0.1 kg ball under an anchor: on a vertical prismatic joint held by a PD motor
/// (target 0), or welded with a fixed joint with feedback. Returns the last message of each JSON
/// channel (Null where the channel is empty) and the ball's weight.
fn hanging_ball(welded: bool) -> (serde_json::Value, serde_json::Value, f64) {
    let mut b = ModelBuilder::new();
    let anchor = b.add_body(RigidBodyDesc::fixed("anchor"));
    let ball = b.add_body(RigidBodyDesc::dynamic("ball").collider(ColliderDesc::ball(0.01)).mass(MASS));
    let joint = if welded {
        JointDesc::fixed("weld", anchor, ball).feedback(true)
    } else {
        // Over-damped (c = 50 N·s/m > 2√(k m) = 20 N·s/m): after 1 s the transient is below
        // e^(−k/c · 1 s) = e^(−20), far under the tolerances below.
        JointDesc::prismatic("lift", anchor, ball, Vector::Z).motor(STIFFNESS, 50.0, f64::INFINITY)
    };
    b.add_joint(joint);
    let model = b.build().expect("model builds");
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("record-joints-{welded}.mcap"));
    let meta = RunMetadata { scene: "ball".into(), files: vec![], seed: None, dt: model.dt(), version: "test".into() };
    let mut recorder = Recorder::create(&path, &meta, RecordOptions::default()).unwrap();
    let mut state = State::new(&model);
    for _ in 0..1000 {
        step(&model, &mut state).unwrap();
        recorder.record(&model, &state).unwrap();
    }
    recorder.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let last_on = |topic: &str| -> serde_json::Value {
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .filter(|m| m.channel.topic == topic)
            .last()
            .map_or(serde_json::Value::Null, |m| serde_json::from_slice(&m.data).unwrap())
    };
    (last_on(JOINT_STATES_TOPIC), last_on(TIP_WRENCH_TOPIC), MASS * model.solver.gravity.length())
}

#[test]
fn a_welded_ball_transmits_its_weight_downwards() {
    let (joints, wrench, weight) = hanging_ball(true);
    assert!(joints.is_null(), "a fixed joint has no coordinate to report");
    assert_eq!(wrench["joint"], "weld");
    assert_eq!(wrench["body"], "ball");
    let f = &wrench["force"];
    // At rest the weld carries exactly the weight; 1 % covers the residual of rapier's iterative
    // joint solve (the measured one is far smaller).
    let tol = 0.01 * weight;
    assert!((f["z"].as_f64().unwrap() + weight).abs() < tol, "force {f}, weight {weight} N");
    assert!(f["x"].as_f64().unwrap().abs() < tol && f["y"].as_f64().unwrap().abs() < tol, "force {f}");
    assert_eq!(wrench["contact"]["z"].as_f64(), Some(0.0), "nothing touches the ball");
}

#[test]
fn a_motor_holding_a_ball_reports_its_weight_as_effort() {
    let (joints, wrench, weight) = hanging_ball(false);
    assert!(wrench.is_null(), "no feedback and no tip body: nothing on the wrench channel");
    assert_eq!(joints["name"][0], "lift");
    let effort = joints["effort"][0].as_f64().expect("a motor has an effort");
    // Static balance k·(0 − q) = m g; 1 % as above for the solver's residual.
    assert!((effort - weight).abs() < 0.01 * weight, "effort {effort} N, weight {weight} N");
    let q = joints["position"][0].as_f64().unwrap();
    assert!((q + weight / STIFFNESS).abs() < 0.01 * weight / STIFFNESS, "sag {q} m");
    assert!(joints["velocity"][0].as_f64().unwrap().abs() < 1e-6, "at rest");
}
