//! A small, bounds-checked reader for the mesh chunks of Autodesk 3DS files.
//!
//! The only 3DS parser on crates.io found (`ds3` 0.1.0) is a single first release by one
//! author; the simulator needs only the geometry and a no-panic guarantee on any input, which
//! a reader this small gives more cheaply than auditing a dependency. It reads:
//! main `0x4D4D` → editor `0x3D3D` → object `0x4000` (NUL-terminated name) → triangle mesh
//! `0x4100` → vertices `0x4110`, faces `0x4120`, local axis `0x4160`. All other chunks
//! (materials, keyframes, UVs, smoothing groups, ...) are skipped by their length. Every length
//! and count is checked against the bytes that remain in its parent chunk, so a truncated or
//! malicious file gives an error, never a panic or an oversized allocation.
//!
//! # The local-axis matrix (0x4160) is not applied
//!
//! Vertices in a 3DS file are stored already transformed by the object's matrix (object
//! coordinates = the modeller's world), and 0x4160 records that matrix only so that an editor
//! can recover the pivot. Blender's exporter writes the vertices transformed by the object's
//! world matrix and then the same matrix as 0x4160; lib3ds (which chai3d, and therefore AMBF,
//! uses) stores it in `mesh->matrix`, and chai3d's `cLoadFile3DS` builds triangles from
//! `mesh->vertices` and never reads it. The thesis files agree: `test_normal/Cheese.3DS` has
//! the same bounding box as `Cheese.STL` (±0.6138 × ±0.6138 × ±0.2129 m) with an identity
//! matrix, while `shapes/Cheese_001.3DS` carries a uniform 1.41 scale in 0x4160 that is already
//! present in its vertices; applying it would scale that body twice. So the vertices are used
//! as stored, as AMBF does, and the matrix is only reported in [`Object3ds::local_axis`].

use super::TriMesh;
use crate::math::Vector;

const MAIN: u16 = 0x4D4D;
const EDITOR: u16 = 0x3D3D;
const OBJECT: u16 = 0x4000;
const TRIMESH: u16 = 0x4100;
const VERTICES: u16 = 0x4110;
const FACES: u16 = 0x4120;
const LOCAL_AXIS: u16 = 0x4160;
const HEADER: usize = 6;

/// One named triangle-mesh object of a 3DS file, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Object3ds {
    /// The object's name (Blender truncates it to 12 bytes).
    pub name: String,
    /// Vertex positions as stored (already in object/world coordinates).
    pub vertices: Vec<[f32; 3]>,
    /// Faces as vertex indices (the per-face flag word is dropped).
    pub faces: Vec<[u16; 3]>,
    /// The 0x4160 matrix: three axis columns (X, Y, Z) then the origin. Informational only.
    pub local_axis: Option<[[f32; 3]; 4]>,
}

/// Parses every triangle-mesh object of a 3DS file. Objects without a mesh (lights, cameras)
/// are skipped; an object whose faces index past its vertices is an error.
pub fn parse(bytes: &[u8]) -> Result<Vec<Object3ds>, String> {
    let mut top = Reader::new(bytes, 0, bytes.len());
    let main = top.chunk()?.ok_or("3DS: empty file")?;
    if main.id != MAIN {
        return Err(format!("3DS: first chunk is 0x{:04X}, not the main chunk 0x4D4D", main.id));
    }
    let mut objects = Vec::new();
    let mut in_main = main.body(bytes);
    while let Some(chunk) = in_main.chunk()? {
        if chunk.id == EDITOR {
            let mut in_editor = chunk.body(bytes);
            while let Some(chunk) = in_editor.chunk()? {
                if chunk.id == OBJECT {
                    objects.extend(read_object(bytes, &chunk)?);
                }
            }
        }
    }
    Ok(objects)
}

/// All objects' triangles in one mesh, in file order, with vertices converted to f64.
pub fn merge(objects: &[Object3ds]) -> TriMesh {
    let mut mesh = TriMesh::default();
    for object in objects {
        // At most 65535 vertices per object (u16 count), so this cannot overflow in practice;
        // saturate rather than panic on absurd object counts.
        let first = u32::try_from(mesh.vertices.len()).unwrap_or(u32::MAX);
        mesh.vertices
            .extend(object.vertices.iter().map(|v| Vector::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))));
        mesh.triangles.extend(object.faces.iter().map(|f| f.map(|i| first.saturating_add(u32::from(i)))));
    }
    mesh
}

