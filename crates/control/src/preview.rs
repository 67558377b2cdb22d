//! Beyond the thesis: preview feed-forward plus a lag-matched PI, for targets known in advance.
//!
//! # Why
//! The thesis law `x_des = x_read + PI(F* − F)` sees the force through a moving average of
//! N = 10 ticks, which delays it by (N − 1)/2 = 4.5 ticks (45 ms at 100 Hz) and, at 5 Hz,
//! attenuates it to 0.64 with 81° of lag. A feedback loop on that signal cannot follow a 5 Hz
//! target, however it is tuned. But the target F*(t) of these experiments is known ahead of time.
//!
//! # Law
//! With the hybrid structure `x_des = x_read + u` on a position servo of stiffness `K`, the
//! servo's spring deflection is `u` and, once the tip settles, the contact force is `F = K·u`
//! whatever the body (the body only sets how far the tip travels). So the command
//!
//! `u = F*(t + τ)/K̂ + kp·e_m + ki·Σ e_m`
//!
//! feeds the target forward, previewed by the plant delay `τ` (the command of a tick acts
//! from that tick on, and the force is read one tick later), and keeps the thesis PI, with the
//! thesis gains, for what the model misses (surface height, friction, K̂ error). Its error is
//! lag-matched: `e_m = MA_N(F*) − MA_N(F)`, the target passed through the same moving average
//! as the force. If the force follows the target, `e_m` is 0 at every frequency, so the
//! feedback does not fight the feed-forward; with a constant target it is the thesis PI's own
//! error, so on a sliding path this law differs from the thesis's only by the feed-forward.
//! The feed-forward is outside the loop, so with a constant target stability is the PI loop's;
//! the stiffness estimate and the harmonic correction below close slow outer loops.
//!
//! `K̂` is the servo stiffness along the press coordinate, from the plant's parameters.
//!
//! # Inverse contact dynamics (soft bodies)
//! `F = K·u` needs the tip to be still. On a soft body it is not: the read-plus-`u` command
//! makes the servo spring a force source `K·u` on the moving stage (mass `m`, servo damping
//! `D` on the joint velocity), which the contact (local stiffness `k = dF/dx`) resists:
//! `m ẍ + D ẋ + F(x) = K·u`. The depth that gives the target is `x*(t) = F⁻¹(F*(t))`, so
//! `ẋ* = Ḟ*/k` and `ẍ* ≈ F̈*/k`, and the command that makes the force follow the target is
//!
//! `K·u_ff = F* + (D/k̂)·Ḟ* + (m/k̂)·F̈*`,
//!
//! with `k̂` estimated online by recursive least squares on the increments of the unfiltered
//! force and the read press coordinate (the same sensor as the thesis PI). On the pinned cloth
//! (`k ≈ 100 N/m` at 2 N, `m = 0.226 kg`, `D = 13.4 N·s/m`) the two terms are 3.4 and 1.8
//! times the 5 Hz target's amplitude: without them the force follows the target with a gain
//! of about 0.3, 100° late. On the rigid cylinder `k̂` is large and they vanish.
//!
//! The same estimate schedules the PI's integral gain, `ki·min(1, k̂/k_ref)`: on a contact
//! softer than `k_ref` the thesis's per-tick integral rings with the moving stage (on the
//! cloth, at ~1.7 Hz, 0.3 N for a second after a 5 Hz target starts).
//!
//! # Harmonic correction (periodic targets)
//! At 5 Hz the arm is not a pure spring: with the shaft pitched the stiff outer joints share
//! the load, the ball slides, soft bodies add mass and damping, so the force's gain and phase
//! per unit `u` differ from `K̂` and the feed-forward alone misses by tenths of a newton. For a
//! target of known frequency ω the law shapes the reference the loop follows to
//! `F* + Re{C e^{iωt}}` and learns `C` (adaptive feed-forward cancellation): it demodulates the
//! *unfiltered* force error at ω and steps `C` by `rate · E / Ĥ`, where `Ĥ` is the complex
//! response at ω of the whole loop (feed-forward + PI + arm + body) from shaped reference to
//! force, itself measured online by demodulating the tick-to-tick increments of both
//! (increments remove the DC parts, which would leak into a short demodulation window).
//! Shaping the reference rather than adding to the command keeps the PI from fighting the
//! correction, and makes `Ĥ` the response of a fixed linear system, so the estimate is
//! unbiased. Averaged over a period the ω-component of the error decays by `(1 − rate)` per
//! tick.

