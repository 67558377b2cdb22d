//! Filters, PI/PID, trajectories, force controllers, experiments and statistics.
//!
//! Everything here is pure (no simulator): per-tick state machines and laws, and
//! post-processing of recorded runs.

pub mod adaptive;
pub mod approach;
pub mod env;
pub mod experiment;
pub mod filter;
pub mod force_law;
pub mod metrics;
pub mod page_trend;
pub mod pi_design;
pub mod pid;
pub mod preview;
pub mod report;
pub mod stats;
pub mod trajectory;
