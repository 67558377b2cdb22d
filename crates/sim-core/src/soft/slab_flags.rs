//! Per-node slab flags: which triangles can meet a sphere, one byte per node.
//!
//! Bit k (k = axis) of a node's flags is set when `x[k] − r ≤ center[k]`, bit 3 + k when
//! `x[k] + r ≥ center[k]`. A triangle's bounding box grown by r holds `center` exactly when, on
//! every axis, some vertex passes each of the two tests, i.e. when the OR of its vertices' flags
//! is [`ALL_SLABS`]. Rounding is monotonic, so `min(xᵢ) − r = min(xᵢ − r)` bit for bit: the test
//! culls exactly the triangles the per-triangle box test did, at one byte per vertex instead of
//! nine loads.
//!
//! Bullet-mode bodies hold their positions in the link kernel's 32-byte slots during the step:
//! there one AVX2 subtraction, addition and two comparisons test a node's three axes at once,
//! the same IEEE operations and ordered comparisons (false on NaN) as the scalar tests.

use super::bullet_links::Slot;
use crate::math::Vector;
use multiversion::multiversion;
use multiversion::target::match_target;

/// All six slab bits set: the node is within the reach box on every side.
pub(crate) const ALL_SLABS: u8 = 0b11_1111;

/// The flags of one node at `x`.
#[inline(always)]
fn flags(x: Vector, center: Vector, r: f64) -> u8 {
    // Plain comparisons joined with `|`: branch-free, and the same tests as `cmple`/`cmpge`.
    let (lo, hi) = (x - r, x + r);
    (lo.x <= center.x) as u8
        | ((lo.y <= center.y) as u8) << 1
        | ((lo.z <= center.z) as u8) << 2
        | ((hi.x >= center.x) as u8) << 3
        | ((hi.y >= center.y) as u8) << 4
        | ((hi.z >= center.z) as u8) << 5
}

/// Flags of the box `lo..=hi` instead of a sphere's reach: bit k when `x[k] ≤ hi[k]`, bit 3 + k
/// when `x[k] ≥ lo[k]`. A triangle's bounding box overlaps the box exactly when the OR of its
/// vertices' flags is [`ALL_SLABS`] (`min(xᵢ) ≤ hi` iff some `xᵢ ≤ hi`, likewise for the max).
pub(crate) fn of_box(positions: &[Vector], lo: Vector, hi: Vector, out: &mut Vec<u8>) {
    out.clear();
    out.extend(positions.iter().map(|x| {
        (x.x <= hi.x) as u8
            | ((x.y <= hi.y) as u8) << 1
            | ((x.z <= hi.z) as u8) << 2
            | ((x.x >= lo.x) as u8) << 3
            | ((x.y >= lo.y) as u8) << 4
            | ((x.z >= lo.z) as u8) << 5
    }));
}

/// The flags of every node at `positions`, into `out` (cleared first).
pub(crate) fn of_positions(positions: &[Vector], center: Vector, r: f64, out: &mut Vec<u8>) {
    out.clear();
    out.extend(positions.iter().map(|x| flags(*x, center, r)));
}

