//! Surface triangles in blocks of consecutive triangles, each with the set of nodes its
//! triangles use, so that face detection culls a whole block with one pass over its nodes.
//!
//! A triangle can touch the sphere only when the OR of its vertices' slab flags is
//! [`ALL_SLABS`](super::slab_flags::ALL_SLABS) (see [`slab_flags`](super::slab_flags)). The OR
//! over a block's nodes contains the OR of each of its triangles, so a block whose OR misses a
//! bit holds no such triangle: skipping it keeps exactly the triangles the per-triangle test
//! keeps, in the same order. Meshes generated row by row (lattices, cloths) keep a block's
//! triangles near each other, so most blocks far from the sphere miss a bit: a cloth's 16
//! triangles share about 18 nodes, one OR each instead of three tests per triangle.

use super::slab_flags::ALL_SLABS;

/// Triangles per block.
const BLOCK: usize = 16;

/// The blocks of one soft body's surface triangles.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct FaceBlocks {
    /// Per block, one past its last node in `nodes`.
    node_ends: Vec<u32>,
    /// The distinct nodes of each block, block after block.
    nodes: Vec<u32>,
}

impl FaceBlocks {
    /// Blocks of [`BLOCK`] consecutive `triangles`.
    pub(crate) fn new(triangles: &[[u32; 3]]) -> Self {
        let mut blocks = Self::default();
        for chunk in triangles.chunks(BLOCK) {
            let mut nodes: Vec<u32> = chunk.iter().flatten().copied().collect();
            nodes.sort_unstable();
            nodes.dedup();
            blocks.nodes.extend(nodes);
            blocks.node_ends.push(blocks.nodes.len() as u32);
        }
        blocks
    }

    /// Calls `reached` with the index and nodes of every triangle of `triangles` (those the
    /// blocks were built from) whose vertices' `flags` OR to all slabs, in order.
    #[inline(always)]
    pub(crate) fn each_reached(&self, triangles: &[[u32; 3]], flags: &[u8], mut reached: impl FnMut(usize, &[u32; 3])) {
        let mut start = 0;
        for ((b, chunk), &end) in triangles.chunks(BLOCK).enumerate().zip(&self.node_ends) {
            let end = end as usize;
            let nodes = self.nodes.get(start..end).unwrap_or(&[]);
            start = end;
            let any = nodes.iter().fold(0, |acc, &i| acc | flags.get(i as usize).copied().unwrap_or(0));
            if any != ALL_SLABS {
                continue;
            }
            for (k, tri) in chunk.iter().enumerate() {
                let [fa, fb, fc] = tri.map(|i| flags.get(i as usize).copied().unwrap_or(0));
                if fa | fb | fc == ALL_SLABS {
                    reached(b * BLOCK + k, tri);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_blocks_reach_exactly_the_triangles_the_per_triangle_test_reaches() {
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = |n: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % n
        };
        let nodes = 200;
        // Mostly local triangles (as a grid makes them) with some spanning the whole body.
        let triangles: Vec<[u32; 3]> = (0..301)
            .map(|t| {
                let base = (t / 2) as u64 % (nodes - 12);
                if t % 7 == 0 {
                    [next(nodes), next(nodes), next(nodes)].map(|i| i as u32)
                } else {
                    [base, base + 1 + next(5), base + 6 + next(5)].map(|i| i as u32)
                }
            })
            .collect();
        let blocks = FaceBlocks::new(&triangles);
        let (mut reached_total, mut culled_total) = (0, 0);
        for _ in 0..200 {
            // Axis 0 as a sphere near node `c` sets it (nodes are numbered along it, as in a
            // grid), axes 1 and 2 at random: far blocks miss an axis-0 bit, near ones reach.
            let (c, w) = (next(nodes), 3 + next(20));
            let flags: Vec<u8> = (0..nodes)
                .map(|i| {
                    let axis0 = (i <= c + w) as u8 | ((i + w >= c) as u8) << 3;
                    axis0 | (next(64) as u8 & 0b11_0110)
                })
                .collect();
            let expected: Vec<(usize, [u32; 3])> = triangles
                .iter()
                .copied()
                .enumerate()
                .filter(|(_, t)| t.iter().fold(0, |a, &i| a | flags[i as usize]) == ALL_SLABS)
                .collect();
            let mut got = Vec::new();
            blocks.each_reached(&triangles, &flags, |k, t| got.push((k, *t)));
            assert_eq!(got, expected);
            reached_total += got.len();
            culled_total += triangles.len() - got.len();
        }
        assert!(reached_total > 1000 && culled_total > 1000, "reached {reached_total}, culled {culled_total}");
    }
}
