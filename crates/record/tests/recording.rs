//! Recordings read back with the reference Rust MCAP reader: what Foxglove will see.

use std::collections::BTreeMap;
use std::path::PathBuf;

use foxglove::Decode;
use foxglove::messages::{FrameTransform, SceneUpdate};
use record::{
    JOINT_STATES_TOPIC, METADATA_NAME, RecordOptions, Recorder, RunMetadata, SCENE_TOPIC, SOFT_BODY_PREFIX, TF_TOPIC,
    TIP_WRENCH_TOPIC, sim_time_ns,
};
use sim_core::math::Pose;
use sim_core::model::{BodyId, SoftBodyId};
use sim_core::scenes::{BuiltinScene, sponge_lattice};

fn out_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("record-{name}.mcap"))
}

fn metadata(scene: &BuiltinScene) -> RunMetadata {
    RunMetadata {
        scene: scene.name.clone(),
        files: Vec::new(),
        seed: Some(7),
        dt: scene.model.dt(),
        version: env!("CARGO_PKG_VERSION").into(),
    }
}

/// What the test remembers of the run at every step, to compare the file with.
struct Truth {
    poses: BTreeMap<u64, Vec<Pose>>,
    soft_positions: BTreeMap<u64, Vec<sim_core::math::Vector>>,
    probe_contact_z: BTreeMap<u64, f64>,
    steps: u64,
}

/// Runs the coarse sponge for `duration` s, recording with `options`.
fn record_sponge(name: &str, duration: f64, options: RecordOptions) -> (BuiltinScene, Vec<u8>, Truth) {
    let scene = sponge_lattice([5, 5, 3]).expect("built-in scene builds");
    let model = &scene.model;
    let path = out_path(name);
    let mut recorder = Recorder::create(&path, &metadata(&scene), options).expect("recording starts");
    let mut state = scene.initial_state();
    let steps = (duration / model.dt()).round() as u64;
    let mut truth =
        Truth { poses: BTreeMap::new(), soft_positions: BTreeMap::new(), probe_contact_z: BTreeMap::new(), steps };
    let remember = |state: &sim_core::State, truth: &mut Truth| {
        let t = sim_time_ns(state.time());
        truth.poses.insert(t, (0..model.bodies.len()).map(|i| state.body_pose(BodyId(i))).collect());
        truth.soft_positions.insert(t, state.soft_body(SoftBodyId(0)).positions.clone());
        truth.probe_contact_z.insert(t, state.contact_force(scene.probe.expect("sponge has a probe")).z);
    };
    recorder.record(model, &state).expect("records");
    remember(&state, &mut truth);
    for _ in 0..steps {
        sim_core::step(model, &mut state).expect("steps");
        recorder.record(model, &state).expect("records");
        remember(&state, &mut truth);
    }
    recorder.finish().expect("finishes");
    let bytes = std::fs::read(&path).expect("recording is readable");
    (scene, bytes, truth)
}

fn messages_on<'a>(bytes: &'a [u8], topic: &str) -> Vec<mcap::Message<'a>> {
    mcap::MessageStream::new(bytes)
        .expect("valid MCAP")
        .map(|m| m.expect("valid message"))
        .filter(|m| m.channel.topic == topic)
        .collect()
}

/// (moving, static) body counts: static frames are written with the scene only.
fn body_counts(scene: &BuiltinScene) -> (u64, u64) {
    let fixed = scene.model.bodies.iter().filter(|b| b.kind == sim_core::model::BodyKind::Static).count() as u64;
    (scene.model.bodies.len() as u64 - fixed, fixed)
}

fn probe_options(scene: &BuiltinScene) -> RecordOptions {
    RecordOptions { tip_bodies: scene.probe.into_iter().collect(), ..RecordOptions::default() }
}

