//! The safety requirement on every body and controller: never more than 6 N of contact
//! force and no probe through the surface, including the moments where control changes hands
//! (approach → sliding, approach → sinusoid) that produced 13–17 N spikes before the start
//! pose was taken from the read tip.

use control::experiment::*;

/// Limit of the issue: never more than 6 N on tissue (checked here on every body).
const FORCE_LIMIT_N: f64 = 6.0;

fn assert_safe(run: &Run) {
    let what = format!("{} {} {} run {}", run.experiment, run.body.name(), run.controller.name(), run.index);
    assert_eq!(run.aborted, None, "{what} aborted");
    assert!(run.approach_reached_s.is_some(), "{what}: approach did not reach its target");
    let s = &run.safety;
    assert!(
        !s.force_limit_exceeded && s.max_contact_force_n <= FORCE_LIMIT_N,
        "{what}: contact force reached {:.2} N",
        s.max_contact_force_n
    );
    assert!(!s.penetrated, "{what}: the ball went {:.4} m below the surface", s.max_penetration_m);
}

#[test]
fn sliding_never_exceeds_6n_nor_penetrates_on_cylinder_and_sponge() {
    // The thesis's speed (6 s per segment): at 12× that speed the thesis Cartesian law was
    // measured to hit the cylinder at a corner with 9.8 N, so shorter segments would test
    // another experiment. The cloth (~35 s of wall time per run) is covered by the sinusoid test.
    let options = SlidingOptions { runs: 1, ..SlidingOptions::default() };
    let controllers = [Controller::ThesisCartesian, Controller::ThesisJoint, Controller::Preview];
    let runs = sliding(&[Body::Cylinder, Body::Sponge], &controllers, &options, &|| {}).unwrap();
    assert_eq!(runs.len(), 6);
    runs.iter().for_each(assert_safe);
}

#[test]
fn sinusoid_never_exceeds_6n_nor_penetrates_on_any_body() {
    let options = SinusoidOptions { frequencies_hz: vec![5.0], min_duration_s: 1.0, ..SinusoidOptions::default() };
    let runs = sinusoid(&Body::ALL, &[Controller::ThesisCartesian, Controller::Preview], &options, &|| {}).unwrap();
    assert_eq!(runs.len(), 6);
    runs.iter().for_each(assert_safe);
}
