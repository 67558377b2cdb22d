//! Integration and link projection (Bullet's `predictMotion`, `PSolve_Links`, `VSolve_Links`,
//! and XPBD for physically parameterised links).

use super::SoftState;
use super::bullet_links;
use super::contact::{self, ContactBuffers, NodePositions};
use super::node_passes;
use super::pose_matching::Moments;
use crate::math::Vector;
use crate::model::{LinkStiffness, SoftBodyModel};

/// Explicit velocity update and position prediction; remembers the start-of-step positions.
/// With `sums`, also accumulates the pose-matching [`Moments`] of the predicted positions in
/// the same pass.
pub(crate) fn predict(
    model: &SoftBodyModel,
    state: &mut SoftState,
    gravity: Vector,
    dt: f64,
    sums: Option<&mut Moments>,
) {
    let SoftState { positions, velocities, previous, .. } = state;
    let nodes = node_passes::PredictNodes {
        x: positions,
        v: velocities,
        q: previous,
        w: &model.inv_mass,
        rest: &model.rest_relative,
        m: &model.desc.masses,
    };
    node_passes::predict(nodes, gravity, dt, sums);
    // Only XPBD links carry multipliers; Bullet-mode links never read them.
    if model.desc.stiffness == LinkStiffness::Physical {
        state.lambdas.fill(0.0);
    }
}

/// Velocity-level link solve (Bullet's `VSolve_Links`), run `viterations` times before the
/// position solve: removes a fraction kLST of each link's relative velocity along it.
pub(crate) fn solve_link_velocities(model: &SoftBodyModel, state: &mut SoftState, dt: f64) {
    let iterations = model.desc.material.viterations;
    if iterations == 0 {
        return;
    }
    let SoftState { positions, velocities, previous, .. } = state;
    for _ in 0..iterations {
        for l in &model.links {
            let (a, b) = (l.a as usize, l.b as usize);
            let d = previous.at(b) - previous.at(a);
            let len = d.length();
            if len <= 1e-12 {
                continue;
            }
            let n = d / len;
            let j = (velocities[b] - velocities[a]).dot(n);
            velocities[a] += n * (j * l.gain_a);
            velocities[b] -= n * (j * l.gain_b);
        }
    }
    // Re-predict positions with the corrected velocities.
    for ((x, v), q) in positions.iter_mut().zip(velocities.iter()).zip(previous.iter()) {
        *x = Vector::new(q[0], q[1], q[2]) + *v * dt;
    }
}

/// Copies a Bullet-mode body's positions into its link slots (see [`bullet_links`]), where
/// they stay until [`finish_velocities`] copies them back: contact detection and the position
/// iterations read the slots. Does nothing for physically parameterised bodies.
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn load_slots(model: &SoftBodyModel, state: &mut SoftState) {
    if model.desc.stiffness == LinkStiffness::Bullet {
        bullet_links::load(&state.positions, &mut state.slots);
    }
}

/// The position iterations: `piterations` times all links, then one PGS pass over the contacts.
///
/// Bullet-mode bodies run on the slots [`load_slots`] (or pose matching) filled, links and
/// contacts alike, so no node is copied between iterations; the slots then hold the final
/// positions, which [`finish_velocities`] copies back in its pass over the nodes.
pub(crate) fn solve_positions(model: &SoftBodyModel, state: &mut SoftState, buffers: &mut ContactBuffers, dt: f64) {
    let iterations = model.desc.material.piterations;
    match model.desc.stiffness {
        LinkStiffness::Bullet => {
            for _ in 0..iterations {
                bullet_links::iterate(&model.link_blocks, &mut state.slots);
                contact::solve(model, &mut state.slots[..], &state.previous, buffers);
            }
        }
        LinkStiffness::Physical => {
            for _ in 0..iterations {
                solve_physical_links(model, state, dt);
                contact::solve(model, &mut state.positions[..], &state.previous, buffers);
            }
        }
    }
}

/// One XPBD iteration over all links (physically parameterised bodies).
fn solve_physical_links(model: &SoftBodyModel, state: &mut SoftState, dt: f64) {
    let x = &mut state.positions;
    let w = &model.inv_mass;
    let inv_dt2 = 1.0 / (dt * dt);
    for (l, lambda) in model.links.iter().zip(state.lambdas.iter_mut()) {
        let (a, b) = (l.a as usize, l.b as usize);
        let d = x[b] - x[a];
        let len = d.length();
        if len <= 1e-12 {
            continue;
        }
        let c = len - l.rest;
        let alpha = l.compliance * inv_dt2;
        let dl = (-c - alpha * *lambda) / (w[a] + w[b] + alpha);
        *lambda += dl;
        let n = d / len;
        x[a] -= n * (dl * w[a]);
        x[b] += n * (dl * w[b]);
    }
}

/// Velocities from the position change, with Bullet's kDP damping: v = (x − q)/dt · (1 − kDP);
/// Bullet-mode bodies first take their positions from the link slots.
///
/// Returns whether every node is finite and below `speed_limit` (m/s): the divergence guard's
/// scan, fused into this last pass over the nodes. NaN fails every comparison, so a non-finite
/// speed fails `<=` as well.
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn finish_velocities(model: &SoftBodyModel, state: &mut SoftState, dt: f64, speed_limit: f64) -> bool {
    let scale = (1.0 - model.desc.material.k_dp) / dt;
    let limit2 = speed_limit * speed_limit;
    let SoftState { positions, velocities, previous, slots, .. } = state;
    match model.desc.stiffness {
        LinkStiffness::Bullet => node_passes::finish_from_slots(positions, velocities, previous, slots, scale, limit2),
        LinkStiffness::Physical => {
            let mut ok = true;
            for ((v, x), q) in velocities.iter_mut().zip(positions.iter()).zip(previous.iter()) {
                *v = (*x - Vector::new(q[0], q[1], q[2])) * scale;
                ok &= x.is_finite() & (v.length_squared() <= limit2);
            }
            ok
        }
    }
}
