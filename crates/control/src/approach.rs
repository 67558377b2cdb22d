//! The thesis's "approach an object and reach a target force" algorithm (§4.3.1), as a pure
//! state machine driven once per control tick.
//!
//! Thesis pseudo-code (its loop condition reads `force < length_max`, an evident typo for
//! `length < length_max`, which is what the text describes):
//!
//! ```text
//! while length < length_max:
//!     force = filter(force_read)
//!     if force < force_target: length += Δl  else: length -= Δl
//!     setJointValue(length)
//!     if force_target − ΔF < force < force_target + ΔF: count += 1
//!     if count == count_max: break
//! ```
//!
//! Faithful details kept here: the insertion moves by ±Δl on *every* tick, including while
//! inside the band and on the tick that completes the count (bang-bang dithering); the band
//! is open (strict inequalities); the length limit is checked at the start of a tick, so the
//! last commanded length can exceed `max_length` by less than one Δl.
//!
//! The pseudo-code never resets `count`, so ticks inside the band are counted cumulatively,
//! while the text says the force must *remain* in the band; [`CountMode`] offers both,
//! defaulting to consecutive ticks. The thesis gives no numbers for Δl, ΔF or `count_max`
//! (only the target, 2 N); the optional minimum length and tick budget are additions.

use serde::Serialize;
use thiserror::Error;

/// Invalid approach parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ApproachError {
    /// A length, step, force or tolerance is not finite, or not > 0 where required.
    #[error("approach: field `{field}` must be finite{extra}, got {value}")]
    BadValue {
        /// Name of the offending field.
        field: &'static str,
        /// Additional constraint.
        extra: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// `count_max` must be at least one tick.
    #[error("approach: field `count_max` must be >= 1")]
    ZeroCount,
    /// `initial_length` must lie in `[min_length, max_length)`.
    #[error("approach: field `initial_length` = {initial} must be in [min_length, max_length) = [{min}, {max})")]
    InitialOutOfRange {
        /// Initial length.
        initial: f64,
        /// Minimum length (−∞ if none).
        min: f64,
        /// Maximum length.
        max: f64,
    },
}

/// How ticks inside the force band are counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum CountMode {
    /// The count restarts whenever the force leaves the band (text: "remains within").
    Consecutive,
    /// The count never restarts (the thesis pseudo-code, literally).
    Cumulative,
}

/// Parameters of the approach (lengths in the insertion joint's units, usually m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ApproachParams {
    /// Insertion step Δl per tick (> 0).
    pub step: f64,
    /// Insertion length at the start.
    pub initial_length: f64,
    /// `length_max`: reaching it without success is a failure (object missed).
    pub max_length: f64,
    /// Optional lower bound: retracting to it is a failure (not in the thesis).
    pub min_length: Option<f64>,
    /// Target force F* (N), in the sign convention where pressing increases it.
    pub target_force: f64,
    /// Half-width ΔF of the success band (N, > 0).
    pub tolerance: f64,
    /// Ticks inside the band needed for success.
    pub count_max: u32,
    /// Consecutive or cumulative counting.
    pub count_mode: CountMode,
    /// Optional budget of ticks before giving up (not in the thesis).
    pub max_ticks: Option<u64>,
}

/// Why the approach failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ApproachFailure {
    /// The insertion reached `max_length` (the thesis's loop exit).
    MaxLengthReached,
    /// The insertion retracted to `min_length`.
    MinLengthReached,
    /// `max_ticks` elapsed.
    TickBudgetExhausted,
}

/// State of the approach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ApproachState {
    /// Moving, force outside the band with no ticks counted.
    Approaching,
    /// Ticks counted inside the band, fewer than `count_max`.
    Settling {
        /// Ticks counted so far.
        count: u32,
    },
    /// `count_max` reached: the target force is held.
    Reached,
    /// Stopped without success.
    Failed(ApproachFailure),
}

impl ApproachState {
    /// Whether no further motion will be commanded.
    pub fn is_finished(&self) -> bool {
        matches!(self, Self::Reached | Self::Failed(_))
    }
}

/// What one tick commands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ApproachCommand {
    /// Change of the insertion length this tick (±Δl, or 0 once finished).
    pub delta: f64,
    /// Insertion length to set.
    pub length: f64,
    /// State after this tick.
    pub state: ApproachState,
}

/// The approach state machine.
#[derive(Debug, Clone)]
pub struct Approach {
    params: ApproachParams,
    length: f64,
    count: u32,
    ticks: u64,
    state: ApproachState,
}