#[test]
fn schemas_are_the_ones_foxglove_renders() {
    let scene = sponge_lattice([5, 5, 3]).unwrap();
    let (_, bytes, _) = record_sponge("schemas", 0.05, probe_options(&scene));
    let summary = mcap::Summary::read(&bytes).expect("summary parses").expect("summary section present");
    let by_topic: BTreeMap<&str, _> = summary.channels.values().map(|c| (c.topic.as_str(), c.clone())).collect();
    let schema = |topic: &str| {
        let c = by_topic.get(topic).unwrap_or_else(|| panic!("channel {topic} missing"));
        let s = c.schema.as_ref().expect("channel has a schema");
        (s.name.clone(), s.encoding.clone(), c.message_encoding.clone())
    };
    assert_eq!(schema(TF_TOPIC), ("foxglove.FrameTransform".into(), "protobuf".into(), "protobuf".into()));
    assert_eq!(schema(SCENE_TOPIC), ("foxglove.SceneUpdate".into(), "protobuf".into(), "protobuf".into()));
    assert_eq!(schema(JOINT_STATES_TOPIC), ("probesim.JointState".into(), "jsonschema".into(), "json".into()));
    assert_eq!(schema(TIP_WRENCH_TOPIC), ("probesim.TipWrench".into(), "jsonschema".into(), "json".into()));
    assert!(!summary.chunk_indexes.is_empty(), "messages are chunked");
    for chunk in &summary.chunk_indexes {
        assert_eq!(chunk.compression, "zstd");
    }
    let index = summary.metadata_indexes.iter().find(|m| m.name == METADATA_NAME).expect("run metadata present");
    let meta = mcap::read::metadata(&bytes, index).expect("metadata readable");
    assert_eq!(meta.metadata["scene"], scene.name);
    assert_eq!(meta.metadata["seed"], "7");
    assert_eq!(meta.metadata["dt"].parse::<f64>().unwrap(), scene.model.dt());
    assert_eq!(meta.metadata["probesim_version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn message_counts_follow_the_rates_in_simulated_time() {
    let duration = 1.0;
    let scene = sponge_lattice([5, 5, 3]).unwrap();
    let (scene, bytes, truth) = record_sponge("rates", duration, probe_options(&scene));
    let samples = truth.steps + 1; // the initial state and every step
    let (moving, fixed) = body_counts(&scene);
    assert!(moving > 0 && fixed > 0, "the sponge scene has both kinds");
    let scenes = 31; // 30 Hz from t = 0 to t = 1 s inclusive: ticks 0, 1/30, …, 30/30.
    assert_eq!(messages_on(&bytes, TF_TOPIC).len() as u64, samples * moving + scenes * fixed);
    assert_eq!(messages_on(&bytes, JOINT_STATES_TOPIC).len() as u64, samples);
    assert_eq!(messages_on(&bytes, TIP_WRENCH_TOPIC).len() as u64, samples);
    let scene_msgs = messages_on(&bytes, SCENE_TOPIC);
    assert_eq!(scene_msgs.len() as u64, scenes);
    // Each /scene message lies within half a step of its tick k/30 s.
    let half_step_ns = sim_time_ns(scene.model.dt() / 2.0);
    for (k, m) in scene_msgs.iter().enumerate() {
        let tick = sim_time_ns(k as f64 / 30.0);
        assert!(m.log_time.abs_diff(tick) <= half_step_ns, "scene {k} at {} ns, tick {tick} ns", m.log_time);
        assert_eq!(m.publish_time, m.log_time);
    }
    let stats = mcap::Summary::read(&bytes).unwrap().unwrap().stats.expect("statistics present");
    assert_eq!(stats.message_count, samples * (moving + 2) + scenes * (fixed + 1));
    assert_eq!(stats.message_end_time, sim_time_ns(truth.steps as f64 * scene.model.dt()));
}

#[test]
fn scene_rate_and_state_rate_are_options() {
    let scene = sponge_lattice([5, 5, 3]).unwrap();
    let options = RecordOptions { scene_hz: 10.0, state_hz: Some(100.0), ..probe_options(&scene) };
    let (scene, bytes, _) = record_sponge("options", 0.5, options);
    // 10 Hz over 0.5 s: ticks 0 … 5; 100 Hz: ticks 0 … 50.
    assert_eq!(messages_on(&bytes, SCENE_TOPIC).len(), 6);
    assert_eq!(messages_on(&bytes, JOINT_STATES_TOPIC).len(), 51);
    let (moving, fixed) = body_counts(&scene);
    assert_eq!(messages_on(&bytes, TF_TOPIC).len() as u64, 51 * moving + 6 * fixed);
}

#[test]
fn tf_poses_are_the_states_at_their_times() {
    let (scene, bytes, truth) = record_sponge("tf", 0.2, RecordOptions::default());
    let tf = messages_on(&bytes, TF_TOPIC);
    assert!(!tf.is_empty());
    for m in &tf {
        let msg = FrameTransform::decode(&m.data[..]).expect("FrameTransform decodes");
        let poses = &truth.poses[&m.log_time];
        let body = scene.model.body(&msg.child_frame_id).expect("child frame is a body name");
        let p = poses[body.0];
        assert_eq!(msg.parent_frame_id, "world");
        let (t, q) = (msg.translation.unwrap(), msg.rotation.unwrap());
        // Exact: protobuf doubles carry the f64 bits unchanged.
        assert_eq!([t.x, t.y, t.z], p.translation.to_array());
        assert_eq!([q.x, q.y, q.z, q.w], [p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w]);
        assert_eq!(msg.timestamp.map(|s| s.sec() as u64 * 1_000_000_000 + s.nsec() as u64), Some(m.log_time));
    }
    // The probe moved (it is pressed into the sponge), so the test compares changing poses.
    let probe = scene.probe.unwrap().0;
    let first = truth.poses.values().next().unwrap()[probe].translation;
    let last = truth.poses.values().last().unwrap()[probe].translation;
    assert!(first.z - last.z > 1e-4, "probe should sink, moved {} m", first.z - last.z);
}

#[test]
fn scene_draws_rigid_shapes_and_the_current_soft_surface() {
    let (scene, bytes, truth) = record_sponge("scene", 0.2, RecordOptions::default());
    let soft = &scene.model.soft_bodies[0];
    let indices: Vec<u32> = soft.desc.triangles.iter().flatten().copied().collect();
    let msgs = messages_on(&bytes, SCENE_TOPIC);
    for m in &msgs {
        let update = SceneUpdate::decode(&m.data[..]).expect("SceneUpdate decodes");
        let table = update.entities.iter().find(|e| e.id == "table").expect("table drawn");
        assert_eq!(table.frame_id, "table");
        let size = table.cubes[0].size.unwrap();
        assert_eq!([size.x, size.y, size.z], [0.6, 0.6, 0.02]); // 2 × the half extents
        let probe = update.entities.iter().find(|e| e.id == "probe").expect("probe drawn");
        assert_eq!(probe.spheres[0].size.unwrap().x, 2.0 * sim_core::scenes::PROBE_RADIUS);
        let sponge =
            update.entities.iter().find(|e| e.id == format!("{SOFT_BODY_PREFIX}sponge")).expect("soft body drawn");
        assert_eq!(sponge.frame_id, "world");
        let mesh = &sponge.triangles[0];
        assert_eq!(mesh.indices, indices);
        let nodes = &truth.soft_positions[&m.log_time];
        let points: Vec<[f64; 3]> = mesh.points.iter().map(|p| [p.x, p.y, p.z]).collect();
        assert_eq!(points, nodes.iter().map(|v| v.to_array()).collect::<Vec<_>>());
    }
}

#[test]
fn tip_wrench_carries_the_ground_truth_contact_force() {
    let scene = sponge_lattice([5, 5, 3]).unwrap();
    let (_, bytes, truth) = record_sponge("tip", 0.3, probe_options(&scene));
    let msgs = messages_on(&bytes, TIP_WRENCH_TOPIC);
    let mut max_contact: f64 = 0.0;
    for m in &msgs {
        let v: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON message");
        assert_eq!(v["joint"], "probe_slider");
        assert_eq!(v["body"], "probe");
        // The built-in probe's joint has no feedback: no joint wrench to report.
        assert!(v["force"].is_null() && v["torque"].is_null());
        let z = v["contact"]["z"].as_f64().expect("contact.z is a number");
        // serde_json writes the shortest decimal that reads back to the same f64.
        assert_eq!(z, truth.probe_contact_z[&m.log_time]);
        max_contact = max_contact.max(z);
    }
    assert!(max_contact > 0.5, "the probe presses the sponge (max contact {max_contact} N)");
}
