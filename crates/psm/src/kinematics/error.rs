//! Why a kinematics query has no answer.

/// A kinematics query that has no valid answer. Every message is one human-readable line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// No joint configuration, inside or outside the limits, places the tool at the target.
    #[error(
        "target ({:.6}, {:.6}, {:.6}) m in the PSM base frame is unreachable: {reason}",
        target[0], target[1], target[2]
    )]
    Unreachable {
        /// The requested position in the PSM base frame (m).
        target: [f64; 3],
        /// Why, in a few words.
        reason: String,
    },
    /// A joint value, given or computed, lies outside its range.
    #[error("joint '{joint}' = {value:.6} is outside its limits [{min:.6}, {max:.6}]")]
    OutOfLimits {
        /// The joint's name, e.g. "insertion".
        joint: &'static str,
        /// The offending value (rad or m).
        value: f64,
        /// The lower limit (rad or m).
        min: f64,
        /// The upper limit (rad or m).
        max: f64,
    },
    /// An input was NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input, e.g. "target position".
        what: &'static str,
    },
}
