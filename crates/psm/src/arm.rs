//! The simulated probe PSM: rigid links, joint PD controllers and the welded ball tip, added
//! to a sim-core [`ModelBuilder`].
//!
//! # Serial equivalent of the parallelogram
//! The real PSM (and the thesis's AMBF model, `PSM_CONFIGS_EXP/*.yaml`) realises its remote
//! centre of motion with a double parallelogram: five pitch links closed by a p2p joint. Its tip
//! kinematics are exactly those of a serial chain of outer yaw (about −y₀ through the RCM),
//! outer pitch (about the yawed −x axis through the RCM) and insertion (along the shaft), thesis
//! eqs. 4.2–4.4. This module builds that serial chain: the same tip positions for every q, no
//! closed loop for the constraint solver to fight (the loop is what made AMBF's arm drift and
//! jitter), and one motor per degree of freedom instead of redundant ones. The RCM is a static
//! body; the five parallelogram links are lumped into one pitch link.
//!
//! # Links (masses from the thesis ADF, inertias estimated)
//! * yaw link: 1.47 kg (`BODY yaw link`), inertia 0.1 kg·m² about each axis: ~0.26 m radius of
//!   gyration, the size of the real casting.
//! * pitch link: 3.774 kg = pitch back 0.985 + bottom 0.446 + end 2.091 + top 0.178 + front
//!   0.074 kg; inertia 0.2 kg·m² (~0.23 m radius of gyration).
//! * main insertion link: 0.225 kg, a rod from the instrument holder (l_RCC behind the RCM at
//!   q3 = 0) to the tip, 0.456 m long: centre of mass at its middle, transverse inertia m·L²/12.
//! * tip (`tip_ball`): sphere of radius 7.5 mm and mass 0.001 kg (thesis §4.2.3.4), welded to
//!   the insertion link by a fixed joint with feedback — the joint the force sensor reads.
//!
//! The centres of mass of the yaw and pitch links are put on the RCM, so their weight exerts no
//! torque on the joints. With [`ProbePsmBuilder::gravity_compensation`] (the default, as the
//! dVRK controller compensates gravity) the three arm links feel no gravity at all; the tip
//! always does, so that the sensor sees its weight as in the thesis.

use crate::kinematics::{ProbeLimits, ProbePsm, PsmBase, probe::ball_distance};
use sim_core::math::{Pose, Rotation, Vector};
use sim_core::model::{BodyId, ColliderDesc, JointDesc, JointId, Model, ModelBuilder, RigidBodyDesc};
use sim_core::scenes::PROBE_RADIUS;
use sim_core::state::State;

/// Why a probe PSM cannot be built or driven. Every message names the offending field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// A builder field is out of range.
    #[error("probe PSM field '{field}': {reason}")]
    InvalidParameter {
        /// The builder field, e.g. "tip_mass".
        field: &'static str,
        /// What is wrong and what is accepted.
        reason: String,
    },
    /// A joint index outside 0..3.
    #[error("probe PSM has joints 0, 1, 2 (yaw, pitch, insertion); got index {index}")]
    JointIndex {
        /// The index given.
        index: usize,
    },
    /// A joint value outside its limits or not finite.
    #[error("probe PSM joint: {0}")]
    Kinematics(#[from] crate::kinematics::KinematicsError),
}

/// Gains of one joint's PD position controller (sim-core's implicit motor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGains {
    /// Proportional gain (N·m/rad or N/m).
    pub stiffness: f64,
    /// Derivative gain (N·m·s/rad or N·s/m).
    pub damping: f64,
    /// Largest torque/force the motor may apply (N·m or N); `f64::INFINITY` for none.
    pub max_force: f64,
}

/// The thesis's 2019 AMBF gains (`controller: {P, D}` of `PSM_CONFIGS_EXP/*.yaml`), for
/// reference: yaw "base link-yaw link" P 1470 D 2.94, pitch "yaw link-pitch back link" P 2455
/// D 4.91, insertion "pitch end link-main insertion link" P 2316 D 4.632. On the 0.226 kg
/// insertion stage these give ω = √(2316/0.226) ≈ 101 rad/s and damping ratio ≈ 0.10: a 1 mm
/// step overshoots by ~72 % and takes ~0.35 s to settle to 2 % (measured in `tests/arm_sensor.rs`),
/// far from the tracking [`default_gains`] deliver.
pub const THESIS_2019_GAINS: [JointGains; 3] = [
    JointGains { stiffness: 1470.0, damping: 2.94, max_force: f64::INFINITY },
    JointGains { stiffness: 2455.0, damping: 4.91, max_force: f64::INFINITY },
    JointGains { stiffness: 2316.0, damping: 4.632, max_force: f64::INFINITY },
];

