//! Property tests of the PSM and probe-PSM kinematics over their joint limits.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use psm::kinematics::full::{WRIST_OFFSET_AT_ZERO_INSERTION, fk, fk_frames};
use psm::kinematics::{L_PITCH_TO_YAW, L_TOOL, PROBE_TIP_OFFSET, ProbePsm, Psm, PsmLimits, probe};

/// Each property runs this many random cases (all are microseconds each).
const CASES: u32 = 2000;

fn config() -> ProptestConfig {
    ProptestConfig { cases: CASES, ..ProptestConfig::default() }
}

/// Joint values uniform over the dVRK limits, with the insertion drawn from `insertion`.
fn joints(insertion: std::ops::RangeInclusive<f64>) -> impl Strategy<Value = [f64; 6]> {
    let l = PsmLimits::dvrk_psm();
    (l.min[0]..=l.max[0], l.min[1]..=l.max[1], insertion, l.min[3]..=l.max[3], l.min[4]..=l.max[4], l.min[5]..=l.max[5])
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

fn probe_joints() -> impl Strategy<Value = [f64; 3]> {
    joints(0.0..=0.24).prop_map(|q| [q[0], q[1], q[2]])
}

fn rotation() -> impl Strategy<Value = UnitQuaternion<f64>> {
    let pi = std::f64::consts::PI;
    (-pi..pi, -pi..pi, -pi..pi).prop_map(|(r, p, y)| UnitQuaternion::from_euler_angles(r, p, y))
}

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let position = (a.translation.vector - b.translation.vector).norm();
    (position, a.rotation.angle_to(&b.rotation))
}

/// IK(FK(q)) recovers q to this (rad or m). The IK divides by the distance of the wrist-pitch
/// centre from the RCM (≥ 0.0194 m below) and by |z6 × p6| ≥ l_Pitch2Yaw = 0.0091 m; with
/// ~0.27 m coordinates each step amplifies round-off by ≤ 0.27/0.0091 ≈ 30, so a few steps of
/// ~1e-16 m errors stay ≲ 1e-13. 1e-10 leaves three orders of magnitude of headroom.
const JOINT_TOL: f64 = 1e-10;

/// Insertion above which the full-PSM IK has exactly one solution within the limits.
///
/// Not unique below: with q3 < l_RCC − l_tool = 0.0156 m the wrist-pitch centre sits above the
/// RCM (the shaft is mirrored through it) and the same pose is also reached with q3' > 0.0156;
/// around q3 = 0.0156 the wrist centre is at the RCM, where yaw and pitch are undefined. The IK
/// proves unique once the wrist centre is farther than 0.0156 m from the RCM, i.e.
/// q3 > 2(l_RCC − l_tool) = 0.0312 m (a mirrored candidate would need q3 = 0.0156 − r' < 0
/// with r' > r). 0.035 keeps the competing candidate ≥ 3.8 mm outside the insertion limit,
/// far beyond the 1e-9 round-off slack of the limit check. Outer yaw at ±1.588 rad beyond
/// ±π/2 is no ambiguity: atan2 keeps q1 unique in (−π, π]. The wrist has no singularity here:
/// the pitch-to-yaw offset keeps |z6 × p6| ≥ l_Pitch2Yaw.
const UNIQUE_INSERTION_MIN: f64 = 0.035;