impl Approach {
    /// Validates `params` and starts in [`ApproachState::Approaching`].
    pub fn new(params: ApproachParams) -> Result<Self, ApproachError> {
        finite_positive("step", params.step)?;
        finite_positive("tolerance", params.tolerance)?;
        finite("initial_length", params.initial_length)?;
        finite("max_length", params.max_length)?;
        finite("target_force", params.target_force)?;
        if let Some(min) = params.min_length {
            finite("min_length", min)?;
        }
        if params.count_max == 0 {
            return Err(ApproachError::ZeroCount);
        }
        let min = params.min_length.unwrap_or(f64::NEG_INFINITY);
        if !(params.initial_length >= min && params.initial_length < params.max_length) {
            return Err(ApproachError::InitialOutOfRange {
                initial: params.initial_length,
                min,
                max: params.max_length,
            });
        }
        Ok(Self { length: params.initial_length, params, count: 0, ticks: 0, state: ApproachState::Approaching })
    }

    /// Current state.
    pub fn state(&self) -> ApproachState {
        self.state
    }

    /// Current commanded insertion length.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Ticks processed (excluding those after finishing).
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// One control tick with the filtered force; returns the command to apply.
    ///
    /// A NaN force compares false with the target, so the insertion retracts (the safe
    /// direction) and the tick does not count as inside the band.
    pub fn step(&mut self, filtered_force: f64) -> ApproachCommand {
        let delta = if self.state.is_finished() { 0.0 } else { self.advance(filtered_force) };
        ApproachCommand { delta, length: self.length, state: self.state }
    }

    /// Runs one unfinished tick; returns the applied delta and updates the state.
    fn advance(&mut self, force: f64) -> f64 {
        let p = &self.params;
        // The thesis's loop condition, evaluated before the tick's motion.
        if self.length >= p.max_length {
            self.state = ApproachState::Failed(ApproachFailure::MaxLengthReached);
            return 0.0;
        }
        if p.max_ticks.is_some_and(|budget| self.ticks >= budget) {
            self.state = ApproachState::Failed(ApproachFailure::TickBudgetExhausted);
            return 0.0;
        }
        let delta = if force < p.target_force { p.step } else { -p.step };
        if p.min_length.is_some_and(|min| self.length + delta < min) {
            self.state = ApproachState::Failed(ApproachFailure::MinLengthReached);
            return 0.0;
        }
        self.length += delta;
        self.ticks += 1;

        let in_band = force > p.target_force - p.tolerance && force < p.target_force + p.tolerance;
        if in_band {
            self.count += 1;
        } else if p.count_mode == CountMode::Consecutive {
            self.count = 0;
        }
        self.state = if self.count >= p.count_max {
            ApproachState::Reached
        } else if self.count > 0 {
            ApproachState::Settling { count: self.count }
        } else {
            ApproachState::Approaching
        };
        delta
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), ApproachError> {
    if value.is_finite() { Ok(()) } else { Err(ApproachError::BadValue { field, extra: "", value }) }
}

fn finite_positive(field: &'static str, value: f64) -> Result<(), ApproachError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ApproachError::BadValue { field, extra: " and > 0", value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ApproachParams {
        ApproachParams {
            step: 1.0e-4,
            initial_length: 0.0,
            max_length: 0.05,
            min_length: None,
            target_force: 2.0,
            tolerance: 0.1,
            count_max: 5,
            count_mode: CountMode::Consecutive,
            max_ticks: None,
        }
    }

    /// Linear spring surface at `surface` with stiffness `k` (N/m) pressed by the length.
    fn spring_force(length: f64, surface: f64, k: f64) -> f64 {
        (k * (length - surface)).max(0.0)
    }

    #[test]
    fn rejects_invalid_parameters() {
        let mut p = params();
        p.step = 0.0;
        assert!(matches!(Approach::new(p), Err(ApproachError::BadValue { field: "step", .. })));
        let mut p = params();
        p.count_max = 0;
        assert_eq!(Approach::new(p).unwrap_err(), ApproachError::ZeroCount);
        let mut p = params();
        p.initial_length = 0.05;
        assert!(matches!(Approach::new(p), Err(ApproachError::InitialOutOfRange { .. })));
        let mut p = params();
        p.target_force = f64::NAN;
        assert!(Approach::new(p).is_err());
    }

