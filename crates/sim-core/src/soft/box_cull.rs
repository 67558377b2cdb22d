//! Which nodes lie in a collider's reach box: the first test of node contact detection, which
//! most nodes of a body fail (those above a table, those away from the probe).
//!
//! The test is `lo ≤ x ≤ hi` on every axis, ordered comparisons that are false on NaN. On a
//! Bullet-mode body's 32-byte slots one AVX2 `cmp_pd` pair tests the three axes at once with
//! the same comparisons; the scalar form had compiled to a chain of branches, one per axis.
//! With the node blocks' bounds (see [`node_blocks`](super::node_blocks)), a block that lies
//! clear of the box on some axis is skipped whole.

use super::bullet_links::Slot;
use super::node_blocks::{BlockBounds, NODE_BLOCK};
use crate::math::Vector;
use multiversion::multiversion;
use multiversion::target::match_target;

/// Whether `x` lies in the box `lo..=hi`.
#[inline(always)]
fn in_box(x: Vector, lo: Vector, hi: Vector) -> bool {
    (x.x >= lo.x) & (x.y >= lo.y) & (x.z >= lo.z) & (x.x <= hi.x) & (x.y <= hi.y) & (x.z <= hi.z)
}

/// The indices of the `positions` in the box `lo..=hi`, in order, into `out` (cleared first;
/// its capacity must hold every node, or the push allocates).
pub(crate) fn of_positions(positions: &[Vector], lo: Vector, hi: Vector, out: &mut Vec<u32>) {
    out.clear();
    for (i, x) in positions.iter().enumerate() {
        if in_box(*x, lo, hi) {
            out.push(i as u32);
        }
    }
}

/// Whether a block with bounds `b` lies clear of the box `lo..=hi` on some axis (never when a
/// bound is NaN).
#[inline(always)]
fn clear_of(b: &BlockBounds, lo: Vector, hi: Vector) -> bool {
    (b.hi[0] < lo.x) | (b.hi[1] < lo.y) | (b.hi[2] < lo.z) | (b.lo[0] > hi.x) | (b.lo[1] > hi.y) | (b.lo[2] > hi.z)
}

/// The same for the first `nodes` slots; `blocks`, when given, are the bounds of their node
/// blocks (ignored unless there is one per block).
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn of_slots(
    slots: &[Slot],
    nodes: usize,
    blocks: Option<&[BlockBounds]>,
    lo: Vector,
    hi: Vector,
    out: &mut Vec<u32>,
) {
    out.clear();
    let slots = &slots[..nodes.min(slots.len())];
    let blocks = blocks.filter(|b| b.len() == slots.len().div_ceil(NODE_BLOCK));
    match_target! {
        "x86_64+avx2+avx" => avx2::of_slots(slots, blocks, lo, hi, out),
        _ => of_slots_generic(slots, blocks, lo, hi, out),
    }
}

