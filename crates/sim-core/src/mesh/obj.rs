//! Wavefront OBJ through `tobj`.

use std::io::Cursor;

use super::TriMesh;
use crate::math::Vector;

/// Parses an OBJ file: all objects/groups merged in file order, polygons fan-triangulated, one
/// vertex per distinct `v/vt/vn` triple in order of first use (as chai3d, and so AMBF, does).
/// Materials are not loaded (the `.mtl` file need not exist).
pub(super) fn parse(bytes: &[u8]) -> Result<TriMesh, String> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) =
        tobj::load_obj_buf(
            &mut Cursor::new(bytes),
            &options,
            |_| Ok(Default::default()),
        )
        .map_err(|e| format!("OBJ: {e}"))?;
    let mut mesh = TriMesh::default();
    for model in &models {
        let m = &model.mesh;
        let first = u32::try_from(mesh.vertices.len())
            .map_err(|_| format!("OBJ: more than {} vertices", u32::MAX))?;
        if m.positions.len() % 3 != 0 || m.indices.len() % 3 != 0 {
            return Err(format!(
                "OBJ object {:?}: ragged position/index arrays",
                model.name
            ));
        }
        let count = (m.positions.len() / 3) as u64;
        mesh.vertices.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vector::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
        );
        for (t, tri) in m.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| u64::from(i) >= count) {
                return Err(format!(
                    "OBJ object {:?} triangle {t}: vertex index {bad} >= {count}",
                    model.name
                ));
            }
            let shifted = |i: u32| {
                first
                    .checked_add(i)
                    .ok_or_else(|| format!("OBJ: more than {} vertices", u32::MAX))
            };
            mesh.triangles
                .push([shifted(tri[0])?, shifted(tri[1])?, shifted(tri[2])?]);
        }
    }
    Ok(mesh)
}
