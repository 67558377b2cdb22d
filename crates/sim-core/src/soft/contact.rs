//! Soft-node (and sphere-vs-face) contact against rigid colliders, solved by projected
//! Gauss-Seidel inside the position iterations, with Coulomb friction.
//!
//! Rigid bodies are held at their start-of-step pose moving with their start-of-step velocity
//! during the soft solve; the accumulated reaction is handed to rapier as a force in the same
//! step (two-way coupling) and recorded as the ground-truth contact force.

use super::SoftState;
use super::box_cull;
use super::bullet_links::Slot;
use super::node_blocks::BlockBounds;
use super::slab_flags;
use crate::math::{Pose, Rotation, Vector};
use crate::model::{LinkStiffness, SoftBodyModel};
use crate::rigid::{ColliderRef, RigidWorld};

/// What the contact stage needs of a collider this step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ColliderSnapshot {
    pub mins: Vector,
    pub maxs: Vector,
    pub pose: Pose,
    pub linvel: Vector,
    pub angvel: Vector,
    pub com: Vector,
    pub friction: f64,
    pub dynamic: bool,
    /// Inverse mass of the collider's body in the soft solve (0 for static and kinematic).
    pub inv_mass: f64,
    /// Inverse mass of the body together with the dynamic bodies welded to it by fixed joints
    /// (0 if one of them is static or kinematic): what the cluster joints push. A probe tip
    /// welded to its insertion link moves with the link, and the thesis's 1 g tip alone would
    /// make the cluster contact a 100 N/m spring the ball sinks through.
    pub welded_inv_mass: f64,
    /// Translation the body makes in reaction to soft contacts during this soft solve (m).
    pub reaction_disp: Vector,
    /// Sphere colliders get an exact (non-linearised) constraint and face contacts.
    pub sphere_radius: Option<f64>,
}

impl ColliderSnapshot {
    fn displacement_at(&self, p: Vector, dt: f64) -> Vector {
        (self.linvel + self.angvel.cross(p - self.com)) * dt
    }
}

/// A node touching a collider.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeContact {
    pub node: u32,
    pub collider: u32,
    /// Outward surface normal at the start of the step (plane constraint).
    pub normal: Vector,
    /// Surface point at the end of the step (start point + rigid displacement); for sphere
    /// colliders, the sphere's centre at the end of the step.
    pub point: Vector,
    /// Rigid surface displacement over the step at the contact.
    pub disp: Vector,
    pub mu: f64,
    pub hardness: f64,
    /// w_node / (w_node + w_body): the node's share of a correction (fixed for the step, so
    /// computed once here rather than per iteration).
    pub share: f64,
    /// w_body / w_node: the body's displacement per unit of node correction.
    pub body_share: f64,
    pub acc_n: f64,
    pub acc_t: Vector,
    /// Sum of all corrections this contact applied to the node (m).
    pub applied: Vector,
}

/// A soft surface triangle touching a sphere collider.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FaceContact {
    pub tri: [u32; 3],
    pub collider: u32,
    pub center: Vector,
    pub radius: f64,
    pub hardness: f64,
    /// +1 or −1: which side of the triangle (by its winding normal) the sphere started on.
    pub side: f64,
    pub applied: [Vector; 3],
}

/// Preallocated per-step contact buffers (cleared, never shrunk).
#[derive(Debug, Clone, Default)]
pub(crate) struct ContactBuffers {
    pub colliders: Vec<ColliderSnapshot>,
    pub nodes: Vec<NodeContact>,
    pub faces: Vec<FaceContact>,
    /// Per node, which sides of a sphere's reach box it lies within (see [`slab_flags`](super::slab_flags)).
    pub node_flags: Vec<u8>,
    /// The nodes in the current collider's reach box (see [`box_cull`]).
    pub in_box: Vec<u32>,
}

