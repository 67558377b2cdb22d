//! Time-parametrised references: scalars (target force) and 2-D/3-D points (tip paths).

use thiserror::Error;

/// Invalid trajectory parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrajectoryError {
    /// Fewer than two waypoints.
    #[error("linear segments: field `waypoints` needs at least 2 points, got {0}")]
    TooFewWaypoints(usize),
    /// `durations` does not have one entry per segment.
    #[error("linear segments: field `durations` needs {expected} entries (one per segment), got {got}")]
    DurationCount {
        /// Number of segments.
        expected: usize,
        /// Number of durations given.
        got: usize,
    },
    /// A duration, frequency or time is not finite and positive.
    #[error("trajectory: field `{field}` must be finite and > 0, got {value}")]
    NonPositive {
        /// Name of the offending field.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A value (waypoint, offset, phase...) is not finite.
    #[error("trajectory: field `{field}` must be finite")]
    NonFinite {
        /// Name of the offending field.
        field: &'static str,
    },
    /// A piece added with its natural duration has none (it lasts forever).
    #[error("sequence: piece {index} has no natural duration; give one explicitly")]
    Unbounded {
        /// Index of the piece in the sequence.
        index: usize,
    },
}

/// A value a trajectory can produce: a vector space element we can interpolate.
pub trait TrajectoryValue: Copy + std::fmt::Debug + Send + Sync + 'static {
    /// `self + other·scale`.
    fn add_scaled(self, other: Self, scale: f64) -> Self;
    /// The additive identity.
    fn zero() -> Self;
    /// Whether all components are finite.
    fn is_finite(&self) -> bool;
    /// `a + (b − a)·s`.
    fn lerp(a: Self, b: Self, s: f64) -> Self {
        a.add_scaled(b.add_scaled(a, -1.0), s)
    }
}

impl TrajectoryValue for f64 {
    fn add_scaled(self, other: Self, scale: f64) -> Self {
        self + other * scale
    }
    fn zero() -> Self {
        0.0
    }
    fn is_finite(&self) -> bool {
        f64::is_finite(*self)
    }
}

impl<const N: usize> TrajectoryValue for [f64; N] {
    fn add_scaled(self, other: Self, scale: f64) -> Self {
        std::array::from_fn(|i| self[i] + other[i] * scale)
    }
    fn zero() -> Self {
        [0.0; N]
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
}

/// A reference signal sampled at time `t` (seconds).
pub trait Trajectory: Send + Sync {
    /// The sampled value type.
    type Value: TrajectoryValue;
    /// Value at time `t`.
    fn sample(&self, t: f64) -> Self::Value;
    /// Time derivative at `t` (used for feed-forward of periodic targets).
    fn rate(&self, t: f64) -> Self::Value;
    /// Natural duration, `None` if the trajectory is defined for all time.
    fn duration(&self) -> Option<f64>;
}

/// Piecewise-linear path through waypoints with a duration per segment.
///
/// Before `t = 0` it holds the first waypoint, after the end the last one.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSegments<V> {
    waypoints: Vec<V>,
    /// `starts[i]` is the start time of segment `i`; the last entry is the total duration.
    starts: Vec<f64>,
}

impl<V: TrajectoryValue> LinearSegments<V> {
    /// Path through `waypoints`; `durations[i]` is the time from waypoint `i` to `i + 1`.
    pub fn new(waypoints: Vec<V>, durations: &[f64]) -> Result<Self, TrajectoryError> {
        if waypoints.len() < 2 {
            return Err(TrajectoryError::TooFewWaypoints(waypoints.len()));
        }
        if durations.len() != waypoints.len() - 1 {
            return Err(TrajectoryError::DurationCount { expected: waypoints.len() - 1, got: durations.len() });
        }
        if !waypoints.iter().all(TrajectoryValue::is_finite) {
            return Err(TrajectoryError::NonFinite { field: "waypoints" });
        }
        let mut starts = Vec::with_capacity(waypoints.len());
        starts.push(0.0);
        for &d in durations {
            positive("durations", d)?;
            starts.push(starts.last().copied().unwrap_or(0.0) + d);
        }
        Ok(Self { waypoints, starts })
    }

