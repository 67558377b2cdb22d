//! The dVRK Patient Side Manipulator (PSM) and the thesis's probe PSM.

pub mod arm;
pub mod kinematics;
pub mod sensor;
pub mod sensor_model;
