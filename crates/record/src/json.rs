//! The JSON channels: joint states and tip wrenches, with their JSON schemas.

use serde_json::{Value, json};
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

fn stamp(t_ns: u64) -> Value {
    json!({"sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000})
}

fn vector(v: Vector) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

/// Joints that have one scalar coordinate (revolute, prismatic), in model order.
pub(crate) fn scalar_joints(model: &Model) -> Vec<JointId> {
    (0..model.joints.len())
        .filter(|&i| matches!(model.joints[i].kind, JointKind::Revolute | JointKind::Prismatic))
        .map(JointId)
        .collect()
}

/// The `/psm/joint_states` message for `joints` at `t_ns`.
pub(crate) fn joint_states(model: &Model, state: &State, joints: &[JointId], t_ns: u64) -> Value {
    // The motor's PD law, not the joint wrench: sim-core's joint wrench covers the locked axes
    // only, so it carries nothing along the free axis that the motor drives.
    let effort = |id: JointId| match model.joints[id.0].motor {
        Some(m) => {
            let f = m.stiffness * (state.joint_target(id) - state.joint_position(model, id))
                - m.damping * state.joint_velocity(model, id);
            json!(f.clamp(-m.max_force, m.max_force))
        }
        None => Value::Null,
    };
    json!({
        "timestamp": stamp(t_ns),
        "name": joints.iter().map(|j| model.joints[j.0].name.as_str()).collect::<Vec<_>>(),
        "position": joints.iter().map(|&j| state.joint_position(model, j)).collect::<Vec<_>>(),
        "velocity": joints.iter().map(|&j| state.joint_velocity(model, j)).collect::<Vec<_>>(),
        "effort": joints.iter().map(|&j| effort(j)).collect::<Vec<_>>(),
    })
}

/// The `/psm/tip/wrench` message of one joint at `t_ns`.
pub(crate) fn tip_wrench(model: &Model, state: &State, joint: JointId, t_ns: u64) -> Value {
    let j = &model.joints[joint.0];
    let (force, torque) = if j.feedback {
        let w = state.joint_wrench(joint);
        (vector(-w.force), vector(-w.torque))
    } else {
        (Value::Null, Value::Null)
    };
    json!({
        "timestamp": stamp(t_ns),
        "frame_id": "world",
        "joint": j.name,
        "body": model.bodies[j.child.0].name,
        "force": force,
        "torque": torque,
        "contact": vector(state.contact_force(j.child)),
    })
}