    /// Path through `waypoints` with the same duration for every segment.
    pub fn uniform(waypoints: Vec<V>, segment_duration: f64) -> Result<Self, TrajectoryError> {
        let n = waypoints.len().saturating_sub(1);
        Self::new(waypoints, &vec![segment_duration; n])
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[V] {
        &self.waypoints
    }

    /// Segment index containing `t` (clamped to the valid range).
    fn segment(&self, t: f64) -> usize {
        let segments = self.waypoints.len() - 1;
        // Number of segment starts ≤ t, minus one; `partition_point` is a binary search.
        let after = self.starts[..segments].partition_point(|&s| s <= t);
        after.saturating_sub(1)
    }

    fn total(&self) -> f64 {
        self.starts[self.starts.len() - 1]
    }
}

impl LinearSegments<[f64; 2]> {
    /// The thesis's sliding path (Fig. 5.2) in the PSM base frame, metres:
    /// (0.07, 0.05) → (0.05, −0.03) → (−0.01, 0.08) → (−0.08, 0.05) → (0.02, −0.02), 6 s each.
    pub fn thesis_path() -> Self {
        let waypoints = vec![[0.07, 0.05], [0.05, -0.03], [-0.01, 0.08], [-0.08, 0.05], [0.02, -0.02]];
        let starts = vec![0.0, 6.0, 12.0, 18.0, 24.0];
        Self { waypoints, starts }
    }
}

impl<V: TrajectoryValue> Trajectory for LinearSegments<V> {
    type Value = V;

    fn sample(&self, t: f64) -> V {
        if t.is_nan() || t <= 0.0 {
            return self.waypoints[0];
        }
        if t >= self.total() {
            return self.waypoints[self.waypoints.len() - 1];
        }
        let i = self.segment(t);
        let (t0, t1) = (self.starts[i], self.starts[i + 1]);
        V::lerp(self.waypoints[i], self.waypoints[i + 1], (t - t0) / (t1 - t0))
    }

    fn rate(&self, t: f64) -> V {
        if t.is_nan() || t < 0.0 || t >= self.total() {
            return V::zero();
        }
        let i = self.segment(t);
        let dt = self.starts[i + 1] - self.starts[i];
        let delta = self.waypoints[i + 1].add_scaled(self.waypoints[i], -1.0);
        V::zero().add_scaled(delta, 1.0 / dt)
    }

    fn duration(&self) -> Option<f64> {
        Some(self.total())
    }
}

/// A constant value, forever.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold<V>(pub V);

impl<V: TrajectoryValue> Trajectory for Hold<V> {
    type Value = V;
    fn sample(&self, _t: f64) -> V {
        self.0
    }
    fn rate(&self, _t: f64) -> V {
        V::zero()
    }
    fn duration(&self) -> Option<f64> {
        None
    }
}

/// `offset + amplitude·sin(2π f t + phase)`, forever (component-wise for vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid<V> {
    offset: V,
    amplitude: V,
    frequency_hz: f64,
    phase_rad: f64,
}

impl<V: TrajectoryValue> Sinusoid<V> {
    /// A sinusoid; `frequency_hz` must be > 0.
    pub fn new(offset: V, amplitude: V, frequency_hz: f64, phase_rad: f64) -> Result<Self, TrajectoryError> {
        positive("frequency_hz", frequency_hz)?;
        if !offset.is_finite() {
            return Err(TrajectoryError::NonFinite { field: "offset" });
        }
        if !amplitude.is_finite() {
            return Err(TrajectoryError::NonFinite { field: "amplitude" });
        }
        if !phase_rad.is_finite() {
            return Err(TrajectoryError::NonFinite { field: "phase_rad" });
        }
        Ok(Self { offset, amplitude, frequency_hz, phase_rad })
    }

