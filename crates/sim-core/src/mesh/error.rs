//! Errors of mesh loading and validation.

use std::path::{Path, PathBuf};

/// Why a mesh could not be loaded or failed validation.
///
/// Every variant names the file it came from where one is known (`path` is `None` only for
/// meshes built in memory and validated before being tied to a file).
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read.
    #[error("cannot read mesh file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a well-formed STL/OBJ/3DS file (truncated, corrupt, inconsistent).
    #[error("malformed mesh file {}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong and where (byte offset, chunk, line, ...).
        message: String,
    },
    /// The extension is none of `stl`, `obj`, `3ds` (any case).
    #[error("unsupported mesh format {ext:?} of {} (expected .stl, .obj or .3ds)", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
        /// Its extension as written (empty when it has none).
        ext: String,
    },
    /// A triangle whose area is zero within the precision of the stored coordinates.
    #[error("{}triangle {triangle} is degenerate: area {area:.3e} <= {min_area:.3e} (file units squared)", at(path.as_deref()))]
    Degenerate {
        /// The file, where known.
        path: Option<PathBuf>,
        /// Index of the triangle in [`TriMesh::triangles`](super::TriMesh::triangles).
        triangle: usize,
        /// Its area.
        area: f64,
        /// The smallest area it would need to count as non-degenerate.
        min_area: f64,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{}vertex {vertex} has a non-finite coordinate {value}", at(path.as_deref()))]
    NonFinite {
        /// The file, where known.
        path: Option<PathBuf>,
        /// Index of the vertex.
        vertex: usize,
        /// The offending coordinate.
        value: f64,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("{}triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices", at(path.as_deref()))]
    IndexOutOfRange {
        /// The file, where known.
        path: Option<PathBuf>,
        /// Index of the triangle.
        triangle: usize,
        /// The vertex index it holds.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// The mesh has no triangles (or no vertices).
    #[error("{}mesh has no triangles", at(path.as_deref()))]
    Empty {
        /// The file, where known.
        path: Option<PathBuf>,
    },
}

fn at(path: Option<&Path>) -> String {
    path.map(|p| format!("{}: ", p.display())).unwrap_or_default()
}

impl MeshError {
    /// Attaches `file` to a validation error that does not name one yet.
    pub fn in_file(mut self, file: &Path) -> Self {
        match &mut self {
            MeshError::Degenerate { path, .. }
            | MeshError::NonFinite { path, .. }
            | MeshError::IndexOutOfRange { path, .. }
            | MeshError::Empty { path } => {
                if path.is_none() {
                    *path = Some(file.to_path_buf());
                }
            }
            MeshError::Io { .. } | MeshError::Parse { .. } | MeshError::UnsupportedFormat { .. } => {}
        }
        self
    }

    pub(crate) fn parse(path: &Path, message: impl Into<String>) -> Self {
        MeshError::Parse { path: path.to_path_buf(), message: message.into() }
    }
}
