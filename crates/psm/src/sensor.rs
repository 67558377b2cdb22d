//! The thesis's force sensor (§4.2.3): the reaction wrench of the joint that welds the probe
//! tip to the main insertion link, read every step.
//!
//! # Sign convention
//! The sensor reports the wrench the **tip transmits into the insertion link**, in the world
//! frame: the negative of sim-core's [`State::joint_wrench`], which is the wrench on the child
//! (the tip). A tip hanging at rest with nothing touching pulls the insertion link down with its
//! weight, so the sensor reads force z = −m·g (−0.0098 N for the thesis's 1 g tip), exactly the
//! thesis's check. The force balance on the tip, joint + contact + weight = m·a ≈ 0, then reads
//!
//! `sensor = contact + weight` (quasi-statically),
//!
//! so pressing down on a surface (contact force up on the tip) makes the sensor z positive:
//! the tip pushes the insertion link up.

use crate::arm::ProbePsmHandle;
use crate::sensor_model::{SensorModel, SensorModelConfig, SensorModelError};
use sim_core::math::Vector;
use sim_core::model::{BodyId, JointId, Model};
use sim_core::state::{State, Wrench};

/// A joint-wrench force sensor on the tip joint, with an optional [`SensorModel`].
#[derive(Debug, Clone)]
pub struct JointWrenchSensor {
    joint: JointId,
    tip: BodyId,
    model: SensorModel,
    last: Vector,
}

impl JointWrenchSensor {
    /// An ideal sensor on `handle`'s tip joint.
    pub fn new(handle: &ProbePsmHandle, model: &Model) -> Result<Self, SensorModelError> {
        Self::with_model(handle, model, SensorModelConfig::default())
    }

    /// A sensor on `handle`'s tip joint whose readings pass through `config`.
    pub fn with_model(
        handle: &ProbePsmHandle,
        model: &Model,
        config: SensorModelConfig,
    ) -> Result<Self, SensorModelError> {
        Ok(Self {
            joint: handle.tip_joint,
            tip: handle.tip,
            model: SensorModel::new(config, model.dt())?,
            last: Vector::ZERO,
        })
    }

    /// The ideal wrench the tip transmits into the insertion link during the last step (N,
    /// N·m about the tip anchor, world frame); see the module documentation for the sign.
    pub fn ideal(&self, state: &State) -> Wrench {
        let on_tip = state.joint_wrench(self.joint);
        Wrench { force: -on_tip.force, torque: -on_tip.torque }
    }

    /// Ground truth beside the sensor: the total contact force on the tip (soft + rigid, N,
    /// world), as sim-core measures it.
    pub fn ground_truth_contact(&self, state: &State) -> Vector {
        state.contact_force(self.tip)
    }

    /// Reads the sensor after a step: the ideal force through the sensor model. Call once per
    /// physics step so that filters, delays and sampling see the physics rate.
    pub fn update(&mut self, state: &State) -> Vector {
        self.last = self.model.process(self.ideal(state).force);
        self.last
    }

    /// The output of the latest [`Self::update`] (N, world).
    pub fn last(&self) -> Vector {
        self.last
    }

    /// Clears the sensor model's history.
    pub fn reset(&mut self) {
        self.model.reset();
        self.last = Vector::ZERO;
    }
}
