//! Soft-body physics checked against analytic answers (uniaxial compression, Hertz contact),
//! plus stability, pinning and determinism.

use sim_core::mesh::box_surface::box_surface;
use sim_core::model::RigidContact;
use sim_core::prelude::*;

fn no_gravity(b: &mut ModelBuilder) {
    b.solver_mut().gravity = Vector::ZERO;
}

/// A frictionless block (E, 4 × 4 × 2 cm) compressed by 5 % between a static floor and a
/// kinematic plate; returns the plate's reaction (N).
fn compression_reaction(youngs: f64) -> f64 {
    let (sx, sy, sz) = (0.04, 0.04, 0.02);
    let strain = 0.05;
    let mut b = ModelBuilder::new();
    no_gravity(&mut b);
    let spec = LatticeSpec {
        min_corner: Vector::new(-sx / 2.0, -sy / 2.0, 0.0),
        size: Vector::new(sx, sy, sz),
        counts: [9, 9, 5],
    };
    let mut block = SoftBodyDesc::lattice_physical("block", spec, youngs, 1000.0);
    let margin = block.margin;
    // Frictionless plates (kDF 0) let the block expand sideways: uniaxial stress, F = E·A·ε.
    // Full hardness so the static answer does not depend on residual penetration.
    block.material.k_df = 0.0;
    block.material.k_khr = 1.0;
    block.material.k_dp = 0.02;
    b.add_soft_body(block);
    b.add_body(
        RigidBodyDesc::fixed("floor")
            .translation(Vector::new(0.0, 0.0, -margin - 0.01))
            .collider(ColliderDesc::cuboid(0.1, 0.1, 0.01)),
    );
    let plate_z0 = sz + margin + 0.01;
    let plate = b.add_body(
        RigidBodyDesc::kinematic("plate")
            .translation(Vector::new(0.0, 0.0, plate_z0))
            .collider(ColliderDesc::cuboid(0.1, 0.1, 0.01)),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    let ramp = 300;
    let mut force = 0.0;
    for k in 0..800 {
        let f = ((k + 1) as f64 / ramp as f64).min(1.0);
        s.set_kinematic_target(plate, Pose::from_translation(Vector::new(0.0, 0.0, plate_z0 - f * strain * sz)));
        step(&model, &mut s).unwrap();
        if k >= 700 {
            force += s.contact_force(plate).z / 100.0;
        }
    }
    let expected = youngs * sx * sy * strain;
    eprintln!("E = {youngs} Pa: reaction {force:.5} N, E·A·ε = {expected:.5} N");
    force / expected
}

#[test]
fn lattice_compressed_five_percent_reacts_with_e_a_epsilon() {
    for e in [5e3, 50e3] {
        let ratio = compression_reaction(e);
        // The 10 %: the lattice is exact for homogeneous strain by construction; what is
        // left is non-uniform strain at the plates and XPBD's finite iteration count.
        assert!((ratio - 1.0).abs() <= 0.10, "E = {e}: reaction / (E A ε) = {ratio}");
    }
}

#[test]
fn sphere_indenting_fine_lattice_follows_hertz_exponent() {
    // Quarter model: symmetry planes x = 0 and y = 0 are frictionless walls, the sphere's centre
    // is on the block's corner axis. 0.5 mm lattice, 5 mm sphere. Nodes of 0.125 mg on 2 N/m
    // links have k·dt²/m = 16 at 1 ms: 8 substeps bring that to 0.25, where XPBD converges.
    let (sx, sy, sz) = (0.010, 0.010, 0.006);
    let r = 0.005;
    let e = 10e3;
    let mut b = ModelBuilder::new();
    no_gravity(&mut b);
    let spec = LatticeSpec { min_corner: Vector::ZERO, size: Vector::new(sx, sy, sz), counts: [21, 21, 13] };
    let mut block = SoftBodyDesc::lattice_physical("block", spec, e, 1000.0);
    let margin = block.margin;
    block.material.k_df = 0.0;
    block.material.k_khr = 1.0;
    block.material.k_dp = 0.05;
    block.material.piterations = 4;
    block.substeps = 8;
    let bottom: Vec<usize> = (0..21 * 21).collect();
    let block = block.fix_nodes(&bottom);
    b.add_soft_body(block);
    for (name, normal, at) in
        [("wall_x", Vector::X, Vector::new(-margin, 0.0, 0.0)), ("wall_y", Vector::Y, Vector::new(0.0, -margin, 0.0))]
    {
        b.add_body(RigidBodyDesc::fixed(name).translation(at).collider(ColliderDesc::new(Shape::Plane { normal })));
    }
    let z_touch = sz + margin + r;
    let sphere = b.add_body(
        RigidBodyDesc::kinematic("sphere").translation(Vector::new(0.0, 0.0, z_touch)).collider(ColliderDesc::ball(r)),
    );
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    let speed = 0.002; // m/s: slow against the block's ~4 ms wave transit
    let mut samples = Vec::new();
    let steps = 600;
    for k in 0..steps {
        let depth = speed * (k + 1) as f64 * model.dt();
        s.set_kinematic_target(sphere, Pose::from_translation(Vector::new(0.0, 0.0, z_touch - depth)));
        step(&model, &mut s).unwrap();
        let f = s.contact_force(sphere).z;
        if depth >= 0.0003 && f > 0.0 {
            samples.push((depth.ln(), f.ln()));
        }
    }
    let n = samples.len() as f64;
    let (mx, my) = samples.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let sxy: f64 = samples.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = samples.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let exponent = sxy / sxx;
    let d = speed * steps as f64 * model.dt();
    let hertz_quarter = 4.0 / 3.0 * e / (1.0 - 0.0625) * r.sqrt() * d.powf(1.5) / 4.0;
    eprintln!(
        "Hertz exponent {exponent:.3}; force at {d} m: {:.4} N vs Hertz {:.4} N",
        s.contact_force(sphere).z,
        hertz_quarter
    );
    // The 1.5 ± 0.2: discreteness (a/h = 2.4 to 4.9 over the fit) bends the curve.
    assert!((exponent - 1.5).abs() <= 0.2, "exponent {exponent}");
}

/// A 7.5 mm sphere probe on a vertical prismatic joint from a static anchor (no motor): it can
/// only move along z, like the PSM's insertion axis.
fn probe_on_slider(b: &mut ModelBuilder, at: Vector, mass: f64) -> BodyId {
    let anchor = b.add_body(RigidBodyDesc::fixed("anchor").translation(at + Vector::new(0.0, 0.0, 0.2)));
    let probe = b.add_body(
        RigidBodyDesc::dynamic("probe")
            .translation(at)
            .collider(ColliderDesc::ball(0.0075))
            .mass(mass)
            .damping(2.0, 2.0),
    );
    b.add_joint(
        JointDesc::prismatic("slider", anchor, probe, Vector::Z).anchors(Vector::new(0.0, 0.0, -0.2), Vector::ZERO),
    );
    probe
}

fn thesis_sponge(b: &mut ModelBuilder, counts: [usize; 3], material: SoftMaterial) -> SoftBodyId {
    let spec = LatticeSpec { min_corner: Vector::new(-0.05, -0.05, 0.0), size: Vector::new(0.1, 0.1, 0.05), counts };
    b.add_soft_body(SoftBodyDesc::lattice_bullet("sponge", spec, 0.1, material))
}

#[test]
fn sponge_dropped_on_table_comes_to_rest_for_thesis_sweep_values() {
    for (k_lst, k_mt) in [(0.008, 0.0001), (0.08, 0.0001), (0.8, 0.0001), (0.7, 0.0005), (0.7, 0.005), (0.7, 0.05)] {
        let mut b = ModelBuilder::new();
        b.add_body(
            RigidBodyDesc::fixed("table")
                .translation(Vector::new(0.0, 0.0, -0.03))
                .collider(ColliderDesc::cuboid(0.3, 0.3, 0.01)),
        );
        let material = SoftMaterial { k_lst, k_mt, ..SoftMaterial::thesis_sponge() };
        let sponge = thesis_sponge(&mut b, [9, 9, 5], material);
        let model = b.build().unwrap();
        let mut s = State::new(&model);
        let mut peak: f64 = 0.0;
        for _ in 0..10_000 {
            step(&model, &mut s).unwrap_or_else(|e| panic!("kLST {k_lst}, kMT {k_mt}: {e}"));
            peak = peak.max(s.soft_body(sponge).kinetic_energy(&model.soft_bodies[0]));
        }
        let ke = s.soft_body(sponge).kinetic_energy(&model.soft_bodies[0]);
        let com = s.soft_body(sponge).center_of_mass(&model.soft_bodies[0]);
        eprintln!("kLST {k_lst} kMT {k_mt}: KE peak {peak:.3e} J, final {ke:.3e} J, com z {:.4}", com.z);
        // At rest: the kinetic energy has decayed by 6 orders of magnitude from the fall's peak.
        assert!(ke < peak * 1e-6, "kLST {k_lst}, kMT {k_mt}: KE {ke} J vs peak {peak} J");
        // On the table, not through it (table top at z = −0.02).
        let min_z = s.soft_body(sponge).positions.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        assert!(min_z > -0.0205, "sponge sank into the table: min z {min_z}");
    }
}

#[test]
fn pinned_cloth_sags_keeps_its_pins_and_stops_a_probe_at_2n() {
    let mut b = ModelBuilder::new();
    let cloth = SoftBodyDesc::cloth("cloth", Vector::new(0.0, 0.0, 0.1), 0.3, 0.3, [30, 30], 0.05)
        .material(SoftMaterial { k_lst: 1.0, k_dp: 0.01, piterations: 4, ..SoftMaterial::default() });
    let pins: Vec<usize> = (0..900).filter(|&i| cloth.masses[i] == 0.0).collect();
    let cloth_id = b.add_soft_body(cloth);
    let probe = probe_on_slider(&mut b, Vector::new(0.01, 0.005, 0.12), 0.001);
    let model = b.build().unwrap();
    let mut s = State::new(&model);
    let rest = model.soft_bodies[0].desc.nodes.clone();
    step_n(&model, &mut s, 1000).unwrap();
    let centre = s.soft_body(cloth_id).positions[15 * 30 + 15];
    assert!(centre.z < 0.1 - 0.001, "cloth did not sag: centre z {}", centre.z);
    s.set_external_force(probe, Vector::new(0.0, 0.0, -2.0 + 0.001 * 9.81));
    step_n(&model, &mut s, 3000).unwrap();
    let positions = &s.soft_body(cloth_id).positions;
    for &p in &pins {
        assert_eq!(positions[p], rest[p], "pin {p} moved");
    }
    let tip = s.body_pose(probe).translation;
    // Not through: every cloth node within the probe's footprint lies below its centre.
    for p in positions.iter().filter(|p| ((p.x - tip.x).powi(2) + (p.y - tip.y).powi(2)).sqrt() < 0.0075) {
        assert!(p.z < tip.z, "cloth node {p:?} above probe centre {tip:?}: the probe passed through");
    }
    let f = s.contact_force(probe).z;
    // Quasi-static: the cloth carries the 2 N push (probe weight cancelled above), to 2 %.
    assert!((f - 2.0).abs() < 0.04, "cloth pushes the probe with {f} N");
}

#[test]
fn same_model_and_inputs_give_bit_identical_states() {
    let run = || {
        let mut b = ModelBuilder::new();
        b.add_body(
            RigidBodyDesc::fixed("table")
                .translation(Vector::new(0.0, 0.0, -0.03))
                .collider(ColliderDesc::cuboid(0.3, 0.3, 0.01)),
        );
        thesis_sponge(&mut b, [9, 9, 5], SoftMaterial::thesis_sponge());
        let probe = probe_on_slider(&mut b, Vector::new(0.003, 0.0, 0.07), 0.01);
        let model = b.build().unwrap();
        let mut s = State::new(&model);
        s.set_external_force(probe, Vector::new(0.0, 0.0, -1.0));
        step_n(&model, &mut s, 1500).unwrap();
        s.hash()
    };
    let hashes = [run(), run(), run()];
    assert_eq!(hashes[0], hashes[1]);
    assert_eq!(hashes[1], hashes[2]);
}

/// Distance (m) from `p` to the nearest of the triangles `top` of `x`.
fn distance_to(x: &[Vector], triangles: &[[u32; 3]], top: &[usize], p: Vector) -> f64 {
    use rapier3d_f64::parry::query::PointQuery;
    use rapier3d_f64::parry::shape::Triangle;
    top.iter()
        .map(|&t| {
            let [a, b, c] = triangles[t].map(|i| x[i as usize]);
            Triangle::new(a, b, c).distance_to_local_point(p, true)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn cluster_contact_sponge_carries_a_2n_probe_at_rest_without_penetration() {
    // The thesis sponge (Cheese.STL's 1.228 × 1.228 × 0.426 m box surface, 9 × 9 × 5 grid,
    // 10 kg, sponge_default.yaml's material) with Bullet's per-face cluster contact, on a table,
    // pressed near its middle by a 7.5 mm ball pushed down with 2 N.
    let mut b = ModelBuilder::new();
    b.add_body(
        RigidBodyDesc::fixed("table")
            .translation(Vector::new(0.0, 0.0, -0.01))
            .collider(ColliderDesc::cuboid(0.7, 0.7, 0.01)),
    );
    let size = Vector::new(1.228, 1.228, 0.426);
    let mesh = box_surface(Vector::new(-0.614, -0.614, 0.0), size, [9, 9, 5]).unwrap();
    let (triangles, top) = (mesh.triangles, mesh.top_triangles);
    let desc = SoftBodyDesc::from_mesh("sponge", mesh.vertices, triangles.clone(), 10.0)
        .material(SoftMaterial::thesis_sponge())
        .rigid_contact(RigidContact::Clusters);
    let sponge = b.add_soft_body(desc);
    let probe_mass = 0.01;
    let probe = probe_on_slider(&mut b, Vector::new(0.03, 0.02, 0.45), probe_mass);
    let model = b.build().unwrap();
    let sm = &model.soft_bodies[0];
    assert_eq!(sm.num_clusters(), triangles.len());
    let mut s = State::new(&model);
    s.set_external_force(probe, Vector::new(0.0, 0.0, -2.0 + probe_mass * 9.81));
    // Kinetic energy from how far the nodes actually moved in a step: a node that a cluster's
    // split impulse holds in place keeps a stored velocity it never moves with (Bullet's
    // split impulses change positions only), so `SoftState::velocities` overstate the motion.
    let dt = model.dt();
    let mut previous = s.soft_body(sponge).positions.clone();
    let (steps, window) = (8000, 1000);
    let (mut peak, mut late_energy, mut force_sum) = (0.0f64, 0.0f64, 0.0);
    let (mut worst_depth, mut late_depth) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for k in 0..steps {
        let report = step(&model, &mut s).unwrap();
        assert_eq!(report.node_contacts + report.face_contacts, 0, "cluster mode made node contacts");
        let x = &s.soft_body(sponge).positions;
        let moved: f64 = x
            .iter()
            .zip(&previous)
            .zip(&sm.desc.masses)
            .map(|((a, b), m)| 0.5 * m * ((*a - *b) / dt).length_squared())
            .sum();
        let energy = moved + s.body_kinetic_energy(probe);
        previous.copy_from_slice(x);
        let tip = s.body_pose(probe).translation;
        let depth = 0.0075 - distance_to(x, &triangles, &top, tip);
        peak = peak.max(energy);
        worst_depth = worst_depth.max(depth);
        if k >= steps - window {
            force_sum += s.contact_force(probe).z;
            late_energy += energy / window as f64;
            late_depth = late_depth.max(depth);
        }
    }
    let force = force_sum / window as f64;
    eprintln!(
        "force {force:.4} N; depth worst {worst_depth:.5} m, last second {late_depth:.5} m; KE peak {peak:.3e} J, last second mean {late_energy:.3e} J"
    );
    // Static balance: the ball's 2 N net push is carried by the sponge. Averaged over the last
    // second, the residual membrane motion (kDP 0.001/ms decays it as e^−t) leaves under 2 %.
    assert!((force - 2.0).abs() < 0.04, "sponge carries {force} N of the 2 N push");
    // Never through (the criterion: the ball's centre stays outside the surface).
    assert!(worst_depth < 0.0075, "the ball sank {worst_depth} m into the sponge's top");
    // At rest, Bullet's Baumgarte contact holds the ball where the joint's bias impulse
    // m_eff·erp·deficit/dt carries the push F·dt: deficit = F·dt²/(kSRHR_CL·m_eff) below the
    // margin shell. The joint's mass is the ball's in series with the cluster's at the contact
    // point; a rigid three-node cluster is lightest at a vertex (turning about the opposite
    // edge moves that node alone), so m_eff ≥ 1/(1/m_ball + 1/m_node): 7.9 g here, and the ball
    // sits at most 2.5 − 1 = 1.5 mm past the 1 mm margin into the surface. More than one
    // cluster under the ball only shares the push.
    let node_mass = sm.desc.masses[0];
    let least_joint_mass = 1.0 / (1.0 / probe_mass + 1.0 / node_mass);
    let deficit = 2.0 * dt * dt / (sm.desc.material.k_srhr_cl * least_joint_mass);
    let depth_bound = deficit - sm.desc.margin;
    assert!(
        late_depth < depth_bound,
        "at rest the ball sits {late_depth} m inside the sponge's top (bound {depth_bound} m)"
    );
    // Energy decays: the fall's kinetic energy is down by 3 orders of magnitude in the last
    // second (kDP alone would give e^−2t ≈ 1e-6 after 7 s; the contact jitter is what remains).
    assert!(late_energy < peak * 1e-3, "KE {late_energy} J vs peak {peak} J");
}

#[test]
fn cluster_contact_is_deterministic() {
    let run = || {
        let mut b = ModelBuilder::new();
        b.add_body(
            RigidBodyDesc::fixed("table")
                .translation(Vector::new(0.0, 0.0, -0.01))
                .collider(ColliderDesc::cuboid(0.4, 0.4, 0.01)),
        );
        let mesh = box_surface(Vector::new(-0.3, -0.3, 0.0), Vector::new(0.6, 0.6, 0.2), [7, 7, 4]).unwrap();
        b.add_soft_body(
            SoftBodyDesc::from_mesh("sponge", mesh.vertices, mesh.triangles, 2.0)
                .material(SoftMaterial::thesis_sponge())
                .rigid_contact(RigidContact::Clusters),
        );
        let probe = probe_on_slider(&mut b, Vector::new(0.013, -0.02, 0.21), 0.01);
        let model = b.build().unwrap();
        let mut s = State::new(&model);
        s.set_external_force(probe, Vector::new(0.0, 0.0, -1.0));
        step_n(&model, &mut s, 1000).unwrap();
        // The probe must have touched, or the comparison would not cover the cluster joints.
        assert!(s.contact_force(probe).z > 0.5, "probe force {}", s.contact_force(probe).z);
        s.hash()
    };
    assert_eq!(run(), run());
}
