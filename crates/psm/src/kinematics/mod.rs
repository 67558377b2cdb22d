//! Pure kinematics of the dVRK PSM and of the probe PSM (f64, no simulator).
//!
//! Frames. Every pose and point here is in the **PSM base frame** unless a name says otherwise:
//! the modified-DH frame 0 of the dVRK user guide (thesis Appendix B, Table B.2), whose origin is
//! the remote centre of motion (RCM). At zero outer yaw and pitch the instrument shaft points
//! along −z0; positive outer yaw moves the tip towards +x0 and positive outer pitch towards −y0
//! (thesis eqs. 4.2–4.4). [`PsmBase`] places that frame in the world.
//!
//! * [`dh`]: the modified (Craig) Denavit–Hartenberg rows of the PSM.
//! * [`full`]: the full 6-joint PSM, [`Psm`]: forward kinematics of the tool control point and its
//!   closed-form inverse.
//! * [`probe`]: the thesis's probe PSM, [`ProbePsm`]: the instrument replaced by a ball tip
//!   (eqs. 4.2–4.10) and its 3×3 Jacobian.
//! * [`rcm`]: shaft direction ↔ outer yaw/pitch about the RCM.
//! * [`limits`]: joint limits, [`JointLimits`].
//! * [`base`]: the base ↔ world transform, [`PsmBase`].
//! * [`error`]: why a query fails, [`KinematicsError`].

pub mod base;
pub mod dh;
pub mod error;
pub mod full;
pub mod limits;
pub mod probe;
pub mod rcm;

pub use base::PsmBase;
pub use dh::{DhRow, JointKind, PSM_DH};
pub use error::KinematicsError;
pub use full::Psm;
pub use limits::{JointLimits, ProbeLimits, PsmLimits};
pub use probe::ProbePsm;

/// The nalgebra types of this API, so that users need not depend on nalgebra themselves.
pub use nalgebra::{Isometry3, Matrix3, Matrix4, Point3, Translation3, UnitQuaternion, Vector3};

/// Distance from the RCM to the instrument-holder origin along the insertion axis at zero
/// insertion, l_RCC (m, dVRK user guide, thesis Table B.2).
pub const L_RCC: f64 = 0.4318;
/// Length of the instrument shaft from the holder to the wrist-pitch axis, l_tool (m).
pub const L_TOOL: f64 = 0.4162;
/// Offset between the wrist-pitch and wrist-yaw axes, l_Pitch2Yaw (m).
pub const L_PITCH_TO_YAW: f64 = 0.0091;
/// Offset from the wrist-yaw axis to the tool control point, l_Yaw2CtrlPnt (m).
pub const L_YAW_TO_CONTROL_POINT: f64 = 0.0102;
/// Extra length δl of the probe: its ball centre lies this far beyond the end of the original
/// tool shaft along the tool axis (m, thesis §4.1.1, "4 cm").
pub const PROBE_TIP_OFFSET: f64 = 0.04;
/// The probe's l_TOOLnew = l_tool + δl (m, thesis §4.1.1).
pub const L_TOOL_PROBE: f64 = L_TOOL + PROBE_TIP_OFFSET;

/// Joint values that are outside a limit by at most this much (rad or m) are accepted by the
/// inverse kinematics and clamped onto the limit: they are round-off of a solution lying on the
/// limit (the IK's own error is ~1e-13, see the property tests), and 1e-9 is four orders of
/// magnitude below the dVRK's encoder resolution, so clamping never moves the arm measurably.
pub const LIMIT_SLACK: f64 = 1e-9;
