//! Bullet-mode link projection (`PSolve_Links`) on 32-byte node slots, four links at a time.
//!
//! A `Vector` is three f64 (24 bytes): every link end costs three scalar loads and three scalar
//! stores. Copying the nodes into 4-lane slots (x, y, z, 0) for the position iterations makes
//! each end one 256-bit load and one 256-bit store.
//!
//! Links are packed at Model build into [`LinkBlock`]s of four that share no node, in the
//! coloured order (see `order_for_latency`). Within a block the four links read their ends
//! before any is written, which is the sequential update because no node is shared; blocks run
//! one after another, so every link still sees the latest positions of its ends. A block that
//! would share a node is closed early and padded with null links (both ends on a padding slot,
//! gains 0), which read and write zeros only.
//!
//! The AVX2 kernel solves a block with one vector division: the four squared lengths come out
//! of two horizontal adds, |d|² = (dx·dx + dy·dy) + (dz·dz + 0·0), which is the scalar
//! (dx·dx + dy·dy) + dz·dz bit for bit. LLVM left to itself kept the gathers and the division
//! scalar, so the kernel is written with `core::arch` intrinsics: safe inside a
//! `#[target_feature]` function, reached through `multiversion`'s checked dispatch, with
//! `bytemuck` moving slots in and out of registers. Both paths perform the same IEEE
//! operations (sub, mul, add, div, each exact per lane) in the same order per link:
//! d = xb − xa, k = (L0² − |d|²)/(L0² + |d|²), xa −= d·(k·ga), xb += d·(k·gb). Rust never
//! contracts a·b + c into a fused multiply-add, so every machine computes bit-identical
//! positions. The fourth lane starts at 0 and stays +0 (0 − 0·s, 0 + 0·s) while the motion is
//! finite.

use crate::math::Vector;
use multiversion::multiversion;
use multiversion::target::match_target;

/// One node as the link kernel stores it: x, y, z and a zero pad lane.
pub(crate) type Slot = [f64; 4];

/// Links per block: one per lane of a 256-bit f64 vector.
pub(crate) const LANES: usize = 4;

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

/// Four links without a shared node, as structure of arrays (one lane per link).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LinkBlock {
    /// First nodes.
    pub a: [u32; LANES],
    /// Second nodes.
    pub b: [u32; LANES],
    /// Rest lengths squared (m²); 1 for a null link, so that its k stays finite.
    pub rest2: [f64; LANES],
    /// Shares of node a (0 for a null link).
    pub gain_a: [f64; LANES],
    /// Shares of node b (0 for a null link).
    pub gain_b: [f64; LANES],
}

/// The slot count for `nodes` nodes: a power of two, so that the kernel can index with a mask
/// the compiler proves in bounds (no per-access bounds check), with at least one padding slot
/// past the nodes for the null links.
pub(crate) fn slot_count(nodes: usize) -> usize {
    (nodes + 1).next_power_of_two()
}

/// How far ahead of the first unpacked link [`pack`] looks for links to fill a block.
const PACK_WINDOW: usize = 32;

/// Packs `links` (in solve order) into blocks of four that share no node, in nearly their
/// order: each block takes the first unpacked link and the next ones, within [`PACK_WINDOW`],
/// that share no node with it. Consecutive links of one colour never share a node, so only
/// colour boundaries pull a link forward; a block that finds fewer than four is padded with
/// null links on the first padding slot (index `nodes`).
pub(crate) fn pack(links: &[BulletLink], nodes: usize) -> Vec<LinkBlock> {
    let null = BulletLink { a: nodes as u32, b: nodes as u32, rest2: 1.0, gain_a: 0.0, gain_b: 0.0 };
    let mut blocks = Vec::with_capacity(links.len().div_ceil(LANES) + 1);
    let mut packed = vec![false; links.len()];
    let mut first = 0;
    while first < links.len() {
        let mut block = [null; LANES];
        let mut count = 0;
        for (j, l) in links.iter().enumerate().skip(first).take(PACK_WINDOW) {
            let shares = block[..count].iter().any(|o| [o.a, o.b].iter().any(|n| *n == l.a || *n == l.b));
            if packed[j] || shares {
                continue;
            }
            packed[j] = true;
            block[count] = *l;
            count += 1;
            if count == LANES {
                break;
            }
        }
        blocks.push(LinkBlock {
            a: block.map(|l| l.a),
            b: block.map(|l| l.b),
            rest2: block.map(|l| l.rest2),
            gain_a: block.map(|l| l.gain_a),
            gain_b: block.map(|l| l.gain_b),
        });
        while packed.get(first) == Some(&true) {
            first += 1;
        }
    }
    blocks
}

