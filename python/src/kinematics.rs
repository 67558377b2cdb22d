//! `probesim.psm`: forward/inverse kinematics and Jacobians of the full dVRK PSM and of the
//! thesis's probe PSM, numpy in and out, all in the PSM base frame.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use psm::kinematics::{KinematicsError as RustKinematicsError, ProbePsm, Psm, full};
use pyo3::prelude::*;

use crate::errors::{KinematicsError, guard, invalid_argument};

/// A rotation block whose columns are off unit length or orthogonality by more than this is
/// not a rotation (1e-6 is far above the ~1e-15 round-off of any matrix built as a product of
/// rotations, and far below any real modelling error a user could make).
const ROTATION_TOL: f64 = 1e-6;

fn kin_error(e: RustKinematicsError) -> PyErr {
    KinematicsError::new_err(e.to_string())
}

fn joints<const N: usize>(py: Python<'_>, q: Vec<f64>, what: &str) -> PyResult<[f64; N]> {
    let arr: [f64; N] = q
        .clone()
        .try_into()
        .map_err(|_| invalid_argument(py, format!("{what} must have {N} joint values, got {}", q.len())))?;
    if !arr.iter().all(|x| x.is_finite()) {
        return Err(invalid_argument(py, format!("{what} must be finite, got {arr:?}")));
    }
    Ok(arr)
}

fn matrix_out<'py>(py: Python<'py>, rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| at(i, j)).into_pyarray(py)
}

fn isometry_out<'py>(py: Python<'py>, iso: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let m = iso.to_homogeneous();
    matrix_out(py, 4, 4, |i, j| m[(i, j)])
}

/// A 4x4 homogeneous transform with an orthonormal, right-handed rotation block.
fn isometry_in(py: Python<'_>, pose: PyReadonlyArray2<'_, f64>) -> PyResult<Isometry3<f64>> {
    let a = pose.as_array();
    if a.shape() != [4, 4] {
        return Err(invalid_argument(py, format!("pose must be a 4x4 matrix, got shape {:?}", a.shape())));
    }
    if !a.iter().all(|x| x.is_finite()) {
        return Err(invalid_argument(py, "pose must be finite".into()));
    }
    let r = Matrix3::from_fn(|i, j| a[[i, j]]);
    let off = (r.transpose() * r - Matrix3::identity()).abs().max();
    if off > ROTATION_TOL || r.determinant() < 0.0 {
        return Err(invalid_argument(py, "pose's upper-left 3x3 block is not a rotation matrix".into()));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(a[[0, 3]], a[[1, 3]], a[[2, 3]]), rotation))
}

/// Full PSM: pose (4x4) of the tool control point for joints q (6).
#[pyfunction]
pub fn psm_fk<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard("psm.fk", || {
        let q = joints::<6>(py, q, "q")?;
        Ok(isometry_out(py, &Psm::new().fk(&q)))
    })
}

/// Full PSM: joints (6) that reach `pose` (4x4) within the dVRK limits; the configuration
/// closest to `near` when given, else the dVRK's preferred one.
#[pyfunction]
#[pyo3(signature = (pose, near = None))]
pub fn psm_ik<'py>(
    py: Python<'py>,
    pose: PyReadonlyArray2<'py, f64>,
    near: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guard("psm.ik", || {
        let pose = isometry_in(py, pose)?;
        let arm = Psm::new();
        let q = match near {
            Some(seed) => arm.ik_near(&pose, &joints::<6>(py, seed, "near")?),
            None => arm.ik(&pose),
        }
        .map_err(kin_error)?;
        Ok(PyArray1::from_slice(py, &q))
    })
}

/// Full PSM: geometric Jacobian (6x6) of the control point: rows vx, vy, vz, wx, wy, wz;
/// column i is joint i (revolute: z_i × (p − o_i) over z_i; prismatic: z_i over 0).
#[pyfunction]
pub fn psm_jacobian<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard("psm.jacobian", || {
        let q = joints::<6>(py, q, "q")?;
        let frames = full::fk_frames(&q);
        let p = frames[7].translation.vector;
        let mut jac = [[0.0; 6]; 6];
        for (i, row) in psm::kinematics::PSM_DH.iter().take(6).enumerate() {
            // Modified DH: joint i moves about (or along) the z axis of the frame after row i.
            let frame = frames[i + 1];
            let z = frame.rotation * nalgebra::Vector3::z();
            let (linear, angular) = match row.kind {
                psm::kinematics::JointKind::Prismatic => (z, nalgebra::Vector3::zeros()),
                _ => (z.cross(&(p - frame.translation.vector)), z),
            };
            for k in 0..3 {
                jac[k][i] = linear[k];
                jac[k + 3][i] = angular[k];
            }
        }
        Ok(matrix_out(py, 6, 6, |i, j| jac[i][j]))
    })
}

/// Probe PSM: ball centre (3,) for joints q (3).
#[pyfunction]
pub fn probe_fk<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guard("psm.probe_fk", || {
        let q = joints::<3>(py, q, "q")?;
        let p = ProbePsm::new().fk(&q);
        Ok(PyArray1::from_slice(py, &[p.x, p.y, p.z]))
    })
}

/// Probe PSM: tip frame (4x4, z along the shaft, origin at the ball centre) for joints q (3).
#[pyfunction]
pub fn probe_fk_pose<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard("psm.probe_fk_pose", || {
        let q = joints::<3>(py, q, "q")?;
        Ok(isometry_out(py, &ProbePsm::new().fk_pose(&q)))
    })
}

/// Probe PSM: joints (3) that put the ball centre at `xyz` (thesis eqs. 4.5–4.10).
#[pyfunction]
pub fn probe_ik<'py>(py: Python<'py>, xyz: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    guard("psm.probe_ik", || {
        let t = joints::<3>(py, xyz, "xyz")?;
        let q = ProbePsm::new().ik(&Point3::new(t[0], t[1], t[2])).map_err(kin_error)?;
        Ok(PyArray1::from_slice(py, &q))
    })
}

/// Probe PSM: Jacobian (3x3) d(ball centre)/d(q1, q2, q3).
#[pyfunction]
pub fn probe_jacobian<'py>(py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard("psm.probe_jacobian", || {
        let q = joints::<3>(py, q, "q")?;
        let j = ProbePsm::new().jacobian(&q);
        Ok(matrix_out(py, 3, 3, |r, c| j[(r, c)]))
    })
}

/// Joint limits of the dVRK PSM: (names, min, max).
#[pyfunction]
pub fn psm_limits() -> (Vec<&'static str>, Vec<f64>, Vec<f64>) {
    let l = Psm::new().limits;
    (l.names.to_vec(), l.min.to_vec(), l.max.to_vec())
}

/// Registers the kinematics functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(psm_fk, m)?)?;
    m.add_function(wrap_pyfunction!(psm_ik, m)?)?;
    m.add_function(wrap_pyfunction!(psm_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(probe_fk, m)?)?;
    m.add_function(wrap_pyfunction!(probe_fk_pose, m)?)?;
    m.add_function(wrap_pyfunction!(probe_ik, m)?)?;
    m.add_function(wrap_pyfunction!(probe_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(psm_limits, m)?)?;
    Ok(())
}
