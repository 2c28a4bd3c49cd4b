//! Sample directions: cosine-weighted over the hemisphere of the normal, stratified on an
//! `rows × cols` grid of the unit square (16 × 32 for 512 rays), ordered in 2 × 4 tiles, jittered by an integer hash of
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
    let h = mix(seed
        ^ mix(vertex.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ mix(sample.wrapping_add(0xD1B5_4A32_D192_ED03))));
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
    (
        Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        Vec3::new(b, s + n.y * n.y * a, -n.y),
    )
}

/// `f32::round` (half away from zero) for |y| < 2³¹ without the library call: adding the float
/// just below ½ with y's sign and truncating is exact (it is LLVM's own lowering of `round`).
#[inline(always)]
fn round_half_away(y: f32) -> f32 {
    ((y + 0.499_999_97f32.copysign(y)) as i32) as f32
}

/// `(sin 2πx, cos 2πx)` for `x` in turns, inlined (no library call, so the sample loop stays
/// in registers): reduced to the nearest quarter turn, then Taylor polynomials on
/// [−π/4, π/4] (degree 9 and 10; error below 3e-7 absolute, tested against the f64 library).
#[inline(always)]
pub fn sin_cos_turns(x: f32) -> (f32, f32) {
    let q = round_half_away(4.0 * x);
    let r = std::f32::consts::TAU * (x - 0.25 * q);
    let r2 = r * r;
    let s =
        r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 / 362_880.0))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 - r2 / 3_628_800.0))));
    // Rotate by q quarter turns.
    match (q as i32).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Fills `out` with the `out.len()` cosine-weighted directions of vertex `vertex` about `n`.
pub fn cosine_directions(n: Vec3, seed: u64, vertex: u64, out: &mut [Vec3]) {
    let (rows, cols) = strata(out.len());
    let (t, b) = onb(n);
    let tiled = rows % 2 == 0 && cols % 4 == 0;
    // The stratum of sample k, stepped without integer division (the hot loop of every bake).
    let tiles_per_row = (cols / 4).max(1);
    let (mut tile_row, mut tile_col) = (0usize, 0usize);
    let (mut plain_row, mut plain_col) = (0usize, 0usize);
    for (k, d) in out.iter_mut().enumerate() {
        let (jr, jc) = jitter(seed, vertex, k as u64);
        // Consecutive groups of 8 samples cover 2 × 4 neighbouring strata, so an 8-ray packet
        // is a narrow bundle (the same set of strata either way).
        let (row, col) = if tiled {
            let w = k & 7;
            if w == 0 && k > 0 {
                tile_col += 1;
                if tile_col == tiles_per_row {
                    tile_col = 0;
                    tile_row += 1;
                }
            }
            (tile_row * 2 + (w >> 2), tile_col * 4 + (w & 3))
        } else {
            let rc = (plain_row, plain_col);
            plain_col += 1;
            if plain_col == cols {
                plain_col = 0;
                plain_row += 1;
            }
            rc
        };
        let u1 = (row as f32 + jr) / rows as f32;
        let u2 = (col as f32 + jc) / cols as f32;
        let r = u1.sqrt();
        let (s, c) = sin_cos_turns(u2);
        let z = (1.0 - u1).max(0.0).sqrt();
        *d = (t * (r * c) + b * (r * s) + n * z).normalize_or(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stratum order and quarter-turn rounding as first written (divisions, `f32::round`).
    fn reference_directions(n: Vec3, seed: u64, vertex: u64, out: &mut [Vec3]) {
        let (rows, cols) = strata(out.len());
        let (t, b) = onb(n);
        let tiled = rows % 2 == 0 && cols % 4 == 0;
        for (k, d) in out.iter_mut().enumerate() {
            let (jr, jc) = jitter(seed, vertex, k as u64);
            let (row, col) = if tiled {
                let (t, w) = (k / 8, k % 8);
                ((t / (cols / 4)) * 2 + w / 4, (t % (cols / 4)) * 4 + w % 4)
            } else {
                (k / cols, k % cols)
            };
            let u1 = (row as f32 + jr) / rows as f32;
            let u2 = (col as f32 + jc) / cols as f32;
            let r = u1.sqrt();
            let x = u2;
            let q = (4.0 * x).round();
            let rr = std::f32::consts::TAU * (x - 0.25 * q);
            let r2 = rr * rr;
            let s = rr
                * (1.0
                    + r2 * (-1.0 / 6.0
                        + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 / 362_880.0))));
            let c = 1.0
                + r2 * (-0.5
                    + r2 * (1.0 / 24.0
                        + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40_320.0 - r2 / 3_628_800.0))));
            let (s, c) = match (q as i32).rem_euclid(4) {
                0 => (s, c),
                1 => (c, -s),
                2 => (-s, -c),
                _ => (-c, s),
            };
            let z = (1.0 - u1).max(0.0).sqrt();
            *d = (t * (r * c) + b * (r * s) + n * z).normalize_or(n);
        }
    }

    #[test]
    fn directions_are_bit_identical_to_the_first_version() {
        let n = Vec3::new(-0.3, 0.8, 0.52).normalize();
        for count in [1usize, 7, 8, 24, 64, 256, 512, 1000] {
            for vertex in 0..50u64 {
                let (mut a, mut b) = (vec![Vec3::ZERO; count], vec![Vec3::ZERO; count]);
                cosine_directions(n, 9, vertex, &mut a);
                reference_directions(n, 9, vertex, &mut b);
                assert_eq!(a, b, "count {count} vertex {vertex}");
            }
        }
        for k in -40_000..=40_000 {
            let y = k as f32 * 1.25e-4;
            for y in [y, y + 0.5, f32::from_bits(0.5f32.to_bits() - 1) + y.trunc()] {
                assert_eq!(round_half_away(y), y.round(), "{y}");
            }
        }
    }

    #[test]
    fn strata_and_directions() {
        assert_eq!(strata(512), (16, 32));
        assert_eq!(strata(7), (1, 7));
        let n = Vec3::new(0.2, -0.9, 0.3).normalize();
        let mut d = vec![Vec3::ZERO; 512];
        cosine_directions(n, 1, 2, &mut d);
        assert!(
            d.iter()
                .all(|v| v.dot(n) >= 0.0 && (v.length() - 1.0).abs() < 1e-5)
        );
        for k in 0..=4096 {
            let x = k as f32 / 4096.0;
            let (s, c) = sin_cos_turns(x);
            let (ws, wc) = (f64::from(x) * std::f64::consts::TAU).sin_cos();
            assert!(
                (f64::from(s) - ws).abs() < 3e-7 && (f64::from(c) - wc).abs() < 3e-7,
                "{x}"
            );
        }
        // Mean of cos θ under the cosine pdf is 2/3.
        let mean: f32 = d.iter().map(|v| v.dot(n)).sum::<f32>() / 512.0;
        assert!((mean - 2.0 / 3.0).abs() < 5e-3, "{mean}");
    }
}
