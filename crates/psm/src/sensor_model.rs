//! Sensor realism for a 3-axis force reading: first-order low-pass, latency, sampling with
//! zero-order hold, constant bias and additive Gaussian noise. Everything is off by default
//! ([`SensorModelConfig::default`] passes the truth through unchanged) and seeded, so a run is
//! reproducible bit for bit.
//!
//! Pipeline, once per physics step, in this order (the order of a real strain-gauge chain):
//! truth → low-pass (the sensor's mechanical/analogue bandwidth) → latency of k steps (transport
//! and processing delay) → sample every n steps and hold (the ADC/bus rate) → + bias + noise
//! (added when a sample is taken, so a held sample keeps its noise).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sim_core::math::Vector;

/// Why a sensor model configuration is rejected. The message names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("sensor model field '{field}': {reason}")]
pub struct SensorModelError {
    /// The configuration field, e.g. "noise_std".
    pub field: &'static str,
    /// What is wrong and what is accepted.
    pub reason: String,
}

/// What the sensor adds to the truth. The default is an ideal sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModelConfig {
    /// Standard deviation of the additive Gaussian noise on each axis (N); 0 for none.
    pub noise_std: f64,
    /// Constant bias added to every sample (N, world frame).
    pub bias: Vector,
    /// Cut-off frequency of the first-order low-pass (Hz); `None` for no filter.
    pub cutoff_hz: Option<f64>,
    /// Delay of the output in physics steps; 0 for none.
    pub latency_steps: usize,
    /// A new sample is taken every this many physics steps and held in between; 1 samples at
    /// the physics rate.
    pub sample_every: usize,
    /// Seed of the noise generator (ChaCha8).
    pub seed: u64,
}

impl Default for SensorModelConfig {
    fn default() -> Self {
        Self { noise_std: 0.0, bias: Vector::ZERO, cutoff_hz: None, latency_steps: 0, sample_every: 1, seed: 0 }
    }
}

/// The running sensor model: filter state, delay line, held sample, noise generator.
#[derive(Debug, Clone)]
pub struct SensorModel {
    config: SensorModelConfig,
    /// Low-pass gain per step, 1 − exp(−2π·f_c·dt): the exact discretisation of the
    /// continuous first-order lag for an input held over each step.
    alpha: f64,
    noise: Option<Normal<f64>>,
    rng: ChaCha8Rng,
    filtered: Option<Vector>,
    /// Delay line of `latency_steps + 1` entries, preallocated; `head` is the newest.
    delay: Vec<Vector>,
    head: usize,
    held: Vector,
    steps: u64,
}

impl SensorModel {
    /// A sensor model for a physics step of `dt` seconds.
    pub fn new(config: SensorModelConfig, dt: f64) -> Result<Self, SensorModelError> {
        let err = |field, reason: String| SensorModelError { field, reason };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(err("dt", format!("must be positive and finite, got {dt}")));
        }
        if !(config.noise_std.is_finite() && config.noise_std >= 0.0) {
            return Err(err("noise_std", format!("must be finite and >= 0, got {}", config.noise_std)));
        }
        if !config.bias.is_finite() {
            return Err(err("bias", "is not finite".into()));
        }
        let alpha = match config.cutoff_hz {
            None => 1.0,
            Some(fc) if fc.is_finite() && fc > 0.0 => 1.0 - (-2.0 * std::f64::consts::PI * fc * dt).exp(),
            Some(fc) => return Err(err("cutoff_hz", format!("must be positive and finite, got {fc}"))),
        };
        if config.sample_every == 0 {
            return Err(err("sample_every", "must be >= 1 step".into()));
        }
        // A delay of more than 10⁶ steps (16 min at 1 ms) is a units mistake, not a sensor.
        if config.latency_steps > 1_000_000 {
            return Err(err("latency_steps", format!("{} steps is unreasonably many (max 1e6)", config.latency_steps)));
        }
        let noise = if config.noise_std > 0.0 {
            Some(Normal::new(0.0, config.noise_std).map_err(|e| err("noise_std", e.to_string()))?)
        } else {
            None
        };
        Ok(Self {
            config,
            alpha,
            noise,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            filtered: None,
            delay: vec![Vector::ZERO; config.latency_steps + 1],
            head: 0,
            held: Vector::ZERO,
            steps: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensorModelConfig {
        &self.config
    }

    /// Feeds one physics step's true value; returns what the sensor outputs at this step.
    ///
    /// Until the delay line has filled, the delayed value is the first input (the sensor is
    /// taken to have rested at its first reading), so no spurious zeros appear at start-up.
    pub fn process(&mut self, truth: Vector) -> Vector {
        let filtered = match self.filtered {
            None => truth,
            Some(y) => y + (truth - y) * self.alpha,
        };
        self.filtered = Some(filtered);
        let len = self.delay.len();
        if self.steps == 0 {
            self.delay.fill(filtered);
        }
        self.head = (self.head + 1) % len;
        self.delay[self.head] = filtered;
        // The oldest entry is the one written `len − 1` steps ago.
        let delayed = self.delay[(self.head + 1) % len];
        if self.steps.is_multiple_of(self.config.sample_every as u64) {
            let mut sample = delayed + self.config.bias;
            if let Some(n) = &self.noise {
                sample += Vector::new(n.sample(&mut self.rng), n.sample(&mut self.rng), n.sample(&mut self.rng));
            }
            self.held = sample;
        }
        self.steps += 1;
        self.held
    }

    /// Forgets all history and restarts the noise sequence from the seed.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.config.seed);
        self.filtered = None;
        self.delay.fill(Vector::ZERO);
        self.head = 0;
        self.held = Vector::ZERO;
        self.steps = 0;
    }
}
