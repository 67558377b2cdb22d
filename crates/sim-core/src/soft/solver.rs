//! Integration and link projection (Bullet's `predictMotion`, `PSolve_Links`, `VSolve_Links`,
//! and XPBD for physically parameterised links).

use super::SoftState;
use super::bullet_links::{self, Slot};
use super::contact::{self, ContactBuffers};
use crate::math::Vector;
use crate::model::{LinkStiffness, SoftBodyModel};

/// Explicit velocity update and position prediction; remembers the start-of-step positions.
pub(crate) fn predict(model: &SoftBodyModel, state: &mut SoftState, gravity: Vector, dt: f64) {
    let SoftState { positions, velocities, previous, lambdas, .. } = state;
    for (((x, v), q), w) in
        positions.iter_mut().zip(velocities.iter_mut()).zip(previous.iter_mut()).zip(&model.inv_mass)
    {
        *q = *x;
        if *w > 0.0 {
            *v += gravity * dt;
            *x += *v * dt;
        } else {
            *v = Vector::ZERO;
        }
    }
    // Only XPBD links carry multipliers; Bullet-mode links never read them.
    if model.desc.stiffness == LinkStiffness::Physical {
        lambdas.fill(0.0);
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
            let d = previous[b] - previous[a];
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
        *x = *q + *v * dt;
    }
}

/// The position iterations: `piterations` times all links, then one PGS pass over the contacts.
///
/// Bullet-mode links run on the kernel's slots (see [`bullet_links`]), loaded once and stored
/// once before the last contact pass; between earlier iterations only the nodes the contacts
/// touch are copied to the positions the contact solver reads and back. Every other node is read and written by the links alone, so
/// the result is bit for bit that of copying everything each iteration.
pub(crate) fn solve_positions(model: &SoftBodyModel, state: &mut SoftState, buffers: &mut ContactBuffers, dt: f64) {
    let iterations = model.desc.material.piterations;
    match model.desc.stiffness {
        LinkStiffness::Bullet => {
            if iterations == 0 {
                return;
            }
            bullet_links::load(&state.positions, &mut state.slots);
            for _ in 1..iterations {
                bullet_links::iterate(&model.bullet_links, &mut state.slots);
                slots_to_positions(buffers, &state.slots, &mut state.positions);
                contact::solve(model, state, buffers);
                positions_to_slots(buffers, &state.positions, &mut state.slots);
            }
            // The last iteration hands every node back before its contact pass.
            bullet_links::iterate(&model.bullet_links, &mut state.slots);
            bullet_links::store(&state.slots, &mut state.positions);
            contact::solve(model, state, buffers);
        }
        LinkStiffness::Physical => {
            for _ in 0..iterations {
                solve_physical_links(model, state, dt);
                contact::solve(model, state, buffers);
            }
        }
    }
}

/// The nodes the contact solver reads and writes: those of node contacts and of face contacts.
fn contact_nodes(buffers: &ContactBuffers) -> impl Iterator<Item = usize> + '_ {
    let nodes = buffers.nodes.iter().map(|c| c.node);
    let faces = buffers.faces.iter().flat_map(|f| f.tri);
    nodes.chain(faces).map(|i| i as usize)
}

/// Slots → positions for the contact nodes.
fn slots_to_positions(buffers: &ContactBuffers, slots: &[Slot], x: &mut [Vector]) {
    for i in contact_nodes(buffers) {
        if let (Some(s), Some(p)) = (slots.get(i), x.get_mut(i)) {
            *p = Vector::new(s[0], s[1], s[2]);
        }
    }
}

/// Positions → slots for the contact nodes.
fn positions_to_slots(buffers: &ContactBuffers, x: &[Vector], slots: &mut [Slot]) {
    for i in contact_nodes(buffers) {
        if let (Some(p), Some(s)) = (x.get(i), slots.get_mut(i)) {
            *s = [p.x, p.y, p.z, 0.0];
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

/// Velocities from the position change, with Bullet's kDP damping: v = (x − q)/dt · (1 − kDP).
///
/// Returns whether every node is finite and below `speed_limit` (m/s): the divergence guard's
/// scan, fused into this last pass over the nodes. NaN fails every comparison, so a non-finite
/// speed fails `<=` as well.
pub(crate) fn finish_velocities(model: &SoftBodyModel, state: &mut SoftState, dt: f64, speed_limit: f64) -> bool {
    let scale = (1.0 - model.desc.material.k_dp) / dt;
    let limit2 = speed_limit * speed_limit;
    let mut ok = true;
    for ((v, x), q) in state.velocities.iter_mut().zip(&state.positions).zip(&state.previous) {
        *v = (*x - *q) * scale;
        ok &= x.is_finite() & (v.length_squared() <= limit2);
    }
    ok
}
