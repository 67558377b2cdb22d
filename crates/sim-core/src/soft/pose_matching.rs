//! Bullet's pose matching (kMT): nodes are pulled towards the rest shape rigidly moved to the
//! body's current best-fit frame (centre of mass + rotation).

use super::SoftState;
use super::contact::NodeBounds;
use crate::math::{Matrix, Rotation, Vector};
use crate::model::SoftBodyModel;
use multiversion::multiversion;
use multiversion::target::match_target;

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
    let frame = (Matrix::from_quat(state.frame_rotation), state.frame_com);
    let nodes = (&model.rest_relative[..], &model.inv_mass[..]);
    Some(match_nodes(&mut state.positions, &state.previous, nodes, frame, k))
}

/// The matching pass over `x` (start-of-step positions `q`; rest offsets and inverse masses in
/// `nodes`) towards `frame` = (rotation, centre).
#[multiversion(targets("x86_64+avx2+avx"))]
fn match_nodes(
    x: &mut [Vector],
    q: &[Vector],
    nodes: (&[Vector], &[f64]),
    frame: (Matrix, Vector),
    k: f64,
) -> NodeBounds {
    match_target! {
        "x86_64+avx2+avx" => avx2::match_nodes(x, q, nodes, frame, k),
        _ => match_nodes_generic(x, q, nodes, frame, k),
    }
}

/// The baseline-target matching pass, the operations the AVX2 one performs per lane.
fn match_nodes_generic(
    x: &mut [Vector],
    q: &[Vector],
    (rest, inv_mass): (&[Vector], &[f64]),
    (rot, com): (Matrix, Vector),
    k: f64,
) -> NodeBounds {
    let mut bounds = NodeBounds::EMPTY;
    for ((x, q), (r, w)) in x.iter_mut().zip(q).zip(rest.iter().zip(inv_mass)) {
        if *w > 0.0 {
            let goal: Vector = rot * *r + com;
            *x += (goal - *x) * k;
        }
        bounds.add(*x, *q);
    }
    bounds
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::NodeBounds;
    use crate::math::{Matrix, Vector};
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_max_pd, _mm256_min_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_setr_pd,
        _mm256_sub_pd,
    };

    /// The matching pass on (x, y, z, 0) registers: goal = ((c₀·rx + c₁·ry) + c₂·rz) + com as
    /// glam's `Mat3 * Vec3 + Vec3`, x + (goal − x)·k, and the bounds with `vminpd`/`vmaxpd`, which
    /// select exactly as glam's `a < b ? a : b` and `a > b ? a : b`. Safe: intrinsics are safe
    /// to call in a function that enables their target feature, and only `multiversion`'s
    /// dispatch (after detecting AVX2) reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn match_nodes(
        x: &mut [Vector],
        q: &[Vector],
        (rest, inv_mass): (&[Vector], &[f64]),
        (rot, com): (Matrix, Vector),
        k: f64,
    ) -> NodeBounds {
        let lanes = |v: Vector| _mm256_setr_pd(v.x, v.y, v.z, 0.0);
        let (c0, c1, c2, com) = (lanes(rot.x_axis), lanes(rot.y_axis), lanes(rot.z_axis), lanes(com));
        let k = _mm256_set1_pd(k);
        let mut lo = _mm256_set1_pd(f64::INFINITY);
        let mut hi = _mm256_set1_pd(f64::NEG_INFINITY);
        let mut motion2: f64 = 0.0;
        for ((x, q), (r, w)) in x.iter_mut().zip(q).zip(rest.iter().zip(inv_mass)) {
            let mut xv = lanes(*x);
            if *w > 0.0 {
                let rx = _mm256_mul_pd(c0, _mm256_set1_pd(r.x));
                let ry = _mm256_mul_pd(c1, _mm256_set1_pd(r.y));
                let rz = _mm256_mul_pd(c2, _mm256_set1_pd(r.z));
                let goal = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(rx, ry), rz), com);
                xv = _mm256_add_pd(xv, _mm256_mul_pd(_mm256_sub_pd(goal, xv), k));
                let out: [f64; 4] = bytemuck::cast(xv);
                *x = Vector::new(out[0], out[1], out[2]);
            }
            lo = _mm256_min_pd(lo, xv);
            hi = _mm256_max_pd(hi, xv);
            motion2 = motion2.max((*x - *q).length_squared());
        }
        let (lo, hi): ([f64; 4], [f64; 4]) = (bytemuck::cast::<__m256d, _>(lo), bytemuck::cast::<__m256d, _>(hi));
        NodeBounds::new(Vector::new(lo[0], lo[1], lo[2]), Vector::new(hi[0], hi[1], hi[2]), motion2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatched_and_generic_matching_give_identical_bits() {
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 20_001) as f64 * 1e-5 - 0.1
        };
        let n = 257;
        let x0: Vec<Vector> = (0..n).map(|_| Vector::new(next(), next(), next())).collect();
        let q: Vec<Vector> = x0.iter().map(|p| *p + Vector::new(next(), next(), next()) * 0.01).collect();
        let rest: Vec<Vector> = (0..n).map(|_| Vector::new(next(), next(), next())).collect();
        // Every seventh node pinned: matching must leave it where it is.
        let inv_mass: Vec<f64> = (0..n).map(|i| if i % 7 == 0 { 0.0 } else { 4000.0 }).collect();
        let rot = Matrix::from_quat(Rotation::from_axis_angle(Vector::new(1.0, 2.0, 3.0).normalize(), 0.3));
        let frame = (rot, Vector::new(0.01, -0.02, 0.03));
        let (mut xd, mut xg) = (x0.clone(), x0.clone());
        let bd = match_nodes(&mut xd, &q, (&rest, &inv_mass), frame, 0.01);
        let bg = match_nodes_generic(&mut xg, &q, (&rest, &inv_mass), frame, 0.01);
        let bits = |v: &[Vector]| v.iter().map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&xd), bits(&xg));
        assert_eq!(format!("{bd:?}"), format!("{bg:?}"));
        assert!(xd.iter().zip(&x0).filter(|(a, b)| a != b).count() > n / 2, "the nodes must have moved");
        assert!(xd.iter().zip(&x0).step_by(7).all(|(a, b)| a == b), "pinned nodes stay");
    }
}
