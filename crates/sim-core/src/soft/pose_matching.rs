//! Bullet's pose matching (kMT): nodes are pulled towards the rest shape rigidly moved to the
//! body's current best-fit frame (centre of mass + rotation).

use super::SoftState;
use super::contact::NodeBounds;
use crate::math::{Matrix, Rotation, Vector};
use crate::model::SoftBodyModel;

/// The sums the best-fit frame comes from: Σ m x and the columns of Σ m x rᵀ.
///
/// A = Σ m (x − c) rᵀ = Σ m x rᵀ − c (Σ m r)ᵀ, and Σ m r = 0 about the rest centre of mass, so
/// the centre drops out of the accumulation and the centre of mass (Σ m x / M, summed in the
/// same order as `SoftState::center_of_mass`) comes out of the same pass: one pass over the
/// nodes, which [`solver::predict`](super::solver::predict) can share.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Moments {
    moment: Vector,
    columns: [Vector; 3],
}

impl Moments {
    /// Adds one node at `x` with rest offset `r` and mass `m`.
    #[inline(always)]
    pub(crate) fn add(&mut self, x: Vector, r: Vector, m: f64) {
        let d = x * m;
        self.moment += d;
        self.columns[0] += d * r.x;
        self.columns[1] += d * r.y;
        self.columns[2] += d * r.z;
    }

    /// The sums over the current positions.
    pub(crate) fn of(model: &SoftBodyModel, positions: &[Vector]) -> Self {
        let mut sums = Self::default();
        for ((x, r), m) in positions.iter().zip(&model.rest_relative).zip(&model.desc.masses) {
            sums.add(*x, *r, *m);
        }
        sums
    }
}

/// Updates the best-fit frame from the current positions (Bullet's `updatePose`).
///
/// The rotation is the rotational part of A = Σ mᵢ (xᵢ − c)(rᵢ)ᵀ, found by Müller et al.'s
/// iterative extraction ("A robust method to extract the rotational part of deformations",
/// 2016), warm-started from the previous frame so a few iterations suffice. `sums` are the
/// [`Moments`] of the current positions.
pub(crate) fn update_frame(model: &SoftBodyModel, state: &mut SoftState, sums: &Moments) {
    let Moments { moment, columns: [c0, c1, c2] } = *sums;
    let com = moment / model.total_mass;
    let a = Matrix::from_cols(c0, c1, c2);
    let mut q = state.frame_rotation;
    for _ in 0..8 {
        let r = Matrix::from_quat(q);
        let num = r.x_axis.cross(a.x_axis) + r.y_axis.cross(a.y_axis) + r.z_axis.cross(a.z_axis);
        let den = (r.x_axis.dot(a.x_axis) + r.y_axis.dot(a.y_axis) + r.z_axis.dot(a.z_axis)).abs() + 1e-12;
        let omega = num / den;
        let angle = omega.length();
        if angle < 1e-12 {
            break;
        }
        q = (Rotation::from_axis_angle(omega / angle, angle) * q).normalize();
    }
    state.frame_rotation = q;
    state.frame_com = com;
}

/// Moves each free node a fraction kMT towards its goal position (Bullet's predictMotion).
///
/// Returns the [`NodeBounds`] of the matched positions, gathered in the same pass, or `None`
/// (positions untouched) when the body has no pose matching.
pub(crate) fn apply(model: &SoftBodyModel, state: &mut SoftState) -> Option<NodeBounds> {
    let k = model.desc.material.k_mt;
    if k <= 0.0 {
        return None;
    }
    let (rot, com) = (Matrix::from_quat(state.frame_rotation), state.frame_com);
    let mut bounds = NodeBounds::EMPTY;
    let nodes = state.positions.iter_mut().zip(&state.previous);
    for ((x, q), (r, w)) in nodes.zip(model.rest_relative.iter().zip(&model.inv_mass)) {
        if *w > 0.0 {
            let goal: Vector = rot * *r + com;
            *x += (goal - *x) * k;
        }
        bounds.add(*x, *q);
    }
    Some(bounds)
}
