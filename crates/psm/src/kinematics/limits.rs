//! Joint limits of the dVRK PSM and of the probe PSM.

use super::{KinematicsError, LIMIT_SLACK};

/// Closed ranges `[min, max]` for N joints (rad for revolute joints, m for the insertion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits<const N: usize> {
    /// Joint names, used in error messages.
    pub names: [&'static str; N],
    /// Lower limits.
    pub min: [f64; N],
    /// Upper limits.
    pub max: [f64; N],
}

/// Limits of the six joints of the full PSM.
pub type PsmLimits = JointLimits<6>;
/// Limits of the three joints of the probe PSM.
pub type ProbeLimits = JointLimits<3>;

/// The names of the six PSM joints, thesis Table 4.1.
pub const PSM_JOINT_NAMES: [&str; 6] =
    ["outer yaw", "outer pitch", "insertion", "outer roll", "wrist pitch", "wrist yaw"];

impl JointLimits<6> {
    /// The dVRK PSM's limits: yaw ±1.588, pitch ±0.925, insertion [0, 0.24] m, roll ±3.054,
    /// wrist pitch ±1.396, wrist yaw ±1.396 rad.
    pub fn dvrk_psm() -> Self {
        Self {
            names: PSM_JOINT_NAMES,
            min: [-1.588, -0.925, 0.0, -3.054, -1.396, -1.396],
            max: [1.588, 0.925, 0.24, 3.054, 1.396, 1.396],
        }
    }
}

impl JointLimits<3> {
    /// The probe PSM keeps the first three joints of the dVRK PSM and their limits.
    pub fn probe_psm() -> Self {
        let full = JointLimits::<6>::dvrk_psm();
        Self {
            names: [full.names[0], full.names[1], full.names[2]],
            min: [full.min[0], full.min[1], full.min[2]],
            max: [full.max[0], full.max[1], full.max[2]],
        }
    }
}

impl<const N: usize> JointLimits<N> {
    /// `Ok` when every joint value is finite and inside its closed range; otherwise the first
    /// offending joint.
    pub fn check(&self, q: &[f64; N]) -> Result<(), KinematicsError> {
        for (i, &value) in q.iter().enumerate() {
            if !value.is_finite() {
                return Err(KinematicsError::NonFinite { what: self.names[i] });
            }
            if value < self.min[i] || value > self.max[i] {
                return Err(self.out_of_limits(i, value));
            }
        }
        Ok(())
    }

    /// Like [`Self::check`], but values at most [`LIMIT_SLACK`] outside a limit are moved onto
    /// it: the inverse kinematics uses this so that a pose computed from a joint at its limit
    /// maps back to that joint instead of failing on round-off.
    pub fn clamp_round_off(&self, q: &[f64; N]) -> Result<[f64; N], KinematicsError> {
        let mut clamped = *q;
        for i in 0..N {
            if !q[i].is_finite() {
                return Err(KinematicsError::NonFinite { what: self.names[i] });
            }
            if q[i] < self.min[i] - LIMIT_SLACK || q[i] > self.max[i] + LIMIT_SLACK {
                return Err(self.out_of_limits(i, q[i]));
            }
            clamped[i] = q[i].clamp(self.min[i], self.max[i]);
        }
        Ok(clamped)
    }

    fn out_of_limits(&self, i: usize, value: f64) -> KinematicsError {
        KinematicsError::OutOfLimits { joint: self.names[i], value, min: self.min[i], max: self.max[i] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_accept_inside_and_boundaries() {
        let limits = PsmLimits::dvrk_psm();
        assert!(limits.check(&[0.0, 0.0, 0.1, 0.0, 0.0, 0.0]).is_ok());
        assert!(limits.check(&limits.min).is_ok());
        assert!(limits.check(&limits.max).is_ok());
    }

    #[test]
    fn limits_name_the_first_offending_joint() {
        let limits = PsmLimits::dvrk_psm();
        let err = limits.check(&[0.0, 0.0, 0.25, 0.0, 2.0, 0.0]).unwrap_err();
        assert_eq!(err, KinematicsError::OutOfLimits { joint: "insertion", value: 0.25, min: 0.0, max: 0.24 });
        let err = limits.check(&[0.0, f64::NAN, 0.1, 0.0, 0.0, 0.0]).unwrap_err();
        assert_eq!(err, KinematicsError::NonFinite { what: "outer pitch" });
    }

    #[test]
    fn round_off_is_clamped_but_real_violations_are_not() {
        let limits = ProbeLimits::probe_psm();
        let q = limits.clamp_round_off(&[0.0, 0.0, -0.5 * LIMIT_SLACK]).unwrap();
        assert_eq!(q, [0.0, 0.0, 0.0]);
        assert!(limits.clamp_round_off(&[0.0, 0.0, -2.0 * LIMIT_SLACK]).is_err());
        assert!(limits.clamp_round_off(&[1.6, 0.0, 0.1]).is_err());
    }
}
