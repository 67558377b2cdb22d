//! numpy conversions of the simulator's vectors, poses and node arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use sim_core::math::{Pose, Vector};

use crate::errors::invalid_argument;

/// A vector as a numpy array of shape (3,).
pub fn vec3<'py>(py: Python<'py>, v: Vector) -> Bound<'py, PyArray1<f64>> {
    v.to_array().to_vec().into_pyarray(py)
}

/// A pose as a 4x4 homogeneous transform (numpy, row-major).
pub fn pose4<'py>(py: Python<'py>, pose: &Pose) -> Bound<'py, PyArray2<f64>> {
    let r = numpy_rotation(pose);
    let t = pose.translation;
    let mut m = Array2::<f64>::eye(4);
    for i in 0..3 {
        for j in 0..3 {
            m[[i, j]] = r[i][j];
        }
    }
    m[[0, 3]] = t.x;
    m[[1, 3]] = t.y;
    m[[2, 3]] = t.z;
    m.into_pyarray(py)
}

/// AMBF's roll, pitch, yaw (rad) of a pose, R = Rz(yaw)·Ry(pitch)·Rx(roll), as a vector
/// (roll, pitch, yaw); pitch in [−π/2, π/2].
pub fn rpy(pose: &Pose) -> Vector {
    let r = numpy_rotation(pose);
    // R[2][0] = −sin(pitch); clamped because round-off can push it past ±1 at the poles.
    let pitch = (-r[2][0]).clamp(-1.0, 1.0).asin();
    let roll = r[2][1].atan2(r[2][2]);
    let yaw = r[1][0].atan2(r[0][0]);
    Vector::new(roll, pitch, yaw)
}

/// The rotation matrix of a pose, rows first.
fn numpy_rotation(pose: &Pose) -> [[f64; 3]; 3] {
    let q = pose.rotation;
    let cols = [q * Vector::X, q * Vector::Y, q * Vector::Z];
    let mut r = [[0.0; 3]; 3];
    for (j, c) in cols.iter().enumerate() {
        r[0][j] = c.x;
        r[1][j] = c.y;
        r[2][j] = c.z;
    }
    r
}

/// Points as a numpy (N, 3) array.
pub fn points<'py>(py: Python<'py>, pts: &[Vector]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| p.to_array()).collect();
    match Array2::from_shape_vec((pts.len(), 3), flat) {
        Ok(a) => a.into_pyarray(py),
        // Unreachable: the vector holds exactly 3 values per point.
        Err(_) => Array2::<f64>::zeros((0, 3)).into_pyarray(py),
    }
}

/// A finite 3-vector from any sequence of three numbers; `what` names the argument.
pub fn finite3(py: Python<'_>, v: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector> {
    let xs: Vec<f64> = v
        .extract()
        .map_err(|_| invalid_argument(py, format!("{what} must be a sequence of 3 numbers")))?;
    if xs.len() != 3 {
        return Err(invalid_argument(py, format!("{what} must have 3 elements, got {}", xs.len())));
    }
    if !xs.iter().all(|x| x.is_finite()) {
        return Err(invalid_argument(py, format!("{what} must be finite, got {xs:?}")));
    }
    Ok(Vector::new(xs[0], xs[1], xs[2]))
}

/// A finite number; `what` names the argument.
pub fn finite(py: Python<'_>, x: f64, what: &str) -> PyResult<f64> {
    if x.is_finite() { Ok(x) } else { Err(invalid_argument(py, format!("{what} must be finite, got {x}"))) }
}