/// The baseline-target form of [`of_slots`] on the node slots, appending to `out`.
fn of_slots_generic(slots: &[Slot], blocks: Option<&[BlockBounds]>, lo: Vector, hi: Vector, out: &mut Vec<u32>) {
    let test = |first: usize, slots: &[Slot], out: &mut Vec<u32>| {
        for (i, s) in slots.iter().enumerate() {
            if in_box(Vector::new(s[0], s[1], s[2]), lo, hi) {
                out.push((first + i) as u32);
            }
        }
    };
    match blocks {
        None => test(0, slots, out),
        Some(blocks) => {
            for ((k, chunk), b) in slots.chunks(NODE_BLOCK).enumerate().zip(blocks) {
                if !clear_of(b, lo, hi) {
                    test(k * NODE_BLOCK, chunk, out);
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{BlockBounds, NODE_BLOCK, Slot};
    use crate::math::Vector;
    use core::arch::x86_64::{
        __m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_and_pd, _mm256_cmp_pd, _mm256_movemask_pd,
        _mm256_or_pd, _mm256_setr_pd,
    };

    /// Appends the indices of the slots in the box. Safe: intrinsics are safe to call in a
    /// function that enables their target feature, and only `multiversion`'s dispatch (after
    /// detecting AVX2) reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn of_slots(slots: &[Slot], blocks: Option<&[BlockBounds]>, lo: Vector, hi: Vector, out: &mut Vec<u32>) {
        let lo = _mm256_setr_pd(lo.x, lo.y, lo.z, 0.0);
        let hi = _mm256_setr_pd(hi.x, hi.y, hi.z, 0.0);
        let test = |first: usize, slots: &[Slot], out: &mut Vec<u32>| {
            for (i, s) in slots.iter().enumerate() {
                let x: __m256d = bytemuck::cast(*s);
                let inside = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(x, lo), _mm256_cmp_pd::<_CMP_LE_OQ>(x, hi));
                // Lane i is axis i; the pad lane's result is dropped.
                if _mm256_movemask_pd(inside) & 0b111 == 0b111 {
                    out.push((first + i) as u32);
                }
            }
        };
        let Some(blocks) = blocks else { return test(0, slots, out) };
        for ((k, chunk), b) in slots.chunks(NODE_BLOCK).enumerate().zip(blocks) {
            let (b_lo, b_hi): (__m256d, __m256d) = (bytemuck::cast(b.lo), bytemuck::cast(b.hi));
            let clear = _mm256_or_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(b_hi, lo), _mm256_cmp_pd::<_CMP_GT_OQ>(b_lo, hi));
            if _mm256_movemask_pd(clear) & 0b111 == 0 {
                test(k * NODE_BLOCK, chunk, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_cull_of_slots_and_of_positions_keep_the_same_nodes() {
        // A coarse grid makes ties (a node exactly on a box face) common; one NaN node.
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed % 21) as f64 - 10.0) * 0.01
        };
        // Numbered row by row with some noise, as a lattice is, so that whole blocks lie clear.
        let mut positions: Vec<Vector> = (0..500)
            .map(|i| {
                let grid = Vector::new((i % 10) as f64, (i / 10 % 10) as f64, (i / 100) as f64) * 0.02;
                grid - Vector::new(0.1, 0.1, 0.05) + Vector::new(next(), next(), next()) * 0.1
            })
            .collect();
        positions[17] = Vector::new(f64::NAN, 0.0, 0.0);
        let slots: Vec<Slot> = positions.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
        let (mut from_positions, mut from_slots) = (Vec::with_capacity(500), Vec::with_capacity(500));
        let blocks = crate::soft::node_blocks::bounds_of(&positions);
        let (mut kept, mut culled, mut skipped) = (0, 0, 0);
        for _ in 0..50 {
            let a = Vector::new(next(), next(), next());
            let b = Vector::new(next(), next(), next());
            let (lo, hi) = (a.min(b), a.max(b));
            of_positions(&positions, lo, hi, &mut from_positions);
            of_slots(&slots, positions.len(), None, lo, hi, &mut from_slots);
            assert_eq!(from_slots, from_positions, "slots (dispatched) and positions disagree");
            of_slots(&slots, positions.len(), Some(&blocks), lo, hi, &mut from_slots);
            assert_eq!(from_slots, from_positions, "slots with block bounds (dispatched)");
            from_slots.clear();
            of_slots_generic(&slots, Some(&blocks), lo, hi, &mut from_slots);
            assert_eq!(from_slots, from_positions, "slots with block bounds (generic)");
            let expected: Vec<u32> = (0..500u32)
                .filter(|&i| {
                    let x = positions[i as usize];
                    x.cmpge(lo).all() && x.cmple(hi).all()
                })
                .collect();
            assert_eq!(from_positions, expected);
            skipped += blocks.iter().filter(|b| clear_of(b, lo, hi)).count();
            kept += expected.len();
            culled += 500 - expected.len();
        }
        assert!(kept > 500 && culled > 500, "kept {kept}, culled {culled}");
        assert!(skipped > 20, "{skipped} blocks skipped whole: the block test was not exercised");
    }
}