/// Mass of the yaw link (kg, ADF `BODY yaw link`).
pub const YAW_LINK_MASS: f64 = 1.47;
/// Mass of the lumped parallelogram, the pitch link (kg, sum of the five ADF pitch links).
pub const PITCH_LINK_MASS: f64 = 0.985 + 0.446 + 2.091 + 0.178 + 0.074;
/// Mass of the main insertion link (kg, ADF `BODY main insertion link`).
pub const INSERTION_LINK_MASS: f64 = 0.225;
/// Mass of the thesis's tip (kg, §4.2.3.4).
pub const TIP_MASS: f64 = 0.001;
/// Principal inertia of the yaw link (kg·m²), see the module documentation.
const YAW_LINK_INERTIA: f64 = 0.1;
/// Principal inertia of the pitch link (kg·m²).
const PITCH_LINK_INERTIA: f64 = 0.2;
/// Length of the insertion rod, holder to ball centre, l_TOOLnew (m).
const INSERTION_ROD_LENGTH: f64 = ProbePsm::L_TOOL_NEW;
/// Axial inertia of the insertion rod (kg·m²): 0.225 kg at a 8.4 mm shaft diameter gives
/// ~2e-6; 1e-5 keeps the inertia ratio of the body within ~400 for the solver, and the axial
/// rotation is locked by the prismatic joint, so its value does not enter any motion.
const INSERTION_AXIAL_INERTIA: f64 = 1e-5;

/// Default PD gains: critically damped (ζ = 1) second-order responses on the rigid links'
/// inertias, at ω = 800 rad/s for the insertion (moving mass 0.226 kg: K = m·ω² ≈ 1.45e5 N/m,
/// D = 2·m·ω ≈ 362 N·s/m; a 1 mm step settles to 2 % in ~5.8/ω ≈ 7 ms) and ω = 200 rad/s for
/// yaw and pitch on their effective inertias about the RCM (0.32 and 0.22 kg·m², the rod's
/// centre of mass taken l_TOOLnew/2 from the RCM; the real offset moves with q3 over 0.24 m,
/// which changes these inertias by < 6 %). No force limit.
pub fn default_gains() -> [JointGains; 3] {
    let rod_com = INSERTION_ROD_LENGTH / 2.0;
    let insertion_about_rcm = INSERTION_LINK_MASS * (INSERTION_ROD_LENGTH.powi(2) / 12.0 + rod_com.powi(2));
    let pitch = PITCH_LINK_INERTIA + insertion_about_rcm;
    let yaw = YAW_LINK_INERTIA + pitch;
    let m3 = INSERTION_LINK_MASS + TIP_MASS;
    let pd = |inertia: f64, omega: f64| JointGains {
        stiffness: inertia * omega * omega,
        damping: 2.0 * inertia * omega,
        max_force: f64::INFINITY,
    };
    [pd(yaw, 200.0), pd(pitch, 200.0), pd(m3, 800.0)]
}

/// Adds a probe PSM to a [`ModelBuilder`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProbePsmBuilder {
    /// Prefix of every body and joint name (so several arms can share a world).
    pub name: String,
    /// Where the PSM base frame (origin at the RCM) sits in the world.
    pub base: PsmBase,
    /// Initial joint values and PD targets [q1 rad, q2 rad, q3 m].
    pub initial_q: [f64; 3],
    /// PD gains of yaw, pitch, insertion.
    pub gains: [JointGains; 3],
    /// Joint limits (also set on the simulated joints).
    pub limits: ProbeLimits,
    /// Tip mass (kg).
    pub tip_mass: f64,
    /// Tip ball radius (m).
    pub tip_radius: f64,
    /// Coulomb friction coefficient of the tip.
    pub tip_friction: f64,
    /// Whether the arm links (not the tip) are exempt from gravity, as under the dVRK's
    /// gravity compensation. Without it the PD holds the links' weight with a static error,
    /// e.g. 0.226 kg·g / 1.45e5 N/m ≈ 15 µm of insertion on a vertical shaft.
    pub gravity_compensation: bool,
}

