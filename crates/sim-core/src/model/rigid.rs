//! Rigid bodies and their collision shapes, as described in a [`Model`](super::Model).

use crate::error::ModelError;
use crate::math::{Pose, Vector};
use std::sync::Arc;

/// How a rigid body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// Never moves (mass 0 in AMBF files).
    Static,
    /// Moved by the user through target poses; pushes everything, is pushed by nothing.
    Kinematic,
    /// Moved by forces, contacts and joints.
    Dynamic,
}

/// An axis of a body's local frame (cylinders, capsules and cones are built along it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Local X.
    X,
    /// Local Y.
    Y,
    /// Local Z.
    Z,
}

/// A triangle mesh collision shape (vertices in the body frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshShape {
    /// Vertex positions in the body frame (m).
    pub vertices: Vec<Vector>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// A collision shape in the body frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with the given half extents (m).
    Box {
        /// Half extents along local x, y, z (m).
        half_extents: Vector,
    },
    /// A sphere (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along `axis`.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half of the height (m).
        half_height: f64,
        /// The cylinder's axis.
        axis: Axis,
    },
    /// A capsule (cylinder with hemispherical caps) along `axis`.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half of the length of the cylindrical part (m).
        half_height: f64,
        /// The capsule's axis.
        axis: Axis,
    },
    /// A cone along `axis`, apex towards +axis.
    Cone {
        /// Base radius (m).
        radius: f64,
        /// Half of the height (m).
        half_height: f64,
        /// The cone's axis.
        axis: Axis,
    },
    /// An infinite plane through the body origin; solid below, free on the side `normal` points to.
    Plane {
        /// Outward unit normal in the body frame.
        normal: Vector,
    },
    /// A triangle mesh (static and kinematic bodies use it as is; dynamic bodies its convex hull).
    Mesh(Arc<MeshShape>),
}

impl Shape {
    /// Volume of the shape (m³); planes have none and meshes use their enclosed volume.
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box { half_extents: h } => 8.0 * h.x * h.y * h.z,
            Shape::Sphere { radius: r } => 4.0 / 3.0 * PI * r.powi(3),
            Shape::Cylinder { radius: r, half_height: h, .. } => PI * r * r * 2.0 * h,
            Shape::Capsule { radius: r, half_height: h, .. } => PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r.powi(3),
            Shape::Cone { radius: r, half_height: h, .. } => PI * r * r * 2.0 * h / 3.0,
            Shape::Plane { .. } => 0.0,
            Shape::Mesh(m) => mesh_volume(m).abs(),
        }
    }

    fn validate(&self, owner: &str) -> Result<(), ModelError> {
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ModelError::new(owner, field, format!("must be a positive finite length, got {v}")))
            }
        };
        match self {
            Shape::Box { half_extents: h } => {
                positive("geometry.x", h.x)?;
                positive("geometry.y", h.y)?;
                positive("geometry.z", h.z)
            }
            Shape::Sphere { radius } => positive("geometry.radius", *radius),
            Shape::Cylinder { radius, half_height, .. }
            | Shape::Capsule { radius, half_height, .. }
            | Shape::Cone { radius, half_height, .. } => {
                positive("geometry.radius", *radius)?;
                positive("geometry.height", *half_height)
            }
            Shape::Plane { normal } => {
                if normal.is_finite() && normal.length() > 1e-9 {
                    Ok(())
                } else {
                    Err(ModelError::new(owner, "geometry.normal", "must be a finite non-zero vector"))
                }
            }
            Shape::Mesh(m) => {
                if m.triangles.is_empty() {
                    return Err(ModelError::new(owner, "mesh", "has no triangles"));
                }
                if let Some(i) = m.vertices.iter().position(|v| !v.is_finite()) {
                    return Err(ModelError::new(owner, "mesh", format!("vertex {i} is not finite")));
                }
                let n = m.vertices.len() as u32;
                if let Some(t) = m.triangles.iter().position(|t| t.iter().any(|&i| i >= n)) {
                    return Err(ModelError::new(owner, "mesh", format!("triangle {t} indexes a missing vertex")));
                }
                Ok(())
            }
        }
    }
}

