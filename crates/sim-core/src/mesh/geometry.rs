//! Measures of a mesh: bounding box, area, enclosed volume.

use super::TriMesh;
use crate::math::Vector;

impl TriMesh {
    /// Axis-aligned bounding box `(min, max)` of the vertices.
    ///
    /// An empty mesh gives the empty box `(+inf, -inf)`, which contains nothing and unites
    /// correctly with any other box.
    pub fn aabb(&self) -> (Vector, Vector) {
        self.vertices.iter().fold((Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY)), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        })
    }

    /// Total surface area (sum of triangle areas; triangles with bad indices count zero).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .filter_map(|t| self.corners(t))
            .map(|[a, b, c]| 0.5 * (b - a).cross(c - a).length())
            .sum()
    }

    /// Signed enclosed volume by the divergence theorem: the sum of the signed volumes of the
    /// tetrahedra (o, a, b, c) over all triangles.
    ///
    /// Positive for a closed mesh with outward (counter-clockwise) winding, independent of `o`
    /// then. `o` is the bounding-box centre rather than the origin so that a mesh placed far
    /// from the origin does not lose digits to cancellation. For an open mesh the value depends
    /// on `o` and has no physical meaning.
    pub fn volume(&self) -> f64 {
        if self.vertices.is_empty() {
            return 0.0;
        }
        let (lo, hi) = self.aabb();
        let o = 0.5 * (lo + hi);
        (0..self.triangles.len())
            .filter_map(|t| self.corners(t))
            .map(|[a, b, c]| (a - o).dot((b - o).cross(c - o)) / 6.0)
            .sum()
    }
}
