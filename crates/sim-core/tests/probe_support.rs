//! The benchmark's press is carried by the soft body, not by the table under it: a probe that
//! slipped through the lattice would still read 2 N, all of it from the table.

use sim_core::scenes::{self, BuiltinScene, PROBE_RADIUS};

/// Mean soft-body share of the probe's contact force and the probe's lowest height over the
/// last `window` of `steps` steps.
fn settled_support(scene: &BuiltinScene, steps: usize, window: usize) -> (f64, f64) {
    let (probe, soft) = (scene.probe.expect("scene has a probe"), scene.soft.expect("scene has a soft body"));
    let mut state = scene.initial_state();
    let (mut soft_force, mut lowest) = (0.0, f64::INFINITY);
    for i in 0..steps {
        sim_core::step::step(&scene.model, &mut state).expect("step");
        if i >= steps - window {
            soft_force += state.contact_force_from_soft(probe, soft).z / window as f64;
            lowest = lowest.min(state.body_pose(probe).translation.z);
        }
    }
    (soft_force, lowest)
}

/// Checks that the soft body carries the press and holds the probe well clear of the table.
fn assert_probe_rests_on_soft_body(counts: [usize; 3]) {
    let scene = scenes::sponge_lattice(counts).expect("scene");
    let (soft_force, lowest) = settled_support(&scene, 1500, 500);
    // At rest the probe's press (2 N including its weight) is balanced by the sponge alone; the
    // per-step force of a 1-iteration lattice rings by ~±10 % (measured on 9×9×5), which a
    // 500-step mean brings well inside 5 %.
    assert!((soft_force - scene.press_force).abs() < 0.05 * scene.press_force, "{counts:?}: soft force {soft_force} N");
    // The table top is z = 0: a probe resting on it sits at z = PROBE_RADIUS. The sponge is 5 cm
    // thick; an indentation of more than half of it is not "resting on the sponge".
    assert!(lowest > PROBE_RADIUS + 0.025, "{counts:?}: probe reached z {lowest} m (table contact at {PROBE_RADIUS})");
}

#[test]
fn probe_rests_on_coarse_lattice_not_on_table() {
    assert_probe_rests_on_soft_body([5, 5, 3]);
}

#[test]
fn probe_rests_on_medium_lattice_not_on_table() {
    assert_probe_rests_on_soft_body([9, 9, 5]);
}

/// The benchmark's thesis sponge meets the probe through surface-face clusters only (a hollow
/// box has no inner nodes), and they must carry the press while the box sags under its weight.
#[test]
fn probe_rests_on_thesis_sponge_clusters_not_on_table() {
    let scene = scenes::thesis_sponge_clusters().expect("scene");
    assert!(scene.model.soft_bodies[0].num_clusters() > 0, "the scene must use cluster contact");
    let (soft_force, lowest) = settled_support(&scene, 3000, 1000);
    // Past 2 s the box has settled enough for a 1 s mean within 5 % (1.990 N at 2 s, 1.9993 N at
    // 10 s, measured).
    assert!((soft_force - scene.press_force).abs() < 0.05 * scene.press_force, "soft force {soft_force} N");
    // The 0.426 m box sags ~7 cm under its own weight (kLST 0.7); on the table the ball would sit
    // at one radius.
    assert!(lowest > 0.3, "probe reached z {lowest} m (table contact at {PROBE_RADIUS})");
}

/// The 13 × 13 × 7 lattice's 85 mg nodes give way under the 2 N point load with Bullet's single
/// position iteration (the probe ended on the table); the scene uses 3 iterations for it.
#[test]
fn probe_rests_on_fine_lattice_not_on_table() {
    assert_probe_rests_on_soft_body([13, 13, 7]);
}

#[test]
fn probe_rests_on_benchmark_cloth_without_passing_through() {
    let scene = scenes::cloth(30).expect("scene");
    let (probe, soft) = (scene.probe.expect("probe"), scene.soft.expect("cloth"));
    let pins: Vec<usize> = (0..900).filter(|&i| scene.model.soft_bodies[0].desc.masses[i] == 0.0).collect();
    assert_eq!(pins.len(), 4, "the cloth is pinned at its four corners");
    let mut state = scene.initial_state();
    sim_core::step::step_n(&scene.model, &mut state, 3000).expect("steps");
    let positions = &state.soft_body(soft).positions;
    for &p in &pins {
        assert_eq!(positions[p], scene.model.soft_bodies[0].desc.nodes[p], "pin {p} moved");
    }
    let tip = state.body_pose(probe).translation;
    // Not through: every cloth node within the probe's footprint lies below its centre.
    let under = positions.iter().filter(|p| (p.x - tip.x).hypot(p.y - tip.y) < PROBE_RADIUS);
    let mut count = 0;
    for p in under {
        count += 1;
        assert!(p.z < tip.z, "cloth node {p:?} above probe centre {tip:?}: the probe passed through");
    }
    assert!(count > 0, "no cloth node under the probe at {tip:?}");
    // After 3 s of an overdamped cloth (kDP 0.8) the probe is at rest: the cloth alone carries
    // the 2 N press to 2 %.
    let f = state.contact_force_from_soft(probe, soft).z;
    assert!((f - scene.press_force).abs() < 0.02 * scene.press_force, "cloth pushes the probe with {f} N");
}
