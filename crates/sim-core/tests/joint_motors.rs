//! Joints: PD position motors track targets, limits hold.

use sim_core::prelude::*;

#[test]
fn prismatic_pd_motor_settles_on_its_target_and_limits_hold() {
    let mut b = ModelBuilder::new();
    b.solver_mut().gravity = Vector::ZERO;
    let base = b.add_body(RigidBodyDesc::fixed("base"));
    let slider = b.add_body(RigidBodyDesc::dynamic("slider").collider(ColliderDesc::ball(0.01)).mass(0.1));
    // ω = √(k/m) = 100 rad/s, critically damped: d = 2√(k m) = 20 N·s/m.
    let j = b.add_joint(JointDesc::prismatic("q", base, slider, Vector::Z).limits(-0.05, 0.05).motor(
        1000.0,
        20.0,
        f64::INFINITY,
    ));
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    s.set_joint_target(j, 0.01);
    step_n(&model, &mut s, 200).unwrap();
    let q = s.joint_position(&model, j);
    // 200 ms is 20 time constants of the critically damped loop: settled to solver precision.
    assert!((q - 0.01).abs() < 1e-5, "q = {q}");
    assert!((s.body_pose(slider).translation.z - 0.01).abs() < 1e-5);
    s.set_joint_target(j, 0.2);
    step_n(&model, &mut s, 300).unwrap();
    let q = s.joint_position(&model, j);
    // Driven past its upper limit, it stops there (rapier's soft limit: < 0.1 mm past it).
    assert!(q <= 0.05 + 1e-4 && q > 0.049, "q = {q}");
}

#[test]
fn revolute_pd_motor_tracks_an_angle() {
    let mut b = ModelBuilder::new();
    b.solver_mut().gravity = Vector::ZERO;
    let base = b.add_body(RigidBodyDesc::fixed("base"));
    let arm = b.add_body(
        RigidBodyDesc::dynamic("arm")
            .translation(Vector::new(0.1, 0.0, 0.0))
            .collider(ColliderDesc::cuboid(0.05, 0.005, 0.005))
            .mass(0.1),
    );
    let j = b.add_joint(
        JointDesc::revolute("yaw", base, arm, Vector::Z).anchors(Vector::ZERO, Vector::new(-0.1, 0.0, 0.0)).motor(
            5.0,
            0.2,
            f64::INFINITY,
        ),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    s.set_joint_target(j, 0.3);
    step_n(&model, &mut s, 1000).unwrap();
    let q = s.joint_position(&model, j);
    assert!((q - 0.3).abs() < 1e-4, "q = {q}");
    let p = s.body_pose(arm).translation;
    // The arm's centre sits 0.1 m from the axis at the commanded angle.
    assert!((p.y.atan2(p.x) - 0.3).abs() < 1e-4, "arm at {p:?}");
}
