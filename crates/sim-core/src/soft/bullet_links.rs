//! Bullet-mode link projection (`PSolve_Links`) on 32-byte node slots.
//!
//! A `Vector` is three f64 (24 bytes): every link end costs three scalar loads and three scalar
//! stores. Copying the nodes into 4-lane slots (x, y, z, 0) for the position iterations makes
//! each end one 256-bit load and one 256-bit store and the link's vector arithmetic one
//! instruction per operation: 28 instructions per link with AVX2, about 38 before (callgrind).
//! Solving four links of one colour per instruction was tried: LLVM kept the gathers and the
//! division scalar, and it was no faster.
//!
//! The kernel is compiled for AVX2 as well as the baseline target and picked at run time
//! (`multiversion`). Both paths perform the same IEEE operations (sub, mul, add, div, each exact
//! per lane) in the same order as the scalar `Vector` code it replaced: d = xb − xa,
//! |d|² = (dx·dx + dy·dy) + dz·dz, k = (L0² − |d|²)/(L0² + |d|²), xa −= d·(k·ga), xb += d·(k·gb).
//! Rust never contracts a·b + c into a fused multiply-add and FMA is not among the targets, so
//! every machine computes bit-identical positions. The fourth lane starts at 0 and stays ±0
//! (0 − 0·s, 0 + 0·s), never read back.

use crate::math::Vector;
use multiversion::multiversion;

/// One node as the link kernel stores it: x, y, z and a zero pad lane.
pub(crate) type Slot = [f64; 4];

/// A Bullet-mode link compiled for the kernel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BulletLink {
    /// First node.
    pub a: u32,
    /// Second node.
    pub b: u32,
    /// Rest length squared (m²).
    pub rest2: f64,
    /// kLST (or kAST) · w_a / (w_a + w_b): the share of the correction node a takes.
    pub gain_a: f64,
    /// The same for node b.
    pub gain_b: f64,
}

/// The slot count for `nodes` nodes: the next power of two, so that the kernel can index with
/// a mask, which the compiler proves in bounds (no per-access bounds check).
pub(crate) fn slot_count(nodes: usize) -> usize {
    nodes.next_power_of_two()
}

/// Copies node positions into `slots`, padded with zero slots to [`slot_count`] (allocated
/// with that capacity: no allocation here). The padding is written once and never touched.
pub(crate) fn load(x: &[Vector], slots: &mut Vec<Slot>) {
    let count = slot_count(x.len());
    if slots.len() != count {
        slots.clear();
        slots.resize(count, [0.0; 4]);
    }
    for (s, p) in slots.iter_mut().zip(x) {
        *s = [p.x, p.y, p.z, 0.0];
    }
}

/// Copies the slots back into node positions.
pub(crate) fn store(slots: &[Slot], x: &mut [Vector]) {
    for (p, s) in x.iter_mut().zip(slots) {
        *p = Vector::new(s[0], s[1], s[2]);
    }
}

/// One position iteration over `links` in order (the coloured order of Model build, in which
/// consecutive links rarely share a node, so the CPU overlaps them).
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn iterate(links: &[BulletLink], slots: &mut [Slot]) {
    iterate_generic(links, slots);
}

