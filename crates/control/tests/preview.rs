//! The beyond-thesis preview law on the simulated arm: the 5 Hz target on the rigid
//! cylinder, against the thesis PI on the same run.

use control::experiment::*;

/// The target for the beyond-thesis controller: mean |F − F*| within 0.1 N at 5 Hz.
const TARGET_5HZ_MEAN_ABS_ERROR_N: f64 = 0.1;

#[test]
fn preview_tracks_the_5hz_sinusoid_within_0_1n_and_beats_the_thesis_pi() {
    let options = SinusoidOptions { frequencies_hz: vec![5.0], ..SinusoidOptions::default() };
    let runs =
        sinusoid(&[Body::Cylinder], &[Controller::Preview, Controller::ThesisCartesian], &options, &|| {}).unwrap();
    let raw = |c: Controller| {
        let run = runs.iter().find(|r| r.controller == c).unwrap();
        assert_eq!(run.aborted, None);
        run.raw_metrics.as_ref().expect("approach reached").mean_abs_error
    };
    let (preview, thesis) = (raw(Controller::Preview), raw(Controller::ThesisCartesian));
    eprintln!("5 Hz, unfiltered force: preview {preview:.4} N, thesis PI {thesis:.4} N");
    // Measured on the force the sensor reads before the N = 10 filter, which alone would put
    // any perfectly tracked 5 Hz force 0.35 N (mean) away from its target.
    assert!(preview < TARGET_5HZ_MEAN_ABS_ERROR_N, "preview {preview} N");
    assert!(preview < thesis, "preview {preview} N vs thesis {thesis} N");
}
