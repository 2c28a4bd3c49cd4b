//! A BVH leaf's triangles (at most 8) as one structure-of-arrays block (the tree's only copy
//! of its triangles: the packet kernels read single lanes of it), and the single-ray
//! occlusion test of all of them at once: one 8-lane AVX2 Möller–Trumbore instead of a loop
//! over the triangles (the layout of Embree's `Triangle8` leaves, Wald et al. 2014 "Embree: a
//! kernel framework for efficient CPU ray tracing", §4). The lanes run the operations of
//! [`Triangle::intersect_range`] in its order (no fused multiply–add), so each lane's answer is
//! the scalar test's bit for bit and the leaf occludes exactly when the loop would say so.

use glam::Vec3;

use super::Triangle;

/// Triangles per block: the BVH's largest leaf.
pub const BLOCK: usize = 8;

/// Up to [`BLOCK`] triangles as rows of vertex 0 and the two edges (unused lanes zero).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
pub struct TriangleBlock {
    /// x, y, z of vertex 0.
    pub v0: [[f32; BLOCK]; 3],
    /// x, y, z of v1 − v0.
    pub e1: [[f32; BLOCK]; 3],
    /// x, y, z of v2 − v0.
    pub e2: [[f32; BLOCK]; 3],
}

impl TriangleBlock {
    /// The block of `tris` (at most [`BLOCK`] of them; more are left out).
    pub fn new(tris: impl IntoIterator<Item = Triangle>) -> TriangleBlock {
        let mut b = TriangleBlock {
            v0: [[0.0; BLOCK]; 3],
            e1: [[0.0; BLOCK]; 3],
            e2: [[0.0; BLOCK]; 3],
        };
        for (lane, t) in tris.into_iter().enumerate().take(BLOCK) {
            for a in 0..3 {
                b.v0[a][lane] = t.v0[a];
                b.e1[a][lane] = t.e1[a];
                b.e2[a][lane] = t.e2[a];
            }
        }
        b
    }

    /// Lane `lane`'s triangle.
    #[inline(always)]
    pub fn triangle(&self, lane: usize) -> Triangle {
        let at = |rows: &[[f32; BLOCK]; 3]| Vec3::new(rows[0][lane], rows[1][lane], rows[2][lane]);
        Triangle {
            v0: at(&self.v0),
            e1: at(&self.e1),
            e2: at(&self.e2),
        }
    }

