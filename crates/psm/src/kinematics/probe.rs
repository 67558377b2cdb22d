//! The thesis's probe PSM (§4.1.1): the instrument replaced by a rigid tip on the insertion
//! link, so only outer yaw q1, outer pitch q2 and insertion q3 remain. The tip point is the
//! centre of its ball, `l_TOOLnew = l_tool + δl` from the instrument holder (Table 4.2).

use super::dh::{DhRow, JointKind, PSM_DH};
use super::rcm::{outer_angles, shaft_direction};
use super::{KinematicsError, L_RCC, L_TOOL_PROBE, LIMIT_SLACK, ProbeLimits};
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use std::f64::consts::FRAC_PI_2;

/// Closer than this (m) to the RCM the shaft direction of a target is undefined. It only
/// matters when custom limits let the ball reach the RCM; 1e-12 m is ~1e4 ulps of the arm's
/// 0.3 m scale, so a direction computed from a target farther away keeps ~4 digits at worst.
const MIN_DIRECTION_RADIUS: f64 = 1e-12;

/// The probe PSM: constants, limits, forward and inverse kinematics, Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbePsm {
    /// Joint limits used by [`Self::ik`].
    pub limits: ProbeLimits,
}

impl Default for ProbePsm {
    fn default() -> Self {
        Self { limits: ProbeLimits::probe_psm() }
    }
}

impl ProbePsm {
    /// l_RCC (m).
    pub const L_RCC: f64 = L_RCC;
    /// l_TOOLnew = l_tool + δl (m).
    pub const L_TOOL_NEW: f64 = L_TOOL_PROBE;

    /// The dVRK probe PSM with the dVRK's limits on its three joints.
    pub fn new() -> Self {
        Self::default()
    }

    /// The thesis's Table 4.2: the first two rows of Table B.2 and an insertion row whose offset
    /// is `−l_RCC + l_TOOLnew`.
    pub fn dh_table() -> [DhRow; 3] {
        [
            PSM_DH[0],
            PSM_DH[1],
            DhRow { alpha: FRAC_PI_2, a: 0.0, theta: 0.0, d: -L_RCC + L_TOOL_PROBE, kind: JointKind::Prismatic },
        ]
    }

    /// Ball centre in the PSM base frame, thesis eqs. 4.2–4.4.
    pub fn fk(&self, q: &[f64; 3]) -> Point3<f64> {
        fk(q)
    }

    /// The tip frame (Table 4.2's frame 3: z along the shaft, origin at the ball centre) in the
    /// PSM base frame.
    pub fn fk_pose(&self, q: &[f64; 3]) -> Isometry3<f64> {
        Self::dh_table().iter().zip(q).fold(Isometry3::identity(), |t, (row, &qi)| t * row.transform(qi))
    }

    /// Joints that put the ball centre at `target` (PSM base frame), thesis eqs. 4.5–4.10.
    ///
    /// The solution is unique: the limits keep q2 inside (−π/2, π/2) and the ball beyond the
    /// RCM (`l_TOOLnew − l_RCC + q3 ≥ 0.0244 m`), so the mirrored configuration through the RCM
    /// never applies. Errors: a non-finite target, a target at the RCM, or a solution outside
    /// [`Self::limits`]; a target outside the spherical shell of [`Self::reach`] (for the dVRK
    /// closer than 0.0244 m to the RCM or farther than 0.2644 m) is reported as unreachable.
    pub fn ik(&self, target: &Point3<f64>) -> Result<[f64; 3], KinematicsError> {
        if !target.coords.iter().all(|c| c.is_finite()) {
            return Err(KinematicsError::NonFinite { what: "probe target position" });
        }
        let r = target.coords.norm();
        let (near, far) = self.reach();
        if r < near - LIMIT_SLACK || r > far + LIMIT_SLACK || r < MIN_DIRECTION_RADIUS {
            return Err(KinematicsError::Unreachable {
                target: [target.x, target.y, target.z],
                reason: format!(
                    "it is {r:.6} m from the remote centre of motion; the ball centre reaches {near:.6} to {far:.6} m"
                ),
            });
        }
        let (q1, q2) = outer_angles(&target.coords);
        let q3 = L_RCC - L_TOOL_PROBE + r;
        self.limits.clamp_round_off(&[q1, q2, q3])
    }

    /// The closest and farthest distances (m) of the ball centre from the RCM that the
    /// insertion limits allow (0.0244 and 0.2644 m for the dVRK).
    pub fn reach(&self) -> (f64, f64) {
        let (a, b) = (ball_distance(self.limits.min[2]), ball_distance(self.limits.max[2]));
        if a.signum() != b.signum() {
            (0.0, a.abs().max(b.abs()))
        } else {
            (a.abs().min(b.abs()), a.abs().max(b.abs()))
        }
    }

    /// d(ball centre)/d(q1, q2, q3) in the PSM base frame: columns are the derivatives of
    /// eqs. 4.2–4.4 with respect to each joint (m/rad, m/rad, m/m).
    pub fn jacobian(&self, q: &[f64; 3]) -> Matrix3<f64> {
        jacobian(q)
    }
}

/// Distance from the RCM to the ball centre along the shaft, `l_TOOLnew − l_RCC + q3` (m).
pub fn ball_distance(q3: f64) -> f64 {
    L_TOOL_PROBE - L_RCC + q3
}

/// Ball centre in the PSM base frame, thesis eqs. 4.2–4.4.
pub fn fk(q: &[f64; 3]) -> Point3<f64> {
    Point3::from(shaft_direction(q[0], q[1]) * ball_distance(q[2]))
}