proptest! {
    #![proptest_config(config())]

    #[test]
    fn full_ik_inverts_fk_where_the_solution_is_unique(q in joints(UNIQUE_INSERTION_MIN..=0.24)) {
        let got = Psm::new().ik(&fk(&q)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for i in 0..6 {
            prop_assert!((got[i] - q[i]).abs() < JOINT_TOL, "joint {i}: {got:?} vs {q:?}");
        }
    }

    /// Over the whole insertion range, where several configurations may share a pose, IK still
    /// returns one within the limits that reaches the pose. Excluded: within 1 mm of the two
    /// singular sets, the wrist centre at the RCM (|q3 − 0.0156| < 1 mm) and the wrist-yaw axis
    /// through the RCM (|d4 cos q5 + l_Pitch2Yaw| < 1 mm, possible only with q3 < 0.0156); there
    /// the construction loses digits in proportion to 1/distance. At ≥ 1 mm the amplification
    /// is ≤ 0.27/0.001 = 270 per step, so errors stay ≲ 1e-11, below the IK's own 1e-9 pose
    /// check that this property uses as its tolerance.
    #[test]
    fn full_ik_reaches_every_pose_of_the_workspace(q in joints(0.0..=0.24)) {
        let d4 = q[2] + WRIST_OFFSET_AT_ZERO_INSERTION;
        prop_assume!(d4.abs() >= 1e-3);
        prop_assume!((d4 * q[4].cos() + L_PITCH_TO_YAW).abs() >= 1e-3);
        let pose = fk(&q);
        let got = Psm::new().ik(&pose).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(PsmLimits::dvrk_psm().check(&got).is_ok());
        let (dp, dr) = pose_error(&fk(&got), &pose);
        prop_assert!(dp < 1e-9 && dr < 1e-9, "{got:?} from {q:?}: {dp:e} m, {dr:e} rad");
    }

    /// Arbitrary poses, most unreachable: IK either fails with an error or returns finite
    /// joints within the limits that reach the pose (1e-9, the IK's own check), never NaN.
    #[test]
    fn full_ik_of_any_pose_is_a_solution_or_an_error(
        x in -0.4f64..0.4, y in -0.4f64..0.4, z in -0.4f64..0.4, rot in rotation(),
    ) {
        let pose = Isometry3::from_parts(Vector3::new(x, y, z).into(), rot);
        if let Ok(q) = Psm::new().ik(&pose) {
            prop_assert!(q.iter().all(|v| v.is_finite()));
            prop_assert!(PsmLimits::dvrk_psm().check(&q).is_ok());
            let (dp, dr) = pose_error(&fk(&q), &pose);
            prop_assert!(dp < 1e-9 && dr < 1e-9);
        }
    }

    /// Farther than the arm's reach (0.2244 m of shaft + 0.0193 m of wrist = 0.2437 m).
    #[test]
    fn full_ik_of_a_target_beyond_reach_is_an_error(
        r in 0.2438f64..10.0, q1 in -3.1f64..3.1, q2 in -1.5f64..1.5, rot in rotation(),
    ) {
        let p = probe::fk(&[q1, q2, 0.0]).coords.normalize() * r;
        let pose = Isometry3::from_parts(p.into(), rot);
        prop_assert!(Psm::new().ik(&pose).is_err());
    }

    /// Probe IK is unique over the whole range (the ball is always ≥ 0.0244 m beyond the RCM).
    /// It divides by the ball's distance from the shaft-yaw axis, r cos q2 ≥ 0.0244·cos 0.925 =
    /// 0.0146 m: round-off ≲ 0.27/0.0146 · 1e-16 ≈ 2e-15; 1e-12 bounds it with margin.
    #[test]
    fn probe_ik_inverts_fk(q in probe_joints()) {
        let got = ProbePsm::new().ik(&probe::fk(&q)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for i in 0..3 {
            prop_assert!((got[i] - q[i]).abs() < 1e-12, "joint {i}: {got:?} vs {q:?}");
        }
    }

    /// The probe is the full PSM with the instrument replaced: its ball centre is the full
    /// chain's frame 4 (end of the shaft, on the wrist-pitch axis) moved δl = 0.04 m along the
    /// tool axis z4, for any roll and wrist angles, equivalently frame 3 moved l_tool + δl
    /// along z3; its tip frame has the shaft frame's axes. Both sides are ≤ 5 rigid transforms
    /// of ≤ 0.5 m: round-off ~1e-16 m; 1e-14 bounds it.
    #[test]
    fn probe_fk_is_the_full_chain_with_the_tool_changed(q in joints(0.0..=0.24)) {
        let frames = fk_frames(&q);
        let ball = probe::fk(&[q[0], q[1], q[2]]);
        let from_wrist = frames[4] * Point3::new(0.0, 0.0, PROBE_TIP_OFFSET);
        let from_holder = frames[3] * Point3::new(0.0, 0.0, L_TOOL + PROBE_TIP_OFFSET);
        prop_assert!((ball - from_wrist).norm() < 1e-14, "{ball} vs {from_wrist}");
        prop_assert!((ball - from_holder).norm() < 1e-14, "{ball} vs {from_holder}");
        let tip = ProbePsm::new().fk_pose(&[q[0], q[1], q[2]]);
        prop_assert!(tip.rotation.angle_to(&frames[3].rotation) < 1e-14);
    }

    /// Central differences with step h have truncation error ≤ h²/6 · max|f'''| and round-off
    /// ≤ k·ε·max|f| / h. Here |f| and |f'''| are bounded by the ball distance L ≤ 0.2644 m
    /// (sines and cosines times L; linear in q3, so no truncation there), ε = 2.2e-16, and one
    /// coordinate of fk is ≤ 4 rounded operations (k = 8 for the two evaluations). With
    /// h = 1e-5 (near the optimum (3ε)^(1/3)) the bound is ≈ 4.4e-12 + 4.7e-11 per entry.
    #[test]
    fn probe_jacobian_equals_central_differences(q in probe_joints()) {
        const H: f64 = 1e-5;
        let l_max = 0.2644;
        let tol = H * H / 6.0 * l_max + 8.0 * f64::EPSILON * l_max / H;
        let j = probe::jacobian(&q);
        for k in 0..3 {
            let (mut plus, mut minus) = (q, q);
            plus[k] += H;
            minus[k] -= H;
            let fd = (probe::fk(&plus) - probe::fk(&minus)) / (2.0 * H);
            for row in 0..3 {
                prop_assert!((j[(row, k)] - fd[row]).abs() < tol, "d/dq{}: {} vs {fd}", k + 1, j.column(k));
            }
        }
    }

    /// Any target: the probe IK returns joints within the limits that put the ball there
    /// (1e-12 m, see `probe_ik_inverts_fk`), or an error; never NaN.
    #[test]
    fn probe_ik_of_any_target_is_a_solution_or_an_error(
        x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0,
    ) {
        let target = Point3::new(x, y, z);
        if let Ok(q) = ProbePsm::new().ik(&target) {
            prop_assert!(q.iter().all(|v| v.is_finite()));
            prop_assert!(ProbePsm::new().limits.check(&q).is_ok());
            prop_assert!((probe::fk(&q) - target).norm() < 1e-12);
        }
    }

    /// Inside the 0.0244 m sphere around the RCM or beyond 0.2644 m, the ball cannot be placed.
    #[test]
    fn probe_ik_of_a_target_outside_the_shell_is_an_error(
        r in prop_oneof![0.0f64..0.0243, 0.2645f64..1e6], q1 in -3.1f64..3.1, q2 in -1.5f64..1.5,
    ) {
        let direction = probe::fk(&[q1, q2, 0.0]).coords.normalize();
        prop_assert!(ProbePsm::new().ik(&Point3::from(direction * r)).is_err());
    }
}
