//! probesim physics core.
//!
//! An immutable, validated [`Model`](model::Model) describes the world; a mutable
//! [`State`](state::State) holds where it is now; [`step`](step::step) advances a state by one
//! fixed timestep. Rigid bodies are simulated by rapier; soft bodies by our own mass-spring /
//! position-based solver with projected Gauss-Seidel contact against rigid colliders.

pub mod math;
pub mod mesh;
pub mod scene;