/// The 3×3 Jacobian of [`fk`] (see [`ProbePsm::jacobian`]).
pub fn jacobian(q: &[f64; 3]) -> Matrix3<f64> {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let l = ball_distance(q[2]);
    let d_dq1 = Vector3::new(c1 * c2 * l, 0.0, s1 * c2 * l);
    let d_dq2 = Vector3::new(-s1 * s2 * l, -c2 * l, c1 * s2 * l);
    let d_dq3 = shaft_direction(q[0], q[1]);
    Matrix3::from_columns(&[d_dq1, d_dq2, d_dq3])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each side is a few products of exactly rounded sines/cosines with ~0.3 m lengths: the
    /// round-off is a few ulps of 0.3 m, ~1e-16 m. 1e-14 m bounds it.
    const POSITION_TOL: f64 = 1e-14;

    const SAMPLES: [[f64; 3]; 5] =
        [[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [-1.5, 0.9, 0.24], [1.58, -0.92, 0.05], [0.7, 0.4, 0.17]];

    #[test]
    fn ball_distance_is_l_tool_new_minus_l_rcc_plus_q3() {
        // l_TOOLnew − l_RCC = 0.4162 + 0.04 − 0.4318 = 0.0244 m.
        assert!((ball_distance(0.0) - 0.0244).abs() < POSITION_TOL);
        assert!((ball_distance(0.1) - 0.1244).abs() < POSITION_TOL);
    }

    #[test]
    fn fk_matches_equations_4_2_to_4_4() {
        for q in SAMPLES {
            let l = ProbePsm::L_TOOL_NEW - ProbePsm::L_RCC + q[2];
            let x = q[0].sin() * q[1].cos() * l;
            let y = -q[1].sin() * l;
            let z = -q[0].cos() * q[1].cos() * l;
            let p = fk(&q);
            assert!((p - Point3::new(x, y, z)).norm() < POSITION_TOL, "{q:?}: {p}");
        }
    }

    #[test]
    fn table_4_2_chain_equals_equations_4_2_to_4_4() {
        // Eq. 4.1: P0 = T30 · P3 with P3 = 0.
        let probe = ProbePsm::new();
        for q in SAMPLES {
            let chain = probe.fk_pose(&q) * Point3::origin();
            assert!((chain - fk(&q)).norm() < POSITION_TOL, "{q:?}: {chain} vs {}", fk(&q));
        }
    }

    #[test]
    fn ik_matches_equations_4_5_to_4_10_below_the_rcm() {
        // Eq. 4.8 holds as written only where Z < 0; every target here is below the RCM.
        let probe = ProbePsm::new();
        for p in [Point3::new(0.01, 0.02, -0.1), Point3::new(-0.05, -0.03, -0.2), Point3::<f64>::new(0.0, 0.0, -0.05)] {
            let r = (p.x * p.x + p.y * p.y + p.z * p.z).sqrt(); // eq. 4.5
            let q1 = (p.x / (p.x * p.x + p.z * p.z).sqrt()).asin(); // eq. 4.8
            let q2 = -(p.y / r).asin(); // eq. 4.9
            let q3 = ProbePsm::L_RCC - ProbePsm::L_TOOL_NEW + r; // eq. 4.10
            let q = probe.ik(&p).unwrap();
            // asin and atan2 of the same ratios agree to a few ulps of 1 rad; q3 is one sum.
            for (got, want) in q.iter().zip([q1, q2, q3]) {
                assert!((got - want).abs() < 1e-14, "{p}: {q:?} vs {:?}", [q1, q2, q3]);
            }
        }
    }

    #[test]
    fn home_ball_is_on_the_axis_below_the_rcm() {
        let p = fk(&[0.0, 0.0, 0.1]);
        assert!((p - Point3::new(0.0, 0.0, -0.1244)).norm() < POSITION_TOL);
    }

    #[test]
    fn ik_rejects_targets_it_cannot_reach() {
        let probe = ProbePsm::new();
        // Inside the 0.0244 m sphere around the RCM (insertion would be negative) and beyond
        // full insertion, 0.2644 m.
        for p in [Point3::new(0.0, 0.0, -0.01), Point3::new(0.0, 0.0, -0.3), Point3::new(1e300, 1e300, 0.0)] {
            let err = probe.ik(&p).unwrap_err();
            assert!(matches!(err, KinematicsError::Unreachable { .. }), "{err}");
        }
        // Straight sideways needs |q2| = π/2 > 0.925.
        let err = probe.ik(&Point3::new(0.0, 0.1, 0.0)).unwrap_err();
        assert!(matches!(err, KinematicsError::OutOfLimits { joint: "outer pitch", .. }), "{err}");
        assert!(matches!(probe.ik(&Point3::origin()), Err(KinematicsError::Unreachable { .. })));
        let err = probe.ik(&Point3::new(f64::NAN, 0.0, -0.1)).unwrap_err();
        assert!(matches!(err, KinematicsError::NonFinite { .. }));
    }

    #[test]
    fn jacobian_columns_match_hand_derivatives_at_home() {
        // At q1 = q2 = 0 the yaw moves the ball along +x, the pitch along −y, the insertion along −z,
        // each yaw/pitch column scaled by the ball distance.
        let l = ball_distance(0.1);
        let j = jacobian(&[0.0, 0.0, 0.1]);
        let expected = Matrix3::new(l, 0.0, 0.0, 0.0, -l, 0.0, 0.0, 0.0, -1.0);
        assert!((j - expected).abs().max() < POSITION_TOL, "{j}");
    }
}
