//! Integration and link projection (Bullet's `predictMotion`, `PSolve_Links`, `VSolve_Links`,
//! and XPBD for physically parameterised links).

use super::SoftState;
use crate::math::Vector;
use crate::model::{Link, LinkStiffness, SoftBodyModel};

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
        LinkStiffness::Bullet => solve_bullet_links(&model.links, x),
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

/// Bullet's PSolve_Links over all links in their (coloured) order.
fn solve_bullet_links(links: &[Link], x: &mut [Vector]) {
    for l in links {
        solve_bullet_link(l, x);
    }
}

/// One Bullet link: k = (L0² − L²) / (c0 (L0² + L²)), c0 = (wa + wb) / kLST, node i moving by
/// k·w_i·d; the link carries kLST·w_i/(wa + wb) precomputed.
#[inline(always)]
fn solve_bullet_link(l: &Link, x: &mut [Vector]) {
    let (a, b) = (l.a as usize, l.b as usize);
    // Both ends are read before either is written: a link never joins a node to itself
    // (validation rejects zero rest length), so this is Bullet's update.
    let (xa, xb) = (x[a], x[b]);
    let d = xb - xa;
    let len2 = d.length_squared();
    let k = (l.rest2 - len2) / (l.rest2 + len2);
    x[a] = xa - d * (k * l.gain_a);
    x[b] = xb + d * (k * l.gain_b);
}

/// Velocities from the position change, with Bullet's kDP damping: v = (x − q)/dt · (1 − kDP).
pub(crate) fn finish_velocities(model: &SoftBodyModel, state: &mut SoftState, dt: f64) {
    let scale = (1.0 - model.desc.material.k_dp) / dt;
    for ((v, x), q) in state.velocities.iter_mut().zip(&state.positions).zip(&state.previous) {
        *v = (*x - *q) * scale;
    }
}
