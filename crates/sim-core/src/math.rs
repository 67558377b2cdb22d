//! Math types used throughout probesim (re-exported from rapier/parry's glam-based types).

pub use rapier3d_f64::math::{Pose, Real, Rotation, Vector};
