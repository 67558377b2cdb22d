//! Joints between rigid bodies, with limits and PD position motors.

use super::BodyId;
use crate::error::ModelError;
use crate::math::{Rotation, Vector};

/// The kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// One rotational degree of freedom about the axis (AMBF revolute/hinge/continuous).
    Revolute,
    /// One translational degree of freedom along the axis (AMBF prismatic/slider).
    Prismatic,
    /// No relative motion (a weld).
    Fixed,
    /// Point-to-point: the anchors coincide, rotation is free (AMBF p2p).
    Ball,
}

/// A PD position motor on a joint's free axis: force = stiffness·(target − q) − damping·q̇,
/// solved implicitly by rapier (stable at any gain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdMotor {
    /// Proportional gain (N/m for prismatic, N·m/rad for revolute).
    pub stiffness: f64,
    /// Derivative gain (N·s/m or N·m·s/rad).
    pub damping: f64,
    /// Largest force/torque the motor may apply (N or N·m); `f64::INFINITY` for none.
    pub max_force: f64,
    /// Initial position target (m or rad).
    pub target: f64,
}

/// A joint between a parent and a child body.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    /// Unique joint name.
    pub name: String,
    /// The parent body (rapier's body 1).
    pub parent: BodyId,
    /// The child body (rapier's body 2).
    pub child: BodyId,
    /// Revolute, prismatic, fixed or ball.
    pub kind: JointKind,
    /// Joint origin in the parent body frame (m).
    pub parent_anchor: Vector,
    /// Joint axis in the parent body frame (unit).
    pub parent_axis: Vector,
    /// Joint origin in the child body frame (m).
    pub child_anchor: Vector,
    /// Joint axis in the child body frame (unit).
    pub child_axis: Vector,
    /// Position limits (m or rad), `[low, high]`.
    pub limits: Option<[f64; 2]>,
    /// Optional PD position motor.
    pub motor: Option<PdMotor>,
    /// Whether the joint's reaction wrench is read out every step (AMBF `enable feedback`).
    pub feedback: bool,
    /// Orientations of the joint frames in the parent and child body frames (local X = the
    /// axis), overriding the minimal-rotation frames built from the axes: they fix the twist
    /// about the axis, i.e. where position 0 is and what a prismatic or fixed joint holds.
    pub frames: Option<(Rotation, Rotation)>,
}

impl JointDesc {
    fn new(name: impl Into<String>, kind: JointKind, parent: BodyId, child: BodyId) -> Self {
        Self {
            name: name.into(),
            parent,
            child,
            kind,
            parent_anchor: Vector::ZERO,
            parent_axis: Vector::X,
            child_anchor: Vector::ZERO,
            child_axis: Vector::X,
            limits: None,
            motor: None,
            feedback: false,
            frames: None,
        }
    }
    /// A revolute joint about `axis` (same axis in both body frames until changed).
    pub fn revolute(name: impl Into<String>, parent: BodyId, child: BodyId, axis: Vector) -> Self {
        Self::new(name, JointKind::Revolute, parent, child).axes(axis, axis)
    }
    /// A prismatic joint along `axis`.
    pub fn prismatic(name: impl Into<String>, parent: BodyId, child: BodyId, axis: Vector) -> Self {
        Self::new(name, JointKind::Prismatic, parent, child).axes(axis, axis)
    }
    /// A fixed joint (weld).
    pub fn fixed(name: impl Into<String>, parent: BodyId, child: BodyId) -> Self {
        Self::new(name, JointKind::Fixed, parent, child)
    }
    /// A ball (point-to-point) joint.
    pub fn ball(name: impl Into<String>, parent: BodyId, child: BodyId) -> Self {
        Self::new(name, JointKind::Ball, parent, child)
    }
    /// Sets the anchors in the parent and child frames (m).
    pub fn anchors(mut self, parent: Vector, child: Vector) -> Self {
        self.parent_anchor = parent;
        self.child_anchor = child;
        self
    }
    /// Sets the axes in the parent and child frames.
    pub fn axes(mut self, parent: Vector, child: Vector) -> Self {
        self.parent_axis = parent;
        self.child_axis = child;
        self
    }
    /// Sets position limits.
    pub fn limits(mut self, low: f64, high: f64) -> Self {
        self.limits = Some([low, high]);
        self
    }
    /// Adds a PD position motor.
    pub fn motor(mut self, stiffness: f64, damping: f64, max_force: f64) -> Self {
        self.motor = Some(PdMotor { stiffness, damping, max_force, target: 0.0 });
        self
    }
    /// Sets the full joint frame orientations (parent, child); the axes become their local X.
    pub fn frames(mut self, parent: Rotation, child: Rotation) -> Self {
        self.parent_axis = parent * Vector::X;
        self.child_axis = child * Vector::X;
        self.frames = Some((parent, child));
        self
    }
    /// Enables the reaction-wrench readout.
    pub fn feedback(mut self, on: bool) -> Self {
        self.feedback = on;
        self
    }

    pub(crate) fn validate(&self, n_bodies: usize) -> Result<(), ModelError> {
        let owner = format!("joint \"{}\"", self.name);
        for (field, id) in [("parent", self.parent), ("child", self.child)] {
            if id.0 >= n_bodies {
                return Err(ModelError::new(&owner, field, format!("body id {} does not exist", id.0)));
            }
        }
        if self.parent == self.child {
            return Err(ModelError::new(&owner, "child", "a joint cannot connect a body to itself"));
        }
        for (field, v) in [("parent pivot", self.parent_anchor), ("child pivot", self.child_anchor)] {
            if !v.is_finite() {
                return Err(ModelError::new(&owner, field, "is not finite"));
            }
        }
        for (field, v) in [("parent axis", self.parent_axis), ("child axis", self.child_axis)] {
            if !v.is_finite() || v.length() < 1e-9 {
                return Err(ModelError::new(&owner, field, "must be a finite non-zero vector"));
            }
        }
        if let Some((f1, f2)) = self.frames
            && !(f1.is_finite() && f2.is_finite() && f1.is_normalized() && f2.is_normalized())
        {
            return Err(ModelError::new(&owner, "frames", "must be finite unit quaternions"));
        }
        if let Some([lo, hi]) = self.limits
            && !(lo.is_finite() && hi.is_finite() && lo <= hi)
        {
            return Err(ModelError::new(&owner, "joint limits", format!("need finite low <= high, got [{lo}, {hi}]")));
        }
        if let Some(m) = &self.motor {
            let ok = m.stiffness.is_finite()
                && m.stiffness >= 0.0
                && m.damping.is_finite()
                && m.damping >= 0.0
                && m.max_force > 0.0
                && !m.max_force.is_nan()
                && m.target.is_finite();
            if !ok {
                return Err(ModelError::new(&owner, "controller", "gains must be finite and >= 0, max force > 0"));
            }
            if matches!(self.kind, JointKind::Fixed | JointKind::Ball) {
                return Err(ModelError::new(&owner, "controller", "fixed and p2p joints have no axis to drive"));
            }
        }
        Ok(())
    }
}
