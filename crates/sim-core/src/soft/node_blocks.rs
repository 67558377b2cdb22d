//! Bounds of consecutive blocks of nodes, gathered by the pose-matching pass, so that contact
//! detection skips a whole block of nodes with one test.
//!
//! Nodes generated row by row (lattices, cloths) lie near their neighbours in the numbering,
//! so a block of [`NODE_BLOCK`] nodes spans a small box and most blocks lie clear of a given
//! collider. The bounds are exact selections (min and max round nothing), and x − x, summed
//! over the block into both bounds, is +0 while every node is finite and NaN otherwise: a
//! lane that holds a non-finite node compares false in every test, so its block is never
//! skipped and its nodes are tested one by one. Skipping a block thus keeps exactly the nodes
//! the per-node tests keep.

use super::bullet_links::Slot;
#[cfg(test)]
use crate::math::Vector;

/// Nodes per block.
pub(crate) const NODE_BLOCK: usize = 16;

/// The box of one block's nodes, per lane (x, y, z, pad); NaN lanes where a node is not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BlockBounds {
    /// Smallest coordinates.
    pub lo: Slot,
    /// Largest coordinates.
    pub hi: Slot,
}

/// The blocks of `nodes` nodes, sized the first time (allocated with that capacity: no
/// allocation here), for the matching pass to fill.
pub(crate) fn sized(blocks: &mut Vec<BlockBounds>, nodes: usize) -> &mut [BlockBounds] {
    let count = nodes.div_ceil(NODE_BLOCK);
    if blocks.len() != count {
        blocks.clear();
        blocks.resize(count, BlockBounds { lo: [f64::NAN; 4], hi: [f64::NAN; 4] });
    }
    blocks
}

/// Block bounds as the matching pass makes them: exact min and max, NaN lanes where a node is
/// not finite.
#[cfg(test)]
pub(crate) fn bounds_of(positions: &[Vector]) -> Vec<BlockBounds> {
    let lane = |v: Vector| [v.x, v.y, v.z, 0.0];
    positions
        .chunks(NODE_BLOCK)
        .map(|c| {
            #[allow(clippy::eq_op, reason = "x − x is +0 for a finite x and NaN otherwise")]
            let nan = c.iter().fold(Vector::ZERO, |a, p| a + (*p - *p));
            let lo = c.iter().fold(Vector::INFINITY, |a, p| a.min(*p)) + nan;
            let hi = c.iter().fold(Vector::NEG_INFINITY, |a, p| a.max(*p)) + nan;
            BlockBounds { lo: lane(lo), hi: lane(hi) }
        })
        .collect()
}
