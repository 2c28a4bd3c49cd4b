//! Occlusion of 8 rays that share one origin (a vertex's samples) through the 4-wide BVH, SIMD
//! across the rays: the directions sit in structure-of-arrays lanes, so each child box's slab
//! test and each triangle's Möller–Trumbore run as 8-wide vector arithmetic (AVX2 intrinsics
//! when the CPU has them, chosen at run time; portable code the compiler vectorises otherwise). Per node the children are visited nearest box
//! first (point-to-box distance from the shared origin): for rays leaving a surface the closest
//! geometry is the likeliest occluder, and the packet stops as soon as every ray is occluded.
//! Per triangle the terms that depend on the origin only (`s = o − v0`, `q = s × e1`, `e2 · q`)
//! are computed once for the packet. The arithmetic per ray is exactly that of
//! [`Triangle::intersect_range`] (same operations, same order, no fused multiply–add), so the
//! answers equal the single-ray and grid kernels' bit for bit.

use glam::Vec3;

use super::bvh::{Bvh, EMPTY, LEAF, ROBUST, box_distance_sq};
use super::{RayFilter, Triangle};

/// Rays per packet.
pub const WIDTH: usize = 8;

pub(super) type Row = [f32; WIDTH];

/// The rays of one packet of `N` as structure of arrays (the 8-ray kernels here, the 16-ray
/// AVX-512 stream in [`super::stream16`]).
#[derive(Clone, Copy)]
pub(super) struct Rays<const N: usize> {
    pub(super) dx: [f32; N],
    pub(super) dy: [f32; N],
    pub(super) dz: [f32; N],
    pub(super) ix: [f32; N],
    pub(super) iy: [f32; N],
    pub(super) iz: [f32; N],
}

/// An 8-ray packet.
pub(super) type Packet = Rays<WIDTH>;

impl<const N: usize> Rays<N> {
    /// Lane `r`: its direction and its finite inverse.
    #[inline(always)]
    pub(super) fn ray(&self, r: usize) -> (Vec3, Vec3) {
        (
            Vec3::new(self.dx[r], self.dy[r], self.dz[r]),
            Vec3::new(self.ix[r], self.iy[r], self.iz[r]),
        )
    }

    /// Up to `N` directions; unused lanes repeat ray 0 (finite arithmetic, never active).
    pub(super) fn new(dirs: &[Vec3]) -> Rays<N> {
        let n = dirs.len().min(N);
        let mut p = Rays {
            dx: [0.0; N],
            dy: [0.0; N],
            dz: [0.0; N],
            ix: [0.0; N],
            iy: [0.0; N],
            iz: [0.0; N],
        };
        for r in 0..N {
            let d = dirs[if r < n { r } else { 0 }];
            p.dx[r] = d.x;
            p.dy[r] = d.y;
            p.dz[r] = d.z;
            p.ix[r] = finite_recip(d.x);
            p.iy[r] = finite_recip(d.y);
            p.iz[r] = finite_recip(d.z);
        }
        p
    }
}

