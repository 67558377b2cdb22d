//! The full dVRK PSM (thesis Table B.2): forward kinematics of the tool control point and its
//! closed-form inverse.
//!
//! The inverse follows the geometric route of the dVRK/AMBF PSM IK: back off from the control
//! point to the wrist-yaw joint, find the wrist-pitch centre from the plane that contains the
//! RCM and the wrist-yaw axis, read outer yaw, pitch and insertion off the wrist-pitch centre,
//! then the three wrist angles off the remaining rotation.

use super::dh::PSM_DH;
use super::rcm::{outer_angles, shaft_direction};
use super::{KinematicsError, L_PITCH_TO_YAW, L_RCC, L_TOOL, L_YAW_TO_CONTROL_POINT, LIMIT_SLACK, PsmLimits};
use nalgebra::{Isometry3, Point3, Vector3};

/// The forward kinematics of a candidate IK solution must reproduce the requested pose to
/// within this (m for the position, rad for the rotation angle). A well-conditioned solution is
/// ~1e-13 off (see the property tests); near a singularity the construction loses digits and a
/// solution worse than 1e-9 is refused rather than returned wrong.
const POSE_CHECK_TOL: f64 = 1e-9;

/// Norms below this (m) mean a direction cannot be formed at all (the wrist-yaw axis through
/// the RCM, or the wrist-pitch centre on it); milder ill-conditioning is caught by
/// [`POSE_CHECK_TOL`].
const DEGENERATE_NORM: f64 = 1e-12;

/// Distance from the RCM to the wrist-pitch centre along the shaft at zero insertion,
/// `l_tool − l_RCC` (m, negative: the wrist is then inside the cannula, above the RCM).
pub const WRIST_OFFSET_AT_ZERO_INSERTION: f64 = L_TOOL - L_RCC;

/// The full PSM with its joint limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Psm {
    /// Joint limits used by the inverse kinematics.
    pub limits: PsmLimits,
}

impl Default for Psm {
    fn default() -> Self {
        Self { limits: PsmLimits::dvrk_psm() }
    }
}

/// All eight frames of the chain in the PSM base frame: index 0 is the base frame itself
/// (identity), index i the frame after DH row i, index 7 the tool control point.
pub fn fk_frames(q: &[f64; 6]) -> [Isometry3<f64>; 8] {
    let mut frames = [Isometry3::identity(); 8];
    for (i, row) in PSM_DH.iter().enumerate() {
        let qi = q.get(i).copied().unwrap_or(0.0);
        frames[i + 1] = frames[i] * row.transform(qi);
    }
    frames
}

/// Pose of the tool control point in the PSM base frame.
pub fn fk(q: &[f64; 6]) -> Isometry3<f64> {
    fk_frames(q)[7]
}

/// The pose that puts the control point at `target` with a straight wrist and zero roll
/// (q4 = q5 = q6 = 0): the whole instrument lies on the line from the RCM through the target,
/// which is what the arm looks like without any wrist articulation. The tool's z axis then
/// points from the RCM to the target.
pub fn straight_wrist_pose(target: &Point3<f64>) -> Result<Isometry3<f64>, KinematicsError> {
    if !target.coords.iter().all(|c| c.is_finite()) {
        return Err(KinematicsError::NonFinite { what: "target position" });
    }
    let r = target.coords.norm();
    if r < DEGENERATE_NORM {
        return Err(KinematicsError::Unreachable {
            target: [target.x, target.y, target.z],
            reason: "the target is the remote centre of motion, where the shaft direction is undefined".into(),
        });
    }
    let (q1, q2) = outer_angles(&target.coords);
    let q3 = r - (L_TOOL - L_RCC + L_PITCH_TO_YAW + L_YAW_TO_CONTROL_POINT);
    Ok(fk(&[q1, q2, q3, 0.0, 0.0, 0.0]))
}

impl Psm {
    /// The dVRK PSM with the dVRK's joint limits.
    pub fn new() -> Self {
        Self::default()
    }

    /// Pose of the tool control point in the PSM base frame (see [`fk`]).
    pub fn fk(&self, q: &[f64; 6]) -> Isometry3<f64> {
        fk(q)
    }

