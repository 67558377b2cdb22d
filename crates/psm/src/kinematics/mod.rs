//! Pure kinematics of the dVRK PSM and of the probe PSM (f64, no simulator).
