//! Where the PSM base frame sits in the world.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};

/// Position of the RCM in the AMBF "base link" body frame of the thesis's PSM ADF files (m).
///
/// From `PSM_CONFIGS_EXP/*.yaml`: the p2p joint "yaw link-pitch end link" that closes the
/// parallelogram pins the insertion axis at yaw-link point (0, 0.0007, −0.4859), on the yaw axis
/// z_yaw = −y_base through the base-link origin; the insertion axis of "pitch end link-main
/// insertion link" passes through the same point. Hence the RCM is 0.4859 m along +y of the
/// base link (the 0.7 mm off-axis term is the export's round-off and is dropped).
pub const RCM_IN_ADF_BASE_LINK: [f64; 3] = [0.0, 0.4859, 0.0];

/// The PSM base frame in the world.
///
/// Frames: the **PSM base frame** is the modified-DH frame 0 of the dVRK PSM (origin at the
/// RCM, shaft along −z at zero outer yaw and pitch; all of [`super`] works in it). The
/// **world frame** is the simulation's global frame (the AMBF world). `pose` maps base-frame
/// coordinates to world coordinates: `p_world = pose · p_base`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsmBase {
    /// Pose of the PSM base frame in the world.
    pub pose: Isometry3<f64>,
}

impl PsmBase {
    /// The base frame at `pose` in the world.
    pub fn new(pose: Isometry3<f64>) -> Self {
        Self { pose }
    }

    /// The base frame of a PSM whose ADF "base link" body has pose `base_link` in the world.
    ///
    /// The RCM offset is [`RCM_IN_ADF_BASE_LINK`]. The axes are taken to be the base link's:
    /// the ADF yaw axis −y_base is the DH yaw axis z1 = −y0, and the exported arm has its shaft
    /// along −z_base at rest. The ADF does not say at which joint values it is at rest, so the
    /// zero offsets of AMBF's joints relative to the DH zeros are not checked here.
    pub fn from_adf_base_link(base_link: Isometry3<f64>) -> Self {
        let [x, y, z] = RCM_IN_ADF_BASE_LINK;
        Self { pose: base_link * Translation3::new(x, y, z) }
    }

    /// A point given in the PSM base frame, in world coordinates.
    pub fn to_world(&self, p: &Point3<f64>) -> Point3<f64> {
        self.pose * p
    }

    /// A point given in world coordinates, in the PSM base frame.
    pub fn to_base(&self, p: &Point3<f64>) -> Point3<f64> {
        self.pose.inverse_transform_point(p)
    }

    /// A free vector (a force, a velocity) given in the base frame, in world coordinates.
    pub fn vector_to_world(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.pose.rotation * v
    }

    /// A free vector given in world coordinates, in the base frame.
    pub fn vector_to_base(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.pose.rotation.inverse() * v
    }

    /// A pose given in the base frame (e.g. the tool from [`super::full::fk`]), in the world.
    pub fn pose_to_world(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        self.pose * pose
    }

    /// A pose given in the world, in the base frame (e.g. to feed [`super::Psm::ik`]).
    pub fn pose_to_base(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        self.pose.inverse() * pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// One rigid transform of ~1 m coordinates: round-off ~1e-16 m; 1e-14 bounds it.
    const TOL: f64 = 1e-14;

    fn base() -> PsmBase {
        let rotation = UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::PI);
        PsmBase::new(Isometry3::from_parts(Translation3::new(0.5, 0.1, -0.18), rotation))
    }

    #[test]
    fn world_and_base_are_inverse() {
        let b = base();
        let p = Point3::new(0.01, -0.02, -0.1);
        assert!((b.to_base(&b.to_world(&p)) - p).norm() < TOL);
        let v = Vector3::new(0.0, 0.0, 2.0);
        assert!((b.vector_to_base(&b.vector_to_world(&v)) - v).norm() < TOL);
        let pose = Isometry3::translation(0.1, 0.2, 0.3);
        let back = b.pose_to_base(&b.pose_to_world(&pose));
        assert!((back.translation.vector - pose.translation.vector).norm() < TOL);
    }

    #[test]
    fn yaw_half_turn_flips_x_and_y() {
        let b = base();
        let w = b.to_world(&Point3::new(0.1, 0.2, -0.3));
        assert!((w - Point3::new(0.4, -0.1, -0.48)).norm() < TOL, "{w}");
    }

    #[test]
    fn adf_base_link_puts_the_rcm_ahead_on_y() {
        let b = PsmBase::from_adf_base_link(Isometry3::translation(0.5, 1.0, -0.7));
        let rcm = b.to_world(&Point3::origin());
        assert!((rcm - Point3::new(0.5, 1.4859, -0.7)).norm() < TOL);
    }
}
