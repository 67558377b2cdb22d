//! Math types used throughout probesim (re-exported from rapier/parry's glam-based types).
//!
//! Frames: SI units, world Z up, gravity along −Z unless a scene says otherwise.

pub use rapier3d_f64::math::{Matrix, Pose, Real, Rotation, Vector};

/// Builds a rotation from roll, pitch, yaw (rad) applied as in AMBF/Bullet: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation {
    Rotation::from_rotation_z(yaw) * Rotation::from_rotation_y(pitch) * Rotation::from_rotation_x(roll)
}