use crate::adaptive::{RlsConfig, StiffnessEstimator};
use crate::filter::MovingAverage;
use crate::force_law::ForceLawInput;
use crate::pid::PidGains;
use serde::Serialize;
use thiserror::Error;

/// Invalid preview-law configuration.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PreviewError {
    /// A parameter is not finite or outside its range.
    #[error("preview force law: field `{field}` must be {requirement}, got {value}")]
    BadValue {
        /// Name of the offending field.
        field: &'static str,
        /// The constraint violated.
        requirement: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The contact-stiffness estimator rejected its configuration.
    #[error("preview force law: field `contact_dynamics.estimator`: {0}")]
    Estimator(String),
}

/// Configuration of the [`PreviewForceLaw`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PreviewConfig {
    /// +1 or −1: sign of the coordinate change that increases the force.
    pub press_direction: f64,
    /// Force per unit of servo deflection `u` (N/m), > 0.
    pub servo_stiffness: f64,
    /// Preview horizon τ (s), ≥ 0: how far ahead of the tick the target is fed forward.
    pub preview_s: f64,
    /// Window of the moving average applied to the measured force (ticks), so that the
    /// target is filtered the same way.
    pub filter_window: usize,
    /// PI gains on the lag-matched error (m/N, per-tick integral as in the thesis).
    pub gains: PidGains,
    /// Control period (s), for the harmonic correction's clock.
    pub dt: f64,
    /// Frequency (Hz) of a periodic target to cancel the error at; `None` for none.
    pub harmonic_hz: Option<f64>,
    /// Fraction of the harmonic error removed per tick, in (0, 0.5).
    pub harmonic_rate: f64,
    /// The stage's dynamics for the inverse contact model; `None` feeds `F*/K̂` only.
    pub contact_dynamics: Option<ContactDynamics>,
    /// With `contact_dynamics`: the integral gain is scheduled as `ki·min(1, k̂/k_ref)`
    /// with this `k_ref` (N/m, > 0); `None` keeps `ki`.
    pub integral_stiffness_ref: Option<f64>,
}

/// Dynamics of the servo stage pressing on the contact (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactDynamics {
    /// Moving mass of the stage along the press coordinate (kg), ≥ 0.
    pub mass: f64,
    /// Servo damping on the stage velocity (N·s/m), ≥ 0.
    pub damping: f64,
    /// Online estimator of the local contact stiffness `k = dF/dx`; its `min_stiffness`
    /// bounds the inverse model's terms.
    pub estimator: RlsConfig,
}

/// The target and its first two time derivatives at the preview time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetPreview {
    /// F*(t + τ) (N).
    pub force: f64,
    /// dF*/dt at t + τ (N/s).
    pub rate: f64,
    /// d²F*/dt² at t + τ (N/s²).
    pub acceleration: f64,
}

impl TargetPreview {
    /// A target held constant at `force`.
    pub fn constant(force: f64) -> Self {
        Self { force, rate: 0.0, acceleration: 0.0 }
    }
}

/// The harmonic correction's state (see the module documentation).
#[derive(Debug, Clone)]
struct Harmonic {
    omega_dt: f64,
    /// Forgetting of the response demodulation per tick.
    forget: f64,
    rate: f64,
    tick: u64,
    /// Learned reference phasor C (N).
    shaping: [f64; 2],
    /// Demodulated increments of the shaped reference and of the force.
    input: [f64; 2],
    output: [f64; 2],
    last: Option<(f64, f64)>,
}

