//! Bad parameters are rejected when the Model is built, naming the body and the field; a
//! diverging simulation stops with an error instead of handing NaN on.

use sim_core::prelude::*;

fn sponge(material: SoftMaterial) -> SoftBodyDesc {
    let spec = LatticeSpec { min_corner: Vector::ZERO, size: Vector::new(0.1, 0.1, 0.05), counts: [3, 3, 2] };
    SoftBodyDesc::lattice_bullet("sponge", spec, 0.1, material)
}

fn build_err(f: impl FnOnce(&mut ModelBuilder)) -> ModelError {
    let mut b = ModelBuilder::new();
    f(&mut b);
    b.build().expect_err("the model should be rejected")
}

#[test]
fn klst_outside_unit_interval_names_body_and_field() {
    let e = build_err(|b| {
        b.add_soft_body(sponge(SoftMaterial { k_lst: 2.0, ..SoftMaterial::default() }));
    });
    assert_eq!((e.owner.as_str(), e.field.as_str()), ("soft body \"sponge\"", "kLST"));
    assert!(e.to_string().contains("[0, 1]"), "{e}");
}

#[test]
fn thesis_kdf_of_ten_is_accepted() {
    let mut b = ModelBuilder::new();
    b.add_soft_body(sponge(SoftMaterial::thesis_sponge()));
    assert!(b.build().is_ok());
}

#[test]
fn negative_mass_is_rejected() {
    let e = build_err(|b| {
        b.add_body(RigidBodyDesc::dynamic("probe").collider(ColliderDesc::ball(0.01)).mass(-1.0));
    });
    assert_eq!((e.owner.as_str(), e.field.as_str()), ("body \"probe\"", "mass"));
}

#[test]
fn zero_volume_lattice_is_rejected() {
    let e = build_err(|b| {
        let spec = LatticeSpec { min_corner: Vector::ZERO, size: Vector::new(0.1, 0.0, 0.05), counts: [3, 3, 3] };
        b.add_soft_body(SoftBodyDesc::lattice_physical("flat", spec, 5e3, 1000.0));
    });
    assert_eq!(e.field, "lattice");
    let e = build_err(|b| {
        let spec = LatticeSpec { min_corner: Vector::ZERO, size: Vector::new(0.1, 0.1, 0.05), counts: [3, 1, 3] };
        b.add_soft_body(SoftBodyDesc::lattice_physical("thin", spec, 5e3, 1000.0));
    });
    assert_eq!(e.field, "lattice");
}

#[test]
fn degenerate_mesh_is_rejected() {
    let e = build_err(|b| {
        let v = vec![Vector::ZERO, Vector::X, Vector::X * 2.0, Vector::Y];
        b.add_soft_body(SoftBodyDesc::from_mesh("sheet", v, vec![[0, 1, 2], [0, 1, 3]], 0.1));
    });
    assert_eq!((e.owner.as_str(), e.field.as_str()), ("soft body \"sheet\"", "mesh"));
    assert!(e.message.contains("triangle 0"), "{e}");
}

#[test]
fn nan_anywhere_is_rejected() {
    let e = build_err(|b| {
        b.add_body(
            RigidBodyDesc::dynamic("ball")
                .translation(Vector::new(f64::NAN, 0.0, 0.0))
                .collider(ColliderDesc::ball(0.01)),
        );
    });
    assert_eq!(e.field, "location");
    let e = build_err(|b| {
        b.add_soft_body(sponge(SoftMaterial { k_dp: f64::NAN, ..SoftMaterial::default() }));
    });
    assert_eq!(e.field, "kDP");
    let e = build_err(|b| {
        b.add_body(RigidBodyDesc::fixed("table").collider(ColliderDesc::cuboid(0.1, f64::NAN, 0.1)));
    });
    assert_eq!(e.field, "geometry.y");
    let e = build_err(|b| {
        b.solver_mut().dt = f64::NAN;
    });
    assert_eq!(e.field, "dt");
}

#[test]
fn fixed_node_out_of_range_is_rejected() {
    let e = build_err(|b| {
        b.add_soft_body(sponge(SoftMaterial::default()).fix_nodes(&[0, 999]));
    });
    assert_eq!(e.field, "fixed nodes");
    assert!(e.message.contains("999"), "{e}");
}

#[test]
fn unstable_contact_frequency_is_rejected() {
    let e = build_err(|b| {
        b.solver_mut().contact_frequency = 10_000.0;
    });
    assert_eq!(e.field, "contact_frequency");
}

#[test]
fn exploding_soft_body_stops_with_an_error_naming_body_and_node() {
    // kLST = 1 links with a pinned node dragged 10 m in one step: the solver must not hand on
    // the resulting velocities as a result.
    let mut b = ModelBuilder::new();
    let sponge_id =
        b.add_soft_body(sponge(SoftMaterial { k_lst: 1.0, piterations: 5, ..SoftMaterial::default() }).fix_nodes(&[0]));
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    s.set_pinned_node(&model, sponge_id, 0, Vector::new(10.0, 0.0, 0.0)).unwrap();
    let err = step(&model, &mut s).expect_err("a 10 km/s node must stop the simulation");
    match err {
        SimError::Diverged { body, node, .. } => {
            assert_eq!(body, "soft body \"sponge\"");
            assert!(node.is_some());
        }
        other => panic!("unexpected error {other}"),
    }
}

#[test]
fn non_finite_joint_target_is_an_input_error() {
    let mut b = ModelBuilder::new();
    let base = b.add_body(RigidBodyDesc::fixed("base"));
    let slider = b.add_body(RigidBodyDesc::dynamic("slider").collider(ColliderDesc::ball(0.01)).mass(0.1));
    let j = b.add_joint(JointDesc::prismatic("q", base, slider, Vector::Z).motor(100.0, 10.0, f64::INFINITY));
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    s.set_joint_target(j, f64::NAN);
    assert!(matches!(step(&model, &mut s), Err(SimError::InvalidInput(_))));
}

#[test]
fn set_dt_keeps_the_default_contact_frequency_valid_for_long_timesteps() {
    // dt = 2 ms with the default 4 substeps puts the 1 kHz contact at the substep Nyquist limit
    // (rejected); set_dt picks 8 substeps of 0.25 ms, and 1 ms keeps the default 4.
    for (dt, substeps) in [(0.002, 8), (0.001, 4), (0.0005, 2), (0.0001, 1)] {
        let mut b = ModelBuilder::new();
        b.solver_mut().set_dt(dt);
        assert_eq!(b.solver_mut().rigid_substeps, substeps, "dt {dt}");
        assert!(b.build().is_ok(), "dt {dt} builds");
    }
}