/// Captures collider poses, bounds and velocities at the start of the step.
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn snapshot_colliders(rigid: &RigidWorld, out: &mut Vec<ColliderSnapshot>) {
    out.clear();
    for ColliderRef { body, handle, friction, dynamic } in &rigid.colliders {
        let c = &rigid.world.colliders[*handle];
        let rb = &rigid.world.bodies[rigid.bodies[body.0]];
        let aabb = c.compute_aabb();
        out.push(ColliderSnapshot {
            mins: aabb.mins,
            maxs: aabb.maxs,
            pose: *c.position(),
            linvel: rb.linvel(),
            angvel: rb.angvel(),
            com: rb.center_of_mass(),
            friction: *friction,
            dynamic: *dynamic,
            inv_mass: if *dynamic && rb.mass() > 0.0 { 1.0 / rb.mass() } else { 0.0 },
            welded_inv_mass: if *dynamic { welded_inv_mass(rigid, rigid.bodies[body.0]) } else { 0.0 },
            reaction_disp: Vector::ZERO,
            sphere_radius: c.shape().as_ball().map(|b| b.radius),
        });
    }
}

/// Empties the node and face contacts (a soft body in cluster mode has none).
pub(crate) fn clear(buffers: &mut ContactBuffers) {
    buffers.nodes.clear();
    buffers.faces.clear();
}

/// 1 / (mass of `handle`'s body and of the bodies joined to it by fixed joints); 0 when one of
/// them is not dynamic or the total mass is 0. Direct welds only (a tip on its link).
fn welded_inv_mass(rigid: &RigidWorld, handle: rapier3d_f64::prelude::RigidBodyHandle) -> f64 {
    use rapier3d_f64::prelude::JointAxesMask;
    let world = &rigid.world;
    let mut mass = world.bodies[handle].mass();
    for (a, b, _, joint) in world.impulse_joints.attached_joints(handle) {
        if joint.data.locked_axes != JointAxesMask::LOCKED_FIXED_AXES {
            continue;
        }
        let other = &world.bodies[if a == handle { b } else { a }];
        if !other.is_dynamic() {
            return 0.0;
        }
        mass += other.mass();
    }
    if mass > 0.0 { 1.0 / mass } else { 0.0 }
}

/// The box of a soft body's predicted positions and the largest squared node motion of the
/// step, from which [`detect`] grows its collider tests.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeBounds {
    lo: Vector,
    hi: Vector,
    max_motion2: f64,
}

impl NodeBounds {
    /// Bounds of no node.
    pub(crate) const EMPTY: Self =
        Self { lo: Vector::splat(f64::INFINITY), hi: Vector::splat(f64::NEG_INFINITY), max_motion2: 0.0 };

    /// Bounds from their parts: the box `lo`..`hi` and the largest squared motion.
    pub(crate) fn new(lo: Vector, hi: Vector, max_motion2: f64) -> Self {
        Self { lo, hi, max_motion2 }
    }

    /// Adds a node at `x` that started the step at `q`.
    #[inline(always)]
    pub(crate) fn add(&mut self, x: Vector, q: Vector) {
        self.lo = self.lo.min(x);
        self.hi = self.hi.max(x);
        self.max_motion2 = self.max_motion2.max((x - q).length_squared());
    }

    /// Bounds of `positions` that started the step at `previous`.
    pub(crate) fn of(positions: &[Vector], previous: &[Slot]) -> Self {
        let mut b = Self::EMPTY;
        for (x, q) in positions.iter().zip(previous) {
            b.add(*x, Vector::new(q[0], q[1], q[2]));
        }
        b
    }
}

/// A collider pose for per-node transforms. Tables and boxes placed without rotation have
/// exactly the identity quaternion, whose product with a vector returns every non-zero component
/// unchanged (q·v = v·(w² − |b|²) + b·(2 v·b) + (b × v)·2w with b = 0, w = 1): the product is
/// skipped for them, which can only change the sign of a zero component (a contact normal's
/// zero axes, added into sums with non-zero terms).
struct Frame {
    pose: Pose,
    identity: bool,
}

impl Frame {
    fn new(pose: Pose) -> Self {
        let identity = pose.rotation.to_array().map(f64::to_bits) == Rotation::IDENTITY.to_array().map(f64::to_bits);
        Self { pose, identity }
    }

    /// World direction of a collider-frame direction.
    #[inline(always)]
    fn rotate(&self, v: Vector) -> Vector {
        if self.identity { v } else { self.pose.rotation * v }
    }

    /// Collider-frame point of a world point.
    #[inline(always)]
    fn to_local(&self, p: Vector) -> Vector {
        if self.identity { p - self.pose.translation } else { self.pose.inverse_transform_point(p) }
    }

    /// World point of a collider-frame point.
    #[inline(always)]
    fn to_world(&self, p: Vector) -> Vector {
        if self.identity { p + self.pose.translation } else { self.pose.transform_point(p) }
    }
}