fn div(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = b[0] * b[0] + b[1] * b[1];
    [(a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d]
}

impl Harmonic {
    fn new(frequency_hz: f64, dt: f64, rate: f64) -> Self {
        let omega_dt = 2.0 * std::f64::consts::PI * frequency_hz * dt;
        // Remember about two periods (at least 20 ticks): long enough to average the 2ω
        // ripple of the demodulation, short enough to follow a changing contact.
        let memory = (2.0 * std::f64::consts::TAU / omega_dt).max(20.0);
        // Prior: a unit response carried by a 0.01 N phasor, so that a few ticks of real
        // increments (a 0.5 N sinusoid moves ~0.1 N per tick at 5 Hz) outweigh it.
        let prior = 0.01;
        Self {
            omega_dt,
            forget: 1.0 / memory,
            rate,
            tick: 0,
            shaping: [0.0, 0.0],
            input: [prior, 0.0],
            output: [prior, 0.0],
            last: None,
        }
    }

    /// Re{C e^{iω(t_k + ahead)}} for the current tick k, `ahead` in ticks.
    fn offset(&self, ahead: f64) -> f64 {
        let phase = self.omega_dt * (self.tick as f64 + ahead);
        self.shaping[0] * phase.cos() - self.shaping[1] * phase.sin()
    }

    /// d/dt of [`Self::offset`] (per second, with the tick `dt`).
    fn offset_rate(&self, ahead: f64, dt: f64) -> f64 {
        let phase = self.omega_dt * (self.tick as f64 + ahead);
        -(self.omega_dt / dt) * (self.shaping[0] * phase.sin() + self.shaping[1] * phase.cos())
    }

    /// The complex response H at ω from shaped reference to force, its magnitude held in
    /// [0.2, 5] so that one bad estimate cannot make a step 5× too large.
    fn response(&self) -> [f64; 2] {
        let h = div(self.output, self.input);
        let m = h[0].hypot(h[1]);
        if !(m.is_finite() && m > 0.0) {
            return [1.0, 0.0];
        }
        let clamped = m.clamp(0.2, 5.0);
        [h[0] * clamped / m, h[1] * clamped / m]
    }

    /// Learns from this tick's shaped reference, unfiltered force and true target, then
    /// advances the clock.
    fn learn(&mut self, shaped: f64, force: f64, target: f64) {
        let phase = self.omega_dt * self.tick as f64;
        let rotor = [phase.cos(), -phase.sin()];
        if let Some((last_shaped, last_force)) = self.last {
            for (acc, v) in [(&mut self.input, shaped - last_shaped), (&mut self.output, force - last_force)] {
                acc[0] += self.forget * (v * rotor[0] - acc[0]);
                acc[1] += self.forget * (v * rotor[1] - acc[1]);
            }
        }
        // e·e^{−iθ} averages to E/2 over a period: step C by rate·E/H.
        let error = target - force;
        let step = div([2.0 * self.rate * error * rotor[0], 2.0 * self.rate * error * rotor[1]], self.response());
        self.shaping[0] += step[0];
        self.shaping[1] += step[1];
        self.last = Some((shaped, force));
        self.tick += 1;
    }
}

/// Preview feed-forward + lag-matched PI (see the module documentation).
#[derive(Debug, Clone)]
pub struct PreviewForceLaw {
    config: PreviewConfig,
    expected: MovingAverage,
    integral: f64,
    harmonic: Option<Harmonic>,
    stiffness: Option<StiffnessEstimator>,
}

impl PreviewForceLaw {
    /// Validates `config` and builds the law.
    pub fn new(config: PreviewConfig) -> Result<Self, PreviewError> {
        let d = config.press_direction;
        check("press_direction", "±1", d, d == 1.0 || d == -1.0)?;
        let k = config.servo_stiffness;
        check("servo_stiffness", "finite and > 0", k, k.is_finite() && k > 0.0)?;
        let tau = config.preview_s;
        check("preview_s", "finite and >= 0", tau, tau.is_finite() && tau >= 0.0)?;
        let (kp, ki) = (config.gains.kp, config.gains.ki);
        check("gains.kp", "finite and >= 0", kp, kp.is_finite() && kp >= 0.0)?;
        check("gains.ki", "finite and >= 0", ki, ki.is_finite() && ki >= 0.0)?;
        let w = config.filter_window as f64;
        let expected = MovingAverage::new(config.filter_window).map_err(|_| PreviewError::BadValue {
            field: "filter_window",
            requirement: ">= 1",
            value: w,
        })?;
        let dt = config.dt;
        check("dt", "finite and > 0", dt, dt.is_finite() && dt > 0.0)?;
        let rate = config.harmonic_rate;
        let harmonic = match config.harmonic_hz {
            Some(f) => {
                check("harmonic_hz", "in (0, 1/(2 dt))", f, f > 0.0 && f < 0.5 / dt)?;
                check("harmonic_rate", "in (0, 0.5)", rate, rate > 0.0 && rate < 0.5)?;
                Some(Harmonic::new(f, dt, rate))
            }
            None => None,
        };
        if let Some(k_ref) = config.integral_stiffness_ref {
            check("integral_stiffness_ref", "finite and > 0", k_ref, k_ref.is_finite() && k_ref > 0.0)?;
        }
        let stiffness = match &config.contact_dynamics {
            Some(c) => {
                check("contact_dynamics.mass", "finite and >= 0", c.mass, c.mass.is_finite() && c.mass >= 0.0)?;
                let d = c.damping;
                check("contact_dynamics.damping", "finite and >= 0", d, d.is_finite() && d >= 0.0)?;
                Some(StiffnessEstimator::new(c.estimator.clone()).map_err(|e| PreviewError::Estimator(e.to_string()))?)
            }
            None => None,
        };
        Ok(Self { config, expected, integral: 0.0, harmonic, stiffness })
    }

    /// Feeds one earlier (read coordinate, unfiltered force) sample to the stiffness estimate
    /// without commanding anything, e.g. the ticks of the approach that preceded this law.
    pub fn observe_contact(&mut self, read_coordinate: f64, raw_force: f64) {
        if let Some(estimator) = &mut self.stiffness {
            estimator.observe(self.config.press_direction * read_coordinate, raw_force);
        }
    }

    /// The current contact-stiffness estimate k̂ (N/m), if the inverse model is on.
    pub fn stiffness_estimate(&self) -> Option<f64> {
        self.stiffness.as_ref().map(StiffnessEstimator::stiffness)
    }

    /// The configuration.
    pub fn config(&self) -> &PreviewConfig {
        &self.config
    }

    /// Commanded coordinate for this tick. `input.target_force` is F* at the time the force
    /// was read, `input.measured_force` the filtered force, `raw_force` the unfiltered one
    /// (used by the harmonic correction and the stiffness estimate), `previewed` F* at t + τ
    /// with its derivatives.
    pub fn command(&mut self, input: &ForceLawInput, raw_force: f64, previewed: TargetPreview) -> f64 {
        let (mut now, mut ahead) = (input.target_force, previewed);
        let dt = self.config.dt;
        if let Some(h) = &mut self.harmonic {
            // The loop (feed-forward + PI) follows the shaped reference F* + Re{C e^{iωt}}.
            let lead = self.config.preview_s / dt;
            now += h.offset(0.0);
            ahead.force += h.offset(lead);
            ahead.rate += h.offset_rate(lead, dt);
            ahead.acceleration -= (h.omega_dt / dt).powi(2) * h.offset(lead);
            h.learn(now, raw_force, input.target_force);
        }
        let expected = self.expected.update(now);
        let error = expected - input.measured_force;
        let mut feed_forward = ahead.force;
        let mut ki = self.config.gains.ki;
        if let (Some(estimator), Some(c)) = (&mut self.stiffness, &self.config.contact_dynamics) {
            let k = estimator.observe(self.config.press_direction * input.read_coordinate, raw_force);
            feed_forward += (c.damping * ahead.rate + c.mass * ahead.acceleration) / k;
            if let Some(k_ref) = self.config.integral_stiffness_ref {
                ki *= (k / k_ref).min(1.0);
            }
        }
        self.integral += ki * error;
        let u = feed_forward / self.config.servo_stiffness + self.config.gains.kp * error + self.integral;
        input.read_coordinate + self.config.press_direction * u
    }

    /// Forgets the integral, the filtered target and the harmonic correction.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.expected.reset();
        if let Some(f) = self.config.harmonic_hz {
            self.harmonic = Some(Harmonic::new(f, self.config.dt, self.config.harmonic_rate));
        }
        if let Some(estimator) = &mut self.stiffness {
            estimator.reset();
        }
    }
}