    #[test]
    fn reaches_target_on_spring_surface_and_stops() {
        // Surface 10 mm below the start, k = 500 N/m: one step Δl changes F by 0.05 N, half
        // the band's half-width, so the ±Δl dithering around 2 N stays inside the band.
        let mut approach = Approach::new(params()).unwrap();
        let (surface, k) = (0.01, 500.0);
        let mut force = 0.0;
        let mut saw_settling = false;
        for _ in 0..10_000 {
            let cmd = approach.step(force);
            saw_settling |= matches!(cmd.state, ApproachState::Settling { .. });
            force = spring_force(cmd.length, surface, k);
            if cmd.state.is_finished() {
                break;
            }
        }
        assert_eq!(approach.state(), ApproachState::Reached);
        assert!(saw_settling);
        // The surface is 100 steps away and the target 40 steps into it.
        assert!(approach.ticks() >= 140 && approach.ticks() < 160, "{}", approach.ticks());
        assert!((force - 2.0).abs() <= 0.1 + k * 1.0e-4);
        // Finished: no further motion.
        let cmd = approach.step(0.0);
        assert_eq!(cmd.delta, 0.0);
        assert_eq!(cmd.length, approach.length());
    }

    #[test]
    fn moves_every_tick_by_plus_or_minus_step() {
        let mut approach = Approach::new(params()).unwrap();
        assert_eq!(approach.step(0.0).delta, 1.0e-4);
        assert_eq!(approach.step(2.0).delta, -1.0e-4); // force ≥ target → retract
        let cmd = approach.step(1.95); // in band: still moves
        assert_eq!(cmd.delta, 1.0e-4);
        assert_eq!(cmd.state, ApproachState::Settling { count: 2 });
    }

    #[test]
    fn band_is_open_interval() {
        let mut approach = Approach::new(params()).unwrap();
        approach.step(2.1);
        assert_eq!(approach.state(), ApproachState::Approaching);
        approach.step(1.9);
        assert_eq!(approach.state(), ApproachState::Approaching);
    }

    #[test]
    fn consecutive_resets_and_cumulative_does_not() {
        let forces = [2.0, 2.0, 3.0, 2.0, 2.0, 2.0];
        let run = |mode| {
            let mut p = params();
            p.count_max = 4;
            p.count_mode = mode;
            let mut approach = Approach::new(p).unwrap();
            forces.iter().map(|&f| approach.step(f).state).collect::<Vec<_>>()
        };
        let consecutive = run(CountMode::Consecutive);
        assert_eq!(consecutive[2], ApproachState::Approaching);
        assert_eq!(consecutive[5], ApproachState::Settling { count: 3 });
        let cumulative = run(CountMode::Cumulative);
        assert_eq!(cumulative[2], ApproachState::Settling { count: 2 });
        assert_eq!(cumulative[4], ApproachState::Reached);
    }

    #[test]
    fn fails_when_nothing_is_touched() {
        let mut approach = Approach::new(params()).unwrap();
        let mut last = approach.step(0.0);
        let mut ticks = 1;
        while !last.state.is_finished() {
            last = approach.step(0.0);
            ticks += 1;
        }
        assert_eq!(last.state, ApproachState::Failed(ApproachFailure::MaxLengthReached));
        // 0.05 m / 1e-4 m = 500 steps, the tick after detects the limit; rounding of the
        // repeated sum may add one step.
        assert!((501..=502).contains(&ticks), "{ticks}");
        assert!(approach.length() < 0.05 + 1.0e-4);
    }

    #[test]
    fn min_length_and_tick_budget_fail() {
        let mut p = params();
        p.min_length = Some(0.0);
        let mut approach = Approach::new(p).unwrap();
        let cmd = approach.step(5.0);
        assert_eq!(cmd.state, ApproachState::Failed(ApproachFailure::MinLengthReached));
        assert_eq!(cmd.delta, 0.0);
        let mut p = params();
        p.max_ticks = Some(3);
        let mut approach = Approach::new(p).unwrap();
        let states: Vec<_> = (0..4).map(|_| approach.step(0.0).state).collect();
        assert_eq!(states[2], ApproachState::Approaching);
        assert_eq!(states[3], ApproachState::Failed(ApproachFailure::TickBudgetExhausted));
    }

    #[test]
    fn nan_force_retracts_and_is_not_counted() {
        let mut approach = Approach::new(params()).unwrap();
        let cmd = approach.step(f64::NAN);
        assert_eq!(cmd.delta, -1.0e-4);
        assert_eq!(cmd.state, ApproachState::Approaching);
    }
}
