//! Beyond the thesis: a force law whose PI gains are scheduled on an online estimate of the
//! contact stiffness, so the closed-loop bandwidth does not depend on the body touched.
//!
//! # Derivation
//! With the hybrid structure `x_des = x_read + u` and a position loop that tracks within a
//! tick, the press coordinate obeys `x[k+1] = x[k] + u[k]`, and a contact of stiffness `k`
//! gives `F[k+1] = F[k] + k·u[k]`. With the per-tick PI `u = kp·e + ki·Σe` (`e = F* − F`,
//! constant F*), the error obeys
//! `e[k+1] = e[k] − K_p e[k] − K_i Σ_{j≤k} e[j]` with dimensionless loop gains
//! `K_p = k·kp`, `K_i = k·ki`, i.e. the characteristic polynomial
//! `z² + (K_p + K_i − 2) z + (1 − K_p)`.
//! Placing a double pole at `r = exp(−ω dt)` (`ω = 2π f_bw`, the desired closed-loop
//! bandwidth) means matching `(z − r)²`:
//!
//! `K_p = 1 − r²`, `K_i = (1 − r)²`, hence `kp = (1 − r²)/k̂`, `ki = (1 − r)²/k̂`.
//!
//! For `ω dt ≪ 1` this is `kp ≈ 2ω dt/k̂`, `ki ≈ (ω dt)²/k̂`. Because only the products
//! `k·kp`, `k·ki` enter, scheduling on `k̂` keeps the poles, and so the bandwidth, fixed.
//!
//! Feed-forward for moving targets: the change of force the target asks for in one tick is
//! `Ḟ*·dt`, which a contact of stiffness `k̂` produces with `Δx_ff = Ḟ*·dt/k̂`.
//!
//! # Estimator
//! Scalar recursive least squares with exponential forgetting λ on increments
//! `ΔF = k·Δx` between consecutive ticks. Increments (rather than `F = a + k x`) remove the
//! unknown surface position. Updates are skipped when `|Δx|` is below an excitation
//! threshold (otherwise forgetting inflates the covariance while nothing is learned) or
//! when either force is below a contact threshold (out of contact ΔF = 0 would drive k̂ to
//! zero and the gains to infinity); k̂ is clamped to configured bounds.

use crate::force_law::{ForceLaw, ForceLawInput};
use serde::Serialize;
use thiserror::Error;

