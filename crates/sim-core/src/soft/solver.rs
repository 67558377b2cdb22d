//! Integration and link projection (Bullet's `predictMotion`, `PSolve_Links`, `VSolve_Links`,
//! and XPBD for physically parameterised links).

use super::SoftState;
use super::bullet_links;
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

/// One position iteration over all links.
#[inline]
pub(crate) fn solve_links(model: &SoftBodyModel, state: &mut SoftState, dt: f64) {
    let x = &mut state.positions;
    match model.desc.stiffness {
        LinkStiffness::Bullet => {
            bullet_links::load(x, &mut state.slots);
            bullet_links::iterate(&model.bullet_links, &mut state.slots);
            bullet_links::store(&state.slots, x);
        }
        LinkStiffness::Physical => {
            let w = &model.inv_mass;
            let inv_dt2 = 1.0 / (dt * dt);
            let lambdas = &mut state.lambdas;
            for (l, lambda) in model.links.iter().zip(lambdas.iter_mut()) {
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
