//! Scalar signal filters for the sensed contact force.
//!
//! The thesis filtered the force read from the simulator with a moving average of
//! N = 10 samples at its 100 Hz control rate (§4.3.1, Test 1). [`MovingAverage`] reproduces it;
//! [`FirstOrderLowPass`] is the usual alternative with a specified cut-off frequency.

use thiserror::Error;

/// Invalid filter parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    /// `window` of a moving average must be at least one sample.
    #[error("moving average: field `window` must be >= 1, got {0}")]
    EmptyWindow(usize),
    /// A frequency or time step is zero, negative or not finite.
    #[error("low-pass filter: field `{field}` must be finite and > 0, got {value}")]
    NonPositive {
        /// Name of the offending field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Moving average over the last `window` samples, O(1) per update.
///
/// While the window is filling (fewer than `window` samples seen since construction or
/// [`reset`](Self::reset)) the output is the mean of the samples seen so far, so the first
/// output equals the first input and there is no start-up bias towards zero.
///
/// Exactness: the running sum is kept with Neumaier (improved Kahan) compensation and is
/// recomputed from the stored samples every `window` updates, so rounding error cannot
/// accumulate over long runs: it stays bounded by that of summing `2·window` numbers.
/// A non-finite input poisons the output until it has left the window and the next
/// recomputation has happened (at most `2·window` further samples).
#[derive(Debug, Clone)]
pub struct MovingAverage {
    buffer: Vec<f64>,
    /// Index of the slot the next sample overwrites.
    head: usize,
    filled: usize,
    sum: f64,
    compensation: f64,
}

impl MovingAverage {
    /// A moving average over `window` samples; the thesis used `window = 10`.
    pub fn new(window: usize) -> Result<Self, FilterError> {
        if window == 0 {
            return Err(FilterError::EmptyWindow(window));
        }
        Ok(Self { buffer: vec![0.0; window], head: 0, filled: 0, sum: 0.0, compensation: 0.0 })
    }

    /// Window length N.
    pub fn window(&self) -> usize {
        self.buffer.len()
    }

    /// Whether `window` samples have been seen since construction or the last reset.
    pub fn is_full(&self) -> bool {
        self.filled == self.buffer.len()
    }

    /// Pushes one sample and returns the current average.
    pub fn update(&mut self, sample: f64) -> f64 {
        let window = self.buffer.len();
        if self.filled == window {
            let leaving = self.buffer[self.head];
            self.add(-leaving);
        } else {
            self.filled += 1;
        }
        self.buffer[self.head] = sample;
        self.add(sample);
        self.head += 1;
        if self.head == window {
            self.head = 0;
            self.recompute();
        }
        self.value().unwrap_or(sample)
    }

    /// Current average, `None` before the first sample.
    pub fn value(&self) -> Option<f64> {
        (self.filled > 0).then(|| (self.sum + self.compensation) / self.filled as f64)
    }

    /// Forgets all samples.
    pub fn reset(&mut self) {
        self.head = 0;
        self.filled = 0;
        self.sum = 0.0;
        self.compensation = 0.0;
    }

    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.compensation += (self.sum - t) + x;
        } else {
            self.compensation += (x - t) + self.sum;
        }
        self.sum = t;
    }

    fn recompute(&mut self) {
        self.sum = 0.0;
        self.compensation = 0.0;
        for i in 0..self.filled {
            let x = self.buffer[i];
            self.add(x);
        }
    }
}

/// First-order low-pass `y[k] = y[k-1] + α (x[k] − y[k-1])` with `α = 1 − exp(−2π f_c dt)`.
///
/// This α is the exact (pole-matching / step-invariant) discretisation of the continuous
/// filter `τ ẏ = x − y` with `τ = 1/(2π f_c)` for an input held constant over each sample:
/// the step response equals the continuous one at the sample instants.
///
/// The first sample after construction or [`reset`](Self::reset) initialises the state
/// (output = input), avoiding a start-up transient from zero; use
/// [`reset_to`](Self::reset_to) to start from a chosen state instead.
#[derive(Debug, Clone)]
pub struct FirstOrderLowPass {
    alpha: f64,
    state: Option<f64>,
}

impl FirstOrderLowPass {
    /// Low-pass with cut-off `cutoff_hz` sampled every `dt` seconds.
    pub fn new(cutoff_hz: f64, dt: f64) -> Result<Self, FilterError> {
        positive("cutoff_hz", cutoff_hz)?;
        positive("dt", dt)?;
        let alpha = -(-2.0 * std::f64::consts::PI * cutoff_hz * dt).exp_m1();
        Ok(Self { alpha, state: None })
    }

    /// The smoothing factor α in (0, 1).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Pushes one sample and returns the filtered value.
    pub fn update(&mut self, sample: f64) -> f64 {
        let y = match self.state {
            None => sample,
            Some(prev) => prev + self.alpha * (sample - prev),
        };
        self.state = Some(y);
        y
    }

    /// Current output, `None` before the first sample.
    pub fn value(&self) -> Option<f64> {
        self.state
    }

