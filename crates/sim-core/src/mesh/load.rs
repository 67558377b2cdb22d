//! Reading a mesh file: choosing the format and turning parser output into a [`TriMesh`].

use std::path::Path;

use super::{MeshError, TriMesh, obj, stl, three_ds};

/// The mesh file formats the simulator reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII.
    Stl,
    /// Wavefront OBJ (polygons are fan-triangulated; materials are ignored).
    Obj,
    /// Autodesk 3D Studio (the mesh chunks only).
    ThreeDs,
}

impl MeshFormat {
    /// The format of `path` by its extension, compared case-insensitively.
    pub fn from_path(path: &Path) -> Result<Self, MeshError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned()).unwrap_or_default();
        match ext.to_ascii_lowercase().as_str() {
            "stl" => Ok(MeshFormat::Stl),
            "obj" => Ok(MeshFormat::Obj),
            "3ds" => Ok(MeshFormat::ThreeDs),
            _ => Err(MeshError::UnsupportedFormat { path: path.to_path_buf(), ext }),
        }
    }
}

/// Loads the mesh in `path`, choosing the reader by extension (`stl`, `obj`, `3ds`, any case).
///
/// The mesh is returned as stored (no welding, no transform; see [`three_ds`] for why the 3DS
/// local-axis matrix is not applied) and has passed [`TriMesh::validate_structure`]; degenerate
/// triangles are not rejected here (the PSM's high-resolution visual meshes contain some), call
/// [`TriMesh::validate`] where they matter.
pub fn load_mesh(path: &Path) -> Result<TriMesh, MeshError> {
    let format = MeshFormat::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io { path: path.to_path_buf(), source })?;
    parse_mesh(&bytes, format, path)
}

/// Parses a mesh held in memory; `path` only names the source in errors.
pub fn parse_mesh(bytes: &[u8], format: MeshFormat, path: &Path) -> Result<TriMesh, MeshError> {
    let mesh = match format {
        MeshFormat::Stl => stl::parse(bytes),
        MeshFormat::Obj => obj::parse(bytes),
        MeshFormat::ThreeDs => three_ds::parse(bytes).map(|objects| three_ds::merge(&objects)),
    }
    .map_err(|message| MeshError::parse(path, message))?;
    mesh.validate_structure().map_err(|e| e.in_file(path))?;
    Ok(mesh)
}
