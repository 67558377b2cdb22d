//! Checks that a mesh is usable for simulation.

use super::{MeshError, TriMesh};

/// A triangle is degenerate when its height over its longest edge is at most this many f32
/// ulps of the largest coordinate magnitude in the mesh.
///
/// All three file formats store coordinates as f32, so each stored corner is off from the
/// modelled one by up to half an ulp per axis; the height of a triangle is therefore only known
/// to about one ulp (sqrt(3)/2 per corner, summed over the apex and the base). A height of a few
/// ulps means the file does not determine the triangle's orientation or area, and its normal
/// (needed for contact and for Bullet's face constraints) is noise. Four ulps covers that error
/// with margin. The thesis meshes' slivers are either far below it (the high-resolution
/// `tip_ball.STL`, 0.04 ulp) or far above it (next thinnest: 40 ulps; low-res meshes: > 450).
pub const DEGENERATE_HEIGHT_ULPS: f64 = 4.0;

impl TriMesh {
    /// Checks the mesh: it has triangles, every coordinate is finite, every index is in range,
    /// and no triangle is degenerate (see [`DEGENERATE_HEIGHT_ULPS`]). The first problem found
    /// is returned, naming the vertex or triangle; errors carry no file (attach one with
    /// [`MeshError::in_file`]).
    pub fn validate(&self) -> Result<(), MeshError> {
        self.validate_structure()?;
        let scale = self.vertices.iter().map(|v| v.abs().max_element()).fold(0.0, f64::max);
        let height_tol = DEGENERATE_HEIGHT_ULPS * f64::from(f32::EPSILON) * scale;
        for t in 0..self.triangles.len() {
            let Some([a, b, c]) = self.corners(t) else {
                continue; // unreachable after validate_structure
            };
            let area = 0.5 * (b - a).cross(c - a).length();
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            let min_area = 0.5 * longest * height_tol;
            if area <= min_area {
                return Err(MeshError::Degenerate { path: None, triangle: t, area, min_area });
            }
        }
        Ok(())
    }

    /// The checks of [`validate`](TriMesh::validate) except degeneracy: what any consumer of
    /// the mesh needs to index it safely. [`load_mesh`](super::load_mesh) applies these.
    pub fn validate_structure(&self) -> Result<(), MeshError> {
        if self.triangles.is_empty() || self.vertices.is_empty() {
            return Err(MeshError::Empty { path: None });
        }
        for (vertex, v) in self.vertices.iter().enumerate() {
            if let Some(&value) = v.to_array().iter().find(|c| !c.is_finite()) {
                return Err(MeshError::NonFinite { path: None, vertex, value });
            }
        }
        let vertex_count = self.vertices.len();
        for (triangle, tri) in self.triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertex_count) {
                return Err(MeshError::IndexOutOfRange { path: None, triangle, index, vertex_count });
            }
        }
        Ok(())
    }
}