    /// Forgets the state; the next sample initialises it.
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// Sets the state to `value`, as if the filter had settled there.
    pub fn reset_to(&mut self, value: f64) {
        self.state = Some(value);
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), FilterError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(FilterError::NonPositive { field, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::fit_sinusoid;
    use std::f64::consts::PI;

    #[test]
    fn moving_average_rejects_empty_window() {
        assert_eq!(MovingAverage::new(0).unwrap_err(), FilterError::EmptyWindow(0));
    }

    #[test]
    fn moving_average_fills_then_slides() {
        let mut ma = MovingAverage::new(3).unwrap();
        assert_eq!(ma.value(), None);
        // Filling: mean of what has been seen.
        assert_eq!(ma.update(3.0), 3.0);
        assert_eq!(ma.update(6.0), 4.5);
        assert!(!ma.is_full());
        assert_eq!(ma.update(9.0), 6.0);
        assert!(ma.is_full());
        // Sliding: 3 leaves.
        assert_eq!(ma.update(12.0), 9.0);
        ma.reset();
        assert_eq!(ma.value(), None);
        assert_eq!(ma.update(1.0), 1.0);
    }

    #[test]
    fn moving_average_step_response_reaches_step_after_window() {
        let n = 10;
        let mut ma = MovingAverage::new(n).unwrap();
        for _ in 0..n {
            ma.update(0.0);
        }
        for k in 1..=n {
            let y = ma.update(2.0);
            // After k samples of the step, k of the N samples are 2.0: exact in binary
            // up to the single division, hence 1 ulp-scale tolerance.
            let expected = 2.0 * k as f64 / n as f64;
            assert!((y - expected).abs() <= 4.0 * f64::EPSILON, "k={k}: {y}");
        }
    }

    #[test]
    fn moving_average_does_not_drift_over_long_runs() {
        // A large offset plus small varying part is the worst case for a naive running sum
        // (catastrophic cancellation accumulates every add/subtract pair).
        let n = 10;
        let mut ma = MovingAverage::new(n).unwrap();
        let signal = |k: usize| 1.0e6 + ((k as f64) * 0.37).sin() * 1.0e-3;
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let y = ma.update(signal(k));
            if k >= n {
                let direct: f64 = (k + 1 - n..=k).map(signal).sum::<f64>() / n as f64;
                worst = worst.max((y - direct).abs());
            }
        }
        // Both values are means of ten numbers near 1e6, each with rounding error of a few
        // ulp(1e6) ≈ 1.2e-10; a drifting sum would grow far past this over 2e5 updates.
        assert!(worst < 1.0e-9, "worst deviation {worst}");
    }

    #[test]
    fn low_pass_rejects_bad_parameters() {
        assert!(FirstOrderLowPass::new(0.0, 0.01).is_err());
        assert!(FirstOrderLowPass::new(5.0, -0.01).is_err());
        assert!(FirstOrderLowPass::new(f64::NAN, 0.01).is_err());
    }

    #[test]
    fn low_pass_step_response_matches_continuous_filter_at_samples() {
        let (fc, dt) = (2.0, 0.01);
        let tau = 1.0 / (2.0 * PI * fc);
        let mut lp = FirstOrderLowPass::new(fc, dt).unwrap();
        lp.reset_to(0.0);
        for k in 1..=200 {
            let y = lp.update(1.0);
            let continuous = 1.0 - (-(k as f64) * dt / tau).exp();
            // Step invariance makes the two equal up to rounding of ~k recursive updates.
            assert!((y - continuous).abs() < 1.0e-13, "k={k}: {y} vs {continuous}");
        }
    }

    #[test]
    fn low_pass_dc_gain_is_one() {
        let mut lp = FirstOrderLowPass::new(5.0, 0.01).unwrap();
        lp.reset_to(0.0);
        let mut y = 0.0;
        for _ in 0..2000 {
            y = lp.update(3.5);
        }
        // (1-α)^2000 with α ≈ 0.27 is far below machine precision.
        assert!((y - 3.5).abs() < 1.0e-12);
    }

    #[test]
    fn low_pass_is_3db_down_at_cutoff() {
        let (fc, dt) = (5.0, 0.01);
        let mut lp = FirstOrderLowPass::new(fc, dt).unwrap();
        lp.reset_to(0.0);
        let omega = 2.0 * PI * fc;
        let (mut t, mut y) = (Vec::new(), Vec::new());
        for k in 0..4000 {
            let tk = k as f64 * dt;
            let out = lp.update((omega * tk).sin());
            // Skip the transient: (1-α)^1000 ≈ e^-314.
            if k >= 1000 {
                t.push(tk);
                y.push(out);
            }
        }
        let fit = fit_sinusoid(&t, &y, fc).unwrap();
        // Exact steady-state gain of the discrete filter α / (1 − (1−α) e^{−jθ}), θ = ω dt.
        let theta = omega * dt;
        let a = 1.0 - lp.alpha();
        let exact = lp.alpha() / (1.0 - 2.0 * a * theta.cos() + a * a).sqrt();
        // The fit of a pure steady-state sinusoid is exact to rounding.
        assert!((fit.amplitude - exact).abs() < 1.0e-10);
        // Against the continuous −3 dB point: expanding the discrete gain for small θ gives
        // |H|² = ½ (1 + θ²/12 + O(θ³)), i.e. a relative gain error of θ²/24. Allow twice that
        // for the higher-order terms (θ = 0.314 here).
        let tolerance = std::f64::consts::FRAC_1_SQRT_2 * 2.0 * theta * theta / 24.0;
        assert!((fit.amplitude - std::f64::consts::FRAC_1_SQRT_2).abs() < tolerance, "gain at fc = {}", fit.amplitude);
    }
}