/// Invalid adaptive-law configuration.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AdaptiveError {
    /// A parameter is not finite or outside its range.
    #[error("adaptive force law: field `{field}` must be {requirement}, got {value}")]
    BadValue {
        /// Name of the offending field.
        field: &'static str,
        /// The constraint violated.
        requirement: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Configuration of the [`StiffnessEstimator`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RlsConfig {
    /// Initial stiffness guess k̂₀ (N/m).
    pub initial_stiffness: f64,
    /// Initial (and maximum) covariance P (in (N/m)² per N², i.e. 1/m²); large = trust data.
    pub initial_covariance: f64,
    /// Forgetting factor λ in (0, 1]; the memory is about 1/(1 − λ) updates.
    pub forgetting: f64,
    /// Minimum |Δx| (m) for an update.
    pub min_excitation: f64,
    /// Minimum force (N) at both ends of an increment for an update.
    pub min_contact_force: f64,
    /// Lower bound of k̂ (N/m), > 0.
    pub min_stiffness: f64,
    /// Upper bound of k̂ (N/m).
    pub max_stiffness: f64,
}

impl RlsConfig {
    /// Defaults sized for the thesis scenario (0.1–10 mm/tick motions, forces of ~2 N):
    /// λ = 0.98 (≈ 50-tick memory, 0.5 s at 100 Hz), P₀ = 10¹² 1/m² so that a 0.1 mm
    /// increment (P₀Δx² = 10⁴ ≫ λ) is trusted at once, 1 µm excitation threshold.
    pub fn with_initial_stiffness(initial_stiffness: f64) -> Self {
        Self {
            initial_stiffness,
            initial_covariance: 1.0e12,
            forgetting: 0.98,
            min_excitation: 1.0e-6,
            min_contact_force: 0.05,
            min_stiffness: 1.0,
            max_stiffness: 1.0e7,
        }
    }

    fn validate(&self) -> Result<(), AdaptiveError> {
        let positive = |field, value: f64| check(field, "finite and > 0", value, value.is_finite() && value > 0.0);
        positive("initial_covariance", self.initial_covariance)?;
        positive("min_stiffness", self.min_stiffness)?;
        check("forgetting", "in (0, 1]", self.forgetting, self.forgetting > 0.0 && self.forgetting <= 1.0)?;
        let non_negative =
            |field, value: f64| check(field, "finite and >= 0", value, value.is_finite() && value >= 0.0);
        non_negative("min_excitation", self.min_excitation)?;
        non_negative("min_contact_force", self.min_contact_force)?;
        check(
            "max_stiffness",
            "finite and >= min_stiffness",
            self.max_stiffness,
            self.max_stiffness.is_finite() && self.max_stiffness >= self.min_stiffness,
        )?;
        check(
            "initial_stiffness",
            "within [min_stiffness, max_stiffness]",
            self.initial_stiffness,
            self.initial_stiffness >= self.min_stiffness && self.initial_stiffness <= self.max_stiffness,
        )
    }
}

/// Online contact-stiffness estimate from (press coordinate, force) pairs.
#[derive(Debug, Clone)]
pub struct StiffnessEstimator {
    config: RlsConfig,
    stiffness: f64,
    covariance: f64,
    previous: Option<(f64, f64)>,
    updates: u64,
}

impl StiffnessEstimator {
    /// Validates `config` and starts at its initial guess.
    pub fn new(config: RlsConfig) -> Result<Self, AdaptiveError> {
        config.validate()?;
        Ok(Self {
            stiffness: config.initial_stiffness,
            covariance: config.initial_covariance,
            config,
            previous: None,
            updates: 0,
        })
    }

    /// Current estimate k̂ (N/m).
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// Number of accepted updates since construction or reset.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Feeds the press coordinate `x` (m, increasing into the body) and the force (N) of
    /// this tick; returns k̂.
    pub fn observe(&mut self, press_coordinate: f64, force: f64) -> f64 {
        if let Some((x0, f0)) = self.previous {
            let contact = f0.min(force) >= self.config.min_contact_force;
            if contact {
                self.observe_increment(press_coordinate - x0, force - f0);
            }
        }
        self.previous = Some((press_coordinate, force));
        self.stiffness
    }

    /// One RLS step on an increment pair `(Δx, ΔF)`; returns k̂.
    pub fn observe_increment(&mut self, dx: f64, df: f64) -> f64 {
        // NaN Δx fails the comparison and is skipped too.
        let excited = dx.abs() >= self.config.min_excitation;
        if !excited || !df.is_finite() {
            return self.stiffness;
        }
        let lambda = self.config.forgetting;
        let denominator = lambda + dx * dx * self.covariance;
        let gain = self.covariance * dx / denominator;
        let updated = self.stiffness + gain * (df - dx * self.stiffness);
        self.stiffness = updated.clamp(self.config.min_stiffness, self.config.max_stiffness);
        // P ← (P − g·Δx·P)/λ simplifies to P/(λ + Δx²P).
        self.covariance = (self.covariance / denominator).min(self.config.initial_covariance);
        self.updates += 1;
        self.stiffness
    }

    /// Back to the initial guess and covariance.
    pub fn reset(&mut self) {
        self.stiffness = self.config.initial_stiffness;
        self.covariance = self.config.initial_covariance;
        self.previous = None;
        self.updates = 0;
    }
}

/// Configuration of the [`AdaptiveForceLaw`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdaptiveConfig {
    /// Control period (s).
    pub dt: f64,
    /// Desired closed-loop bandwidth f_bw (Hz), below the Nyquist rate 1/(2 dt).
    pub bandwidth_hz: f64,
    /// +1 or −1: sign of the coordinate change that increases the force.
    pub press_direction: f64,
    /// Add the target-rate feed-forward `Ḟ*·dt/k̂`.
    pub feed_forward: bool,
    /// Optional limit on |x_des − x_read| per tick (m); the integral does not wind up
    /// against it (conditional integration).
    pub max_step: Option<f64>,
    /// Stiffness estimator settings.
    pub estimator: RlsConfig,
}

/// Stiffness-scheduled PI with optional feed-forward (see the module documentation).
#[derive(Debug, Clone)]
pub struct AdaptiveForceLaw {
    config: AdaptiveConfig,
    estimator: StiffnessEstimator,
    /// Integral term in position units, so gain changes are bumpless.
    integral: f64,
    loop_kp: f64,
    loop_ki: f64,
}

impl AdaptiveForceLaw {
    /// Validates `config` and builds the law.
    pub fn new(config: AdaptiveConfig) -> Result<Self, AdaptiveError> {
        let dt = config.dt;
        check("dt", "finite and > 0", dt, dt.is_finite() && dt > 0.0)?;
        let f = config.bandwidth_hz;
        check("bandwidth_hz", "in (0, 1/(2 dt))", f, f > 0.0 && f < 0.5 / dt)?;
        let d = config.press_direction;
        check("press_direction", "±1", d, d == 1.0 || d == -1.0)?;
        if let Some(m) = config.max_step {
            check("max_step", "finite and > 0", m, m.is_finite() && m > 0.0)?;
        }
        let estimator = StiffnessEstimator::new(config.estimator.clone())?;
        let r = (-2.0 * std::f64::consts::PI * f * dt).exp();
        Ok(Self { loop_kp: 1.0 - r * r, loop_ki: (1.0 - r) * (1.0 - r), config, estimator, integral: 0.0 })
    }

    /// The stiffness estimator.
    pub fn estimator(&self) -> &StiffnessEstimator {
        &self.estimator
    }

    /// Dimensionless loop gains `(K_p, K_i) = (1 − r², (1 − r)²)`.
    pub fn loop_gains(&self) -> (f64, f64) {
        (self.loop_kp, self.loop_ki)
    }

    /// Scheduled `(kp, ki)` (m/N per tick) for the current estimate.
    pub fn scheduled_gains(&self) -> (f64, f64) {
        let k = self.estimator.stiffness();
        (self.loop_kp / k, self.loop_ki / k)
    }
}

impl ForceLaw for AdaptiveForceLaw {
    fn command(&mut self, input: &ForceLawInput) -> f64 {
        let direction = self.config.press_direction;
        self.estimator.observe(direction * input.read_coordinate, input.measured_force);
        let (kp, ki) = self.scheduled_gains();
        let error = input.target_force - input.measured_force;
        let feed_forward = if self.config.feed_forward {
            input.target_force_rate * self.config.dt / self.estimator.stiffness()
        } else {
            0.0
        };
        let integral = self.integral + ki * error;
        let mut step = kp * error + integral + feed_forward;
        match self.config.max_step {
            Some(limit) if step.abs() > limit => {
                // Keep the previous integral if this increment pushes further out.
                if (integral - self.integral) * step <= 0.0 {
                    self.integral = integral;
                }
                step = step.clamp(-limit, limit);
            }
            _ => self.integral = integral,
        }
        input.read_coordinate + direction * step
    }

    fn reset(&mut self) {
        self.integral = 0.0;
        self.estimator.reset();
    }
}

fn check(field: &'static str, requirement: &'static str, value: f64, ok: bool) -> Result<(), AdaptiveError> {
    if ok { Ok(()) } else { Err(AdaptiveError::BadValue { field, requirement, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force_law::{HybridForceLaw, ThesisBody};
    use crate::trajectory::{Sinusoid, Trajectory};

    /// SplitMix64 + Box–Muller: deterministic Gaussian noise without a dependency.
    struct Noise(u64);
    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        fn gaussian(&mut self, sigma: f64) -> f64 {
            let (u1, u2) = (self.uniform(), self.uniform());
            sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        }
    }

    #[test]
    fn rejects_invalid_configuration() {
        let mut rls = RlsConfig::with_initial_stiffness(100.0);
        rls.forgetting = 1.5;
        assert!(StiffnessEstimator::new(rls).is_err());
        let rls = RlsConfig::with_initial_stiffness(0.0);
        assert!(matches!(
            StiffnessEstimator::new(rls),
            Err(AdaptiveError::BadValue { field: "initial_stiffness", .. })
        ));
        let mut cfg = config(100.0, true);
        cfg.bandwidth_hz = 60.0; // above Nyquist at 100 Hz
        assert!(AdaptiveForceLaw::new(cfg).is_err());
    }

    #[test]
    fn estimator_recovers_spring_stiffness_from_noisy_data() {
        // Spring F = k (z0 − z) + noise with z wandering randomly; press coordinate x = −z.
        let (k, z0, sigma) = (800.0, 0.02, 0.01);
        let mut noise = Noise(7);
        let mut rls = RlsConfig::with_initial_stiffness(100.0);
        rls.forgetting = 0.995;
        let mut est = StiffnessEstimator::new(rls).unwrap();
        let mut z = 0.0175;
        for _ in 0..3000 {
            z += (noise.uniform() - 0.5) * 2.0e-4;
            z = z.clamp(0.016, 0.019);
            let force = k * (z0 - z) + noise.gaussian(sigma);
            est.observe(-z, force);
        }
        // Steady-state spread of k̂: the increment noise has σ√2 = 0.014 N, the excitation
        // |Δz|rms = 5.8e-5 m, and λ = 0.995 averages ~200 increments (400 with the
        // correlated-noise factor ≈ 1), so σ(k̂) ≈ 0.014/(5.8e-5·√200) ≈ 17 N/m ≈ 2 %;
        // 5 % is a 2.4σ bound.
        let rel = (est.stiffness() - k).abs() / k;
        assert!(rel < 0.05, "k̂ = {}", est.stiffness());
        assert!(est.updates() > 2900);
    }

    #[test]
    fn estimator_ignores_no_contact_and_no_motion() {
        let mut est = StiffnessEstimator::new(RlsConfig::with_initial_stiffness(300.0)).unwrap();
        est.observe(0.0, 0.0);
        est.observe(0.001, 0.0); // moving in the air
        est.observe(0.001, 1.0);
        est.observe(0.001, 1.2); // no motion
        assert_eq!(est.stiffness(), 300.0);
        assert_eq!(est.updates(), 0);
        est.observe(0.002, 2.2);
        assert!((est.stiffness() - 1000.0).abs() < 1.0, "{}", est.stiffness());
        est.reset();
        assert_eq!(est.stiffness(), 300.0);
    }

    #[test]
    fn scheduled_gains_place_double_pole() {
        let law = AdaptiveForceLaw::new(config(500.0, false)).unwrap();
        let (kp_loop, ki_loop) = law.loop_gains();
        let r = (-2.0 * std::f64::consts::PI * 10.0 * 0.01f64).exp();
        // (z − r)² = z² + (K_p + K_i − 2) z + (1 − K_p).
        assert!((kp_loop + ki_loop - 2.0 + 2.0 * r).abs() < 1e-15);
        assert!((1.0 - kp_loop - r * r).abs() < 1e-15);
        let (kp, ki) = law.scheduled_gains();
        assert!((kp * 500.0 - kp_loop).abs() < 1e-15 && (ki * 500.0 - ki_loop).abs() < 1e-15);
    }

    fn config(initial_stiffness: f64, feed_forward: bool) -> AdaptiveConfig {
        AdaptiveConfig {
            dt: 0.01,
            bandwidth_hz: 10.0,
            press_direction: 1.0,
            feed_forward,
            max_step: None,
            estimator: RlsConfig::with_initial_stiffness(initial_stiffness),
        }
    }

    /// Scalar plant: position loop with first-order lag `x += β (x_des − x)` per tick,
    /// contact `F = k·max(0, x)` plus Gaussian noise; 5 Hz sinusoidal target 2 ± 0.5 N.
    /// Returns the RMS force error after the first 2 s (estimator and loop transients).
    fn track_sinusoid(law: &mut dyn ForceLaw, k: f64) -> f64 {
        let dt = 0.01;
        let beta = 0.7;
        let target = Sinusoid::new(2.0, 0.5, 5.0, 0.0).unwrap();
        let mut noise = Noise(42);
        let mut x = 2.0 / k;
        let (mut sum_sq, mut count) = (0.0, 0);
        for i in 0..600 {
            let t = i as f64 * dt;
            let force = k * x.max(0.0) + noise.gaussian(0.005);
            let input = ForceLawInput {
                target_force: target.sample(t),
                target_force_rate: target.rate(t),
                measured_force: force,
                read_coordinate: x,
            };
            let x_des = law.command(&input);
            if t >= 2.0 {
                let e = input.target_force - force;
                sum_sq += if e.is_finite() { e * e } else { f64::INFINITY };
                count += 1;
            }
            x += beta * (x_des - x);
        }
        (sum_sq / count as f64).sqrt()
    }

    #[test]
    fn adaptive_beats_fixed_pi_on_5hz_target_across_stiffness() {
        let mut adaptive_rms = Vec::new();
        for k in [200.0, 800.0, 2000.0] {
            let mut fixed = HybridForceLaw::thesis(ThesisBody::Cylinder, 1.0).unwrap();
            let fixed_rms = track_sinusoid(&mut fixed, k);
            // Deliberately wrong initial guess: the estimator must find k itself.
            let mut adaptive = AdaptiveForceLaw::new(config(150.0, true)).unwrap();
            let rms = track_sinusoid(&mut adaptive, k);
            let k_hat = adaptive.estimator().stiffness();
            // After 6 s of 5 Hz excitation with 5 mN noise the estimate is well inside 5 %.
            assert!((k_hat - k).abs() / k < 0.05, "k = {k}: k̂ = {k_hat}");
            assert!(rms < fixed_rms, "k = {k}: adaptive {rms} vs fixed {fixed_rms}");
            adaptive_rms.push(rms);
        }
        // Once k̂ ≈ k the error dynamics in force units do not depend on k (only k·kp and
        // k·ki enter), so the RMS error is the same for all bodies; 10 % allows for the
        // residual estimation error of a few tenths of a percent acting on a 5 Hz error.
        let (lo, hi) = adaptive_rms.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
        assert!(hi / lo < 1.1, "{adaptive_rms:?}");
    }

    #[test]
    fn feed_forward_reduces_sinusoid_tracking_error() {
        let mut with = AdaptiveForceLaw::new(config(800.0, true)).unwrap();
        let mut without = AdaptiveForceLaw::new(config(800.0, false)).unwrap();
        let (a, b) = (track_sinusoid(&mut with, 800.0), track_sinusoid(&mut without, 800.0));
        assert!(a < b, "with ff {a}, without {b}");
    }

    #[test]
    fn step_limit_bounds_each_correction() {
        let mut cfg = config(100.0, false);
        cfg.max_step = Some(1.0e-4);
        let mut law = AdaptiveForceLaw::new(cfg).unwrap();
        for i in 0..50 {
            let read = i as f64 * 1.0e-4;
            let input =
                ForceLawInput { target_force: 2.0, target_force_rate: 0.0, measured_force: 0.0, read_coordinate: read };
            let cmd = law.command(&input);
            assert!((cmd - read).abs() <= 1.0e-4 + 1e-18);
        }
        // Saturated the whole time by kp·e alone, with the error pushing the same way: the
        // conditional integration never accepted an increment.
        assert_eq!(law.integral, 0.0);
    }
}