/// Copies node positions into `slots`, padded with zero slots to [`slot_count`] (allocated
/// with that capacity: no allocation here). The padding is written once; only null links touch
/// it afterwards, and they write back the zeros they read.
pub(crate) fn load(x: &[Vector], slots: &mut Vec<Slot>) {
    for (s, p) in sized(slots, x.len()).iter_mut().zip(x) {
        *s = [p.x, p.y, p.z, 0.0];
    }
}

/// The slots of `nodes` nodes, padded with zero slots to [`slot_count`] the first time (the
/// vector is allocated with that capacity: no allocation here), for a pass to fill.
pub(crate) fn sized(slots: &mut Vec<Slot>, nodes: usize) -> &mut [Slot] {
    let count = slot_count(nodes);
    if slots.len() != count {
        slots.clear();
        slots.resize(count, [0.0; 4]);
    }
    slots
}

/// Copies the slots back into node positions (the solver does so in its velocity pass).
#[cfg(test)]
pub(crate) fn store(slots: &[Slot], x: &mut [Vector]) {
    for (p, s) in x.iter_mut().zip(slots) {
        *p = Vector::new(s[0], s[1], s[2]);
    }
}

/// One position iteration over `blocks` in order.
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn iterate(blocks: &[LinkBlock], slots: &mut [Slot]) {
    match_target! {
        "x86_64+avx2+avx" => avx2::iterate(blocks, slots),
        _ => iterate_generic(blocks, slots),
    }
}

