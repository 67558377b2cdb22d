//! The indexed triangle mesh and its rigid/scaling transforms.

use crate::math::{Pose, Vector};

/// An indexed triangle mesh.
///
/// Triangles list vertex indices counter-clockwise seen from outside (the STL/OBJ/3DS and
/// Blender convention), so [`volume`](TriMesh::volume) of a closed mesh is positive.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions, in the units of the file (metres for AMBF meshes).
    pub vertices: Vec<Vector>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from vertices and triangles (not checked: see [`validate`](TriMesh::validate)).
    pub fn new(vertices: Vec<Vector>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh { vertices, triangles }
    }

    /// The mesh with every vertex multiplied component-wise by `s` (AMBF's `scale`).
    ///
    /// A scale with an odd number of negative components mirrors the mesh; the winding of every
    /// triangle is then reversed so that normals keep pointing outwards and the volume stays
    /// positive.
    pub fn scaled(&self, s: Vector) -> TriMesh {
        let mirrored = s.x * s.y * s.z < 0.0;
        TriMesh {
            vertices: self.vertices.iter().map(|v| *v * s).collect(),
            triangles: if mirrored {
                self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
            } else {
                self.triangles.clone()
            },
        }
    }

    /// The mesh with every vertex mapped by `pose` (rotation then translation).
    pub fn transformed(&self, pose: &Pose) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|v| pose.transform_point(*v)).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The three corner positions of triangle `t`, or `None` where an index is out of range.
    pub fn corners(&self, t: usize) -> Option<[Vector; 3]> {
        let [a, b, c] = *self.triangles.get(t)?;
        Some([*self.vertices.get(a as usize)?, *self.vertices.get(b as usize)?, *self.vertices.get(c as usize)?])
    }
}