fn read_object(bytes: &[u8], chunk: &Chunk) -> Result<Option<Object3ds>, String> {
    let mut r = chunk.body(bytes);
    let name = r.c_string().map_err(|e| format!("{e} (object name at byte {})", chunk.start))?;
    let mut object = None;
    while let Some(sub) = r.chunk()? {
        if sub.id == TRIMESH {
            object = Some(read_trimesh(bytes, &sub, name.clone())?);
        }
    }
    Ok(object)
}

fn read_trimesh(bytes: &[u8], chunk: &Chunk, name: String) -> Result<Object3ds, String> {
    let mut object = Object3ds { name, vertices: Vec::new(), faces: Vec::new(), local_axis: None };
    let mut r = chunk.body(bytes);
    while let Some(sub) = r.chunk()? {
        let mut body = sub.body(bytes);
        let context = |e: String| format!("{e} (chunk 0x{:04X} at byte {})", sub.id, sub.start);
        match sub.id {
            VERTICES => {
                let count = usize::from(body.u16().map_err(context)?);
                body.need(count * 12).map_err(context)?;
                object.vertices = (0..count).map(|_| body.vec3()).collect::<Result<_, _>>().map_err(context)?;
            }
            FACES => {
                let count = usize::from(body.u16().map_err(context)?);
                body.need(count * 8).map_err(context)?;
                object.faces = (0..count)
                    .map(|_| {
                        let face = [body.u16()?, body.u16()?, body.u16()?];
                        body.u16()?; // edge-visibility flags
                        Ok(face)
                    })
                    .collect::<Result<_, String>>()
                    .map_err(context)?;
            }
            LOCAL_AXIS => {
                let axis = [body.vec3(), body.vec3(), body.vec3(), body.vec3()];
                let [x, y, z, o] = axis.map(|a| a.map_err(context));
                object.local_axis = Some([x?, y?, z?, o?]);
            }
            _ => {}
        }
    }
    let vertex_count = object.vertices.len();
    for (f, face) in object.faces.iter().enumerate() {
        if let Some(&bad) = face.iter().find(|&&i| usize::from(i) >= vertex_count) {
            return Err(format!(
                "3DS object {:?} face {f}: vertex index {bad} >= vertex count {vertex_count}",
                object.name
            ));
        }
    }
    Ok(object)
}

/// A chunk header and the byte range of its body.
struct Chunk {
    id: u16,
    start: usize,
    body_start: usize,
    end: usize,
}

impl Chunk {
    fn body<'a>(&self, bytes: &'a [u8]) -> Reader<'a> {
        Reader::new(bytes, self.body_start, self.end)
    }
}

/// Reads little-endian values from `bytes[pos..end]`, never past `end`.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8], pos: usize, end: usize) -> Self {
        let end = end.min(bytes.len());
        Reader { bytes, pos: pos.min(end), end }
    }

    fn need(&self, n: usize) -> Result<(), String> {
        let left = self.end - self.pos;
        if n > left { Err(format!("3DS: need {n} bytes at byte {}, only {left} left", self.pos)) } else { Ok(()) }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        self.need(N)?;
        let mut out = [0u8; N];
        out.copy_from_slice(&self.bytes[self.pos..self.pos + N]);
        self.pos += N;
        Ok(out)
    }

    fn u16(&mut self) -> Result<u16, String> {
        self.take().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.take().map(u32::from_le_bytes)
    }

    fn vec3(&mut self) -> Result<[f32; 3], String> {
        Ok([f32::from_le_bytes(self.take()?), f32::from_le_bytes(self.take()?), f32::from_le_bytes(self.take()?)])
    }

    fn c_string(&mut self) -> Result<String, String> {
        let rest = &self.bytes[self.pos..self.end];
        let len =
            rest.iter().position(|&b| b == 0).ok_or_else(|| format!("3DS: unterminated name at byte {}", self.pos))?;
        let name = String::from_utf8_lossy(&rest[..len]).into_owned();
        self.pos += len + 1;
        Ok(name)
    }

    /// The next chunk header, or `None` at the end; the reader moves past the whole chunk.
    /// Fewer than 6 trailing bytes are padding some writers leave and are ignored.
    fn chunk(&mut self) -> Result<Option<Chunk>, String> {
        if self.end - self.pos < HEADER {
            self.pos = self.end;
            return Ok(None);
        }
        let start = self.pos;
        let id = self.u16()?;
        let len = self.u32()? as usize;
        let left = self.end - start;
        if len < HEADER || len > left {
            return Err(format!(
                "3DS: chunk 0x{id:04X} at byte {start} claims {len} bytes, but {left} remain \
                 in its parent (minimum 6)"
            ));
        }
        self.pos = start + len;
        Ok(Some(Chunk { id, start, body_start: start + HEADER, end: start + len }))
    }
}
