//! Foxglove scene entities: rigid collision shapes in their body frames, soft-body surfaces in
//! the world frame.

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, Point3, Pose as FgPose, Quaternion, SceneEntity, SpherePrimitive,
    Timestamp, TriangleListPrimitive, Vector3,
};
use sim_core::math::{Pose, Rotation, Vector};
use sim_core::model::{Axis, BodyKind, RigidBodyDesc, Shape, SoftBodyModel};
use sim_core::soft::SoftState;

/// Entity ids of soft bodies are this prefix plus the soft body's name (rigid ones: the body name).
pub const SOFT_BODY_PREFIX: &str = "soft/";

/// Half the side of the square drawn for an infinite plane (m): larger than any probesim scene.
const PLANE_HALF_SIDE: f64 = 1.0;

pub(crate) fn timestamp(t_ns: u64) -> Timestamp {
    Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

fn vector3(v: Vector) -> Vector3 {
    Vector3 { x: v.x, y: v.y, z: v.z }
}

fn point3(v: Vector) -> Point3 {
    Point3 { x: v.x, y: v.y, z: v.z }
}

pub(crate) fn quaternion(r: Rotation) -> Quaternion {
    Quaternion { x: r.x, y: r.y, z: r.z, w: r.w }
}

fn pose(p: Pose) -> FgPose {
    FgPose { position: Some(vector3(p.translation)), orientation: Some(quaternion(p.rotation)) }
}

fn color(kind: BodyKind) -> Color {
    match kind {
        BodyKind::Static => Color { r: 0.55, g: 0.55, b: 0.6, a: 1.0 },
        BodyKind::Kinematic => Color { r: 0.3, g: 0.5, b: 0.9, a: 1.0 },
        BodyKind::Dynamic => Color { r: 0.9, g: 0.6, b: 0.2, a: 1.0 },
    }
}

/// Foxglove cylinders and cones are built along local z; ours along `axis`.
fn along(axis: Axis) -> Rotation {
    match axis {
        Axis::X => Rotation::from_rotation_arc(Vector::Z, Vector::X),
        Axis::Y => Rotation::from_rotation_arc(Vector::Z, Vector::Y),
        Axis::Z => Rotation::IDENTITY,
    }
}

fn triangle_list(
    at: Pose,
    vertices: impl Iterator<Item = Vector>,
    triangles: &[[u32; 3]],
    c: Color,
) -> TriangleListPrimitive {
    TriangleListPrimitive {
        pose: Some(pose(at)),
        points: vertices.map(point3).collect(),
        color: Some(c),
        colors: Vec::new(),
        indices: triangles.iter().flatten().copied().collect(),
    }
}

/// The entity drawing a rigid body's colliders, in the body's frame (`frame_id` = body name,
/// frame-locked so it follows `/tf`); `None` for a body without colliders.
pub fn rigid_entity(body: &RigidBodyDesc, t_ns: u64) -> Option<SceneEntity> {
    if body.colliders.is_empty() {
        return None;
    }
    let c = color(body.kind);
    let mut e = SceneEntity {
        timestamp: Some(timestamp(t_ns)),
        frame_id: body.name.clone(),
        id: body.name.clone(),
        frame_locked: true,
        ..SceneEntity::default()
    };
    for collider in &body.colliders {
        let at = collider.local_pose;
        match &collider.shape {
            Shape::Box { half_extents } => e.cubes.push(CubePrimitive {
                pose: Some(pose(at)),
                size: Some(vector3(*half_extents * 2.0)),
                color: Some(c),
            }),
            Shape::Sphere { radius } => e.spheres.push(SpherePrimitive {
                pose: Some(pose(at)),
                size: Some(vector3(Vector::splat(2.0 * radius))),
                color: Some(c),
            }),
            Shape::Cylinder { radius, half_height, axis } | Shape::Cone { radius, half_height, axis } => {
                let apex = matches!(collider.shape, Shape::Cone { .. });
                e.cylinders.push(CylinderPrimitive {
                    pose: Some(pose(at * along(*axis))),
                    size: Some(Vector3 { x: 2.0 * radius, y: 2.0 * radius, z: 2.0 * half_height }),
                    bottom_scale: 1.0,
                    top_scale: if apex { 0.0 } else { 1.0 },
                    color: Some(c),
                });
            }
            Shape::Capsule { radius, half_height, axis } => {
                let frame = at * along(*axis);
                e.cylinders.push(CylinderPrimitive {
                    pose: Some(pose(frame)),
                    size: Some(Vector3 { x: 2.0 * radius, y: 2.0 * radius, z: 2.0 * half_height }),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: Some(c),
                });
                for end in [-half_height, *half_height] {
                    e.spheres.push(SpherePrimitive {
                        pose: Some(pose(frame * Pose::from_translation(Vector::new(0.0, 0.0, end)))),
                        size: Some(vector3(Vector::splat(2.0 * radius))),
                        color: Some(c),
                    });
                }
            }
            Shape::Plane { normal } => {
                let frame = at * Pose::from_rotation(Rotation::from_rotation_arc(Vector::Z, normal.normalize()));
                let s = PLANE_HALF_SIDE;
                let corners = [
                    Vector::new(-s, -s, 0.0),
                    Vector::new(s, -s, 0.0),
                    Vector::new(s, s, 0.0),
                    Vector::new(-s, s, 0.0),
                ];
                e.triangles.push(triangle_list(frame, corners.into_iter(), &[[0, 1, 2], [0, 2, 3]], c));
            }
            Shape::Mesh(mesh) => e.triangles.push(triangle_list(at, mesh.vertices.iter().copied(), &mesh.triangles, c)),
        }
    }
    Some(e)
}

/// The entity drawing a soft body's surface triangles at its current node positions (world
/// frame); `None` for a soft body without surface triangles.
pub fn soft_entity(model: &SoftBodyModel, state: &SoftState, t_ns: u64) -> Option<SceneEntity> {
    if model.desc.triangles.is_empty() {
        return None;
    }
    let c = Color { r: 0.95, g: 0.85, b: 0.3, a: 0.9 };
    Some(SceneEntity {
        timestamp: Some(timestamp(t_ns)),
        frame_id: "world".into(),
        id: format!("{SOFT_BODY_PREFIX}{}", model.desc.name),
        triangles: vec![triangle_list(Pose::IDENTITY, state.positions.iter().copied(), &model.desc.triangles, c)],
        ..SceneEntity::default()
    })
}
