//! Merging duplicate vertices, numbered the way AMBF numbers soft-body nodes.

use std::collections::HashMap;

use super::TriMesh;
use crate::math::Vector;

/// A mesh whose duplicate vertices were merged, and where each original vertex went.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldedMesh {
    /// The merged mesh. Its triangles are the original triangles, in the same order, with
    /// their corners renumbered.
    pub mesh: TriMesh,
    /// For each original vertex, its index in `mesh.vertices`, or
    /// [`WeldedMesh::UNREFERENCED`] for a vertex that no triangle uses.
    pub original_to_welded: Vec<u32>,
}

impl WeldedMesh {
    /// Marks an original vertex that no triangle refers to; such vertices are dropped.
    pub const UNREFERENCED: u32 = u32::MAX;
}

impl TriMesh {
    /// Merges vertices that lie within `tolerance` of each other (`tolerance <= 0` or NaN: only
    /// bit-identical positions, with `-0.0 == 0.0`).
    ///
    /// Numbering follows AMBF, whose ADF `fixed nodes` indices refer to it: the triangle corners
    /// are walked in order (triangle 0 corners 0, 1, 2, then triangle 1, ...) and each position
    /// not seen before becomes the next welded vertex. AMBF (through chai3d) creates one vertex
    /// per triangle corner for STL and 3DS and one per first-seen OBJ `v/vt/vn` triple, then keeps
    /// the first occurrence of each position (`afSoftMultiMesh::computeUniqueVerticesandTriangles`),
    /// which is this order. A welded vertex keeps the position of its first occurrence; a later
    /// vertex joins the earliest welded vertex within `tolerance` of it (so merging is not
    /// transitive: a chain of points each `tolerance` apart is not collapsed into one).
    ///
    /// Lookup uses a hash grid with cells of size `tolerance`, so the cost is O(n). Triangles
    /// whose corners merge keep their place (with repeated indices); [`TriMesh::validate`]
    /// reports them as degenerate. Out-of-range indices are left as they are.
    pub fn weld(&self, tolerance: f64) -> WeldedMesh {
        let mut index = PositionIndex::new(tolerance);
        let mut original_to_welded = vec![WeldedMesh::UNREFERENCED; self.vertices.len()];
        let mut vertices = Vec::new();
        let triangles = self
            .triangles
            .iter()
            .map(|tri| {
                tri.map(|corner| {
                    let Some(&p) = self.vertices.get(corner as usize) else {
                        return corner;
                    };
                    let slot = &mut original_to_welded[corner as usize];
                    if *slot == WeldedMesh::UNREFERENCED {
                        *slot = index.find_or_insert(p, &mut vertices);
                    }
                    *slot
                })
            })
            .collect();
        WeldedMesh { mesh: TriMesh { vertices, triangles }, original_to_welded }
    }
}

/// Finds an earlier welded vertex near a position, either by exact bits or by a hash grid.
enum PositionIndex {
    Exact(HashMap<[u64; 3], u32>),
    Grid { cell: f64, cells: HashMap<[i64; 3], Vec<u32>> },
}

impl PositionIndex {
    fn new(tolerance: f64) -> Self {
        if tolerance > 0.0 && tolerance.is_finite() {
            PositionIndex::Grid { cell: tolerance, cells: HashMap::new() }
        } else {
            PositionIndex::Exact(HashMap::new())
        }
    }

    fn find_or_insert(&mut self, p: Vector, vertices: &mut Vec<Vector>) -> u32 {
        let next = vertices.len() as u32;
        match self {
            PositionIndex::Exact(map) => {
                // Adding 0.0 turns -0.0 into +0.0, so both zeros share one key.
                let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
                let id = *map.entry(key).or_insert(next);
                if id == next {
                    vertices.push(p);
                }
                id
            }
            PositionIndex::Grid { cell, cells } => {
                let tolerance = *cell;
                let key = grid_key(p, tolerance);
                // A point within `tolerance` lies in this cell or one of its 26 neighbours.
                let mut best: Option<u32> = None;
                for dx in -1..=1i64 {
                    for dy in -1..=1i64 {
                        for dz in -1..=1i64 {
                            let k = [key[0].saturating_add(dx), key[1].saturating_add(dy), key[2].saturating_add(dz)];
                            for &id in cells.get(&k).into_iter().flatten() {
                                let near = vertices[id as usize].distance(p) <= tolerance;
                                if near && best.is_none_or(|b| id < b) {
                                    best = Some(id);
                                }
                            }
                        }
                    }
                }
                best.unwrap_or_else(|| {
                    cells.entry(key).or_default().push(next);
                    vertices.push(p);
                    next
                })
            }
        }
    }
}

fn grid_key(p: Vector, cell: f64) -> [i64; 3] {
    // `as` saturates (and maps NaN to 0), so huge or non-finite coordinates cannot overflow.
    [p.x, p.y, p.z].map(|c| (c / cell).floor() as i64)
}