/// Finds node and face contacts of one soft body against every collider; `bounds` are the
/// [`NodeBounds`] of its current positions, and a Bullet-mode body's slots must hold them
/// (`solver::load_slots`, or pose matching). `blocks`, when given, are the bounds of its node blocks at these
/// positions (from pose matching), with which whole blocks are culled.
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn detect(
    model: &SoftBodyModel,
    state: &SoftState,
    rigid: &RigidWorld,
    buffers: &mut ContactBuffers,
    dt: f64,
    (bounds, blocks): (&NodeBounds, Option<&[BlockBounds]>),
) {
    let ContactBuffers { colliders, nodes, faces, node_flags, in_box } = buffers;
    nodes.clear();
    faces.clear();
    let margin = model.desc.margin;
    let mat = &model.desc.material;
    // Soft body bounds (predicted positions), grown by the margin and by how far nodes moved.
    let NodeBounds { lo, hi, max_motion2 } = *bounds;
    let max_motion = max_motion2.sqrt();
    for (ci, snap) in colliders.iter().enumerate() {
        let reach = margin + max_motion + (snap.linvel.length() + snap.angvel.length() * 0.1) * dt + 1e-4;
        let overlap = (lo - reach).cmple(snap.maxs).all() && (hi + reach).cmpge(snap.mins).all();
        if !overlap {
            continue;
        }
        let shape = rigid.world.colliders[rigid.colliders[ci].handle].shape();
        let hardness = if snap.dynamic { mat.k_chr } else { mat.k_khr };
        let mu = mat.k_df * snap.friction;
        let box_lo = snap.mins - reach;
        let box_hi = snap.maxs + reach;
        let frame = Frame::new(snap.pose);
        // Downcasts are virtual calls: once per collider, not per node.
        let (cuboid, halfspace) = (shape.as_cuboid(), shape.as_halfspace());
        match model.desc.stiffness {
            LinkStiffness::Bullet => {
                box_cull::of_slots(&state.slots, state.positions.len(), blocks, box_lo, box_hi, in_box)
            }
            LinkStiffness::Physical => box_cull::of_positions(&state.positions, box_lo, box_hi, in_box),
        }
        for &i in in_box.iter() {
            let i = i as usize;
            let (Some(x), Some(&w)) = (state.positions.get(i), model.inv_mass.get(i)) else { continue };
            if w == 0.0 {
                continue;
            }
            // Closest surface point and outward normal at the start-of-step collider pose.
            let (point, normal, distance) = if let Some(r) = snap.sphere_radius {
                let d = *x - snap.pose.translation;
                let len = d.length();
                let n = if len > 1e-12 { d / len } else { Vector::Z };
                (snap.pose.translation + n * r, n, len - r)
            } else if let Some(cuboid) = cuboid {
                // Analytic box: parry's generic projection costs several times more per node.
                let local = frame.to_local(*x);
                let h = cuboid.half_extents;
                let clamped = local.clamp(-h, h);
                if clamped != local {
                    let d = local - clamped;
                    let len = d.length();
                    let world_point = frame.to_world(clamped);
                    (world_point, frame.rotate(d / len), len)
                } else {
                    // Inside: leave through the nearest face.
                    let gap = h - local.abs();
                    let axis = if gap.x <= gap.y && gap.x <= gap.z {
                        0
                    } else if gap.y <= gap.z {
                        1
                    } else {
                        2
                    };
                    let mut n_local = Vector::ZERO;
                    n_local[axis] = local[axis].signum();
                    let mut surface = local;
                    surface[axis] = h[axis] * local[axis].signum();
                    (frame.to_world(surface), frame.rotate(n_local), -gap[axis])
                }
            } else if let Some(hs) = halfspace {
                let n = snap.pose.rotation * hs.normal;
                let dist = (*x - snap.pose.translation).dot(n);
                (*x - n * dist, n, dist)
            } else {
                let proj = shape.project_point(&snap.pose, *x, false);
                let d = *x - proj.point;
                let len = d.length();
                if len < 1e-12 {
                    continue; // exactly on the surface: no usable normal this step
                }
                let n = if proj.is_inside { -d / len } else { d / len };
                (proj.point, n, if proj.is_inside { -len } else { len })
            };
            if distance > reach {
                continue;
            }
            let disp = snap.displacement_at(point, dt);
            // Spheres keep their exact constraint: `point` is then the centre at the end of the step.
            let end_point = match snap.sphere_radius {
                Some(_) => snap.pose.translation + snap.linvel * dt,
                None => point + disp,
            };
            nodes.push(NodeContact {
                node: i as u32,
                collider: ci as u32,
                normal,
                point: end_point,
                disp,
                mu,
                hardness,
                share: w / (w + snap.inv_mass),
                body_share: snap.inv_mass / w,
                acc_n: 0.0,
                acc_t: Vector::ZERO,
                applied: Vector::ZERO,
            });
        }
        if let Some(radius) = snap.sphere_radius
            && model.desc.face_contacts
        {
            let start = snap.pose.translation;
            let center = start + snap.linvel * dt;
            let r = radius + margin + max_motion + snap.linvel.length() * dt;
            match model.desc.stiffness {
                LinkStiffness::Bullet => {
                    slab_flags::of_slots(&state.slots, state.positions.len(), center, r, node_flags)
                }
                LinkStiffness::Physical => slab_flags::of_positions(&state.positions, center, r, node_flags),
            }
            model.face_blocks.each_reached(&model.desc.triangles, node_flags, |_, tri| {
                let [a, b, c] = tri.map(|i| state.positions[i as usize]);
                let (q, _) = closest_on_triangle(center, a, b, c);
                if (q - center).length() < r {
                    // The side is decided at the start of the step, so a sphere that crossed the
                    // plane during prediction is still pushed back to where it came from.
                    let [pa, pb, pc] = tri.map(|i| state.previous.at(i as usize));
                    let normal = (pb - pa).cross(pc - pa);
                    let side = if normal.dot(start - pa) >= 0.0 { 1.0 } else { -1.0 };
                    faces.push(FaceContact {
                        tri: *tri,
                        collider: ci as u32,
                        center,
                        radius,
                        hardness,
                        side,
                        applied: [Vector::ZERO; 3],
                    });
                }
            });
        }
    }
}

