//! The rapier side of a [`State`](crate::state::State): building rapier sets from a
//! [`Model`], driving motors and kinematic bodies, and reading joints and contacts back.

use crate::math::{Pose, Rotation, Vector};
use crate::model::{Axis, BodyId, BodyKind, JointDesc, JointKind, Model, RigidBodyDesc, Shape};
use rapier3d_f64::prelude::*;

/// A collider as the soft-body contact stage sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ColliderRef {
    pub body: BodyId,
    pub handle: ColliderHandle,
    pub friction: f64,
    pub dynamic: bool,
}

/// rapier's world plus the mapping from our typed ids to rapier handles.
pub(crate) struct RigidWorld {
    pub world: PhysicsWorld,
    pub bodies: Vec<RigidBodyHandle>,
    pub colliders: Vec<ColliderRef>,
    pub joints: Vec<ImpulseJointHandle>,
}

fn axis_rotation(axis: Axis) -> Rotation {
    // rapier builds cylinders, capsules and cones along local Y.
    match axis {
        Axis::Y => Rotation::IDENTITY,
        Axis::X => Rotation::from_rotation_z(-std::f64::consts::FRAC_PI_2),
        Axis::Z => Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
    }
}

fn collider_builder(shape: &Shape, dynamic: bool) -> (ColliderBuilder, Pose) {
    match shape {
        Shape::Box { half_extents: h } => (ColliderBuilder::cuboid(h.x, h.y, h.z), Pose::IDENTITY),
        Shape::Sphere { radius } => (ColliderBuilder::ball(*radius), Pose::IDENTITY),
        Shape::Cylinder { radius, half_height, axis } => {
            (ColliderBuilder::cylinder(*half_height, *radius), Pose::from_rotation(axis_rotation(*axis)))
        }
        Shape::Capsule { radius, half_height, axis } => {
            (ColliderBuilder::capsule_y(*half_height, *radius), Pose::from_rotation(axis_rotation(*axis)))
        }
        Shape::Cone { radius, half_height, axis } => {
            (ColliderBuilder::cone(*half_height, *radius), Pose::from_rotation(axis_rotation(*axis)))
        }
        Shape::Plane { normal } => {
            (ColliderBuilder::halfspace(rapier3d_f64::na::Unit::new_unchecked(normal.normalize())), Pose::IDENTITY)
        }
        Shape::Mesh(mesh) => {
            let b = if dynamic {
                ColliderBuilder::convex_hull(&mesh.vertices)
            } else {
                ColliderBuilder::trimesh(mesh.vertices.clone(), mesh.triangles.clone()).ok()
            };
            // Validation guarantees a non-empty finite mesh; a hull can still fail on flat input.
            (b.unwrap_or_else(|| ColliderBuilder::ball(1e-6)), Pose::IDENTITY)
        }
    }
}

fn body_builder(desc: &RigidBodyDesc) -> RigidBodyBuilder {
    let b = match desc.kind {
        BodyKind::Static => RigidBodyBuilder::fixed(),
        BodyKind::Kinematic => RigidBodyBuilder::kinematic_position_based(),
        BodyKind::Dynamic => RigidBodyBuilder::dynamic(),
    };
    b.pose(desc.pose)
        .linvel(desc.linear_velocity)
        .linear_damping(desc.linear_damping)
        .angular_damping(desc.angular_damping)
        .gravity_scale(if desc.gravity { 1.0 } else { 0.0 })
        // Sleeping would freeze a probe resting on tissue; determinism wants no heuristics either.
        .can_sleep(false)
}

fn free_axis(kind: JointKind) -> Option<JointAxis> {
    match kind {
        JointKind::Revolute => Some(JointAxis::AngX),
        JointKind::Prismatic => Some(JointAxis::LinX),
        JointKind::Fixed | JointKind::Ball => None,
    }
}

fn joint_builder(j: &JointDesc) -> GenericJoint {
    let mask = match j.kind {
        JointKind::Revolute => JointAxesMask::LOCKED_REVOLUTE_AXES,
        JointKind::Prismatic => JointAxesMask::LOCKED_PRISMATIC_AXES,
        JointKind::Fixed => JointAxesMask::LOCKED_FIXED_AXES,
        JointKind::Ball => JointAxesMask::LOCKED_SPHERICAL_AXES,
    };
    let mut b = GenericJointBuilder::new(mask)
        .local_anchor1(j.parent_anchor)
        .local_anchor2(j.child_anchor)
        .local_axis1(j.parent_axis.normalize())
        .local_axis2(j.child_axis.normalize())
        .contacts_enabled(false);
    if let Some((f1, f2)) = j.frames {
        b = b.local_frame1(Pose::from_parts(j.parent_anchor, f1)).local_frame2(Pose::from_parts(j.child_anchor, f2));
    }
    if let Some(axis) = free_axis(j.kind) {
        if let Some(lim) = j.limits {
            b = b.limits(axis, lim);
        }
        if let Some(m) = &j.motor {
            b = b
                .motor_model(axis, MotorModel::ForceBased)
                .motor_position(axis, m.target, m.stiffness, m.damping)
                .motor_max_force(axis, m.max_force);
        }
    }
    b.build()
}

