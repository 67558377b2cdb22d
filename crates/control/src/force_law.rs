//! Hybrid force/position laws of the thesis: a PI on the force error corrects one position
//! coordinate on top of its read value.
//!
//! * Joint space (Fig. 4.19): `q3_des = q3_read + PI(F* − F)`.
//! * Cartesian (Fig. 4.21): `Z_des = Z_read + PI(F* − F)`, X/Y from a path.
//!
//! Both are the same scalar law on a different coordinate; the inverse kinematics that
//! turns `Z_des` into joints lives elsewhere. Because the correction is added to the *read*
//! coordinate every tick, the proportional term already integrates the error over ticks
//! (when the position loop tracks), and the thesis's I term adds a second integration.

use crate::pid::{AntiWindup, IntegralForm, Pid, PidConfig, PidError, PidGains};
use serde::Serialize;

/// One tick's inputs to a force law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceLawInput {
    /// Target force F* (N).
    pub target_force: f64,
    /// Time derivative of the target (N/s); 0 when unknown or constant.
    pub target_force_rate: f64,
    /// Measured (filtered) force F (N).
    pub measured_force: f64,
    /// Read value of the controlled coordinate (q3 or Z, m).
    pub read_coordinate: f64,
}

/// A law turning force error into a commanded coordinate.
pub trait ForceLaw {
    /// Commanded coordinate for this tick.
    fn command(&mut self, input: &ForceLawInput) -> f64;
    /// Forgets internal state (integral, estimates).
    fn reset(&mut self);
    /// Takes over a coordinate that another controller left commanded at `commanded` while
    /// it reads `read`, so that the first command continues it instead of jumping. The
    /// default keeps the law's state as it is.
    fn hand_over(&mut self, _read: f64, _commanded: f64) -> Result<(), PidError> {
        Ok(())
    }
}

/// The bodies of the thesis experiments (Appendix G).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ThesisBody {
    /// Rigid, slightly inclined cylinder.
    Cylinder,
    /// Soft sponge.
    Sponge,
    /// Soft cloth constrained at four nodes.
    Cloth,
}

impl ThesisBody {
    /// Table G.1 PI gains (m/N, per 100 Hz tick) of the Cartesian force control.
    pub fn pi_gains(self) -> PidGains {
        match self {
            Self::Cylinder => PidGains::pi(1.5e-3, 0.8e-3),
            Self::Sponge => PidGains::pi(1.5e-3, 0.4e-3),
            Self::Cloth => PidGains::pi(1.0e-3, 0.8e-3),
        }
    }
}

/// Thesis control period: its scripts ran a 100 Hz loop.
pub const THESIS_CONTROL_DT: f64 = 0.01;

/// `commanded = read + direction · PI(F* − F)`.
#[derive(Debug, Clone)]
pub struct HybridForceLaw {
    pi: Pid,
    press_direction: f64,
}

impl HybridForceLaw {
    /// A law from a PI configuration.
    ///
    /// `press_direction` is the sign (+1 or −1) of the coordinate change that increases the
    /// force: +1 reproduces the thesis formula literally (q3 grows with insertion); use −1
    /// for a Z axis pointing away from the surface.
    pub fn new(config: PidConfig, press_direction: f64) -> Result<Self, PidError> {
        if press_direction != 1.0 && press_direction != -1.0 {
            return Err(PidError::BadValue { field: "press_direction", extra: " and ±1", value: press_direction });
        }
        Ok(Self { pi: Pid::new(config)?, press_direction })
    }

    /// The thesis's law for `body`: Table G.1 gains, per-tick integral, 100 Hz, no clamps.
    pub fn thesis(body: ThesisBody, press_direction: f64) -> Result<Self, PidError> {
        let mut config = PidConfig::new(body.pi_gains(), IntegralForm::PerTick, THESIS_CONTROL_DT);
        config.anti_windup = AntiWindup::None;
        Self::new(config, press_direction)
    }

