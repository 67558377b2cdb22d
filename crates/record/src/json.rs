//! The JSON channels: joint states and tip wrenches, with their JSON schemas.

use serde::Serialize;
use sim_core::math::Vector;
use sim_core::model::{JointId, JointKind};
use sim_core::{Model, State};

/// JSON schema of `/psm/joint_states` (the fields of ROS `sensor_msgs/JointState`).
pub const JOINT_STATES_SCHEMA: &str = r#"{
  "title": "probesim.JointState",
  "description": "Revolute and prismatic joints, in model order. Positions in m or rad, velocities in m/s or rad/s; effort (N or N·m) is the PD motor's force k·(target − q) − c·q̇, clamped to its maximum, null for joints without a motor.",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "name": {"type": "array", "items": {"type": "string"}},
    "position": {"type": "array", "items": {"type": "number"}},
    "velocity": {"type": "array", "items": {"type": "number"}},
    "effort": {"type": "array", "items": {"type": ["number", "null"]}}
  }
}"#;

/// JSON schema of `/psm/tip/wrench`: one message per sensed joint and sample.
pub const TIP_WRENCH_SCHEMA: &str = r##"{
  "title": "probesim.TipWrench",
  "description": "World frame. force/torque: the wrench the child body transmits to the joint through its constrained axes (the negated sim-core joint reaction, N and N·m about the child's joint anchor; a motor driving a free axis is not included), null without joint feedback. contact: ground-truth total contact force on the child body (soft and rigid contacts, N).",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "frame_id": {"type": "string", "const": "world"},
    "joint": {"type": "string"},
    "body": {"type": "string"},
    "force": {"$ref": "#/$defs/vector_or_null"},
    "torque": {"$ref": "#/$defs/vector_or_null"},
    "contact": {"$ref": "#/$defs/vector"}
  },
  "$defs": {
    "vector": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
    "vector_or_null": {"anyOf": [{"$ref": "#/$defs/vector"}, {"type": "null"}]}
  }
}"##;

#[derive(Serialize)]
pub(crate) struct Stamp {
    sec: u64,
    nsec: u64,
}

impl Stamp {
    pub(crate) fn of(t_ns: u64) -> Self {
        Self { sec: t_ns / 1_000_000_000, nsec: t_ns % 1_000_000_000 }
    }
}

#[derive(Serialize)]
pub(crate) struct Xyz {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

impl From<Vector> for Xyz {
    fn from(v: Vector) -> Self {
        Self { x: v.x, y: v.y, z: v.z }
    }
}

#[derive(Serialize)]
struct JointStates<'a> {
    timestamp: Stamp,
    name: &'a [String],
    position: &'a [f64],
    velocity: &'a [f64],
    effort: &'a [Option<f64>],
}

#[derive(Serialize)]
struct TipWrench<'a> {
    timestamp: Stamp,
    frame_id: &'static str,
    joint: &'a str,
    body: &'a str,
    force: Option<Xyz>,
    torque: Option<Xyz>,
    contact: Xyz,
}

/// Joints that have one scalar coordinate (revolute, prismatic), in model order.
pub(crate) fn scalar_joints(model: &Model) -> Vec<JointId> {
    (0..model.joints.len())
        .filter(|&i| matches!(model.joints[i].kind, JointKind::Revolute | JointKind::Prismatic))
        .map(JointId)
        .collect()
}

/// Buffers reused from sample to sample: the recorder runs every step.
#[derive(Default)]
pub(crate) struct JsonWriter {
    names: Vec<String>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    effort: Vec<Option<f64>>,
    /// The last encoded message.
    pub(crate) bytes: Vec<u8>,
}

impl JsonWriter {
    /// Encodes the `/psm/joint_states` message for `joints` at `t_ns` into `self.bytes`.
    pub(crate) fn joint_states(&mut self, model: &Model, state: &State, joints: &[JointId], t_ns: u64) {
        if self.names.len() != joints.len() {
            self.names = joints.iter().map(|j| model.joints[j.0].name.clone()).collect();
        }
        self.position.clear();
        self.position.extend(joints.iter().map(|&j| state.joint_position(model, j)));
        self.velocity.clear();
        self.velocity.extend(joints.iter().map(|&j| state.joint_velocity(model, j)));
        // The motor's PD law, not the joint wrench: sim-core's joint wrench covers the locked
        // axes only, so it carries nothing along the free axis that the motor drives.
        self.effort.clear();
        self.effort.extend(joints.iter().zip(&self.position).zip(&self.velocity).map(|((&id, &q), &v)| {
            model.joints[id.0]
                .motor
                .map(|m| (m.stiffness * (state.joint_target(id) - q) - m.damping * v).clamp(-m.max_force, m.max_force))
        }));
        let msg = JointStates {
            timestamp: Stamp::of(t_ns),
            name: &self.names,
            position: &self.position,
            velocity: &self.velocity,
            effort: &self.effort,
        };
        encode(&mut self.bytes, &msg);
    }

    /// Encodes the `/psm/tip/wrench` message of one joint at `t_ns` into `self.bytes`.
    pub(crate) fn tip_wrench(&mut self, model: &Model, state: &State, joint: JointId, t_ns: u64) {
        let j = &model.joints[joint.0];
        let w = j.feedback.then(|| state.joint_wrench(joint));
        let msg = TipWrench {
            timestamp: Stamp::of(t_ns),
            frame_id: "world",
            joint: &j.name,
            body: &model.bodies[j.child.0].name,
            force: w.map(|w| (-w.force).into()),
            torque: w.map(|w| (-w.torque).into()),
            contact: state.contact_force(j.child).into(),
        };
        encode(&mut self.bytes, &msg);
    }
}

pub(crate) fn encode(bytes: &mut Vec<u8>, msg: &impl Serialize) {
    bytes.clear();
    // Writing plain numbers and strings into a Vec cannot fail; non-finite numbers become null.
    serde_json::to_writer(bytes, msg).expect("JSON into memory");
}
