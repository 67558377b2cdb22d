//! Contact clusters of a soft body (Bullet's `generateClusters(0)` on a surface mesh): one per
//! triangle, a rigid group of its three nodes with the mass, centre of mass and inertia Bullet's
//! `initializeClusters` gives it.

use crate::math::{Matrix, Vector};
use crate::model::SoftBodyDesc;

/// Mass Bullet gives a pinned node inside a cluster (`BT_LARGE_FLOAT`): the cluster then barely
/// moves, as a pinned node does not.
const PINNED_NODE_MASS: f64 = 1e30;

/// One triangle cluster, precomputed at its rest shape.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ClusterModel {
    /// The triangle's nodes, in face order.
    pub nodes: [u32; 3],
    /// Node masses inside the cluster (kg; pinned nodes get [`PINNED_NODE_MASS`]).
    pub masses: [f64; 3],
    /// 1 / Σ masses.
    pub inv_mass: f64,
    /// Inverse inertia about the rest centre of mass, in the axes of the rest triangle's
    /// [`triangle_frame`]: with F that frame now, the world inverse inertia is F·I⁻¹·Fᵀ
    /// (Bullet's R·I₀⁻¹·Rᵀ with R the rotation from the rest triangle's frame to the current one).
    pub local_inv_inertia: Matrix,
    /// Whether a node is pinned (Bullet does not collide such clusters with static bodies).
    pub contains_anchor: bool,
}

/// Orthonormal frame of triangle abc, or `None` for a degenerate (collinear) one.
pub(crate) fn triangle_frame(a: Vector, b: Vector, c: Vector) -> Option<Matrix> {
    let e1 = b - a;
    let n = e1.cross(c - a);
    let (l1, ln) = (e1.length(), n.length());
    // A triangle whose area is below 1e-12 of its first edge squared is a sliver: its normal is
    // round-off, and so would be its rotation.
    if !(l1 > 0.0 && ln > 1e-12 * l1 * l1) {
        return None;
    }
    let (e1, n) = (e1 / l1, n / ln);
    Some(Matrix::from_cols(e1, n.cross(e1), n))
}

/// Smallest area / (longest edge)² of a triangle that gets a cluster: 0.05 is a triangle whose
/// height is a tenth of its longest edge (an equilateral one has 0.43, the sponge grids' cells
/// 0.2). A thinner cluster's inverse inertia about its long axis, ∝ 1/(m·width²), makes its
/// contact impulses spin it: `Cheese.STL`'s internal sliver faces (0.002–0.006, 1–5 mm wide)
/// sent the sponge to 172 m/s within 60 ms of touching a floor. Bullet would build them; their
/// nodes keep their other faces' clusters here.
const MIN_CLUSTER_ASPECT: f64 = 0.05;

fn is_sliver(x: [Vector; 3]) -> bool {
    let area = (x[1] - x[0]).cross(x[2] - x[0]).length() / 2.0;
    let longest =
        (x[1] - x[0]).length_squared().max((x[2] - x[1]).length_squared()).max((x[0] - x[2]).length_squared());
    area < MIN_CLUSTER_ASPECT * longest
}

/// One cluster per triangle of `desc`, except degenerate and sliver triangles (see
/// [`MIN_CLUSTER_ASPECT`]).
pub(crate) fn face_clusters(desc: &SoftBodyDesc) -> Vec<ClusterModel> {
    let mut clusters = Vec::with_capacity(desc.triangles.len());
    for tri in &desc.triangles {
        let x = tri.map(|i| desc.nodes[i as usize]);
        let Some(rest_frame) = triangle_frame(x[0], x[1], x[2]) else { continue };
        if is_sliver(x) {
            continue;
        }
        let masses = tri.map(|i| {
            let m = desc.masses[i as usize];
            if m > 0.0 { m } else { PINNED_NODE_MASS }
        });
        let contains_anchor = tri.iter().any(|&i| desc.masses[i as usize] <= 0.0);
        let total: f64 = masses.iter().sum();
        let com = (x[0] * masses[0] + x[1] * masses[1] + x[2] * masses[2]) / total;
        // Point-mass inertia about the centre of mass, in the rest frame's axes (where it is
        // the same matrix Bullet inverts, rotated).
        let mut inertia = Matrix::ZERO;
        for (p, m) in x.iter().zip(&masses) {
            let k = rest_frame.transpose() * (*p - com);
            inertia += (Matrix::IDENTITY * k.length_squared() - outer(k, k)) * *m;
        }
        let det = inertia.determinant();
        if !(det.is_finite() && det > 0.0) {
            continue;
        }
        clusters.push(ClusterModel {
            nodes: *tri,
            masses,
            inv_mass: 1.0 / total,
            local_inv_inertia: inertia.inverse(),
            contains_anchor,
        });
    }
    clusters
}

/// a bᵀ.
pub(crate) fn outer(a: Vector, b: Vector) -> Matrix {
    Matrix::from_cols(a * b.x, a * b.y, a * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_cluster_has_the_rigid_inertia_of_its_three_nodes() {
        // Equilateral triangle of side s, three masses m: about the centroid, the in-plane
        // moments are m s²/2 each and the normal one m s² (perpendicular axis theorem).
        let (s, m) = (0.3, 0.04);
        let h = s * 3f64.sqrt() / 2.0;
        let nodes = vec![Vector::ZERO, Vector::new(s, 0.0, 0.0), Vector::new(s / 2.0, h, 0.0)];
        let desc = SoftBodyDesc::from_mesh("t", nodes, vec![[0, 1, 2]], 3.0 * m);
        let c = &face_clusters(&desc)[0];
        let inertia = c.local_inv_inertia.inverse();
        let expected = [m * s * s / 2.0, m * s * s / 2.0, m * s * s];
        for (axis, want) in expected.iter().enumerate() {
            // Exact arithmetic up to round-off of a 3 × 3 inverse (condition number 2).
            assert!((inertia.col(axis)[axis] - want).abs() < 1e-12, "axis {axis}: {inertia}");
        }
        // One division of a sum of three equal masses: exact to round-off (1e-15 relative).
        assert!((c.inv_mass - 1.0 / (3.0 * m)).abs() < 1e-12);
    }

    #[test]
    fn collinear_and_sliver_triangles_get_no_cluster() {
        // [0, 1, 2] is collinear, [0, 1, 4] has aspect 0.045 (height 0.09 on a unit edge), just
        // under the limit, [0, 1, 3] is a right triangle (0.25).
        let nodes = vec![Vector::ZERO, Vector::X, Vector::X * 2.0, Vector::Y, Vector::new(0.5, 0.09, 0.0)];
        let desc = SoftBodyDesc::from_mesh("t", nodes, vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]], 1.0);
        let clusters = face_clusters(&desc);
        assert_eq!(clusters.len(), 1);
        assert_eq!(clusters[0].nodes, [0, 1, 3]);
    }
}
