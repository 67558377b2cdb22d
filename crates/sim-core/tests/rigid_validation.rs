//! Rigid-body physics checked against analytic answers.

use sim_core::prelude::*;

const G: f64 = 9.81;

fn table(b: &mut ModelBuilder) -> BodyId {
    b.add_body(
        RigidBodyDesc::fixed("table")
            .translation(Vector::new(0.0, 0.0, -0.05))
            .collider(ColliderDesc::cuboid(0.5, 0.5, 0.05)),
    )
}

#[test]
fn free_fall_matches_analytic_after_one_second() {
    let mut b = ModelBuilder::new();
    let ball = b.add_body(
        RigidBodyDesc::dynamic("ball")
            .translation(Vector::new(0.0, 0.0, 10.0))
            .collider(ColliderDesc::ball(0.01))
            .mass(0.1),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    step_n(&model, &mut s, 1000).unwrap();
    let z = s.body_pose(ball).translation.z;
    let vz = s.body_linear_velocity(ball).z;
    // Symplectic Euler over m = 1000·substeps substeps of h: z = z0 − g h² m(m+1)/2, i.e.
    // −g t²/2 − g t h/2, a known first-order term (0.6 mm at t = 1 s). We check the integrator
    // exactly to 1e-9 and the continuous answer to within that O(h) term.
    let m = 1000.0 * model.solver.rigid_substeps as f64;
    let h = model.solver.dt / model.solver.rigid_substeps as f64;
    let z_discrete = 10.0 - G * h * h * m * (m + 1.0) / 2.0;
    assert!((z - z_discrete).abs() < 1e-9, "z = {z}, discrete {z_discrete}");
    assert!((z - (10.0 - 0.5 * G)).abs() <= 0.5 * G * h + 1e-9);
    assert!((vz + G).abs() < 1e-9, "vz = {vz}");
}

fn resting_sphere(mass: f64, push: f64) -> (f64, f64) {
    let mut b = ModelBuilder::new();
    let t = table(&mut b);
    let r = 0.01;
    let ball = b.add_body(
        RigidBodyDesc::dynamic("ball").translation(Vector::new(0.0, 0.0, r)).collider(ColliderDesc::ball(r)).mass(mass),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    s.set_external_force(ball, Vector::new(0.0, 0.0, -push));
    step_n(&model, &mut s, 2000).unwrap();
    let f_on_ball = s.contact_force(ball).z;
    let f_on_table = s.contact_force(t).z;
    assert!((f_on_ball + f_on_table).abs() < 1e-9 * f_on_ball.abs().max(1.0), "action = reaction");
    let penetration = r - s.body_pose(ball).translation.z;
    (f_on_ball, penetration)
}

#[test]
fn sphere_resting_on_box_contact_force_equals_weight() {
    for mass in [0.001, 0.1, 1.0] {
        let (f, pen) = resting_sphere(mass, 0.0);
        // The 0.5 %: a resting contact must carry the weight, nothing else.
        assert!((f - mass * G).abs() <= 0.005 * mass * G, "m = {mass}: contact {f} N vs weight {} N", mass * G);
        assert!(pen.abs() <= 0.5e-3, "m = {mass}: penetration {pen} m");
    }
}

#[test]
fn light_sphere_pushed_at_5n_penetrates_less_than_half_a_millimetre() {
    let (f, pen) = resting_sphere(0.001, 5.0);
    assert!((f - (5.0 + 0.001 * G)).abs() <= 0.005 * 5.0, "contact {f} N");
    assert!(pen <= 0.5e-3, "penetration {pen} m under 5 N");
}

#[test]
fn fixed_joint_wrench_carries_the_hanging_weight() {
    let mut b = ModelBuilder::new();
    let base = b.add_body(RigidBodyDesc::fixed("base").translation(Vector::new(0.0, 0.0, 1.0)));
    let mass = 0.5;
    let bob = b.add_body(
        RigidBodyDesc::dynamic("bob")
            .translation(Vector::new(0.0, 0.0, 0.9))
            .collider(ColliderDesc::ball(0.01))
            .mass(mass),
    );
    let j = b.add_joint(
        JointDesc::fixed("weld", base, bob).anchors(Vector::new(0.0, 0.0, -0.1), Vector::ZERO).feedback(true),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    step_n(&model, &mut s, 500).unwrap();
    let w = s.joint_wrench(j);
    // The weld holds the bob up: +m g on the child, to solver precision.
    assert!((w.force.z - mass * G).abs() < 1e-3 * mass * G, "wrench {:?}", w.force);
    assert!(w.force.x.abs() < 1e-6 && w.force.y.abs() < 1e-6);
}

#[test]
fn box_resting_on_an_incline_is_held_by_friction_straight_up() {
    // A 20° incline with μ = 1 > tan 20°: the box sticks, so normal force + friction = −weight.
    let mut b = ModelBuilder::new();
    let tilt = Rotation::from_rotation_x(20f64.to_radians());
    b.add_body(
        RigidBodyDesc::fixed("incline")
            .pose(Pose::from_parts(Vector::ZERO, tilt))
            .collider(ColliderDesc::cuboid(0.5, 0.5, 0.05).friction(1.0)),
    );
    let mass = 0.2;
    let up = tilt * Vector::Z;
    let cube = b.add_body(
        RigidBodyDesc::dynamic("cube")
            .pose(Pose::from_parts(up * 0.0701, tilt))
            .collider(ColliderDesc::cuboid(0.02, 0.02, 0.02).friction(1.0))
            .mass(mass),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    step_n(&model, &mut s, 1000).unwrap();
    let f = s.contact_force(cube);
    let v = s.body_linear_velocity(cube).length();
    assert!(v < 1e-3, "the box slides at {v} m/s");
    // Static equilibrium: the contact force is +m g along world z, to the 0.5 % of the resting case.
    assert!((f.z - mass * G).abs() < 0.005 * mass * G, "contact force {f:?}");
    assert!(f.x.abs() < 0.005 * mass * G && f.y.abs() < 0.005 * mass * G, "friction not counted: {f:?}");
}
