//! Sample directions: cosine-weighted over the hemisphere of the normal, stratified on an
//! `rows × cols` grid of the unit square (16 × 32 for 512 rays), jittered by an integer hash of
//! (seed, vertex, sample) — so a vertex's rays do not depend on threads or scheduling.
//! With pdf cos θ / π, the DSR estimator is simply `T_i ≈ (1/N) Σ_k Y_i(s_k) V(s_k)`.

use glam::Vec3;

/// The stratification of `n` samples: `rows × cols = n`, rows the divisor of n nearest √(n/2).
pub fn strata(n: usize) -> (usize, usize) {
    let target = (n as f64 / 2.0).sqrt();
    let mut best = (1, n);
    for r in 1..=n {
        if r * r > n * 2 {
            break;
        }
        if n.is_multiple_of(r) && (r as f64 - target).abs() < (best.0 as f64 - target).abs() {
            best = (r, n / r);
        }
    }
    best
}

/// 64-bit mix (SplitMix64 finaliser).
#[inline]
pub fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Two uniform numbers in [0, 1) for (seed, vertex, sample).
#[inline]
pub fn jitter(seed: u64, vertex: u64, sample: u64) -> (f32, f32) {
    let h = mix(seed ^ mix(vertex.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ mix(sample.wrapping_add(0xD1B5_4A32_D192_ED03))));
    let a = (h >> 40) as f32 / (1u64 << 24) as f32;
    let b = ((h >> 16) & 0xFF_FFFF) as f32 / (1u64 << 24) as f32;
    (a, b)
}

/// Orthonormal basis around unit `n` (Duff et al. 2017, branchless).
#[inline]
pub fn onb(n: Vec3) -> (Vec3, Vec3) {
    let s = 1.0f32.copysign(n.z);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x), Vec3::new(b, s + n.y * n.y * a, -n.y))
}

/// Fills `out` with the `out.len()` cosine-weighted directions of vertex `vertex` about `n`.
pub fn cosine_directions(n: Vec3, seed: u64, vertex: u64, out: &mut [Vec3]) {
    let (rows, cols) = strata(out.len());
    let (t, b) = onb(n);
    for (k, d) in out.iter_mut().enumerate() {
        let (jr, jc) = jitter(seed, vertex, k as u64);
        let u1 = ((k / cols) as f32 + jr) / rows as f32;
        let u2 = ((k % cols) as f32 + jc) / cols as f32;
        let r = u1.sqrt();
        let (s, c) = (std::f32::consts::TAU * u2).sin_cos();
        let z = (1.0 - u1).max(0.0).sqrt();
        *d = (t * (r * c) + b * (r * s) + n * z).normalize_or(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_and_directions() {
        assert_eq!(strata(512), (16, 32));
        assert_eq!(strata(7), (1, 7));
        let n = Vec3::new(0.2, -0.9, 0.3).normalize();
        let mut d = vec![Vec3::ZERO; 512];
        cosine_directions(n, 1, 2, &mut d);
        assert!(d.iter().all(|v| v.dot(n) >= 0.0 && (v.length() - 1.0).abs() < 1e-5));
        // Mean of cos θ under the cosine pdf is 2/3.
        let mean: f32 = d.iter().map(|v| v.dot(n)).sum::<f32>() / 512.0;
        assert!((mean - 2.0 / 3.0).abs() < 5e-3, "{mean}");
    }
}
