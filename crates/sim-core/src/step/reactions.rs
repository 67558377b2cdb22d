//! Soft-contact reactions summed into the rigid bodies' forces, one run of contacts at a time.
//!
//! The contact lists hold each collider's contacts together. Adding each contact's force
//! straight into `from_soft`, `torque_from_soft` and `per_soft` cost three indexed
//! read-modify-writes per contact; a run instead starts from the stored sums, adds into
//! registers and writes back when the collider changes. The additions happen in the same order
//! on the same values, so the sums are the same bits.

use crate::math::Vector;
use crate::rigid::ColliderRef;
use crate::soft::contact::ColliderSnapshot;
use crate::state::ContactForces;

/// The sums of the current run of contacts on one collider.
struct Run {
    collider: u32,
    body: usize,
    com: Vector,
    force: Vector,
    torque: Vector,
    per_soft: Vector,
}

/// Accumulates one soft body's reactions into `forces`; call [`Reactions::finish`] at the end.
pub(super) struct Reactions<'a> {
    forces: &'a mut ContactForces,
    colliders: &'a [ColliderRef],
    snaps: &'a [ColliderSnapshot],
    /// Where this soft body's row of `per_soft` starts.
    per_soft_row: usize,
    run: Option<Run>,
}

impl<'a> Reactions<'a> {
    pub(super) fn new(
        forces: &'a mut ContactForces,
        colliders: &'a [ColliderRef],
        snaps: &'a [ColliderSnapshot],
        per_soft_row: usize,
    ) -> Self {
        Self { forces, colliders, snaps, per_soft_row, run: None }
    }

    /// Adds `force` (N) at `point` on collider `collider`.
    #[inline(always)]
    pub(super) fn add(&mut self, collider: u32, force: Vector, point: Vector) {
        if self.run.as_ref().map(|r| r.collider) != Some(collider) {
            self.start(collider);
        }
        if let Some(r) = &mut self.run {
            r.force += force;
            r.torque += (point - r.com).cross(force);
            r.per_soft += force;
        }
    }

    /// Writes the current run back and starts one on `collider` from the stored sums.
    fn start(&mut self, collider: u32) {
        self.finish();
        let (Some(c), Some(snap)) = (self.colliders.get(collider as usize), self.snaps.get(collider as usize)) else {
            return;
        };
        let body = c.body.0;
        let f = &self.forces;
        let (Some(&force), Some(&torque), Some(&per_soft)) =
            (f.from_soft.get(body), f.torque_from_soft.get(body), f.per_soft.get(self.per_soft_row + body))
        else {
            return;
        };
        self.run = Some(Run { collider, body, com: snap.com, force, torque, per_soft });
    }

    /// Writes the current run back.
    pub(super) fn finish(&mut self) {
        if let Some(r) = self.run.take() {
            self.forces.from_soft[r.body] = r.force;
            self.forces.torque_from_soft[r.body] = r.torque;
            self.forces.per_soft[self.per_soft_row + r.body] = r.per_soft;
        }
    }
}
