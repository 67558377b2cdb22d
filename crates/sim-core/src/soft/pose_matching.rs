//! Bullet's pose matching (kMT): nodes are pulled towards the rest shape rigidly moved to the
//! body's current best-fit frame (centre of mass + rotation).

use super::SoftState;
use super::bullet_links::{self, Slot};
use super::contact::NodeBounds;
use super::node_blocks::{self, BlockBounds, NODE_BLOCK};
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
    pub(crate) moment: Vector,
    pub(crate) columns: [Vector; 3],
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
/// (positions untouched) when the body has no pose matching. The same pass copies the matched
/// positions into the link slots, which a Bullet-mode body's contact detection and position
/// iterations read next (what `solver::load_slots` does otherwise), and gathers the
/// [`BlockBounds`] of the state's node blocks.
pub(crate) fn apply(model: &SoftBodyModel, state: &mut SoftState) -> Option<NodeBounds> {
    let k = model.desc.material.k_mt;
    if k <= 0.0 {
        return None;
    }
    let frame = (Matrix::from_quat(state.frame_rotation), state.frame_com);
    let nodes = (&model.rest_relative[..], &model.inv_mass[..]);
    let slots = bullet_links::sized(&mut state.slots, state.positions.len());
    let blocks = node_blocks::sized(&mut state.node_blocks, state.positions.len());
    Some(match_nodes(&mut state.positions, (slots, blocks), &state.previous, nodes, frame, k))
}

/// The matching pass over `x` (start-of-step positions `q`; rest offsets and inverse masses in
/// `nodes`) towards `frame` = (rotation, centre), copying the results into `out.0` (at least
/// one slot per node) and the bounds of each block of nodes into `out.1` (one per block).
#[multiversion(targets("x86_64+avx2+avx"))]
fn match_nodes(
    x: &mut [Vector],
    out: (&mut [Slot], &mut [BlockBounds]),
    q: &[Slot],
    nodes: (&[Vector], &[f64]),
    frame: (Matrix, Vector),
    k: f64,
) -> NodeBounds {
    match_target! {
        "x86_64+avx2+avx" => avx2::match_nodes(x, out, q, nodes, frame, k),
        _ => match_nodes_generic(x, out, q, nodes, frame, k),
    }
}

