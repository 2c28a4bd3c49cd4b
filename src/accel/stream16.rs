//! The ray stream of [`super::stream`] in **16-ray packets** with AVX-512, for CPUs that have it
//! (chosen at run time): 32 packets of 16 carry a vertex's 512 rays, so a node's slab tests and
//! a leaf's Möller–Trumbore tests issue half the instructions of the 8-ray AVX2 stream, and the
//! per-packet bookkeeping (lane masks, stack entries) halves with them. The tests are the same
//! IEEE operations in the same order (no fused multiply–add), so the answers equal the 8-ray,
//! single-ray and grid kernels' bit for bit; only the packet width differs.

use std::arch::x86_64::*;

use glam::Vec3;

use super::RayFilter;
use super::bvh::{Bvh, ROBUST};
use super::packet::{Rays, TriangleFrame};
use super::stream::{MAX_RAYS, StreamLanes, stream_body};

/// Rays per packet.
const WIDTH: usize = 16;
/// Packets per pass: 32 × 16 = [`MAX_RAYS`].
const PACKETS: usize = MAX_RAYS / WIDTH;

/// A 16-ray packet.
type Packet = Rays<WIDTH>;

/// Whether this CPU runs the 16-ray stream.
pub(super) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx512f")
}

/// One pass of up to [`MAX_RAYS`] rays of `dirs` from `o`: sets `out[k]` for each occluded ray.
///
/// # Safety
/// The CPU must support AVX-512F ([`available`]).
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn stream_avx512(
    bvh: &Bvh,
    o: Vec3,
    dirs: &[Vec3],
    t_max: f32,
    filter: &RayFilter,
    out: &mut [bool],
) {
    // SAFETY: this function's own precondition.
    unsafe { stream_body::<Lanes, PACKETS>(bvh, o, dirs, t_max, filter, out) }
}

/// The 16 rays in vector registers.
pub(super) struct Lanes {
    dx: __m512,
    dy: __m512,
    dz: __m512,
    ix: __m512,
    iy: __m512,
    iz: __m512,
}

impl StreamLanes for Lanes {
    const WIDTH: usize = WIDTH;
    type Rays = Packet;
    type Mask = u16;

    #[inline(always)]
    fn rays(dirs: &[Vec3]) -> Packet {
        Packet::new(dirs)
    }

    #[inline(always)]
    fn ray(p: &Packet, r: usize) -> (Vec3, Vec3) {
        p.ray(r)
    }

    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    unsafe fn load_rays(p: &Packet) -> Lanes {
        // SAFETY: the caller guarantees AVX-512F; each row holds 16 f32.
        unsafe {
            Lanes {
                dx: _mm512_loadu_ps(p.dx.as_ptr()),
                dy: _mm512_loadu_ps(p.dy.as_ptr()),
                dz: _mm512_loadu_ps(p.dz.as_ptr()),
                ix: _mm512_loadu_ps(p.ix.as_ptr()),
                iy: _mm512_loadu_ps(p.iy.as_ptr()),
                iz: _mm512_loadu_ps(p.iz.as_ptr()),
            }
        }
    }

    /// The slab test of [`super::packet`] (box relative to the origin, far distance widened
    /// by [`ROBUST`]), 16 lanes.
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    unsafe fn slab_mask(&self, b: &[f32; 6], t_max: f32) -> u16 {
        // SAFETY: the caller guarantees AVX-512F. No NaN arises (finite inverses and boxes).
        unsafe {
            let s = _mm512_set1_ps;
            let (mul, min, max) = (_mm512_mul_ps, _mm512_min_ps, _mm512_max_ps);
            let tx0 = mul(s(b[0]), self.ix);
            let tx1 = mul(s(b[1]), self.ix);
            let ty0 = mul(s(b[2]), self.iy);
            let ty1 = mul(s(b[3]), self.iy);
            let tz0 = mul(s(b[4]), self.iz);
            let tz1 = mul(s(b[5]), self.iz);
            let tn = max(
                max(min(tx0, tx1), min(ty0, ty1)),
                max(min(tz0, tz1), _mm512_setzero_ps()),
            );
            let tf = min(max(tx0, tx1), min(max(ty0, ty1), max(tz0, tz1)));
            let tf = min(mul(tf, s(ROBUST)), s(t_max));
            _mm512_cmp_ps_mask::<_CMP_LE_OQ>(tn, tf)
        }
    }

    /// Möller–Trumbore in the operation order of [`super::Triangle::intersect_range`],
    /// 16 lanes: the rays that hit with `t_min < t < t_max`.
    ///
    /// # Safety
    /// AVX-512F.
    #[inline(always)]
    unsafe fn triangle_mask(&self, f: &TriangleFrame, t_min: f32, t_max: f32) -> u16 {
        let (e1, e2, s, q, tq) = (f.e1, f.e2, f.s, f.q, f.tq);
        // SAFETY: the caller guarantees AVX-512F.
        unsafe {
            let b = _mm512_set1_ps;
            let (mul, sub, add) = (_mm512_mul_ps, _mm512_sub_ps, _mm512_add_ps);
            let (dx, dy, dz) = (self.dx, self.dy, self.dz);
            // p = d × e2
            let px = sub(mul(dy, b(e2.z)), mul(b(e2.y), dz));
            let py = sub(mul(dz, b(e2.x)), mul(b(e2.z), dx));
            let pz = sub(mul(dx, b(e2.y)), mul(b(e2.x), dy));
            let det = add(add(mul(b(e1.x), px), mul(b(e1.y), py)), mul(b(e1.z), pz));
            let inv = _mm512_div_ps(b(1.0), det);
            let u = mul(
                add(add(mul(b(s.x), px), mul(b(s.y), py)), mul(b(s.z), pz)),
                inv,
            );
            let v = mul(
                add(add(mul(dx, b(q.x)), mul(dy, b(q.y))), mul(dz, b(q.z))),
                inv,
            );
            let t = mul(b(tq), inv);
            let zero = _mm512_setzero_ps();
            let abs = _mm512_abs_ps(det);
            let ok = _mm512_cmp_ps_mask::<_CMP_NEQ_UQ>(det, zero)
                & _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs, b(f32::INFINITY))
                & _mm512_cmp_ps_mask::<_CMP_GE_OQ>(u, zero)
                & _mm512_cmp_ps_mask::<_CMP_LE_OQ>(u, b(1.0));
            let outside = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(v, zero)
                | _mm512_cmp_ps_mask::<_CMP_GT_OQ>(add(u, v), b(1.0));
            ok & !outside
                & _mm512_cmp_ps_mask::<_CMP_GT_OQ>(t, b(t_min))
                & _mm512_cmp_ps_mask::<_CMP_LT_OQ>(t, b(t_max))
        }
    }
}