/// Occlusion of up to [`WIDTH`] rays from `o`; sets `out[k]` for each occluded ray (others are
/// left as they are).
pub(super) fn occluded_packet(
    bvh: &Bvh,
    o: Vec3,
    dirs: &[Vec3],
    t_max: f32,
    filter: &RayFilter,
    out: &mut [bool],
) {
    #[cfg(target_arch = "x86_64")]
    {
        if bvh.avx2 {
            // SAFETY: `bvh.avx2` is set only when the running CPU reports AVX2.
            unsafe { occluded_packet_avx2(bvh, o, dirs, t_max, filter, out) };
            return;
        }
    }
    occluded_packet_body::<Portable>(bvh, o, dirs, t_max, filter, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn occluded_packet_avx2(
    bvh: &Bvh,
    o: Vec3,
    dirs: &[Vec3],
    t_max: f32,
    filter: &RayFilter,
    out: &mut [bool],
) {
    occluded_packet_body::<avx2::Avx2>(bvh, o, dirs, t_max, filter, out)
}

#[inline(always)]
fn occluded_packet_body<L: Lanes>(
    bvh: &Bvh,
    o: Vec3,
    dirs: &[Vec3],
    t_max: f32,
    filter: &RayFilter,
    out: &mut [bool],
) {
    let n = dirs.len().min(WIDTH);
    if n == 0 {
        return;
    }
    let p = Packet::new(dirs);
    // SAFETY: `occluded_packet` instantiates `Avx2` only on CPUs with AVX2.
    let lanes = unsafe { L::load(&p) };
    let mut active: u32 = (1u32 << n) - 1;
    let mut stack = [(0u32, 0u32); 96];
    stack[0] = (0, active);
    let mut sp = 1;
    while sp > 0 {
        sp -= 1;
        let (node, m) = stack[sp];
        if m & active == 0 {
            continue;
        }
        let nd = &bvh.nodes[node as usize];
        // Children hit by at least one active ray, with their distance from the origin.
        let mut kids = [(0.0f32, 0u32, 0u32); 4];
        let mut count = 0;
        for lane in 0..4 {
            let code = nd.child[lane];
            if code == EMPTY {
                continue;
            }
            let b = nd.child_box_from(lane, o);
            // SAFETY: as for `load`.
            let hit = unsafe { lanes.slab(&b, t_max) } & m & active;
            if hit == 0 {
                continue;
            }
            kids[count] = (box_distance_sq(&b), code, hit);
            count += 1;
        }
        // Push the farthest first so the nearest is popped first; leaves are tested at once.
        sort_desc(&mut kids[..count]);
        for &(_, code, hit) in &kids[..count] {
            if code & LEAF != 0 {
                let std::ops::Range { start, end } = Bvh::leaf_range(code);
                for k in start..end {
                    if !filter.exclude.is_empty() && filter.exclude.contains(&bvh.ids[k]) {
                        continue;
                    }
                    let live = hit & active;
                    if live == 0 {
                        break;
                    }
                    // SAFETY: as for `load`.
                    let frame = TriangleFrame::new(&bvh.triangle(k), o);
                    let got = unsafe { lanes.triangle(&frame, filter.t_min, t_max) } & live;
                    active &= !got;
                }
                if active == 0 {
                    break;
                }
            } else if sp < stack.len() {
                stack[sp] = (code, hit);
                sp += 1;
            }
        }
        if active == 0 {
            break;
        }
    }
    let occluded = ((1u32 << n) - 1) & !active;
    for (r, o) in out.iter_mut().enumerate().take(n) {
        if occluded >> r & 1 != 0 {
            *o = true;
        }
    }
}

/// Insertion sort of up to 4 children by distance, farthest first.
#[inline(always)]
pub(super) fn sort_desc(kids: &mut [(f32, u32, u32)]) {
    sort_desc_by(kids, |k| k.0);
}

/// Insertion sort of up to 4 children by `distance`, farthest first (ties keep their order).
#[inline(always)]
pub(super) fn sort_desc_by<T>(kids: &mut [T], distance: impl Fn(&T) -> f32) {
    for i in 1..kids.len() {
        let mut j = i;
        while j > 0 && distance(&kids[j - 1]) < distance(&kids[j]) {
            kids.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// `1/x`, with ±f32::MAX for ±0 (and subnormals) so that `0 × (1/x)` stays 0 in the slab
/// test, never NaN (the AVX2 min/max do not skip NaN the way `f32::min` does).
#[inline(always)]
pub(super) fn finite_recip(x: f32) -> f32 {
    let r = 1.0 / x;
    if r.is_infinite() {
        f32::MAX.copysign(r)
    } else {
        r
    }
}

/// A triangle seen from one ray origin: its edges and the terms of Möller–Trumbore that depend
/// on the origin only (`s = o − v0`, `q = s × e1`, `e2 · q`), computed once for every ray from
/// that origin.
pub(super) struct TriangleFrame {
    pub(super) e1: Vec3,
    pub(super) e2: Vec3,
    pub(super) s: Vec3,
    pub(super) q: Vec3,
    pub(super) tq: f32,
}

impl TriangleFrame {
    #[inline(always)]
    pub(super) fn new(tri: &Triangle, o: Vec3) -> TriangleFrame {
        let s = o - tri.v0;
        let q = s.cross(tri.e1);
        TriangleFrame {
            e1: tri.e1,
            e2: tri.e2,
            s,
            q,
            tq: tri.e2.dot(q),
        }
    }
}

/// The 8 rays in vector registers: the two tests the traversal needs.
pub(super) trait Lanes: Sized {
    /// # Safety
    /// The CPU must support the instructions of the implementation.
    unsafe fn load(p: &Packet) -> Self;
    /// # Safety
    /// As for `load`.
    unsafe fn slab(&self, b: &[f32; 6], t_max: f32) -> u32;
    /// # Safety
    /// As for `load`.
    unsafe fn triangle(&self, frame: &TriangleFrame, t_min: f32, t_max: f32) -> u32;
}

/// Plain arrays; the compiler vectorises the 8-lane loops.
pub(super) struct Portable(Packet);

impl Lanes for Portable {
    #[inline(always)]
    unsafe fn load(p: &Packet) -> Self {
        Portable(*p)
    }
    #[inline(always)]
    unsafe fn slab(&self, b: &[f32; 6], t_max: f32) -> u32 {
        slab_mask(&self.0, b, t_max)
    }
    #[inline(always)]
    unsafe fn triangle(&self, frame: &TriangleFrame, t_min: f32, t_max: f32) -> u32 {
        triangle_mask(frame, &self.0, t_min, t_max)
    }
}

/// Bit mask of the rays whose segment `[0, t_max]` crosses the box given relative to the
/// origin as `[x0, x1, y0, y1, z0, z1]`; the far distance is widened by [`ROBUST`] (Ize 2013).
#[inline(always)]
fn slab_mask(p: &Packet, b: &[f32; 6], t_max: f32) -> u32 {
    let mut bits = 0u32;
    for r in 0..WIDTH {
        let (tx0, tx1) = (b[0] * p.ix[r], b[1] * p.ix[r]);
        let (ty0, ty1) = (b[2] * p.iy[r], b[3] * p.iy[r]);
        let (tz0, tz1) = (b[4] * p.iz[r], b[5] * p.iz[r]);
        let tn = tx0.min(tx1).max(ty0.min(ty1)).max(tz0.min(tz1)).max(0.0);
        let tf = (tx0.max(tx1).min(ty0.max(ty1)).min(tz0.max(tz1)) * ROBUST).min(t_max);
        bits |= u32::from(tn <= tf) << r;
    }
    bits
}

/// Bit mask of the rays that hit `tri` with `t_min < t < t_max`: Möller–Trumbore in the
/// operation order of [`Triangle::intersect_range`].
#[inline(always)]
fn triangle_mask(f: &TriangleFrame, p: &Packet, t_min: f32, t_max: f32) -> u32 {
    let (e1, e2, s, q, tq) = (f.e1, f.e2, f.s, f.q, f.tq);
    let mut bits = 0u32;
    for r in 0..WIDTH {
        let (dx, dy, dz) = (p.dx[r], p.dy[r], p.dz[r]);
        // p = d × e2
        let px = dy * e2.z - e2.y * dz;
        let py = dz * e2.x - e2.z * dx;
        let pz = dx * e2.y - e2.x * dy;
        let det = e1.x * px + e1.y * py + e1.z * pz;
        let inv = 1.0 / det;
        let u = (s.x * px + s.y * py + s.z * pz) * inv;
        let v = (dx * q.x + dy * q.y + dz * q.z) * inv;
        let t = tq * inv;
        // Non-short-circuit `&`: one vector mask per condition.
        let ok = (det != 0.0)
            & (det.abs() < f32::INFINITY)
            & (0.0..=1.0).contains(&u)
            & !((v < 0.0) | (u + v > 1.0))
            & (t > t_min)
            & (t < t_max);
        bits |= u32::from(ok) << r;
    }
    bits
}

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    //! The two tests in AVX intrinsics (the same IEEE operations in the same order as the
    //! portable code and [`Triangle::intersect_range`]).
    use std::arch::x86_64::*;

    use super::{Lanes, Packet, ROBUST, TriangleFrame};

    pub(in crate::accel) struct Avx2 {
        dx: __m256,
        dy: __m256,
        dz: __m256,
        ix: __m256,
        iy: __m256,
        iz: __m256,
    }

    impl Lanes for Avx2 {
        #[inline(always)]
        unsafe fn load(p: &Packet) -> Self {
            // SAFETY: the caller guarantees AVX; the arrays hold 8 f32 each.
            unsafe {
                Avx2 {
                    dx: _mm256_loadu_ps(p.dx.as_ptr()),
                    dy: _mm256_loadu_ps(p.dy.as_ptr()),
                    dz: _mm256_loadu_ps(p.dz.as_ptr()),
                    ix: _mm256_loadu_ps(p.ix.as_ptr()),
                    iy: _mm256_loadu_ps(p.iy.as_ptr()),
                    iz: _mm256_loadu_ps(p.iz.as_ptr()),
                }
            }
        }

        #[inline(always)]
        unsafe fn slab(&self, b: &[f32; 6], t_max: f32) -> u32 {
            // SAFETY: the caller guarantees AVX. No NaN can arise (finite inverses, finite
            // boxes), so min/max need no NaN handling.
            unsafe {
                let tx0 = _mm256_mul_ps(_mm256_set1_ps(b[0]), self.ix);
                let tx1 = _mm256_mul_ps(_mm256_set1_ps(b[1]), self.ix);
                let ty0 = _mm256_mul_ps(_mm256_set1_ps(b[2]), self.iy);
                let ty1 = _mm256_mul_ps(_mm256_set1_ps(b[3]), self.iy);
                let tz0 = _mm256_mul_ps(_mm256_set1_ps(b[4]), self.iz);
                let tz1 = _mm256_mul_ps(_mm256_set1_ps(b[5]), self.iz);
                let tn = _mm256_max_ps(
                    _mm256_max_ps(_mm256_min_ps(tx0, tx1), _mm256_min_ps(ty0, ty1)),
                    _mm256_max_ps(_mm256_min_ps(tz0, tz1), _mm256_setzero_ps()),
                );
                let tf = _mm256_min_ps(
                    _mm256_max_ps(tx0, tx1),
                    _mm256_min_ps(_mm256_max_ps(ty0, ty1), _mm256_max_ps(tz0, tz1)),
                );
                let tf = _mm256_min_ps(
                    _mm256_mul_ps(tf, _mm256_set1_ps(ROBUST)),
                    _mm256_set1_ps(t_max),
                );
                _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tn, tf)) as u32
            }
        }

        #[inline(always)]
        unsafe fn triangle(&self, f: &TriangleFrame, t_min: f32, t_max: f32) -> u32 {
            let (e1, e2, s, q, tq) = (f.e1, f.e2, f.s, f.q, f.tq);
            // SAFETY: the caller guarantees AVX.
            unsafe {
                let b = _mm256_set1_ps;
                let (mul, sub, add) = (_mm256_mul_ps, _mm256_sub_ps, _mm256_add_ps);
                let (dx, dy, dz) = (self.dx, self.dy, self.dz);
                // p = d × e2
                let px = sub(mul(dy, b(e2.z)), mul(b(e2.y), dz));
                let py = sub(mul(dz, b(e2.x)), mul(b(e2.z), dx));
                let pz = sub(mul(dx, b(e2.y)), mul(b(e2.x), dy));
                let det = add(add(mul(b(e1.x), px), mul(b(e1.y), py)), mul(b(e1.z), pz));
                let inv = _mm256_div_ps(b(1.0), det);
                let u = mul(
                    add(add(mul(b(s.x), px), mul(b(s.y), py)), mul(b(s.z), pz)),
                    inv,
                );
                let v = mul(
                    add(add(mul(dx, b(q.x)), mul(dy, b(q.y))), mul(dz, b(q.z))),
                    inv,
                );
                let t = mul(b(tq), inv);
                let abs = _mm256_andnot_ps(b(-0.0), det);
                let mut ok = _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, _mm256_setzero_ps());
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LT_OQ>(abs, b(f32::INFINITY)));
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(u, _mm256_setzero_ps()));
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LE_OQ>(u, b(1.0)));
                let out = _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(v, _mm256_setzero_ps()),
                    _mm256_cmp_ps::<_CMP_GT_OQ>(add(u, v), b(1.0)),
                );
                ok = _mm256_andnot_ps(out, ok);
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GT_OQ>(t, b(t_min)));
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LT_OQ>(t, b(t_max)));
                _mm256_movemask_ps(ok) as u32
            }
        }
    }
}
