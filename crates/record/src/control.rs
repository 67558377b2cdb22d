//! The control channels of an experiment: `/control/force` and `/control/tip`, one message per
//! control tick, with their JSON schemas.

use serde::Serialize;

use crate::json::{Stamp, Xyz};

/// JSON schema of `/control/force`: one message per control tick.
pub const CONTROL_FORCE_SCHEMA: &str = r#"{
  "title": "probesim.ControlForce",
  "description": "The force loop at one control tick (N, world z, positive pressing on the body). read: the sensor's force before filtering (after the sensor model's noise and latency); filtered: the moving average the force law sees (CSV column f_read); target: the target force (CSV f_target); error: target − filtered (CSV error).",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "read": {"type": "number"},
    "filtered": {"type": "number"},
    "target": {"type": "number"},
    "error": {"type": "number"}
  }
}"#;

/// JSON schema of `/control/tip`: one message per control tick.
pub const CONTROL_TIP_SCHEMA: &str = r##"{
  "title": "probesim.ControlTip",
  "description": "The probe tip at one control tick, in the PSM base frame (m). desired: the position the controller commands (CSV x_des, y_des, z_des); read: the simulated tip (CSV x_read, y_read, z_read).",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "frame_id": {"type": "string", "const": "psm_base"},
    "desired": {"$ref": "#/$defs/vector"},
    "read": {"$ref": "#/$defs/vector"}
  },
  "$defs": {
    "vector": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}}
  }
}"##;

/// One control tick, as the force loop saw and commanded it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlSample {
    /// Simulated time of the tick (s).
    pub t: f64,
    /// Sensor force before filtering (N).
    pub read: f64,
    /// Filtered force the law sees (N).
    pub filtered: f64,
    /// Target force (N).
    pub target: f64,
    /// `target − filtered` (N).
    pub error: f64,
    /// Commanded tip position, PSM base frame (m).
    pub tip_desired: [f64; 3],
    /// Simulated tip position, PSM base frame (m).
    pub tip_read: [f64; 3],
}

#[derive(Serialize)]
struct ControlForce {
    timestamp: Stamp,
    read: f64,
    filtered: f64,
    target: f64,
    error: f64,
}

#[derive(Serialize)]
struct ControlTip {
    timestamp: Stamp,
    frame_id: &'static str,
    desired: Xyz,
    read: Xyz,
}

fn xyz(p: [f64; 3]) -> Xyz {
    Xyz { x: p[0], y: p[1], z: p[2] }
}

/// Encodes the `/control/force` message of `sample` into `bytes`.
pub(crate) fn force(bytes: &mut Vec<u8>, sample: &ControlSample, t_ns: u64) {
    let msg = ControlForce {
        timestamp: Stamp::of(t_ns),
        read: sample.read,
        filtered: sample.filtered,
        target: sample.target,
        error: sample.error,
    };
    crate::json::encode(bytes, &msg);
}

/// Encodes the `/control/tip` message of `sample` into `bytes`.
pub(crate) fn tip(bytes: &mut Vec<u8>, sample: &ControlSample, t_ns: u64) {
    let msg = ControlTip {
        timestamp: Stamp::of(t_ns),
        frame_id: "psm_base",
        desired: xyz(sample.tip_desired),
        read: xyz(sample.tip_read),
    };
    crate::json::encode(bytes, &msg);
}
