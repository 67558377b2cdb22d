//! The dVRK Patient Side Manipulator (PSM) and the thesis's probe PSM.

pub mod kinematics;
