//! The closed, outward-wound triangle mesh of a box's surface, each face a grid of nodes: the
//! shape of the thesis's `Cheese.STL` sponge (a hollow box) built in memory, for scenes and
//! benchmarks that cannot ship the thesis's mesh.

use crate::ModelError;
use crate::math::Vector;

/// A closed triangle mesh of a box surface, outward-wound, and which triangles form its top.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSurface {
    /// Node positions (m).
    pub vertices: Vec<Vector>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Indices into `triangles` of the top (+z) face's triangles.
    pub top_triangles: Vec<usize>,
    /// Indices into `vertices` of the top face's nodes.
    pub top_nodes: Vec<usize>,
}

/// Largest node count along one edge: 64 keeps a box under 25 000 surface nodes.
pub const MAX_BOX_COUNT: usize = 64;

/// The surface of the box `[min_corner, min_corner + size]` with `counts` nodes along x, y, z
/// (each ≥ 2, ≤ [`MAX_BOX_COUNT`]): every face is the grid of the nodes on it, each grid cell split
/// into two triangles along alternating diagonals (a checkerboard, so no face has a preferred
/// direction, as Blender's "triangulate" of a subdivided cube gives).
pub fn box_surface(min_corner: Vector, size: Vector, counts: [usize; 3]) -> Result<BoxSurface, ModelError> {
    if counts.iter().any(|&n| !(2..=MAX_BOX_COUNT).contains(&n)) {
        return Err(ModelError::new("box surface", "counts", format!("each in 2..={MAX_BOX_COUNT}, got {counts:?}")));
    }
    if !(size.x > 0.0 && size.y > 0.0 && size.z > 0.0 && size.is_finite() && min_corner.is_finite()) {
        return Err(ModelError::new("box surface", "size", format!("must be finite and > 0, got {size:?}")));
    }
    let [nx, ny, nz] = counts;
    let on_surface =
        |i: usize, j: usize, k: usize| i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1;
    let mut index = vec![u32::MAX; nx * ny * nz];
    let mut vertices = Vec::new();
    let mut top_nodes = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if on_surface(i, j, k) {
                    index[(k * ny + j) * nx + i] = vertices.len() as u32;
                    if k == nz - 1 {
                        top_nodes.push(vertices.len());
                    }
                    let f = |c: usize, n: usize| c as f64 / (n - 1) as f64;
                    vertices.push(min_corner + size * Vector::new(f(i, nx), f(j, ny), f(k, nz)));
                }
            }
        }
    }
    let node = |c: [usize; 3]| index[(c[2] * ny + c[1]) * nx + c[0]];
    let mut triangles = Vec::new();
    let mut top_triangles = Vec::new();
    // Each face: the axis it is normal to, which side, and its two in-plane axes (u, v) ordered so
    // that u × v points outward on the max side; the min side reverses the winding.
    for (axis, u, v) in [(0usize, 1usize, 2usize), (1, 2, 0), (2, 0, 1)] {
        for max_side in [false, true] {
            let fixed = if max_side { counts[axis] - 1 } else { 0 };
            for a in 0..counts[u] - 1 {
                for b in 0..counts[v] - 1 {
                    let corner = |da: usize, db: usize| {
                        let mut c = [0; 3];
                        c[axis] = fixed;
                        c[u] = a + da;
                        c[v] = b + db;
                        node(c)
                    };
                    let (p00, p10, p11, p01) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
                    let quad = if (a + b) % 2 == 0 {
                        [[p00, p10, p11], [p00, p11, p01]]
                    } else {
                        [[p00, p10, p01], [p10, p11, p01]]
                    };
                    for t in quad {
                        let t = if max_side { t } else { [t[0], t[2], t[1]] };
                        if axis == 2 && max_side {
                            top_triangles.push(triangles.len());
                        }
                        triangles.push(t);
                    }
                }
            }
        }
    }
    Ok(BoxSurface { vertices, triangles, top_triangles, top_nodes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn thesis_coarse() -> BoxSurface {
        box_surface(Vector::ZERO, Vector::new(1.228, 1.228, 0.426), [9, 9, 5]).unwrap()
    }

    #[test]
    fn node_and_triangle_counts_are_those_of_a_box_surface() {
        let s = thesis_coarse();
        // All lattice nodes minus the interior ones: 405 − 7·7·3.
        assert_eq!(s.vertices.len(), 9 * 9 * 5 - 7 * 7 * 3);
        // Two triangles per grid cell of the six faces.
        assert_eq!(s.triangles.len(), 2 * (2 * 8 * 8 + 4 * 8 * 4));
        assert_eq!(s.top_nodes.len(), 81);
        assert_eq!(s.top_triangles.len(), 128);
    }

    #[test]
    fn surface_is_closed_and_consistently_wound() {
        let s = thesis_coarse();
        // Closed and oriented: each directed edge occurs exactly once and its reverse once.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &s.triangles {
            for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *directed.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "edge {a}-{b} used {n} times in one direction");
            assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}-{b} has no opposite");
        }
        // Euler characteristic of a sphere: V − E + F = 2.
        let (v, e, f) = (s.vertices.len() as i64, directed.len() as i64 / 2, s.triangles.len() as i64);
        assert_eq!(v - e + f, 2);
    }

    #[test]
    fn every_triangle_faces_outward_and_the_volume_is_the_box() {
        let s = thesis_coarse();
        let centre = Vector::new(0.614, 0.614, 0.213);
        let mut volume = 0.0;
        for t in &s.triangles {
            let [a, b, c] = t.map(|i| s.vertices[i as usize]);
            let normal = (b - a).cross(c - a);
            assert!(normal.dot((a + b + c) / 3.0 - centre) > 0.0, "triangle {t:?} faces inward");
            volume += a.dot(b.cross(c)) / 6.0;
        }
        // Divergence theorem; only f64 round-off separates it from the box's volume.
        assert!((volume - 1.228 * 1.228 * 0.426).abs() < 1e-12, "volume {volume}");
    }

    #[test]
    fn bad_counts_and_sizes_are_errors() {
        assert!(box_surface(Vector::ZERO, Vector::ONE, [1, 2, 2]).is_err());
        assert!(box_surface(Vector::ZERO, Vector::ONE, [2, 2, MAX_BOX_COUNT + 1]).is_err());
        assert!(box_surface(Vector::ZERO, Vector::new(1.0, 0.0, 1.0), [2, 2, 2]).is_err());
        assert!(box_surface(Vector::ZERO, Vector::new(1.0, f64::NAN, 1.0), [2, 2, 2]).is_err());
    }
}