fn check(field: &'static str, requirement: &'static str, value: f64, ok: bool) -> Result<(), PreviewError> {
    if ok { Ok(()) } else { Err(PreviewError::BadValue { field, requirement, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force_law::{ForceLaw, HybridForceLaw, ThesisBody};

    fn config(preview_s: f64) -> PreviewConfig {
        PreviewConfig {
            press_direction: 1.0,
            servo_stiffness: 200.0,
            preview_s,
            filter_window: 10,
            gains: ThesisBody::Cylinder.pi_gains(),
            dt: 0.01,
            harmonic_hz: None,
            harmonic_rate: 0.02,
            contact_dynamics: None,
            integral_stiffness_ref: None,
        }
    }

    #[test]
    fn rejects_invalid_configuration() {
        for (field, mut c) in [("servo_stiffness", config(0.01)), ("preview_s", config(0.01))] {
            match field {
                "servo_stiffness" => c.servo_stiffness = 0.0,
                _ => c.preview_s = f64::NAN,
            }
            assert!(matches!(PreviewForceLaw::new(c), Err(PreviewError::BadValue { field: f, .. }) if f == field));
        }
        let mut c = config(0.0);
        c.filter_window = 0;
        assert!(PreviewForceLaw::new(c).is_err());
    }

    /// Plant of the module documentation on a rigid surface at x = 0: the servo deflection
    /// of the last command is the force `lag` ticks later, scaled by `k_true`
    /// (F[k+lag] = k_true·x_des[k]), read through an N = 10 moving average. Target
    /// 2 + 0.5 sin(2π·5 t). Returns the mean |F − F*| of the true force over 2–6 s.
    fn track_lagged(law: &mut dyn FnMut(&ForceLawInput, f64, f64) -> f64, k_true: f64, lag: usize) -> f64 {
        let dt = 0.01;
        let target = |t: f64| 2.0 + 0.5 * (2.0 * std::f64::consts::PI * 5.0 * t).sin();
        let mut filter = MovingAverage::new(10).unwrap();
        let (mut force, mut sum, mut n) = (2.0, 0.0, 0);
        let mut pipeline = std::collections::VecDeque::from(vec![2.0 / k_true; lag - 1]);
        for i in 0..600 {
            let t = i as f64 * dt;
            if t >= 2.0 {
                sum += (force - target(t)).abs();
                n += 1;
            }
            let input = ForceLawInput {
                target_force: target(t),
                target_force_rate: 0.0,
                measured_force: filter.update(force),
                read_coordinate: 0.0,
            };
            let x_des = law(&input, force, target(t + dt));
            pipeline.push_back(x_des);
            force = k_true * pipeline.pop_front().unwrap_or(x_des).max(0.0);
        }
        sum / n as f64
    }

    fn track(law: &mut dyn FnMut(&ForceLawInput, f64, f64) -> f64, k_true: f64) -> f64 {
        track_lagged(law, k_true, 1)
    }

    #[test]
    fn preview_tracks_5hz_where_thesis_pi_cannot() {
        let mut preview = PreviewForceLaw::new(config(0.01)).unwrap();
        let preview_error = track(&mut |i, r, p| preview.command(i, r, TargetPreview::constant(p)), 200.0);
        let mut thesis = HybridForceLaw::thesis(ThesisBody::Cylinder, 1.0).unwrap();
        let thesis_error = track(&mut |i, _, _| thesis.command(i), 200.0);
        // With the exact plant model and one tick of preview the force equals the target at
        // every tick; only round-off remains.
        assert!(preview_error < 1e-9, "preview {preview_error}");
        // The thesis PI on a 0.64-gain, 81°-late measurement: its error is a sizeable part
        // of the 0.5 N amplitude (the simulated runs measure ~0.4 N).
        assert!(thesis_error > 0.1, "thesis {thesis_error}");
    }

    #[test]
    fn feedback_keeps_error_small_under_stiffness_mismatch() {
        // The plant is 20 % stiffer than the model.
        let mut open = PreviewForceLaw::new(PreviewConfig { gains: PidGains::pi(0.0, 0.0), ..config(0.01) }).unwrap();
        let open_error = track(&mut |i, r, p| open.command(i, r, TargetPreview::constant(p)), 240.0);
        let mut closed = PreviewForceLaw::new(config(0.01)).unwrap();
        let closed_error = track(&mut |i, r, p| closed.command(i, r, TargetPreview::constant(p)), 240.0);
        // Open loop: F = 1.2·F*, so |F − F*| = 0.2·F*, mean 0.2·2 = 0.4 N.
        assert!((open_error - 0.4).abs() < 0.01, "open {open_error}");
        // The integral removes the 0.4 N offset, most of the open-loop error; what remains is
        // the 20 % of the 0.5 N sinusoid (0.1 N amplitude, mean 0.064 N) as the PI's 5 Hz
        // response reshapes it, which the harmonic correction (next test) is for.
        assert!(closed_error < 0.5 * open_error, "closed {closed_error}, open {open_error}");
    }

    #[test]
    fn harmonic_correction_learns_unmodelled_gain_and_delay() {
        // Plant 60 % stiffer than the model and 3 ticks late (54° more lag at 5 Hz than the
        // one-tick preview assumes): feed-forward + PI alone miss the sinusoid badly.
        let plain = |c: PreviewConfig| PreviewForceLaw::new(c).unwrap();
        let mut without = plain(config(0.01));
        let without_error = track_lagged(&mut |i, r, p| without.command(i, r, TargetPreview::constant(p)), 320.0, 3);
        let mut with = plain(PreviewConfig { harmonic_hz: Some(5.0), ..config(0.01) });
        let with_error = track_lagged(&mut |i, r, p| with.command(i, r, TargetPreview::constant(p)), 320.0, 3);
        // Error phasor of the plain law: |1 − 1.6 e^{−i·36°}|·0.5 N ≈ 0.47 N amplitude less
        // what the PI recovers; the learned correction removes it within ~1/rate = 50 ticks
        // (of the 200 measured after the first 2 s, the decay is long finished).
        assert!(without_error > 0.15, "without {without_error}");
        assert!(with_error < 0.02, "with {with_error}");
    }

    /// The module's soft-contact plant: the servo spring pushes the stage (mass 0.226 kg,
    /// damping 13.4 N·s/m on its velocity) with `K·(x_des − x)` against a contact spring
    /// `k = 100 N/m` (the cloth at 2 N), integrated with 1 ms semi-implicit Euler steps inside
    /// each 10 ms tick. Returns the mean |F − F*| over 2–6 s of the 5 Hz target.
    fn track_soft(law: &mut PreviewForceLaw) -> f64 {
        let (mass, damping, k, stiffness) = (0.226, 13.4, 100.0, 200.0);
        let target = |t: f64| 2.0 + 0.5 * (std::f64::consts::TAU * 5.0 * t).sin();
        let w = std::f64::consts::TAU * 5.0;
        let mut filter = MovingAverage::new(10).unwrap();
        let (mut x, mut v) = (2.0 / k, 0.0);
        let (mut sum, mut n) = (0.0, 0);
        for i in 0..600 {
            let t = i as f64 * 0.01;
            let force = k * x;
            if t >= 2.0 {
                sum += (force - target(t)).abs();
                n += 1;
            }
            let input = ForceLawInput {
                target_force: target(t),
                target_force_rate: 0.0,
                measured_force: filter.update(force),
                read_coordinate: x,
            };
            let a = w * (t + 0.01);
            let ahead = TargetPreview {
                force: target(t + 0.01),
                rate: 0.5 * w * a.cos(),
                acceleration: -0.5 * w * w * a.sin(),
            };
            let x_des = law.command(&input, force, ahead);
            for _ in 0..10 {
                v += 1e-3 * (stiffness * (x_des - x) - damping * v - k * x) / mass;
                x += 1e-3 * v;
            }
        }
        sum / n as f64
    }

    #[test]
    fn inverse_contact_model_tracks_5hz_on_a_soft_moving_contact() {
        let dynamics = ContactDynamics {
            mass: 0.226,
            damping: 13.4,
            estimator: crate::adaptive::RlsConfig::with_initial_stiffness(1.0e4),
        };
        let build = |model: bool, harmonic: bool| {
            PreviewForceLaw::new(PreviewConfig {
                contact_dynamics: model.then(|| dynamics.clone()),
                harmonic_hz: harmonic.then_some(5.0),
                harmonic_rate: 0.01,
                // The integral scheduled as in the experiments (k_ref = 2K): at the full gain
                // it rings with the learning on this soft plant (0.09 N here).
                integral_stiffness_ref: Some(400.0),
                ..config(0.01)
            })
            .unwrap()
        };
        let without_error = track_soft(&mut build(false, false));
        let mut model = build(true, false);
        let model_error = track_soft(&mut model);
        let both_error = track_soft(&mut build(true, true));
        // Without the model the force follows F*/K through k/(k − mω² + iDω): gain 0.29,
        // 103° late, an error phasor ~0.55 N (mean ~0.3 N less what the PI recovers).
        assert!(without_error > 0.2, "without {without_error}");
        // With it the zero-order hold within each tick remains unmodelled: a half-tick delay,
        // 9° at 5 Hz, i.e. an error phasor ~0.08 N (mean ~0.05 N) plus the PI's reaction.
        assert!(model_error < 0.1, "model {model_error}");
        // The harmonic correction learns that residual phasor within ~1 s of the 4 s measured.
        assert!(both_error < 0.1 * model_error, "model + harmonic {both_error}, model {model_error}");
        let k = model.stiffness_estimate().unwrap();
        // The increments are exact (ΔF = k·Δx): RLS recovers k to round-off.
        assert!((k - 100.0).abs() < 1e-6, "k̂ {k}");
    }
}
