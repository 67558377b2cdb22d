//! The prediction and velocity passes over a body's nodes, on (x, y, z, 0) AVX2 registers.
//!
//! A `Vector` is three scalar f64: LLVM kept these passes scalar, three of each operation per
//! node. Here each node's three axes take one vector operation: the same IEEE operations per
//! lane, in the same order, as the baseline forms (no fused multiply-add; Rust never contracts),
//! so both give identical bits, which the tests check. The pad lane starts at +0 and is dropped.

use super::bullet_links::Slot;
use super::pose_matching::Moments;
use crate::math::Vector;
use multiversion::multiversion;
use multiversion::target::match_target;

/// The nodes as the prediction reads and writes them.
pub(crate) struct PredictNodes<'a> {
    /// Positions, predicted in place.
    pub x: &'a mut [Vector],
    /// Velocities, updated in place.
    pub v: &'a mut [Vector],
    /// Receives the start-of-step positions (pad lane 0).
    pub q: &'a mut [Slot],
    /// Inverse masses (0: pinned).
    pub w: &'a [f64],
    /// Rest offsets from the rest centre of mass.
    pub rest: &'a [Vector],
    /// Masses.
    pub m: &'a [f64],
}

/// q = x; free nodes v += g·dt, x += v·dt; pinned nodes v = 0. With `sums`, adds every
/// predicted position to the pose-matching [`Moments`] in node order.
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn predict(nodes: PredictNodes<'_>, gravity: Vector, dt: f64, sums: Option<&mut Moments>) {
    match_target! {
        "x86_64+avx2+avx" => match sums {
            Some(sums) => avx2::predict::<true>(nodes, gravity, dt, sums),
            None => avx2::predict::<false>(nodes, gravity, dt, &mut Moments::default()),
        },
        _ => predict_generic(nodes, gravity, dt, sums),
    }
}

/// The baseline-target prediction.
pub(crate) fn predict_generic(nodes: PredictNodes<'_>, gravity: Vector, dt: f64, sums: Option<&mut Moments>) {
    let mut sums = sums;
    let mut also = |x: Vector, r: Vector, m: f64| {
        if let Some(s) = sums.as_deref_mut() {
            s.add(x, r, m);
        }
    };
    let PredictNodes { x, v, q, w, rest, m } = nodes;
    let state = x.iter_mut().zip(v.iter_mut()).zip(q.iter_mut());
    for (((x, v), q), ((w, r), m)) in state.zip(w.iter().zip(rest).zip(m)) {
        *q = [x.x, x.y, x.z, 0.0];
        if *w > 0.0 {
            *v += gravity * dt;
            *x += *v * dt;
        } else {
            *v = Vector::ZERO;
        }
        also(*x, *r, *m);
    }
}

/// Bullet-mode velocity pass: x = slot, v = (x − q)·scale. Returns whether every node has a
/// finite position and velocity and |v|² ≤ `limit2`: exactly when each node passes
/// `x.is_finite() && |v|² ≤ limit2` (a non-finite velocity fails the comparison there).
#[multiversion(targets("x86_64+avx2+avx"))]
pub(crate) fn finish_from_slots(
    x: &mut [Vector],
    v: &mut [Vector],
    q: &[Slot],
    slots: &[Slot],
    scale: f64,
    limit2: f64,
) -> bool {
    match_target! {
        "x86_64+avx2+avx" => avx2::finish_from_slots(x, v, q, slots, scale, limit2),
        _ => finish_from_slots_generic(x, v, q, slots, scale, limit2),
    }
}

