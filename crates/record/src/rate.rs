//! Deciding by simulated time when a rate-limited channel is due.

/// Fires at t = 0, 1/hz, 2/hz, … of simulated time: on the first sample at or after each tick
/// (within half a step, so a tick that falls between two steps goes to the nearer one). A rate at
/// or above the step rate fires on every sample; `None` fires on every sample.
#[derive(Debug, Clone)]
pub struct RateGate {
    period: Option<f64>,
    next_tick: u64,
}

impl RateGate {
    /// A gate for `hz` (None: every sample). `hz` must be positive and finite.
    pub fn new(hz: Option<f64>) -> Self {
        Self { period: hz.map(|h| 1.0 / h), next_tick: 0 }
    }

    /// Whether a sample at simulated time `t` (s), with step `dt` (s), is due; advances the gate.
    pub fn due(&mut self, t: f64, dt: f64) -> bool {
        let Some(period) = self.period else { return true };
        let reach = t + 0.5 * dt;
        if reach < self.next_tick as f64 * period {
            return false;
        }
        // The next tick after the one just served: skips ticks that fell inside one step.
        self.next_tick = (reach / period).floor() as u64 + 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::RateGate;

    fn firings(hz: Option<f64>, dt: f64, steps: u64) -> Vec<u64> {
        let mut gate = RateGate::new(hz);
        (0..=steps).filter(|&k| gate.due(k as f64 * dt, dt)).collect()
    }

    #[test]
    fn thirty_hz_at_one_millisecond_fires_on_the_nearest_steps() {
        let fired = firings(Some(30.0), 0.001, 1000);
        assert_eq!(fired.len(), 31);
        // Tick k/30 s lies within half a step of step round(k·1000/30).
        for (k, step) in fired.iter().enumerate() {
            assert_eq!(*step, (k as f64 * 1000.0 / 30.0).round() as u64, "tick {k}");
        }
    }

    #[test]
    fn a_rate_above_the_step_rate_fires_every_step() {
        assert_eq!(firings(Some(5000.0), 0.001, 100).len(), 101);
        assert_eq!(firings(None, 0.001, 100).len(), 101);
    }
}