    /// Frequency in Hz.
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
}

impl<V: TrajectoryValue> Trajectory for Sinusoid<V> {
    type Value = V;
    fn sample(&self, t: f64) -> V {
        let arg = 2.0 * std::f64::consts::PI * self.frequency_hz * t + self.phase_rad;
        self.offset.add_scaled(self.amplitude, arg.sin())
    }
    fn rate(&self, t: f64) -> V {
        let omega = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let arg = omega * t + self.phase_rad;
        V::zero().add_scaled(self.amplitude, omega * arg.cos())
    }
    fn duration(&self) -> Option<f64> {
        None
    }
}

/// Pieces played one after another, each sampled in its own local time (starting at 0).
///
/// After the last piece's end, the last piece keeps being sampled (a [`LinearSegments`]
/// then holds its final point, a [`Sinusoid`] keeps oscillating). Before `t = 0` the first
/// piece is sampled at negative local time.
pub struct Sequence<V> {
    pieces: Vec<(Box<dyn Trajectory<Value = V>>, f64)>,
}

impl<V: TrajectoryValue> Default for Sequence<V> {
    fn default() -> Self {
        Self { pieces: Vec::new() }
    }
}

impl<V: TrajectoryValue> std::fmt::Debug for Sequence<V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let durations: Vec<f64> = self.pieces.iter().map(|p| p.1).collect();
        f.debug_struct("Sequence").field("durations", &durations).finish()
    }
}

impl<V: TrajectoryValue> Sequence<V> {
    /// An empty sequence (samples as zero until a piece is added).
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `piece`, played for `duration` seconds.
    pub fn then(mut self, piece: impl Trajectory<Value = V> + 'static, duration: f64) -> Result<Self, TrajectoryError> {
        positive("duration", duration)?;
        self.pieces.push((Box::new(piece), duration));
        Ok(self)
    }

    /// Appends `piece` for its natural duration; fails if it has none.
    pub fn then_whole(self, piece: impl Trajectory<Value = V> + 'static) -> Result<Self, TrajectoryError> {
        let index = self.pieces.len();
        let duration = piece.duration().ok_or(TrajectoryError::Unbounded { index })?;
        self.then(piece, duration)
    }

    /// Piece index and local time for global time `t`.
    fn locate(&self, t: f64) -> Option<(usize, f64)> {
        let last = self.pieces.len().checked_sub(1)?;
        let mut start = 0.0;
        for (i, (_, d)) in self.pieces.iter().enumerate() {
            if i == last || t < start + d {
                return Some((i, t - start));
            }
            start += d;
        }
        None
    }
}

impl<V: TrajectoryValue> Trajectory for Sequence<V> {
    type Value = V;
    fn sample(&self, t: f64) -> V {
        match self.locate(t) {
            Some((i, local)) => self.pieces[i].0.sample(local),
            None => V::zero(),
        }
    }
    fn rate(&self, t: f64) -> V {
        match self.locate(t) {
            Some((i, local)) => self.pieces[i].0.rate(local),
            None => V::zero(),
        }
    }
    fn duration(&self) -> Option<f64> {
        Some(self.pieces.iter().map(|p| p.1).sum())
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), TrajectoryError> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(TrajectoryError::NonPositive { field, value }) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    // Linear interpolation of decimal waypoints: a few ulps of values ~0.1.
    const EPS: f64 = 1e-15;

    fn close2(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < EPS && (a[1] - b[1]).abs() < EPS
    }

    #[test]
    fn thesis_path_hits_waypoints_and_midpoints() {
        let path = LinearSegments::thesis_path();
        assert_eq!(path.duration(), Some(24.0));
        for (i, w) in path.waypoints().iter().enumerate() {
            assert!(close2(path.sample(6.0 * i as f64), *w), "waypoint {i}");
        }
        assert!(close2(path.sample(3.0), [0.06, 0.01]));
        assert!(close2(path.sample(-1.0), [0.07, 0.05]));
        assert!(close2(path.sample(100.0), [0.02, -0.02]));
        // Segment 2 runs (-0.01, 0.08) → (-0.08, 0.05) over 6 s.
        let r = path.rate(13.0);
        assert!(close2(r, [-0.07 / 6.0, -0.03 / 6.0]));
        assert_eq!(path.rate(30.0), [0.0, 0.0]);
    }