/// The flags of the first `nodes` slots, into `out` (cleared first).
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn of_slots(slots: &[Slot], nodes: usize, center: Vector, r: f64, out: &mut Vec<u8>) {
    out.clear();
    let slots = &slots[..nodes.min(slots.len())];
    out.resize(slots.len(), 0);
    match_target! {
        "x86_64+avx2+avx" => avx2::of_slots(slots, center, r, out),
        _ => {
            for (f, s) in out.iter_mut().zip(slots) {
                *f = flags(Vector::new(s[0], s[1], s[2]), center, r);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Slot;
    use crate::math::Vector;
    use core::arch::x86_64::{
        __m256d, _CMP_GE_OQ, _CMP_LE_OQ, _mm256_add_pd, _mm256_cmp_pd, _mm256_movemask_pd, _mm256_set1_pd,
        _mm256_setr_pd, _mm256_sub_pd,
    };

    /// Writes the flags of `slots` into `out` (one byte per slot). Safe: intrinsics are safe to
    /// call in a function that enables their target feature, and only `multiversion`'s
    /// dispatch (after detecting AVX2) reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn of_slots(slots: &[Slot], center: Vector, r: f64, out: &mut [u8]) {
        let c = _mm256_setr_pd(center.x, center.y, center.z, 0.0);
        let r = _mm256_set1_pd(r);
        // Written in place into the sized buffer: `extend` with a closure had left the closure
        // out of line (it does not carry the target feature), a call per node.
        for (f, s) in out.iter_mut().zip(slots) {
            let x: __m256d = bytemuck::cast(*s);
            // Lane i of each mask is the test on axis i; the pad lane's result is dropped.
            let lo = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_sub_pd(x, r), c)) & 0b111;
            let hi = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_add_pd(x, r), c)) & 0b111;
            *f = (lo | hi << 3) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-triangle box test the slab flags replace.
    fn box_test_keeps(a: Vector, b: Vector, c: Vector, center: Vector, r: f64) -> bool {
        let tmin = a.min(b).min(c);
        let tmax = a.max(b).max(c);
        !((tmin - r).cmpgt(center).any() || (tmax + r).cmplt(center).any())
    }

    /// Coordinates on a coarse grid from a xorshift sequence: ties (a vertex exactly on the box)
    /// are common, which is where a differently rounded test would disagree.
    fn grid_coordinates(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed % 41) as f64 - 20.0) * 0.0025
        }
    }

    #[test]
    fn box_flags_keep_exactly_the_triangles_whose_bounds_overlap_the_box() {
        let mut next = grid_coordinates(0x2545_f491_4f6c_dd1d);
        let positions: Vec<Vector> = (0..300).map(|_| Vector::new(next(), next(), next())).collect();
        let mut flags = Vec::new();
        let (mut kept, mut culled) = (0, 0);
        for _ in 0..50 {
            let (a, b) = (Vector::new(next(), next(), next()), Vector::new(next(), next(), next()));
            let (lo, hi) = (a.min(b), a.max(b) + Vector::splat(0.005));
            of_box(&positions, lo, hi, &mut flags);
            for (x, f) in positions.chunks_exact(3).zip(flags.chunks_exact(3)) {
                let keeps = f[0] | f[1] | f[2] == ALL_SLABS;
                let (tlo, thi) = (x[0].min(x[1]).min(x[2]), x[0].max(x[1]).max(x[2]));
                let overlaps = tlo.cmple(hi).all() && thi.cmpge(lo).all();
                assert_eq!(keeps, overlaps, "{x:?} vs {lo}..{hi}");
                if keeps { kept += 1 } else { culled += 1 }
            }
        }
        assert!(kept > 100 && culled > 100, "kept {kept}, culled {culled}");
    }

    #[test]
    fn slab_flags_keep_exactly_the_triangles_the_box_test_keeps() {
        let mut next = grid_coordinates(0x9e37_79b9_7f4a_7c15);
        let positions: Vec<Vector> = (0..300).map(|_| Vector::new(next(), next(), next())).collect();
        let mut flags = Vec::new();
        let (mut kept, mut culled) = (0, 0);
        for _ in 0..50 {
            let center = Vector::new(next(), next(), next());
            let r = 0.0075 + next().abs();
            of_positions(&positions, center, r, &mut flags);
            let slots: Vec<Slot> = positions.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
            let mut from_slots = Vec::new();
            of_slots(&slots, positions.len(), center, r, &mut from_slots);
            assert_eq!(from_slots, flags, "slot flags (dispatched) differ from the scalar ones");
            for (x, f) in positions.chunks_exact(3).zip(flags.chunks_exact(3)) {
                let keeps = f[0] | f[1] | f[2] == ALL_SLABS;
                let (a, b, c) = (x[0], x[1], x[2]);
                assert_eq!(keeps, box_test_keeps(a, b, c, center, r), "{a} {b} {c} vs {center} r {r}");
                if keeps { kept += 1 } else { culled += 1 }
            }
        }
        // Both outcomes must occur, or the comparison above proved nothing.
        assert!(kept > 100 && culled > 100, "kept {kept}, culled {culled}");
    }
}