/// The baseline-target matching pass, the operations the AVX2 one performs per lane.
fn match_nodes_generic(
    x: &mut [Vector],
    (slots, blocks): (&mut [Slot], &mut [BlockBounds]),
    q: &[Slot],
    (rest, inv_mass): (&[Vector], &[f64]),
    (rot, com): (Matrix, Vector),
    k: f64,
) -> NodeBounds {
    let mut bounds = NodeBounds::EMPTY;
    let b = NODE_BLOCK;
    let chunks = x.chunks_mut(b).zip(slots.chunks_mut(b)).zip(q.chunks(b)).zip(rest.chunks(b).zip(inv_mass.chunks(b)));
    for ((((x, slots), q), (rest, inv_mass)), block) in chunks.zip(blocks) {
        let (mut lo, mut hi) = (Vector::INFINITY, Vector::NEG_INFINITY);
        let mut nan = Vector::ZERO;
        for (((x, s), q), (r, w)) in x.iter_mut().zip(slots).zip(q).zip(rest.iter().zip(inv_mass)) {
            if *w > 0.0 {
                let goal: Vector = rot * *r + com;
                *x += (goal - *x) * k;
            }
            *s = [x.x, x.y, x.z, 0.0];
            bounds.add(*x, Vector::new(q[0], q[1], q[2]));
            lo = lo.min(*x);
            hi = hi.max(*x);
            #[allow(clippy::eq_op, reason = "x − x is +0 for a finite x and NaN otherwise")]
            let poison = *x - *x;
            nan += poison;
        }
        let (lo, hi) = (lo + nan, hi + nan);
        *block = BlockBounds { lo: [lo.x, lo.y, lo.z, 0.0], hi: [hi.x, hi.y, hi.z, 0.0] };
    }
    bounds
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{BlockBounds, NODE_BLOCK, NodeBounds};
    use crate::math::{Matrix, Vector};
    use crate::soft::bullet_links::Slot;
    use core::arch::x86_64::{
        __m256d, _mm_add_sd, _mm_cvtsd_f64, _mm_max_sd, _mm_set_sd, _mm256_add_pd, _mm256_castpd256_pd128,
        _mm256_extractf128_pd, _mm256_hadd_pd, _mm256_max_pd, _mm256_min_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_setr_pd, _mm256_setzero_pd, _mm256_sub_pd,
    };

    /// The matching pass on (x, y, z, 0) registers: goal = ((c₀·rx + c₁·ry) + c₂·rz) + com as
    /// glam's `Mat3 * Vec3 + Vec3`, x + (goal − x)·k, and the bounds with `vminpd`/`vmaxpd`, which
    /// select exactly as glam's `a < b ? a : b` and `a > b ? a : b`. The slot is the register
    /// itself: its pad lane is +0 (0·r sums to ±0, plus com's +0 lane). Safe: intrinsics are safe
    /// to call in a function that enables their target feature, and only `multiversion`'s
    /// dispatch (after detecting AVX2) reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn match_nodes(
        x: &mut [Vector],
        (slots, blocks): (&mut [Slot], &mut [BlockBounds]),
        q: &[Slot],
        (rest, inv_mass): (&[Vector], &[f64]),
        (rot, com): (Matrix, Vector),
        k: f64,
    ) -> NodeBounds {
        let lanes = |v: Vector| _mm256_setr_pd(v.x, v.y, v.z, 0.0);
        let (c0, c1, c2, com) = (lanes(rot.x_axis), lanes(rot.y_axis), lanes(rot.z_axis), lanes(com));
        let k = _mm256_set1_pd(k);
        let mut lo = _mm256_set1_pd(f64::INFINITY);
        let mut hi = _mm256_set1_pd(f64::NEG_INFINITY);
        let mut motion2 = _mm_set_sd(0.0);
        let b = NODE_BLOCK;
        let chunks =
            x.chunks_mut(b).zip(slots.chunks_mut(b)).zip(q.chunks(b)).zip(rest.chunks(b).zip(inv_mass.chunks(b)));
        for ((((x, slots), q), (rest, inv_mass)), block) in chunks.zip(blocks) {
            let mut block_lo = _mm256_set1_pd(f64::INFINITY);
            let mut block_hi = _mm256_set1_pd(f64::NEG_INFINITY);
            let mut nan = _mm256_setzero_pd();
            for (((x, s), q), (r, w)) in x.iter_mut().zip(slots).zip(q).zip(rest.iter().zip(inv_mass)) {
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
                *s = bytemuck::cast(xv);
                lo = _mm256_min_pd(lo, xv);
                hi = _mm256_max_pd(hi, xv);
                block_lo = _mm256_min_pd(block_lo, xv);
                block_hi = _mm256_max_pd(block_hi, xv);
                nan = _mm256_add_pd(nan, _mm256_sub_pd(xv, xv));
                // |x − q|² as glam's (dx² + dy²) + dz²: `hadd` puts dx² + dy² in lane 0 and
                // dz² + 0 (both pad lanes are +0) in lane 2.
                let d = _mm256_sub_pd(xv, bytemuck::cast(*q));
                let sq = _mm256_mul_pd(d, d);
                let h = _mm256_hadd_pd(sq, sq);
                let len2 = _mm_add_sd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd::<1>(h));
                // `maxsd` returns its second operand when either is NaN: a NaN |x − q|² is
                // dropped, as `f64::max` drops it (the running maximum is never NaN).
                motion2 = _mm_max_sd(len2, motion2);
            }
            *block = BlockBounds {
                lo: bytemuck::cast(_mm256_add_pd(block_lo, nan)),
                hi: bytemuck::cast(_mm256_add_pd(block_hi, nan)),
            };
        }
        let (lo, hi): ([f64; 4], [f64; 4]) = (bytemuck::cast::<__m256d, _>(lo), bytemuck::cast::<__m256d, _>(hi));
        NodeBounds::new(Vector::new(lo[0], lo[1], lo[2]), Vector::new(hi[0], hi[1], hi[2]), _mm_cvtsd_f64(motion2))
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
        let q: Vec<Slot> =
            x0.iter().map(|p| *p + Vector::new(next(), next(), next()) * 0.01).map(|p| [p.x, p.y, p.z, 0.0]).collect();
        let rest: Vec<Vector> = (0..n).map(|_| Vector::new(next(), next(), next())).collect();
        // Every seventh node pinned: matching must leave it where it is.
        let inv_mass: Vec<f64> = (0..n).map(|i| if i % 7 == 0 { 0.0 } else { 4000.0 }).collect();
        let rot = Matrix::from_quat(Rotation::from_axis_angle(Vector::new(1.0, 2.0, 3.0).normalize(), 0.3));
        let frame = (rot, Vector::new(0.01, -0.02, 0.03));
        let (mut xd, mut xg) = (x0.clone(), x0.clone());
        let (mut sd, mut sg) = (vec![[1.0; 4]; n], vec![[1.0; 4]; n]);
        let (mut blocks_d, mut blocks_g) = (Vec::new(), Vec::new());
        let (blocks_d, blocks_g) = (node_blocks::sized(&mut blocks_d, n), node_blocks::sized(&mut blocks_g, n));
        let bd = match_nodes(&mut xd, (&mut sd, &mut *blocks_d), &q, (&rest, &inv_mass), frame, 0.01);
        let bg = match_nodes_generic(&mut xg, (&mut sg, &mut *blocks_g), &q, (&rest, &inv_mass), frame, 0.01);
        let bits = |v: &[Vector]| v.iter().map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&xd), bits(&xg));
        let slot_bits = |v: &[Slot]| v.iter().map(|s| s.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(slot_bits(&sd), slot_bits(&sg), "slots");
        let copies: Vec<Slot> = xg.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
        assert_eq!(slot_bits(&sg), slot_bits(&copies), "the slots hold the matched positions, pad lane +0");
        assert_eq!(format!("{blocks_d:?}"), format!("{blocks_g:?}"), "block bounds");
        for (block, x) in blocks_g.iter().zip(xg.chunks(NODE_BLOCK)) {
            let lo = x.iter().fold(Vector::INFINITY, |a, p| a.min(*p));
            let hi = x.iter().fold(Vector::NEG_INFINITY, |a, p| a.max(*p));
            assert_eq!(*block, BlockBounds { lo: [lo.x, lo.y, lo.z, 0.0], hi: [hi.x, hi.y, hi.z, 0.0] });
        }
        // A non-finite node makes its block's bounds NaN on that axis, so no test skips it.
        xg[40].y = f64::INFINITY;
        let _ = match_nodes_generic(&mut xg, (&mut sg, &mut *blocks_g), &q, (&rest, &inv_mass), frame, 0.01);
        let poisoned = blocks_g[40 / NODE_BLOCK];
        assert!(poisoned.lo[1].is_nan() && poisoned.hi[1].is_nan() && !poisoned.lo[0].is_nan());
        assert!(!blocks_g[0].lo[1].is_nan());
        assert_eq!(format!("{bd:?}"), format!("{bg:?}"));
        assert!(xd.iter().zip(&x0).filter(|(a, b)| a != b).count() > n / 2, "the nodes must have moved");
        assert!(xd.iter().zip(&x0).step_by(7).all(|(a, b)| a == b), "pinned nodes stay");
    }
}