/// Signed volume enclosed by a triangle mesh (divergence theorem), m³.
pub(crate) fn mesh_volume(m: &MeshShape) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// One collision shape attached to a rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct ColliderDesc {
    /// The shape, in the collider frame.
    pub shape: Shape,
    /// The collider frame in the body frame.
    pub local_pose: Pose,
    /// Coulomb friction coefficient (AMBF `friction.static`).
    pub friction: f64,
    /// Restitution coefficient in [0, 1].
    pub restitution: f64,
    /// Bit mask of the collision groups this collider belongs to and collides with (AMBF
    /// `collision groups`); colliders sharing no bit do not collide. `u32::MAX` = all.
    pub groups: u32,
}

impl ColliderDesc {
    /// A collider with `shape`, friction 0.5, no restitution, in every collision group.
    pub fn new(shape: Shape) -> Self {
        Self { shape, local_pose: Pose::IDENTITY, friction: 0.5, restitution: 0.0, groups: u32::MAX }
    }
    /// A sphere collider of `radius` (m).
    pub fn ball(radius: f64) -> Self {
        Self::new(Shape::Sphere { radius })
    }
    /// A box collider with half extents (m).
    pub fn cuboid(hx: f64, hy: f64, hz: f64) -> Self {
        Self::new(Shape::Box { half_extents: Vector::new(hx, hy, hz) })
    }
    /// Sets the friction coefficient.
    pub fn friction(mut self, friction: f64) -> Self {
        self.friction = friction;
        self
    }
    /// Sets the restitution coefficient.
    pub fn restitution(mut self, restitution: f64) -> Self {
        self.restitution = restitution;
        self
    }
    /// Places the collider in the body frame.
    pub fn local_pose(mut self, pose: Pose) -> Self {
        self.local_pose = pose;
        self
    }
    /// Sets the collision group mask.
    pub fn groups(mut self, groups: u32) -> Self {
        self.groups = groups;
        self
    }
}

/// A rigid body: how it moves, where it starts, its mass properties and its colliders.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBodyDesc {
    /// Unique name (AMBF `name`).
    pub name: String,
    /// Static, kinematic or dynamic.
    pub kind: BodyKind,
    /// Initial pose of the body frame in the world.
    pub pose: Pose,
    /// Initial linear velocity (m/s, world frame).
    pub linear_velocity: Vector,
    /// Collision shapes.
    pub colliders: Vec<ColliderDesc>,
    /// Mass (kg); `None` computes it from the colliders with a density of 1000 kg/m³.
    pub mass: Option<f64>,
    /// Principal inertia (kg·m²) about the centre of mass; `None` computes it from the colliders.
    pub inertia: Option<Vector>,
    /// Centre of mass in the body frame (AMBF `inertial offset`); `None` uses the colliders'.
    pub center_of_mass: Option<Vector>,
    /// Linear velocity damping (1/s).
    pub linear_damping: f64,
    /// Angular velocity damping (1/s).
    pub angular_damping: f64,
    /// Whether gravity acts on this body.
    pub gravity: bool,
}