/// Node positions as the contact solver reads and writes them: plain positions, or the link
/// kernel's slots (x, y, z, 0) of a Bullet-mode body, so that its contact passes need no copy.
pub(crate) trait NodePositions {
    /// Position of node `i`.
    fn at(&self, i: usize) -> Vector;
    /// Sets the position of node `i`.
    fn set(&mut self, i: usize, x: Vector);
}

impl NodePositions for [Vector] {
    #[inline(always)]
    fn at(&self, i: usize) -> Vector {
        self[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, x: Vector) {
        self[i] = x;
    }
}

impl NodePositions for [Slot] {
    #[inline(always)]
    fn at(&self, i: usize) -> Vector {
        let s = self[i];
        Vector::new(s[0], s[1], s[2])
    }
    #[inline(always)]
    fn set(&mut self, i: usize, x: Vector) {
        self[i] = [x.x, x.y, x.z, 0.0];
    }
}

/// One PGS pass over the contacts of one soft body.
///
/// Contacts with dynamic bodies are two-way: a correction is shared between the node and the
/// body in proportion to their inverse masses (translation only), the body's share being kept
/// as `reaction_disp` so later contacts see it; the same impulse is then given to rapier.
///
/// `x` holds the node positions being solved (the positions, or a Bullet-mode body's link
/// slots), `q` the start-of-step positions (slots).
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn solve<X: NodePositions + ?Sized>(
    model: &SoftBodyModel,
    x: &mut X,
    q: &[Slot],
    buffers: &mut ContactBuffers,
) {
    let margin = model.desc.margin;
    let ContactBuffers { colliders, nodes, faces, .. } = buffers;
    for c in nodes.iter_mut() {
        let i = c.node as usize;
        let snap = &mut colliders[c.collider as usize];
        let share = c.share;
        let moved = snap.reaction_disp;
        let mut xi = x.at(i);
        let (n, violation) = match snap.sphere_radius {
            Some(r) => {
                let d = xi - (c.point + moved);
                let len = d.length();
                let n = if len > 1e-12 { d / len } else { c.normal };
                (n, len - r - margin)
            }
            None => (c.normal, (xi - (c.point + moved)).dot(c.normal) - margin),
        };
        // Normal: push out a fraction `hardness` of the penetration; the accumulated push stays >= 0.
        let dn = (-violation * c.hardness * share).max(-c.acc_n);
        c.acc_n += dn;
        let corr_n = n * dn;
        xi += corr_n;
        // Friction: cancel the tangential motion relative to the surface, within the Coulomb cone.
        let rel = (xi - q.at(i)) - (c.disp + moved);
        let tangential = rel - n * rel.dot(n);
        let mut acc_t = c.acc_t - tangential * share;
        let limit = c.mu * c.acc_n;
        let len_t = acc_t.length();
        if len_t > limit {
            acc_t *= if len_t > 0.0 { limit / len_t } else { 0.0 };
        }
        let corr_t = acc_t - c.acc_t;
        c.acc_t = acc_t;
        xi += corr_t;
        x.set(i, xi);
        let corr = corr_n + corr_t;
        c.applied += corr;
        if snap.inv_mass > 0.0 {
            // Momentum balance: m_node·Δx_node = −m_body·Δx_body.
            snap.reaction_disp -= corr * c.body_share;
        }
    }
    let w = &model.inv_mass;
    for f in faces.iter_mut() {
        let [ia, ib, ic] = f.tri.map(|i| i as usize);
        let snap = &mut colliders[f.collider as usize];
        let center = f.center + snap.reaction_disp;
        let [xa, xb, xc] = [ia, ib, ic].map(|i| x.at(i));
        let (p, bary) = closest_on_triangle(center, xa, xb, xc);
        let inside = bary.iter().all(|&b| b > 1e-9);
        // Inside the triangle the face normal (towards the sphere's side) decides; at its edges
        // and corners, the direction from the sphere to the closest point does.
        let (n, violation) = if inside {
            let raw = (xb - xa).cross(xc - xa);
            let len = raw.length();
            if len < 1e-18 {
                continue;
            }
            let towards_sphere = raw * (f.side / len);
            (-towards_sphere, (center - p).dot(towards_sphere) - f.radius - margin)
        } else {
            let d = p - center;
            let len = d.length();
            if len < 1e-12 {
                continue;
            }
            (d / len, len - f.radius - margin)
        };
        if violation >= 0.0 {
            continue;
        }
        let denom = w[ia] * bary[0] * bary[0] + w[ib] * bary[1] * bary[1] + w[ic] * bary[2] * bary[2];
        if denom <= 0.0 {
            continue;
        }
        // Generalised inverse mass of the face point plus the body's.
        let s = -violation * f.hardness / (denom + snap.inv_mass);
        for (k, idx) in [ia, ib, ic].into_iter().enumerate() {
            let corr = n * (s * w[idx] * bary[k]);
            x.set(idx, x.at(idx) + corr);
            f.applied[k] += corr;
        }
        snap.reaction_disp -= n * (s * snap.inv_mass);
    }
}

/// Reaction of one soft body's contacts on the rigid colliders, as (collider index, force N,
/// application point) handed to `sink`.
///
/// `weight` scales the forces (1/substeps when a step is split into substeps of `dt`).
// Out of line: one profile entry per stage (inlining them measured slightly more instructions).
#[inline(never)]
pub(crate) fn reactions(
    model: &SoftBodyModel,
    state: &SoftState,
    buffers: &ContactBuffers,
    dt: f64,
    weight: f64,
    mut sink: impl FnMut(u32, Vector, Vector),
) {
    let inv_dt2 = weight / (dt * dt);
    for c in &buffers.nodes {
        if c.applied != Vector::ZERO {
            let m = model.desc.masses[c.node as usize];
            sink(c.collider, -c.applied * (m * inv_dt2), state.positions[c.node as usize]);
        }
    }
    for f in &buffers.faces {
        let mut total = Vector::ZERO;
        let mut point = Vector::ZERO;
        for (k, idx) in f.tri.iter().enumerate() {
            total += f.applied[k] * model.desc.masses[*idx as usize];
            point += state.positions[*idx as usize];
        }
        if total != Vector::ZERO {
            sink(f.collider, -total * inv_dt2, point / 3.0);
        }
    }
}

/// Closest point on triangle abc to p, with its barycentric coordinates (Ericson, RTCD §5.1.5).
pub(crate) fn closest_on_triangle(p: Vector, a: Vector, b: Vector, c: Vector) -> (Vector, [f64; 3]) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, [1.0 - v, v, 0.0]);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, [1.0 - w, 0.0, w]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, [0.0, 1.0 - w, w]);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, [1.0 - v - w, v, w])
}