impl ProbePsmBuilder {
    /// A probe PSM named "psm" at `base`, at q = (0, 0, 0.1 m), with [`default_gains`], the dVRK
    /// limits, the thesis tip (7.5 mm, 1 g, frictionless) and gravity compensation.
    ///
    /// Frictionless because every thesis PSM file (`PSM_CONFIGS_EXP/PSM_*.yaml`, body `tool roll
    /// link` with mesh `tip_ball.STL`) sets `friction: {rolling: 0.0, static: 0.0}`, with the
    /// earlier 0.5 commented out; Bullet multiplies the two bodies' coefficients (and kDF for
    /// soft bodies), so the thesis's probe slid without friction on every body.
    pub fn new(base: PsmBase) -> Self {
        Self {
            name: "psm".into(),
            base,
            initial_q: [0.0, 0.0, 0.1],
            gains: default_gains(),
            limits: ProbeLimits::probe_psm(),
            tip_mass: TIP_MASS,
            tip_radius: PROBE_RADIUS,
            tip_friction: 0.0,
            gravity_compensation: true,
        }
    }
    /// Sets the name prefix.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
    /// Sets the initial joint values (also the initial PD targets).
    pub fn initial_q(mut self, q: [f64; 3]) -> Self {
        self.initial_q = q;
        self
    }
    /// Sets the PD gains.
    pub fn gains(mut self, gains: [JointGains; 3]) -> Self {
        self.gains = gains;
        self
    }
    /// Sets the tip mass (kg).
    pub fn tip_mass(mut self, mass: f64) -> Self {
        self.tip_mass = mass;
        self
    }
    /// Sets the tip friction coefficient.
    pub fn tip_friction(mut self, friction: f64) -> Self {
        self.tip_friction = friction;
        self
    }
    /// Enables or disables gravity compensation of the arm links.
    pub fn gravity_compensation(mut self, on: bool) -> Self {
        self.gravity_compensation = on;
        self
    }

    fn validate(&self) -> Result<(), ArmError> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ArmError::InvalidParameter { field, reason: format!("must be positive and finite, got {v}") })
            }
        };
        positive("tip_mass", self.tip_mass)?;
        positive("tip_radius", self.tip_radius)?;
        if !(self.tip_friction.is_finite() && self.tip_friction >= 0.0) {
            return Err(ArmError::InvalidParameter {
                field: "tip_friction",
                reason: format!("must be finite and >= 0, got {}", self.tip_friction),
            });
        }
        let t = self.base.pose.translation.vector;
        let r = self.base.pose.rotation.coords;
        if !(t.iter().chain(r.iter()).all(|c| c.is_finite())) {
            return Err(ArmError::InvalidParameter { field: "base", reason: "pose is not finite".into() });
        }
        for g in &self.gains {
            let ok = g.stiffness.is_finite()
                && g.stiffness >= 0.0
                && g.damping.is_finite()
                && g.damping >= 0.0
                && g.max_force > 0.0;
            if !ok {
                return Err(ArmError::InvalidParameter {
                    field: "gains",
                    reason: format!("need finite stiffness, damping >= 0 and max_force > 0, got {g:?}"),
                });
            }
        }
        self.limits.check(&self.initial_q)?;
        Ok(())
    }

    /// Adds the RCM, the three links, the tip and the four joints to `builder`.
    pub fn add_to(&self, builder: &mut ModelBuilder) -> Result<ProbePsmHandle, ArmError> {
        self.validate()?;
        let [q1, q2, q3] = self.initial_q;
        let base = to_pose(&self.base);
        let yaw_pose = base * Pose::from_rotation(Rotation::from_axis_angle(-Vector::Y, q1));
        let pitch_pose = yaw_pose * Pose::from_rotation(Rotation::from_axis_angle(-Vector::X, q2));
        let insertion_pose = pitch_pose * Pose::from_translation(Vector::new(0.0, 0.0, -q3));
        let tip_offset = Vector::new(0.0, 0.0, -ball_distance(0.0));
        let tip_pose = insertion_pose * Pose::from_translation(tip_offset);
        let arm_gravity = !self.gravity_compensation;
        let n = &self.name;

        let rcm = builder.add_body(RigidBodyDesc::fixed(format!("{n}/rcm")).pose(base));
        let yaw_link = builder.add_body(
            RigidBodyDesc::dynamic(format!("{n}/yaw link"))
                .pose(yaw_pose)
                .mass(YAW_LINK_MASS)
                .inertia(Vector::splat(YAW_LINK_INERTIA))
                .gravity(arm_gravity),
        );
        let pitch_link = builder.add_body(
            RigidBodyDesc::dynamic(format!("{n}/pitch link"))
                .pose(pitch_pose)
                .mass(PITCH_LINK_MASS)
                .inertia(Vector::splat(PITCH_LINK_INERTIA))
                .gravity(arm_gravity),
        );
        let transverse = INSERTION_LINK_MASS * INSERTION_ROD_LENGTH.powi(2) / 12.0;
        let mut insertion = RigidBodyDesc::dynamic(format!("{n}/main insertion link"))
            .pose(insertion_pose)
            .mass(INSERTION_LINK_MASS)
            .inertia(Vector::new(transverse, transverse, INSERTION_AXIAL_INERTIA))
            .gravity(arm_gravity);
        // The rod runs from the tip (z = −0.0244 m) back to the holder (z = +l_RCC).
        insertion.center_of_mass = Some(Vector::new(0.0, 0.0, (tip_offset.z + ProbePsm::L_RCC) / 2.0));
        let insertion_link = builder.add_body(insertion);
        let tip = builder.add_body(
            RigidBodyDesc::dynamic(format!("{n}/tip_ball"))
                .pose(tip_pose)
                .collider(ColliderDesc::ball(self.tip_radius).friction(self.tip_friction))
                .mass(self.tip_mass),
        );

        let motor = |desc: JointDesc, i: usize| {
            let g = self.gains[i];
            let mut d = desc.limits(self.limits.min[i], self.limits.max[i]).motor(g.stiffness, g.damping, g.max_force);
            if let Some(m) = d.motor.as_mut() {
                m.target = self.initial_q[i];
            }
            d
        };
        let yaw = builder.add_joint(motor(JointDesc::revolute(format!("{n}/outer yaw"), rcm, yaw_link, -Vector::Y), 0));
        let pitch = builder
            .add_joint(motor(JointDesc::revolute(format!("{n}/outer pitch"), yaw_link, pitch_link, -Vector::X), 1));
        let insert = builder.add_joint(motor(
            JointDesc::prismatic(format!("{n}/insertion"), pitch_link, insertion_link, -Vector::Z),
            2,
        ));
        let tip_joint = builder.add_joint(
            JointDesc::fixed(format!("{n}/main insertion link-tip_ball"), insertion_link, tip)
                .anchors(tip_offset, Vector::ZERO)
                .feedback(true),
        );
        Ok(ProbePsmHandle {
            joints: [yaw, pitch, insert],
            tip,
            tip_joint,
            insertion_link,
            links: [yaw_link, pitch_link, insertion_link],
            rcm,
            base: self.base,
        })
    }
}