    #[test]
    fn thesis_path_equals_uniform_constructor() {
        let w = LinearSegments::thesis_path().waypoints().to_vec();
        let built = LinearSegments::uniform(w, 6.0).unwrap();
        assert_eq!(built, LinearSegments::thesis_path());
    }

    #[test]
    fn linear_segments_validate_input() {
        assert_eq!(LinearSegments::new(vec![1.0], &[]).unwrap_err(), TrajectoryError::TooFewWaypoints(1));
        assert!(matches!(LinearSegments::new(vec![1.0, 2.0], &[1.0, 1.0]), Err(TrajectoryError::DurationCount { .. })));
        assert!(LinearSegments::new(vec![1.0, 2.0], &[0.0]).is_err());
        assert!(LinearSegments::new(vec![[1.0, f64::NAN, 0.0], [0.0; 3]], &[1.0]).is_err());
    }

    #[test]
    fn three_d_segments_with_unequal_durations() {
        let path = LinearSegments::new(vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [1.0, 2.0, 5.0]], &[1.0, 4.0]).unwrap();
        assert_eq!(path.sample(0.5), [0.5, 1.0, 1.5]);
        assert_eq!(path.sample(3.0), [1.0, 2.0, 4.0]);
        assert_eq!(path.rate(3.0), [0.0, 0.0, 0.5]);
    }

    #[test]
    fn sinusoid_value_and_rate() {
        let s = Sinusoid::new(2.0, 0.5, 0.5, PI / 6.0).unwrap();
        let t = 0.3;
        let arg = 2.0 * PI * 0.5 * t + PI / 6.0;
        assert!((s.sample(t) - (2.0 + 0.5 * arg.sin())).abs() < 1e-15);
        // Rate against a central difference: truncation error h²/6·|f'''| ≈ 1e-12 for
        // h = 1e-5, rounding error ε·|f|/h ≈ 4e-11.
        let h = 1e-5;
        let numeric = (s.sample(t + h) - s.sample(t - h)) / (2.0 * h);
        assert!((s.rate(t) - numeric).abs() < 1e-9);
        assert!(Sinusoid::new(0.0, 1.0, 0.0, 0.0).is_err());
        assert!(Sinusoid::new(0.0, f64::NAN, 1.0, 0.0).is_err());
    }

    #[test]
    fn sequence_plays_pieces_in_local_time() {
        let seq = Sequence::new()
            .then(Hold(1.0), 2.0)
            .unwrap()
            .then_whole(LinearSegments::new(vec![1.0, 3.0], &[2.0]).unwrap())
            .unwrap()
            .then(Sinusoid::new(3.0, 1.0, 1.0, 0.0).unwrap(), 5.0)
            .unwrap();
        assert_eq!(seq.duration(), Some(9.0));
        assert_eq!(seq.sample(1.0), 1.0);
        assert_eq!(seq.sample(3.0), 2.0);
        assert_eq!(seq.rate(3.0), 1.0);
        // Sinusoid starts at t = 4 with zero local phase.
        assert!((seq.sample(4.25) - 4.0).abs() < 1e-15);
        // Past the end, the last piece keeps going: local time 6.25 → sin(2π·6.25) = 1.
        assert!((seq.sample(10.25) - 4.0).abs() < 1e-12);
        assert!(matches!(Sequence::new().then_whole(Hold(0.0)), Err(TrajectoryError::Unbounded { index: 0 })));
        assert!(Sequence::new().then(Hold(0.0), -1.0).is_err());
        assert_eq!(Sequence::<f64>::new().sample(1.0), 0.0);
    }
}