/// The baseline-target velocity pass.
pub(crate) fn finish_from_slots_generic(
    x: &mut [Vector],
    v: &mut [Vector],
    q: &[Slot],
    slots: &[Slot],
    scale: f64,
    limit2: f64,
) -> bool {
    let mut ok = true;
    for (((v, x), q), s) in v.iter_mut().zip(x.iter_mut()).zip(q).zip(slots) {
        *x = Vector::new(s[0], s[1], s[2]);
        *v = (*x - Vector::new(q[0], q[1], q[2])) * scale;
        ok &= x.is_finite() & (v.length_squared() <= limit2);
    }
    ok
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Moments, PredictNodes, Slot};
    use crate::math::Vector;
    use core::arch::x86_64::{
        __m128d, __m256d, _CMP_EQ_OQ, _mm_add_sd, _mm_max_sd, _mm_set_sd, _mm256_add_pd, _mm256_and_pd,
        _mm256_castpd256_pd128, _mm256_cmp_pd, _mm256_extractf128_pd, _mm256_hadd_pd, _mm256_movemask_pd,
        _mm256_mul_pd, _mm256_set1_pd, _mm256_setr_pd, _mm256_setzero_pd, _mm256_sub_pd,
    };

    #[target_feature(enable = "avx2,avx")]
    #[inline]
    fn lanes(v: Vector) -> __m256d {
        _mm256_setr_pd(v.x, v.y, v.z, 0.0)
    }

    #[target_feature(enable = "avx2,avx")]
    #[inline]
    fn vector(r: __m256d) -> Vector {
        let a: [f64; 4] = bytemuck::cast(r);
        Vector::new(a[0], a[1], a[2])
    }

    /// The prediction; with `SUMS`, d = x·m, moment += d, column k += d·r[k] as
    /// [`Moments::add`] does per axis. Safe: intrinsics are safe to call in a function that
    /// enables their target feature, and only `multiversion`'s dispatch (after detecting AVX2)
    /// reaches it.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn predict<const SUMS: bool>(nodes: PredictNodes<'_>, gravity: Vector, dt: f64, sums: &mut Moments) {
        let PredictNodes { x, v, q, w, rest, m } = nodes;
        // `gravity * dt` per axis, as the scalar `*v += gravity * dt`.
        let gdt = lanes(gravity * dt);
        let dtv = _mm256_set1_pd(dt);
        let (mut moment, mut c0) = (lanes(sums.moment), lanes(sums.columns[0]));
        let (mut c1, mut c2) = (lanes(sums.columns[1]), lanes(sums.columns[2]));
        let state = x.iter_mut().zip(v.iter_mut()).zip(q.iter_mut());
        for (((x, v), q), ((w, r), m)) in state.zip(w.iter().zip(rest).zip(m)) {
            let mut xv = lanes(*x);
            *q = bytemuck::cast(xv);
            if *w > 0.0 {
                let vv = _mm256_add_pd(lanes(*v), gdt);
                *v = vector(vv);
                xv = _mm256_add_pd(xv, _mm256_mul_pd(vv, dtv));
                *x = vector(xv);
            } else {
                *v = Vector::ZERO;
            }
            if SUMS {
                let d = _mm256_mul_pd(xv, _mm256_set1_pd(*m));
                moment = _mm256_add_pd(moment, d);
                c0 = _mm256_add_pd(c0, _mm256_mul_pd(d, _mm256_set1_pd(r.x)));
                c1 = _mm256_add_pd(c1, _mm256_mul_pd(d, _mm256_set1_pd(r.y)));
                c2 = _mm256_add_pd(c2, _mm256_mul_pd(d, _mm256_set1_pd(r.z)));
            }
        }
        if SUMS {
            sums.moment = vector(moment);
            sums.columns = [vector(c0), vector(c1), vector(c2)];
        }
    }

    /// The velocity pass. |v|² is (vx² + vy²) + vz² as glam's dot: one `hadd` gives
    /// vx² + vy² in lane 0 and vz² + 0 in lane 2. x − x + (v − v) is +0 exactly when both are
    /// finite; the largest |v|² of finite velocities is then compared once. Safe: as above.
    #[target_feature(enable = "avx2,avx")]
    pub(super) fn finish_from_slots(
        x: &mut [Vector],
        v: &mut [Vector],
        q: &[Slot],
        slots: &[Slot],
        scale: f64,
        limit2: f64,
    ) -> bool {
        let scale = _mm256_set1_pd(scale);
        let zero = _mm256_setzero_pd();
        let mut finite = _mm256_cmp_pd::<_CMP_EQ_OQ>(zero, zero);
        let mut max_len2: __m128d = _mm_set_sd(0.0);
        for (((v, x), q), s) in v.iter_mut().zip(x.iter_mut()).zip(q).zip(slots) {
            let xv: __m256d = bytemuck::cast(*s);
            *x = vector(xv);
            let vv = _mm256_mul_pd(_mm256_sub_pd(xv, bytemuck::cast(*q)), scale);
            *v = vector(vv);
            let sums = _mm256_add_pd(_mm256_sub_pd(xv, xv), _mm256_sub_pd(vv, vv));
            finite = _mm256_and_pd(finite, _mm256_cmp_pd::<_CMP_EQ_OQ>(sums, zero));
            let sq = _mm256_mul_pd(vv, vv);
            let h = _mm256_hadd_pd(sq, sq);
            let len2 = _mm_add_sd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd::<1>(h));
            max_len2 = _mm_max_sd(len2, max_len2);
        }
        let max_len2: [f64; 2] = bytemuck::cast(max_len2);
        _mm256_movemask_pd(finite) & 0b111 == 0b111 && max_len2[0] <= limit2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed % 20_001) as f64 * 1e-5 - 0.1
    }

    fn vectors(n: usize, seed: &mut u64) -> Vec<Vector> {
        (0..n).map(|_| Vector::new(noise(seed), noise(seed), noise(seed))).collect()
    }

    fn bits(v: &[Vector]) -> Vec<[u64; 3]> {
        v.iter().map(|p| p.to_array().map(f64::to_bits)).collect()
    }

    #[test]
    fn dispatched_and_generic_prediction_give_identical_bits() {
        let mut seed = 0x2545_f491_4f6c_dd1d;
        let n = 203;
        let (x0, v0, rest) = (vectors(n, &mut seed), vectors(n, &mut seed), vectors(n, &mut seed));
        // Every fifth node pinned: its velocity is zeroed and it stays.
        let w: Vec<f64> = (0..n).map(|i| if i % 5 == 0 { 0.0 } else { 4000.0 }).collect();
        let m: Vec<f64> = (0..n).map(|i| 2.5e-4 + i as f64 * 1e-7).collect();
        let gravity = Vector::new(0.0, 0.3, -9.81);
        for fused in [false, true] {
            let mut out = Vec::new();
            for dispatched in [true, false] {
                let (mut x, mut v, mut q) = (x0.clone(), v0.clone(), vec![[1.0; 4]; n]);
                let mut sums = Moments::default();
                let nodes = PredictNodes { x: &mut x, v: &mut v, q: &mut q, w: &w, rest: &rest, m: &m };
                let sums_arg = fused.then_some(&mut sums);
                if dispatched {
                    predict(nodes, gravity, 1e-3, sums_arg);
                } else {
                    predict_generic(nodes, gravity, 1e-3, sums_arg);
                }
                let sums_bits = bits(&[sums.moment, sums.columns[0], sums.columns[1], sums.columns[2]]);
                assert!(q.iter().all(|s| s[3].to_bits() == 0), "q's pad lane is +0");
                let q: Vec<Vector> = q.iter().map(|s| Vector::new(s[0], s[1], s[2])).collect();
                out.push((bits(&x), bits(&v), bits(&q), sums_bits));
            }
            assert_eq!(out[0], out[1], "fused {fused}");
            assert_eq!(out[0].2, bits(&x0), "q holds the start-of-step positions");
            assert_ne!(out[0].0, bits(&x0), "the free nodes moved");
            assert_eq!(out[0].3 != bits(&[Vector::ZERO; 4]), fused, "sums only when asked");
        }
    }

    #[test]
    fn dispatched_and_generic_velocity_passes_give_identical_bits_and_verdicts() {
        let mut seed = 0x9e37_79b9_7f4a_7c15;
        let n = 157;
        let q = vectors(n, &mut seed);
        let moved = vectors(n, &mut seed);
        let q_slots: Vec<Slot> = q.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
        let base: Vec<Slot> =
            q.iter().zip(&moved).map(|(a, d)| [a.x + d.x * 0.01, a.y + d.y * 0.01, a.z + d.z * 0.01, 0.0]).collect();
        let scale = (1.0 - 0.01) / 1e-3;
        // Largest |v|² of the base motion: a limit just below it must fail, just above pass.
        let mut top = 0.0f64;
        for (s, q) in base.iter().zip(&q) {
            top = top.max(((Vector::new(s[0], s[1], s[2]) - *q) * scale).length_squared());
        }
        let mut cases = vec![(base.clone(), top, true), (base.clone(), top * (1.0 - 1e-15), false)];
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut slots = base.clone();
            slots[77][1] = bad;
            cases.push((slots, f64::MAX, false));
        }
        for (slots, limit2, expected) in cases {
            let mut verdicts = Vec::new();
            let mut results = Vec::new();
            for dispatched in [true, false] {
                let (mut x, mut v) = (vec![Vector::ZERO; n], vec![Vector::ZERO; n]);
                let ok = if dispatched {
                    finish_from_slots(&mut x, &mut v, &q_slots, &slots, scale, limit2)
                } else {
                    finish_from_slots_generic(&mut x, &mut v, &q_slots, &slots, scale, limit2)
                };
                verdicts.push(ok);
                results.push((bits(&x), bits(&v)));
            }
            assert_eq!(verdicts, [expected, expected], "limit2 {limit2}");
            assert_eq!(results[0], results[1]);
        }
    }
}