/// The baseline-target kernel: each block's links one after another, each link on its two
/// slots with the scalar operations of the AVX2 kernel's lanes.
pub(crate) fn iterate_generic(blocks: &[LinkBlock], slots: &mut [Slot]) {
    debug_assert!(slots.len().is_power_of_two(), "slots come from `load`");
    // Node indices are below slots.len(), a power of two: masking leaves them unchanged, and
    // `i & (len − 1) < len` lets the compiler drop the bounds checks.
    let mask = slots.len().wrapping_sub(1);
    if slots.is_empty() {
        return;
    }
    for blk in blocks {
        for k in 0..LANES {
            let (a, b) = (blk.a[k] as usize & mask, blk.b[k] as usize & mask);
            // Both ends are read before either is written (a null link's ends coincide).
            let (pa, pb) = (slots[a], slots[b]);
            let d = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2], pb[3] - pa[3]];
            let len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let r2 = blk.rest2[k];
            let kk = (r2 - len2) / (r2 + len2);
            let (sa, sb) = (kk * blk.gain_a[k], kk * blk.gain_b[k]);
            slots[a] = [pa[0] - d[0] * sa, pa[1] - d[1] * sa, pa[2] - d[2] * sa, pa[3] - d[3] * sa];
            slots[b] = [pb[0] + d[0] * sb, pb[1] + d[1] * sb, pb[2] + d[2] * sb, pb[3] + d[3] * sb];
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{LANES, LinkBlock, Slot};
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_div_pd, _mm256_hadd_pd, _mm256_mul_pd, _mm256_permute2f128_pd,
        _mm256_permute4x64_pd, _mm256_sub_pd,
    };

    /// The block kernel. Safe: intrinsics are safe to call in a function that enables their
    /// target feature, and only `multiversion`'s dispatch (after detecting AVX2) reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn iterate(blocks: &[LinkBlock], slots: &mut [Slot]) {
        let mask = slots.len().wrapping_sub(1);
        if slots.is_empty() {
            return;
        }
        for blk in blocks {
            let ia: [usize; LANES] = blk.a.map(|i| i as usize & mask);
            let ib: [usize; LANES] = blk.b.map(|i| i as usize & mask);
            let pa: [__m256d; LANES] = ia.map(|i| bytemuck::cast(slots[i]));
            let pb: [__m256d; LANES] = ib.map(|i| bytemuck::cast(slots[i]));
            let d: [__m256d; LANES] = std::array::from_fn(|k| _mm256_sub_pd(pb[k], pa[k]));
            let sq = d.map(|v| _mm256_mul_pd(v, v));
            // hadd(u, v) = (u0 + u1, v0 + v1, u2 + u3, v2 + v3): the x + y sums of two links in
            // the low half, their z + w sums in the high half.
            let h01 = _mm256_hadd_pd(sq[0], sq[1]);
            let h23 = _mm256_hadd_pd(sq[2], sq[3]);
            let xy = _mm256_permute2f128_pd::<0x20>(h01, h23);
            let zw = _mm256_permute2f128_pd::<0x31>(h01, h23);
            let len2 = _mm256_add_pd(xy, zw);
            let rest2: __m256d = bytemuck::cast(blk.rest2);
            let k = _mm256_div_pd(_mm256_sub_pd(rest2, len2), _mm256_add_pd(rest2, len2));
            let sa = _mm256_mul_pd(k, bytemuck::cast(blk.gain_a));
            let sb = _mm256_mul_pd(k, bytemuck::cast(blk.gain_b));
            let spread = |s: __m256d| {
                [
                    _mm256_permute4x64_pd::<0x00>(s),
                    _mm256_permute4x64_pd::<0x55>(s),
                    _mm256_permute4x64_pd::<0xaa>(s),
                    _mm256_permute4x64_pd::<0xff>(s),
                ]
            };
            let (sa, sb) = (spread(sa), spread(sb));
            for k in 0..LANES {
                slots[ia[k]] = bytemuck::cast(_mm256_sub_pd(pa[k], _mm256_mul_pd(d[k], sa[k])));
                slots[ib[k]] = bytemuck::cast(_mm256_add_pd(pb[k], _mm256_mul_pd(d[k], sb[k])));
            }
        }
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

    /// The one-link-after-another `Vector` update of the real links, block by block in the
    /// packed order: the Gauss-Seidel order both kernels must reproduce.
    fn iterate_vectors(body: &SoftBodyModel, x: &mut [Vector]) {
        let n = x.len() as u32;
        for blk in &body.link_blocks {
            for k in 0..LANES {
                let (a, b) = (blk.a[k], blk.b[k]);
                if a == n {
                    continue; // null link
                }
                let (a, b) = (a as usize, b as usize);
                let (xa, xb) = (x[a], x[b]);
                let d = xb - xa;
                let len2 = d.length_squared();
                let k2 = (blk.rest2[k] - len2) / (blk.rest2[k] + len2);
                x[a] = xa - d * (k2 * blk.gain_a[k]);
                x[b] = xb + d * (k2 * blk.gain_b[k]);
            }
        }
    }

    fn bits(x: &[Vector]) -> Vec<[u64; 3]> {
        x.iter().map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).collect()
    }

    #[test]
    fn dispatched_generic_and_sequential_link_blocks_give_identical_bits() {
        for body in bodies() {
            let x0 = jittered(&body);
            let n = x0.len();
            let mut reference = x0.clone();
            let (mut dispatched, mut generic) = (Vec::with_capacity(n), Vec::with_capacity(n));
            load(&x0, &mut dispatched);
            load(&x0, &mut generic);
            for _ in 0..20 {
                iterate_vectors(&body, &mut reference);
                iterate(&body.link_blocks, &mut dispatched);
                iterate_generic(&body.link_blocks, &mut generic);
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
            assert!(dispatched[n..].iter().all(|s| *s == [0.0; 4]), "{name}: padding slots must stay zero");
        }
    }

    #[test]
    fn packed_blocks_hold_every_link_once_and_share_no_node() {
        for body in bodies() {
            let n = body.num_nodes() as u32;
            let mut real = Vec::new();
            for blk in &body.link_blocks {
                let ends: Vec<u32> = (0..LANES).flat_map(|k| [blk.a[k], blk.b[k]]).filter(|&i| i != n).collect();
                let mut unique = ends.clone();
                unique.sort_unstable();
                unique.dedup();
                assert_eq!(unique.len(), ends.len(), "{}: a block shares a node", body.desc.name);
                for k in 0..LANES {
                    if blk.a[k] == n {
                        assert_eq!((blk.b[k], blk.gain_a[k], blk.gain_b[k]), (n, 0.0, 0.0), "null link");
                    } else {
                        real.push((blk.a[k], blk.b[k]));
                    }
                }
            }
            let mut order: Vec<(u32, u32)> = body.links.iter().map(|l| (l.a, l.b)).collect();
            real.sort_unstable();
            order.sort_unstable();
            assert_eq!(real, order, "{}: every link exactly once", body.desc.name);
            // Null links are padding at colour boundaries, not a large share of the work.
            assert!(body.link_blocks.len() * LANES < order.len() * 21 / 20, "{}", body.desc.name);
        }
    }
}