impl RigidWorld {
    pub fn new(model: &Model) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = model.solver.gravity;
        let p = &mut world.integration_parameters;
        p.dt = model.solver.dt;
        p.num_solver_iterations = model.solver.rigid_substeps;
        p.contact_softness = SpringCoefficients::new(model.solver.contact_frequency, 1.0);
        p.static_contact_softness = SpringCoefficients::new(model.solver.contact_frequency, 1.0);
        // Millimetre-scale robotics: rapier's 5 mm slop would let the probe sink visibly.
        p.normalized_allowed_linear_error = 1e-5;
        p.normalized_prediction_distance = 0.002;
        p.contact_recycling = false;
        p.warmstart_joints = true;
        // Per-point Coulomb friction (rapier's default is a simplified manifold-level model).
        p.friction_model = FrictionModel::Coulomb;

        let mut bodies = Vec::with_capacity(model.bodies.len());
        let mut colliders = Vec::new();
        for (i, desc) in model.bodies.iter().enumerate() {
            let dynamic = desc.kind == BodyKind::Dynamic;
            let handle = world.bodies.insert(body_builder(desc));
            let total_volume: f64 = desc.colliders.iter().map(|c| c.shape.volume()).sum();
            for c in &desc.colliders {
                let (builder, shape_frame) = collider_builder(&c.shape, dynamic);
                // Distribute the given mass over colliders by volume; rapier derives inertia.
                let density = match desc.mass {
                    Some(m) if total_volume > 0.0 => m / total_volume,
                    Some(_) => 0.0,
                    None => 1000.0,
                };
                let group = Group::from_bits_truncate(c.groups);
                let collider = builder
                    .position(c.local_pose * shape_frame)
                    .friction(c.friction)
                    .friction_combine_rule(CoefficientCombineRule::Multiply)
                    .restitution(c.restitution)
                    .density(density)
                    .collision_groups(InteractionGroups::new(group, group, InteractionTestMode::And))
                    .build();
                let ch = world.colliders.insert_with_parent(collider, handle, &mut world.bodies);
                colliders.push(ColliderRef { body: BodyId(i), handle: ch, friction: c.friction, dynamic });
            }
            if dynamic {
                let rb = &mut world.bodies[handle];
                let needs_explicit = desc.inertia.is_some() || desc.center_of_mass.is_some() || total_volume <= 0.0;
                if needs_explicit {
                    let mass = desc.mass.unwrap_or(1.0);
                    let com = desc.center_of_mass.unwrap_or(Vector::ZERO);
                    // Without shapes to integrate, a solid sphere of 1 cm radius is a neutral guess.
                    let inertia = desc.inertia.unwrap_or(Vector::splat(0.4 * mass * 1e-4));
                    for ch in rb.colliders().to_vec() {
                        world.colliders[ch].set_density(0.0);
                    }
                    let rb = &mut world.bodies[handle];
                    rb.set_additional_mass_properties(MassProperties::new(com, mass, inertia), false);
                }
            }
            bodies.push(handle);
        }
        let mut joints = Vec::with_capacity(model.joints.len());
        for j in &model.joints {
            let data = joint_builder(j);
            joints.push(world.impulse_joints.insert(bodies[j.parent.0], bodies[j.child.0], data, true));
        }
        // Let rapier compute mass properties and initial contacts before the first real step.
        let mut s = Self { world, bodies, colliders, joints };
        s.world.collision_pipeline = CollisionPipeline::new();
        s
    }

    /// Position of a joint's free coordinate (m or rad); 0 for fixed and ball joints.
    pub fn joint_position(&self, desc: &JointDesc, handle: ImpulseJointHandle) -> f64 {
        let Some(joint) = self.world.impulse_joints.get(handle) else { return 0.0 };
        let b1 = &self.world.bodies[joint.body1()];
        let b2 = &self.world.bodies[joint.body2()];
        let f1 = *b1.position() * joint.data.local_frame1;
        let f2 = *b2.position() * joint.data.local_frame2;
        match desc.kind {
            JointKind::Prismatic => (f2.translation - f1.translation).dot(f1.rotation * Vector::X),
            JointKind::Revolute => {
                let rel = f1.rotation.inverse() * f2.rotation;
                // Twist about local X of the relative rotation.
                2.0 * rel.x.atan2(rel.w)
            }
            JointKind::Fixed | JointKind::Ball => 0.0,
        }
    }

    /// Velocity of a joint's free coordinate (m/s or rad/s).
    pub fn joint_velocity(&self, desc: &JointDesc, handle: ImpulseJointHandle) -> f64 {
        let Some(joint) = self.world.impulse_joints.get(handle) else { return 0.0 };
        let b1 = &self.world.bodies[joint.body1()];
        let b2 = &self.world.bodies[joint.body2()];
        let f1 = *b1.position() * joint.data.local_frame1;
        let axis = f1.rotation * Vector::X;
        match desc.kind {
            JointKind::Prismatic => {
                let f2 = *b2.position() * joint.data.local_frame2;
                (b2.velocity_at_point(f2.translation) - b1.velocity_at_point(f2.translation)).dot(axis)
            }
            JointKind::Revolute => (b2.angvel() - b1.angvel()).dot(axis),
            JointKind::Fixed | JointKind::Ball => 0.0,
        }
    }

    /// Sets the motor target of a joint's free axis.
    pub fn set_motor_target(&mut self, desc: &JointDesc, handle: ImpulseJointHandle, target: f64) {
        let (Some(axis), Some(m)) = (free_axis(desc.kind), desc.motor.as_ref()) else { return };
        if let Some(joint) = self.world.impulse_joints.get_mut(handle, true) {
            joint.data.set_motor_position(axis, target, m.stiffness, m.damping);
        }
    }
}
