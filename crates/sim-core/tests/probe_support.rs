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

/// Known failure (see the perf3 report): with Bullet's piterations 1 the 13×13×7 lattice's
/// 85 mg nodes give way under the 2 N point load (a single PBD node contact carries
/// m·Δx/dt², so it needs Δx ≈ 2.4 cm per step), the surface wraps around the probe and closes
/// over it, and the probe ends on the table. piterations 2 or 4 soft substeps hold it.
#[test]
#[ignore = "known bug: the probe sinks through the 13x13x7 lattice onto the table"]
fn probe_rests_on_fine_lattice_not_on_table() {
    assert_probe_rests_on_soft_body([13, 13, 7]);
}