impl RigidBodyDesc {
    fn new(name: impl Into<String>, kind: BodyKind) -> Self {
        Self {
            name: name.into(),
            kind,
            pose: Pose::IDENTITY,
            linear_velocity: Vector::ZERO,
            colliders: Vec::new(),
            mass: None,
            inertia: None,
            center_of_mass: None,
            linear_damping: 0.0,
            angular_damping: 0.0,
            gravity: true,
        }
    }
    /// A dynamic body named `name`.
    pub fn dynamic(name: impl Into<String>) -> Self {
        Self::new(name, BodyKind::Dynamic)
    }
    /// A static body named `name`.
    pub fn fixed(name: impl Into<String>) -> Self {
        Self::new(name, BodyKind::Static)
    }
    /// A kinematic (position-driven) body named `name`.
    pub fn kinematic(name: impl Into<String>) -> Self {
        Self::new(name, BodyKind::Kinematic)
    }
    /// Sets the initial position (m, world frame).
    pub fn translation(mut self, t: Vector) -> Self {
        self.pose.translation = t;
        self
    }
    /// Sets the initial pose.
    pub fn pose(mut self, pose: Pose) -> Self {
        self.pose = pose;
        self
    }
    /// Sets the initial linear velocity (m/s).
    pub fn linear_velocity(mut self, v: Vector) -> Self {
        self.linear_velocity = v;
        self
    }
    /// Adds a collider.
    pub fn collider(mut self, c: ColliderDesc) -> Self {
        self.colliders.push(c);
        self
    }
    /// Sets the mass (kg).
    pub fn mass(mut self, mass: f64) -> Self {
        self.mass = Some(mass);
        self
    }
    /// Sets the principal inertia (kg·m²).
    pub fn inertia(mut self, inertia: Vector) -> Self {
        self.inertia = Some(inertia);
        self
    }
    /// Sets linear and angular damping (1/s).
    pub fn damping(mut self, linear: f64, angular: f64) -> Self {
        self.linear_damping = linear;
        self.angular_damping = angular;
        self
    }
    /// Enables or disables gravity on this body.
    pub fn gravity(mut self, on: bool) -> Self {
        self.gravity = on;
        self
    }

    pub(crate) fn validate(&self) -> Result<(), ModelError> {
        let owner = format!("body \"{}\"", self.name);
        let finite_pose = self.pose.translation.is_finite() && self.pose.rotation.is_finite();
        if !finite_pose {
            return Err(ModelError::new(&owner, "location", "pose is not finite"));
        }
        if !self.linear_velocity.is_finite() {
            return Err(ModelError::new(&owner, "velocity", "is not finite"));
        }
        if let Some(m) = self.mass
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(ModelError::new(&owner, "mass", format!("must be finite and >= 0, got {m}")));
        }
        if self.kind == BodyKind::Dynamic {
            if self.mass == Some(0.0) {
                return Err(ModelError::new(&owner, "mass", "a dynamic body needs a positive mass"));
            }
            if self.mass.is_none() && self.colliders.iter().all(|c| c.shape.volume() <= 0.0) {
                return Err(ModelError::new(
                    &owner,
                    "mass",
                    "no mass given and no collider with a volume to derive it from",
                ));
            }
        }
        if let Some(i) = self.inertia
            && !(i.is_finite() && i.min_element() > 0.0)
        {
            return Err(ModelError::new(&owner, "inertia", format!("must be finite and positive, got {i:?}")));
        }
        if let Some(c) = self.center_of_mass
            && !c.is_finite()
        {
            return Err(ModelError::new(&owner, "inertial offset", "is not finite"));
        }
        for (field, v) in [("damping.linear", self.linear_damping), ("damping.angular", self.angular_damping)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::new(&owner, field, format!("must be finite and >= 0, got {v}")));
            }
        }
        for c in &self.colliders {
            c.shape.validate(&owner)?;
            if !(c.friction.is_finite() && c.friction >= 0.0) {
                return Err(ModelError::new(
                    &owner,
                    "friction",
                    format!("must be finite and >= 0, got {}", c.friction),
                ));
            }
            if !(c.restitution.is_finite() && (0.0..=1.0).contains(&c.restitution)) {
                return Err(ModelError::new(
                    &owner,
                    "restitution",
                    format!("must be in [0, 1], got {}", c.restitution),
                ));
            }
            if !(c.local_pose.translation.is_finite() && c.local_pose.rotation.is_finite()) {
                return Err(ModelError::new(&owner, "collision offset", "is not finite"));
            }
        }
        Ok(())
    }
}