    /// The underlying PI.
    pub fn pi(&self) -> &Pid {
        &self.pi
    }
}

impl ForceLaw for HybridForceLaw {
    fn command(&mut self, input: &ForceLawInput) -> f64 {
        let correction = self.pi.update(input.target_force, input.measured_force);
        input.read_coordinate + self.press_direction * correction
    }

    fn reset(&mut self) {
        self.pi.reset();
    }

    /// Presets the integral to `direction·(commanded − read)`: with zero error the first
    /// command is then `commanded` itself. On a compliant position servo the gap between
    /// them is the servo's deflection, F/K, which carries the whole contact force; the law
    /// started from a zero integral commands `read` and so drops the force at its first tick.
    fn hand_over(&mut self, read: f64, commanded: f64) -> Result<(), PidError> {
        self.pi.preset_integral(self.press_direction * (commanded - read))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(target: f64, measured: f64, read: f64) -> ForceLawInput {
        ForceLawInput { target_force: target, target_force_rate: 0.0, measured_force: measured, read_coordinate: read }
    }

    #[test]
    fn thesis_law_is_read_plus_pi_of_error() {
        let mut law = HybridForceLaw::thesis(ThesisBody::Sponge, 1.0).unwrap();
        let (kp, ki) = (1.5e-3, 0.4e-3);
        let z1 = law.command(&input(2.0, 1.0, 0.10));
        assert!((z1 - (0.10 + kp * 1.0 + ki * 1.0)).abs() < 1e-15);
        let z2 = law.command(&input(2.0, 2.5, 0.11));
        assert!((z2 - (0.11 + kp * -0.5 + ki * 0.5)).abs() < 1e-15);
    }

    #[test]
    fn hand_over_continues_the_previous_command() {
        let mut law = HybridForceLaw::thesis(ThesisBody::Cloth, -1.0).unwrap();
        // Base z points away from the body (press direction −1): the servo holds the force
        // with the command 1 cm below the read tip.
        law.hand_over(-0.18, -0.19).unwrap();
        let z = law.command(&input(2.0, 2.0, -0.18));
        assert!((z - -0.19).abs() < 1e-15, "first command {z}");
        // The error still acts on top of the handed-over integral: 1 N more force wanted
        // moves the command kp + ki = 1.8 mm further down.
        let z = law.command(&input(2.0, 1.0, -0.18));
        assert!((z - (-0.19 - 1.8e-3)).abs() < 1e-12, "second command {z}");
        assert!(law.hand_over(0.0, f64::NAN).is_err());
    }

    #[test]
    fn press_direction_flips_correction_and_is_validated() {
        let mut law = HybridForceLaw::thesis(ThesisBody::Cylinder, -1.0).unwrap();
        assert!(law.command(&input(2.0, 0.0, 0.0)) < 0.0);
        law.reset();
        assert_eq!(law.pi().integral(), 0.0);
        assert!(HybridForceLaw::thesis(ThesisBody::Cloth, 0.5).is_err());
    }

    #[test]
    fn thesis_law_regulates_a_spring_contact() {
        // Ideal position loop (read = last command) on a spring F = k·(z − z_s), k = 300 N/m.
        // Loop gains k·kp = 0.45, k·ki = 0.24 give poles inside the unit circle
        // (z² + (Kp+Ki−2) z + (1−Kp): roots ≈ 0.66 ± 0.34i), so the error decays ~0.74^n.
        let mut law = HybridForceLaw::thesis(ThesisBody::Cylinder, 1.0).unwrap();
        let (k, surface) = (300.0, 0.0);
        let mut z = 0.003;
        for _ in 0..200 {
            let f = k * (z - surface);
            z = law.command(&input(2.0, f, z));
        }
        // 0.74^200 is ~1e-26 of the initial 1.1 N error.
        assert!((k * z - 2.0).abs() < 1e-9);
    }
}