    /// Whether the ray hits one of the first `count` triangles with `t_min < t < t_max`, one
    /// triangle at a time (what the AVX2 test must equal, and the test where AVX2 is missing).
    pub fn occludes(&self, count: usize, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> bool {
        (0..count.min(BLOCK)).any(|lane| {
            self.triangle(lane)
                .intersect_range(o, d, t_min, t_max)
                .is_some()
        })
    }

    /// [`Self::occludes`] with the `count` triangles as 8 AVX2 lanes.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub unsafe fn occludes_avx2(
        &self,
        count: usize,
        o: Vec3,
        d: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> bool {
        use std::arch::x86_64::*;
        // SAFETY: AVX2 is enabled for this function; each row is 8 f32 aligned to 32 bytes.
        unsafe {
            let (mul, sub, add) = (_mm256_mul_ps, _mm256_sub_ps, _mm256_add_ps);
            let b = _mm256_set1_ps;
            let ld = |row: &[f32; BLOCK]| _mm256_load_ps(row.as_ptr());
            let (v0x, v0y, v0z) = (ld(&self.v0[0]), ld(&self.v0[1]), ld(&self.v0[2]));
            let (e1x, e1y, e1z) = (ld(&self.e1[0]), ld(&self.e1[1]), ld(&self.e1[2]));
            let (e2x, e2y, e2z) = (ld(&self.e2[0]), ld(&self.e2[1]), ld(&self.e2[2]));
            let (dx, dy, dz) = (b(d.x), b(d.y), b(d.z));
            // p = d × e2 (glam's cross: y·z' − y'·z, …)
            let px = sub(mul(dy, e2z), mul(e2y, dz));
            let py = sub(mul(dz, e2x), mul(e2z, dx));
            let pz = sub(mul(dx, e2y), mul(e2x, dy));
            let det = add(add(mul(e1x, px), mul(e1y, py)), mul(e1z, pz));
            let inv = _mm256_div_ps(b(1.0), det);
            // s = o − v0
            let (sx, sy, sz) = (sub(b(o.x), v0x), sub(b(o.y), v0y), sub(b(o.z), v0z));
            let u = mul(add(add(mul(sx, px), mul(sy, py)), mul(sz, pz)), inv);
            // q = s × e1
            let qx = sub(mul(sy, e1z), mul(e1y, sz));
            let qy = sub(mul(sz, e1x), mul(e1z, sx));
            let qz = sub(mul(sx, e1y), mul(e1x, sy));
            let v = mul(add(add(mul(dx, qx), mul(dy, qy)), mul(dz, qz)), inv);
            let t = mul(add(add(mul(e2x, qx), mul(e2y, qy)), mul(e2z, qz)), inv);
            let zero = _mm256_setzero_ps();
            let abs = _mm256_andnot_ps(b(-0.0), det);
            let m = |x: __m256| _mm256_movemask_ps(x) as u32;
            let ok = m(_mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero))
                & m(_mm256_cmp_ps::<_CMP_LT_OQ>(abs, b(f32::INFINITY)))
                & m(_mm256_cmp_ps::<_CMP_GE_OQ>(u, zero))
                & m(_mm256_cmp_ps::<_CMP_LE_OQ>(u, b(1.0)));
            let outside = m(_mm256_cmp_ps::<_CMP_LT_OQ>(v, zero))
                | m(_mm256_cmp_ps::<_CMP_GT_OQ>(add(u, v), b(1.0)));
            let hit = ok
                & !outside
                & m(_mm256_cmp_ps::<_CMP_GT_OQ>(t, b(t_min)))
                & m(_mm256_cmp_ps::<_CMP_LT_OQ>(t, b(t_max)));
            hit & ((1u32 << count.min(BLOCK)) - 1) != 0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small integer hash to [0, 1).
    fn unit(k: u32) -> f32 {
        let h = crate::sampling::hash32(k);
        (h >> 8) as f32 / (1u32 << 24) as f32
    }

    #[test]
    fn eight_lanes_answer_as_the_loop_does_at_edges_vertices_and_bounds() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut key = 0u32;
        let mut next = || {
            key += 1;
            unit(key)
        };
        let (mut hits, mut cases) = (0, 0);
        for leaf in 0..400 {
            let count = 1 + leaf % BLOCK;
            // A full block, of which only the first `count` triangles belong to the leaf.
            let tris: Vec<Triangle> = (0..BLOCK)
                .map(|_| {
                    let c = Vec3::new(next(), next(), next()) * 4.0 - 2.0;
                    let a = Vec3::new(next(), next(), next()) - 0.5;
                    let b = Vec3::new(next(), next(), next()) - 0.5;
                    // Every tenth triangle degenerate (collinear edges): det = 0.
                    let b = if next() < 0.1 { a * 2.0 } else { b };
                    Triangle::new(c, c + a, c + b)
                })
                .collect();
            let block = TriangleBlock::new(tris.iter().copied());
            let o = Vec3::new(next(), next(), next()) * 6.0 - 3.0;
            for ray in 0..64 {
                // Aim at a vertex, an edge's midpoint or inside a triangle of the leaf (or of
                // a lane past `count`, which must never answer).
                let t = &tris[ray % BLOCK];
                let target = match ray % 4 {
                    0 => t.v0 + t.e1,
                    1 => t.v0 + 0.5 * t.e2,
                    2 => t.v0 + 0.3 * t.e1 + 0.3 * t.e2,
                    _ => Vec3::new(next(), next(), next()) * 4.0 - 2.0,
                };
                let d = target - o;
                for (t_min, t_max) in [
                    (0.0, f32::INFINITY),
                    (0.0, 1.0),
                    (0.5, 1.0 + 1e-6),
                    (1.0, 2.0),
                ] {
                    let loop_says = block.occludes(count, o, d, t_min, t_max);
                    // SAFETY: checked above.
                    let lanes_say = unsafe { block.occludes_avx2(count, o, d, t_min, t_max) };
                    assert_eq!(
                        lanes_say, loop_says,
                        "leaf {leaf} ray {ray} ({t_min}, {t_max})"
                    );
                    hits += usize::from(loop_says);
                    cases += 1;
                }
            }
        }
        // Both answers occur often, so the comparison is not of misses only.
        assert!(
            hits > cases / 10 && hits < cases * 9 / 10,
            "{hits} of {cases}"
        );
        // The loop itself equals the triangles' own test, taken from the input.
        let tris = [Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)];
        let block = TriangleBlock::new(tris.iter().copied());
        let (o, d) = (Vec3::new(0.25, 0.25, 1.0), Vec3::NEG_Z);
        assert!(block.occludes(1, o, d, 0.0, 2.0));
        assert!(!block.occludes(1, o, d, 0.0, 0.5));
        assert!(!block.occludes(0, o, d, 0.0, 2.0));
    }
}