/// The kernel body: inlined into every target clone of [`iterate`], and callable directly as
/// the baseline-target path for tests.
#[inline(always)]
pub(crate) fn iterate_generic(links: &[BulletLink], slots: &mut [Slot]) {
    debug_assert!(slots.len().is_power_of_two(), "slots come from `load`");
    // Node indices are below the node count ≤ slots.len(), a power of two: masking leaves
    // them unchanged, and `i & (len − 1) < len` lets the compiler drop the bounds checks.
    let mask = slots.len().wrapping_sub(1);
    if slots.is_empty() {
        return;
    }
    for l in links {
        let (a, b) = (l.a as usize & mask, l.b as usize & mask);
        // Both ends are read before either is written: a link never joins a node to itself
        // (validation rejects zero rest length), so this is Bullet's update.
        let (pa, pb) = (slots[a], slots[b]);
        let d = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2], pb[3] - pa[3]];
        let len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let k = (l.rest2 - len2) / (l.rest2 + len2);
        let (sa, sb) = (k * l.gain_a, k * l.gain_b);
        slots[a] = [pa[0] - d[0] * sa, pa[1] - d[1] * sa, pa[2] - d[2] * sa, pa[3] - d[3] * sa];
        slots[b] = [pb[0] + d[0] * sb, pb[1] + d[1] * sb, pb[2] + d[2] * sb, pb[3] + d[3] * sb];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{LatticeSpec, ModelBuilder, SoftBodyDesc, SoftBodyModel, SoftMaterial};

    /// A coarse lattice and a cloth (with bending links), as Model build colours them.
    fn bodies() -> Vec<SoftBodyModel> {
        let spec = LatticeSpec { min_corner: Vector::ZERO, size: Vector::new(0.1, 0.08, 0.05), counts: [6, 5, 4] };
        let lattice = SoftBodyDesc::lattice_bullet("lattice", spec, 0.1, SoftMaterial::thesis_sponge());
        let cloth = SoftBodyDesc::cloth("cloth", Vector::ZERO, 0.3, 0.3, [11, 11], 1.0);
        let mut b = ModelBuilder::new();
        b.add_soft_body(lattice);
        b.add_soft_body(cloth);
        b.build().expect("valid bodies").soft_bodies
    }

    /// Positions jittered off the rest shape so every link has work to do.
    fn jittered(body: &SoftBodyModel) -> Vec<Vector> {
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed % 10_000) as f64 * 1e-4 - 0.5) * 0.004
        };
        body.desc.nodes.iter().map(|p| *p + Vector::new(next(), next(), next())).collect()
    }

    /// The one-link-after-another `Vector` update of the links in their coloured order: what the
    /// solver computed before the kernel.
    fn iterate_vectors(body: &SoftBodyModel, x: &mut [Vector]) {
        for l in &body.links {
            let (a, b) = (l.a as usize, l.b as usize);
            let (xa, xb) = (x[a], x[b]);
            let d = xb - xa;
            let len2 = d.length_squared();
            let k = (l.rest2 - len2) / (l.rest2 + len2);
            x[a] = xa - d * (k * l.gain_a);
            x[b] = xb + d * (k * l.gain_b);
        }
    }

    fn bits(x: &[Vector]) -> Vec<[u64; 3]> {
        x.iter().map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).collect()
    }

    #[test]
    fn dispatched_generic_and_sequential_links_give_identical_bits() {
        for body in bodies() {
            let x0 = jittered(&body);
            let n = x0.len();
            let mut reference = x0.clone();
            let (mut dispatched, mut generic) = (Vec::with_capacity(n), Vec::with_capacity(n));
            load(&x0, &mut dispatched);
            load(&x0, &mut generic);
            for _ in 0..20 {
                iterate_vectors(&body, &mut reference);
                iterate(&body.bullet_links, &mut dispatched);
                iterate_generic(&body.bullet_links, &mut generic);
            }
            let (mut xd, mut xg) = (x0.clone(), x0.clone());
            store(&dispatched, &mut xd);
            store(&generic, &mut xg);
            let name = &body.desc.name;
            // The nodes must have moved, or equality would prove nothing.
            assert!(reference.iter().zip(&x0).filter(|(a, b)| a != b).count() > n / 2, "{name}");
            assert_eq!(bits(&xd), bits(&reference), "{name}: dispatched kernel");
            assert_eq!(bits(&xg), bits(&reference), "{name}: generic kernel");
            assert!(dispatched.iter().all(|s| s[3] == 0.0), "{name}: the pad lane must stay zero");
        }
    }
}
