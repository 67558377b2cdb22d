//! Errors raised when a [`Model`](crate::model::Model) is built and when a step fails.

/// An invalid parameter found while building a [`Model`](crate::model::Model).
///
/// Always names the body (or joint) and the field, so that a user can find it in their scene.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{owner}: invalid `{field}`: {message}")]
pub struct ModelError {
    /// The body, soft body or joint the field belongs to (e.g. `soft body "sponge"`).
    pub owner: String,
    /// The field name, with Bullet/AMBF spelling where one exists (e.g. `kLST`).
    pub field: String,
    /// What is wrong and what is accepted.
    pub message: String,
}

impl ModelError {
    /// Builds an error for `field` of `owner`.
    pub fn new(owner: impl Into<String>, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { owner: owner.into(), field: field.into(), message: message.into() }
    }
}

/// A step that could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state became non-finite or exploded; the step is abandoned rather than pass NaN on.
    #[error("simulation diverged at t = {time:.6} s: {body}{} has {quantity}", node.map(|n| format!(" node {n}")).unwrap_or_default())]
    Diverged {
        /// Simulation time at the start of the failed step (s).
        time: f64,
        /// The body whose state diverged.
        body: String,
        /// The soft-body node, when a soft body diverged.
        node: Option<usize>,
        /// What was wrong (e.g. `non-finite position`, `speed 1.2e4 m/s above the 1e3 m/s limit`).
        quantity: String,
    },
    /// An input (joint target, kinematic pose, pinned node position) was non-finite or out of range.
    #[error("invalid input: {0}")]
    InvalidInput(String),
}
