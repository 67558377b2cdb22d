//! Wavefront OBJ through `tobj`.

use std::io::Cursor;

use super::TriMesh;
use crate::math::Vector;

/// Parses an OBJ file: all objects/groups merged in file order, polygons fan-triangulated, one
/// vertex per distinct `v/vt/vn` triple in order of first use (as chai3d, and so AMBF, does).
/// Materials are not loaded (the `.mtl` file need not exist).
pub(super) fn parse(bytes: &[u8]) -> Result<TriMesh, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("OBJ: not UTF-8 text: {e}"))?;
    check_face_indices(text)?;
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let (models, _materials) = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| Ok(Default::default()))
        .map_err(|e| format!("OBJ: {e}"))?;
    let mut mesh = TriMesh::default();
    for model in &models {
        let m = &model.mesh;
        let first = u32::try_from(mesh.vertices.len()).map_err(|_| format!("OBJ: more than {} vertices", u32::MAX))?;
        if m.positions.len() % 3 != 0 || m.indices.len() % 3 != 0 {
            return Err(format!("OBJ object {:?}: ragged position/index arrays", model.name));
        }
        let count = (m.positions.len() / 3) as u64;
        mesh.vertices.extend(
            m.positions.chunks_exact(3).map(|p| Vector::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
        );
        for (t, tri) in m.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| u64::from(i) >= count) {
                return Err(format!("OBJ object {:?} triangle {t}: vertex index {bad} >= {count}", model.name));
            }
            let shifted = |i: u32| first.checked_add(i).ok_or_else(|| format!("OBJ: more than {} vertices", u32::MAX));
            mesh.triangles.push([shifted(tri[0])?, shifted(tri[1])?, shifted(tri[2])?]);
        }
    }
    Ok(mesh)
}

/// Rejects face corners whose `v/vt/vn` indices point outside the file.
///
/// tobj turns an out-of-range negative (relative) index or a huge positive one into an index
/// near `usize::MAX` and then multiplies it, which overflows (a panic in debug builds). This
/// pass mirrors tobj's tokenising (whitespace-separated words, `/`-separated indices) and
/// stops such files first: a positive index must be at most the file's count of that kind, a
/// negative one at most the count so far, and 0 is never valid.
fn check_face_indices(text: &str) -> Result<(), String> {
    const KINDS: [&str; 3] = ["v", "vt", "vn"];
    let mut total = [0i64; 3];
    for line in text.lines() {
        if let Some(k) = line.split_whitespace().next().and_then(|w| KINDS.iter().position(|&k| k == w)) {
            total[k] += 1;
        }
    }
    let mut so_far = [0i64; 3];
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some(w) => {
                if let Some(k) = KINDS.iter().position(|&k| k == w) {
                    so_far[k] += 1;
                    continue;
                }
                if w != "f" && w != "l" {
                    continue;
                }
            }
            None => continue,
        }
        for corner in words {
            for (k, field) in corner.split('/').enumerate().take(3) {
                let Ok(i) = field.parse::<i64>() else {
                    continue; // empty (`v//vn`) or not a number: tobj handles or rejects it
                };
                let ok = if i > 0 { i <= total[k] } else { i < 0 && -i <= so_far[k] };
                if !ok {
                    return Err(format!(
                        "OBJ line {}: face corner {corner:?}: {} index {i} out of range \
                         (the file has {} {} entries, {} before this line)",
                        n + 1,
                        KINDS[k],
                        total[k],
                        KINDS[k],
                        so_far[k]
                    ));
                }
            }
        }
    }
    Ok(())
}