/// The ids of a probe PSM in its model, and how to drive and read it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbePsmHandle {
    /// Outer yaw, outer pitch, insertion.
    pub joints: [JointId; 3],
    /// The tip ball body.
    pub tip: BodyId,
    /// The fixed joint that welds the tip to the insertion link (feedback on).
    pub tip_joint: JointId,
    /// The main insertion link.
    pub insertion_link: BodyId,
    /// Yaw link, pitch link, insertion link.
    pub links: [BodyId; 3],
    /// The static body at the RCM.
    pub rcm: BodyId,
    /// The PSM base frame in the world.
    pub base: PsmBase,
}

impl ProbePsmHandle {
    fn joint(&self, i: usize) -> Result<JointId, ArmError> {
        self.joints.get(i).copied().ok_or(ArmError::JointIndex { index: i })
    }

    /// Sets the PD target of joint `i` (0 yaw rad, 1 pitch rad, 2 insertion m).
    pub fn set_joint_pos(&self, state: &mut State, i: usize, value: f64) -> Result<(), ArmError> {
        let joint = self.joint(i)?;
        if !value.is_finite() {
            return Err(ArmError::InvalidParameter { field: "joint target", reason: format!("is {value}") });
        }
        state.set_joint_target(joint, value);
        Ok(())
    }

    /// Sets all three PD targets.
    pub fn set_joint_positions(&self, state: &mut State, q: [f64; 3]) -> Result<(), ArmError> {
        (0..3).try_for_each(|i| self.set_joint_pos(state, i, q[i]))
    }

    /// The simulated position of joint `i` (rad or m).
    pub fn get_joint_pos(&self, state: &State, model: &Model, i: usize) -> Result<f64, ArmError> {
        Ok(state.joint_position(model, self.joint(i)?))
    }

    /// All three simulated joint positions.
    pub fn joint_positions(&self, state: &State, model: &Model) -> [f64; 3] {
        self.joints.map(|j| state.joint_position(model, j))
    }

    /// The tip ball centre in the world, from the simulator (the thesis found the simulated
    /// position more faithful than forward kinematics of the measured joints).
    pub fn tip_position(&self, state: &State) -> Vector {
        state.body_pose(self.tip).translation
    }
}

/// The base frame as a sim-core pose.
pub fn to_pose(base: &PsmBase) -> Pose {
    let t = base.pose.translation.vector;
    let q = base.pose.rotation.coords; // (i, j, k, w)
    Pose::from_parts(Vector::new(t.x, t.y, t.z), Rotation::from_xyzw(q.x, q.y, q.z, q.w))
}