    /// Joints that put the tool control point at `pose` (PSM base frame), within the limits.
    ///
    /// Up to four configurations share a pose. The one returned first is the dVRK's: wrist
    /// centre beyond the RCM (insertion ≥ l_RCC − l_tool = 0.0156 m) and the wrist bent by less
    /// than 90°; that one is the only solution whenever insertion > 2(l_RCC − l_tool) = 0.0312 m.
    /// Only when it is outside the limits are the configurations with the wrist centre inside
    /// the cannula (insertion < 0.0156 m, shaft mirrored through the RCM) tried. On failure the
    /// error of the dVRK configuration is returned.
    pub fn ik(&self, pose: &Isometry3<f64>) -> Result<[f64; 6], KinematicsError> {
        let mut first_error = None;
        for candidate in self.candidates(pose)? {
            match candidate {
                Ok(q) => return Ok(q),
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.expect("candidates() yields four entries"))
    }

    /// Every configuration within the limits that reaches `pose`, dVRK configuration first
    /// (empty when none does).
    pub fn ik_all(&self, pose: &Isometry3<f64>) -> Result<Vec<[f64; 6]>, KinematicsError> {
        Ok(self.candidates(pose)?.into_iter().filter_map(Result::ok).collect())
    }

    /// The configuration within the limits that reaches `pose` and is closest to `seed`
    /// (Euclidean in joint space, m and rad mixed as the dVRK does), e.g. the current joints.
    pub fn ik_near(&self, pose: &Isometry3<f64>, seed: &[f64; 6]) -> Result<[f64; 6], KinematicsError> {
        let all = self.ik_all(pose)?;
        let distance = |q: &[f64; 6]| q.iter().zip(seed).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        all.into_iter().min_by(|a, b| distance(a).total_cmp(&distance(b))).map_or_else(|| self.ik(pose), Ok)
    }

    /// The farthest the control point gets from the RCM (m): the longest shaft the insertion
    /// limits allow plus the two wrist links (0.2437 m for the dVRK).
    pub fn reach(&self) -> f64 {
        let shaft = |q3: f64| (q3 + WRIST_OFFSET_AT_ZERO_INSERTION).abs();
        shaft(self.limits.min[2]).max(shaft(self.limits.max[2])) + L_PITCH_TO_YAW + L_YAW_TO_CONTROL_POINT
    }

    /// The four geometric configurations for `pose`, in preference order. Two binary choices:
    /// the sign of the wrist-pitch axis (which side of the wrist-yaw joint the pitch centre
    /// lies) and whether the shaft points from the RCM towards the wrist-pitch centre or away.
    fn candidates(&self, pose: &Isometry3<f64>) -> Result<[Result<[f64; 6], KinematicsError>; 4], KinematicsError> {
        let p7 = pose.translation.vector;
        let r7 = pose.rotation;
        if !p7.iter().chain(r7.coords.iter()).all(|c| c.is_finite()) {
            return Err(KinematicsError::NonFinite { what: "target pose" });
        }
        let target = [p7.x, p7.y, p7.z];
        let reach = self.reach();
        let distance = p7.norm();
        // An overflowed (infinite) distance is refused here too.
        if distance > reach + LIMIT_SLACK {
            let reason = format!(
                "it is {distance:.6} m from the remote centre of motion; the control point reaches at most {reach:.6} m"
            );
            return Err(KinematicsError::Unreachable { target, reason });
        }
        // Row 7 is Rx(−π/2)·Tz(l_Yaw2CtrlPnt): the control point sits l_Yaw2CtrlPnt along z7
        // from the wrist-yaw joint, and the wrist-yaw axis is z6 = −y7.
        let p6 = p7 - L_YAW_TO_CONTROL_POINT * (r7 * Vector3::z());
        let z6 = -(r7 * Vector3::y());
        // The RCM, the wrist-pitch centre p5 and p6 lie in the plane normal to the wrist-pitch
        // axis z5 (the shaft and the pitch-to-yaw link are both perpendicular to z5), and z6 lies
        // in that plane too (row 6 has alpha = −π/2 about x5). So z5 ∥ z6 × p6.
        let normal = z6.cross(&p6);
        let normal_norm = normal.norm();
        if normal_norm < DEGENERATE_NORM {
            let reason = "the wrist-yaw axis passes through the remote centre of motion";
            return Err(KinematicsError::Unreachable { target, reason: reason.into() });
        }
        let n = normal / normal_norm;
        // With y5 = z6, x5 = y5 × z5. Prefer the sign that puts the pitch-to-yaw link pointing
        // away from the RCM: the only one with |q5| < π/2 for a wrist centre beyond the RCM.
        let away = if z6.cross(&n).dot(&p6) >= 0.0 { 1.0 } else { -1.0 };
        let choices = [(away, 1.0), (-away, 1.0), (away, -1.0), (-away, -1.0)];
        Ok(choices
            .map(|(pitch_sign, shaft_sign)| self.candidate(pose, &p6, &z6, &(pitch_sign * n), shaft_sign, target)))
    }

    fn candidate(
        &self,
        pose: &Isometry3<f64>,
        p6: &Vector3<f64>,
        z6: &Vector3<f64>,
        z5: &Vector3<f64>,
        shaft_sign: f64,
        target: [f64; 3],
    ) -> Result<[f64; 6], KinematicsError> {
        let x5 = z6.cross(z5);
        let p5 = p6 - L_PITCH_TO_YAW * x5;
        let r = p5.norm();
        if r < DEGENERATE_NORM {
            let reason = "the wrist-pitch centre would sit on the remote centre of motion";
            return Err(KinematicsError::Unreachable { target, reason: reason.into() });
        }
        let (q1, q2) = outer_angles(&(shaft_sign * p5));
        let q3 = shaft_sign * r - WRIST_OFFSET_AT_ZERO_INSERTION;
        debug_assert!((shaft_direction(q1, q2) * (shaft_sign * r) - p5).norm() < 1e-9);
        // Axes of frames 3 (= 4 up to the roll) and 5 in frame-3 coordinates: z5 = (−s4, c4, 0),
        // x5 = (c4 s5, s4 s5, c5); and the tool x axis in frame 5 is x7 = (s6, 0, c6).
        let frame3 = fk_frames(&[q1, q2, q3, 0.0, 0.0, 0.0])[3];
        let z5_in_3 = frame3.rotation.inverse() * z5;
        let x5_in_3 = frame3.rotation.inverse() * x5;
        let q4 = (-z5_in_3.x).atan2(z5_in_3.y);
        let (s4, c4) = q4.sin_cos();
        let q5 = (c4 * x5_in_3.x + s4 * x5_in_3.y).atan2(x5_in_3.z);
        let frame5 = fk_frames(&[q1, q2, q3, q4, q5, 0.0])[5];
        let x7_in_5 = frame5.rotation.inverse() * (pose.rotation * Vector3::x());
        let q6 = x7_in_5.x.atan2(x7_in_5.z);
        let q = self.limits.clamp_round_off(&[q1, q2, q3, q4, q5, q6])?;
        let reached = fk(&q);
        let position_error = (reached.translation.vector - pose.translation.vector).norm();
        let rotation_error = reached.rotation.angle_to(&pose.rotation);
        if position_error > POSE_CHECK_TOL || rotation_error > POSE_CHECK_TOL {
            let reason = format!(
                "numerically ill-conditioned near a singularity (solution misses by {position_error:.1e} m, {rotation_error:.1e} rad)"
            );
            return Err(KinematicsError::Unreachable { target, reason });
        }
        Ok(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of eight transforms with ~0.5 m lengths: round-off ~1e-16 m; 1e-14 bounds it.
    const TOL: f64 = 1e-14;

    fn shaft_axis_distance(frame: &Isometry3<f64>, p: &Vector3<f64>) -> f64 {
        let axis = frame.rotation * Vector3::z();
        p.cross(&axis).norm()
    }

    #[test]
    fn home_control_point_is_on_the_insertion_axis_below_the_rcm() {
        let pose = fk(&[0.0, 0.0, 0.1, 0.0, 0.0, 0.0]);
        // Straight wrist: q3 − l_RCC + l_tool + l_Pitch2Yaw + l_Yaw2CtrlPnt = 0.1037 m along −z0.
        let depth = 0.1 - L_RCC + L_TOOL + L_PITCH_TO_YAW + L_YAW_TO_CONTROL_POINT;
        let p = pose.translation.vector;
        assert!((p - Vector3::new(0.0, 0.0, -depth)).norm() < TOL, "{p}");
        assert!(depth > 0.1, "the control point is below the RCM");
    }

    #[test]
    fn insertion_axis_passes_through_the_rcm_for_any_yaw_and_pitch() {
        for &(q1, q2, q3) in &[(0.5, -0.3, 0.05), (-1.5, 0.9, 0.2), (1.2, 0.1, 0.0)] {
            let frames = fk_frames(&[q1, q2, q3, 0.4, -0.2, 0.3]);
            // Frames 3 and 4 lie on the line through the RCM along the shaft (z3 = z4).
            for f in &frames[3..=4] {
                assert!(shaft_axis_distance(f, &f.translation.vector) < TOL);
            }
            let wrist = frames[4].translation.vector;
            let expected = shaft_direction(q1, q2) * (q3 + WRIST_OFFSET_AT_ZERO_INSERTION);
            assert!((wrist - expected).norm() < TOL);
        }
    }

    #[test]
    fn roll_turns_about_the_shaft_without_moving_the_wrist_centre() {
        let a = fk_frames(&[0.3, 0.2, 0.1, 0.0, 0.5, 0.4]);
        let b = fk_frames(&[0.3, 0.2, 0.1, 1.0, 0.5, 0.4]);
        assert!((a[4].translation.vector - b[4].translation.vector).norm() < TOL);
        let (za, zb) = (a[4].rotation * Vector3::z(), b[4].rotation * Vector3::z());
        assert!((za - zb).norm() < TOL);
        // The wrist-pitch axis turns by the roll angle about the shaft.
        let (xa, xb) = (a[5].rotation * Vector3::z(), b[5].rotation * Vector3::z());
        assert!((xa.dot(&xb) - 1.0f64.cos()).abs() < TOL);
    }

    #[test]
    fn wrist_links_have_the_table_b2_lengths() {
        let f = fk_frames(&[-0.4, 0.3, 0.15, 2.0, -1.2, 0.9]);
        let d = |i: usize, j: usize| (f[i].translation.vector - f[j].translation.vector).norm();
        assert!((d(5, 6) - L_PITCH_TO_YAW).abs() < TOL);
        assert!((d(6, 7) - L_YAW_TO_CONTROL_POINT).abs() < TOL);
        assert!(d(4, 5) < TOL, "wrist pitch axis passes through the end of the shaft");
    }

    #[test]
    fn ik_recovers_a_typical_configuration() {
        let q = [0.3, -0.2, 0.12, 0.5, -0.4, 0.7];
        let got = Psm::new().ik(&fk(&q)).unwrap();
        // Condition of the construction ≤ 1/l_Pitch2Yaw ≈ 110 per metre: error ≲ 1e-13.
        for (a, b) in got.iter().zip(q) {
            assert!((a - b).abs() < 1e-12, "{got:?} vs {q:?}");
        }
    }

    #[test]
    fn straight_wrist_pose_ik_has_zero_wrist_angles() {
        let target = Point3::new(0.03, -0.02, -0.12);
        let pose = straight_wrist_pose(&target).unwrap();
        assert!((pose.translation.vector - target.coords).norm() < TOL);
        let q = Psm::new().ik(&pose).unwrap();
        assert!(q[3].abs() < 1e-12 && q[4].abs() < 1e-12 && q[5].abs() < 1e-12, "{q:?}");
    }

    #[test]
    fn ik_rejects_poses_out_of_reach() {
        let psm = Psm::new();
        // 0.5 m below the RCM needs 0.4 m of insertion; the limit is 0.24 m.
        let far = Isometry3::translation(0.0, 0.0, -0.5);
        assert!(matches!(psm.ik(&far), Err(KinematicsError::Unreachable { .. })));
        // 0.2 m below needs only 0.19 m of insertion, but the wrist would have to bend 90°,
        // beyond ±1.396 rad.
        let bent = fk(&[0.0, 0.0, 0.2, 0.0, 0.0, 0.0])
            * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        let err = psm.ik(&bent).unwrap_err();
        assert!(matches!(err, KinematicsError::OutOfLimits { .. }), "{err}");
        let nan = Isometry3::translation(f64::NAN, 0.0, -0.1);
        assert!(matches!(psm.ik(&nan), Err(KinematicsError::NonFinite { .. })));
    }

    #[test]
    fn ik_near_picks_the_configuration_closest_to_the_seed() {
        let psm = Psm::new();
        let q = [0.3, -0.2, 0.12, 0.5, -0.4, 0.7];
        let got = psm.ik_near(&fk(&q), &[0.0; 6]).unwrap();
        for (a, b) in got.iter().zip(q) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
