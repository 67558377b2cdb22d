//! STL (binary and ASCII) through `stl_io`.

use std::io::Cursor;

use super::TriMesh;
use crate::math::Vector;

const BINARY_HEADER: usize = 80 + 4;
const BINARY_TRIANGLE: usize = 50;

/// Parses an STL file into a mesh with three vertices per triangle, as stored.
pub(super) fn parse(bytes: &[u8]) -> Result<TriMesh, String> {
    // stl_io decides "ASCII" whenever the file starts with "solid ", but some exporters write
    // that word into binary headers too. A file whose length is exactly what its binary
    // triangle count implies is binary; hide the misleading word from stl_io then.
    let patched;
    let input = if is_binary_by_size(bytes) && bytes.starts_with(b"solid") {
        let mut copy = bytes.to_vec();
        copy[0] = b'_';
        patched = copy;
        &patched[..]
    } else {
        bytes
    };
    let mut cursor = Cursor::new(input);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| format!("STL: {e}"))?;
    let mut mesh = TriMesh::default();
    for (t, triangle) in reader.enumerate() {
        let triangle = triangle.map_err(|e| format!("STL triangle {t}: {e}"))?;
        let first = u32::try_from(mesh.vertices.len())
            .ok()
            .filter(|&n| n <= u32::MAX - 3)
            .ok_or_else(|| format!("STL: more than {} vertices", u32::MAX))?;
        for v in triangle.vertices {
            mesh.vertices.push(Vector::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])));
        }
        mesh.triangles.push([first, first + 1, first + 2]);
    }
    Ok(mesh)
}

fn is_binary_by_size(bytes: &[u8]) -> bool {
    let Some(count) = bytes.get(80..84) else {
        return false;
    };
    let count = u32::from_le_bytes([count[0], count[1], count[2], count[3]]) as u64;
    count.checked_mul(BINARY_TRIANGLE as u64).and_then(|n| n.checked_add(BINARY_HEADER as u64))
        == Some(bytes.len() as u64)
}
