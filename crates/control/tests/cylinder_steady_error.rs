//! Why the joint-space law beats the Cartesian one on the rigid cylinder, unlike in the thesis:
//! on a body that does not move, both laws' error is the steady error of a PI whose required
//! output drifts with the shaft angle, and the Cartesian law's requirement drifts twice as fast.
//!
//! The compliant insertion pushes along the shaft, at θ from vertical, while the sensor reads
//! world z: the frictionless contact needs a servo force F*·cos θ. The joint law's output is
//! the insertion's deflection, so it needs Δq3 = F*·cos θ / K; the Cartesian law's output is a
//! z offset that goes down the shaft as Δz / cos θ, so it needs Δz = F*·cos² θ / K. On a rigid
//! body the read coordinate stays on the surface and only the I term (ki per tick) moves the
//! output, so it lags a requirement R(t) by a steady error e = (dR/dt)·dt / ki. The rate of
//! cos² θ is 2·cos θ times that of cos θ.

use control::experiment::*;
use control::force_law::THESIS_CONTROL_DT;

/// Least-squares slope through the origin of `measured` on `predicted`, and the fraction of
/// the measured variance about its mean that the prediction itself (slope 1) explains.
fn fit(predicted: &[f64], measured: &[f64]) -> (f64, f64) {
    let slope =
        predicted.iter().zip(measured).map(|(p, m)| p * m).sum::<f64>() / predicted.iter().map(|p| p * p).sum::<f64>();
    let mean = measured.iter().sum::<f64>() / measured.len() as f64;
    let residual: f64 = predicted.iter().zip(measured).map(|(p, m)| (m - p).powi(2)).sum();
    let total: f64 = measured.iter().map(|m| (m - mean).powi(2)).sum();
    (slope, 1.0 - residual / total)
}

/// Mean error and predicted steady error per 0.5 s bin of one sliding run on the cylinder,
/// leaving out the approach and the first second after each waypoint (the turn's transient).
/// `power` is 1 for the joint law's requirement F*·cos θ / K, 2 for the Cartesian law's.
fn bins(controller: Controller, power: i32) -> (Vec<f64>, Vec<f64>) {
    let options = SlidingOptions { runs: 1, ..SlidingOptions::default() };
    let run = run_variation(Body::Cylinder, controller, 0, &options).unwrap();
    assert_eq!(run.aborted, None);
    let start = run.approach_reached_s.expect("the approach reached 2 N");
    let k = options.control.insertion_stiffness;
    let ki = Body::Cylinder.thesis_body().pi_gains().ki;
    let requirement = |r: &Row| {
        let cos = r.z_read.abs() / (r.x_read.powi(2) + r.y_read.powi(2) + r.z_read.powi(2)).sqrt();
        r.f_target * cos.powi(power) / k
    };
    let (mut predicted, mut measured) = (Vec::new(), Vec::new());
    for bin in run.rows.chunks_exact(50) {
        let (first, last) = (&bin[0], &bin[bin.len() - 1]);
        let since_start = first.t - start;
        if since_start < 0.0 || since_start % options.segment_s < 1.0 || last.t - start > 4.0 * options.segment_s {
            continue;
        }
        let rate = (requirement(last) - requirement(first)) / (last.t - first.t);
        predicted.push(rate * THESIS_CONTROL_DT / ki);
        measured.push(bin.iter().map(|r| r.error).sum::<f64>() / bin.len() as f64);
    }
    (predicted, measured)
}

#[test]
fn cartesian_law_error_on_the_cylinder_is_the_pi_lagging_its_cos2_requirement() {
    let (predicted, measured) = bins(Controller::ThesisCartesian, 2);
    let (slope, explained) = fit(&predicted, &measured);
    let mean_abs = |v: &[f64]| v.iter().map(|e| e.abs()).sum::<f64>() / v.len() as f64;
    eprintln!(
        "Cartesian: {} bins, measured = {slope:.3} × predicted, prediction explains {explained:.3}; mean |e| {:.4} N, predicted {:.4} N",
        measured.len(),
        mean_abs(&measured),
        mean_abs(&predicted)
    );
    assert!(measured.len() >= 30, "only {} bins", measured.len());
    // Measured 1.04 × and 93 % (99 % and 97 % with the top untilted): no parameter is fitted.
    // The remaining few per cent are the top's 4.4° tilt and the filter's 45 ms delay.
    assert!((slope - 1.0).abs() < 0.1, "measured error is {slope} × the predicted steady error");
    assert!(explained > 0.85, "the prediction explains only {explained} of the error's variance");
}

#[test]
fn joint_law_error_on_the_cylinder_follows_its_cos_requirement() {
    let (predicted, measured) = bins(Controller::ThesisJoint, 1);
    let (slope, explained) = fit(&predicted, &measured);
    eprintln!("joint: {} bins, measured = {slope:.3} × predicted, prediction explains {explained:.3}", measured.len());
    // Measured 0.91 ×, explaining 41 %: the joint law also sees the insertion's own depth
    // changes as q1/q2 step, which reach the force through the servo's dynamics. The slope
    // still says this drift is its main steady error; the Cartesian law's 2·cos θ ≈ 1.85 times
    // faster-drifting requirement is what makes it the worse of the two on a rigid body.
    assert!((slope - 1.0).abs() < 0.2, "measured error is {slope} × the predicted steady error");
}
