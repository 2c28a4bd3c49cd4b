//! Sample directions: cosine-weighted over the hemisphere of the normal, stratified on an
//! `rows × cols` grid of the unit square (16 × 32 for 512 rays), ordered in 4 × 4 tiles made of
//! two 2 × 4 halves (a 16- and an 8-ray packet), jittered by an integer hash of
//! (seed, vertex, sample) — so a vertex's rays do not depend on threads or scheduling.
//! With pdf cos θ / π, the DSR estimator is simply `T_i ≈ (1/N) Σ_k Y_i(s_k) V(s_k)`.
//!
//! Ground code (pbrt's `util/sampling`): `prt`, `bake` and `accel`'s tests draw from it; it
//! imports nothing of Velum (docs/ARCHITECTURE.md, "Module map").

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
    truncate_i32(y + 0.499_999_97f32.copysign(y)) as f32
}

/// `y as i32` for |y| < 2³¹, in one vector instruction. Rust's `as` saturates and maps NaN to
/// 0, which LLVM lowered lane by lane in the AVX-512 sample loop (16 scalar conversions and
/// compares per vector); clamping first makes the unchecked conversion sound (NaN becomes the
/// lower bound, since `max` returns its other operand).
#[inline(always)]
#[allow(clippy::manual_clamp)] // `clamp` keeps NaN, which `to_int_unchecked` must not see.
fn truncate_i32(y: f32) -> i32 {
    let y = y.max(-2.0e9).min(2.0e9);
    // SAFETY: `y` is finite and inside i32's range.
    unsafe { y.to_int_unchecked::<i32>() }
}

/// A 32-bit integer hash with full avalanche (Wellons's "lowbias32", 2018): two multiplies,
/// so the sample loop needs no 64-bit arithmetic.
#[inline(always)]
pub fn hash32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^ (x >> 16)
}

/// `(sin 2πx, cos 2πx)` for `x` in turns, inlined (no library call, so the sample loop stays
/// in registers): reduced to the nearest quarter turn, then Taylor polynomials on
/// [−π/4, π/4] (degree 9 and 10; error below 3e-7 absolute, tested against the f64 library).
/// The quarter-turn rotation is done by selects and sign flips, not a branch on the quadrant
/// (the quadrant of a random angle is what a branch predictor cannot guess).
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
    let quadrant = truncate_i32(q) as u32;
    // Odd quadrants swap sine and cosine; quadrants 2 and 3 negate the sine, 1 and 2 the cosine.
    let odd = quadrant & 1 != 0;
    let (s1, c1) = if odd { (c, s) } else { (s, c) };
    let flip_s = ((quadrant >> 1) & 1) << 31;
    let flip_c = ((quadrant ^ (quadrant >> 1)) & 1) << 31;
    (
        f32::from_bits(s1.to_bits() ^ flip_s),
        f32::from_bits(c1.to_bits() ^ flip_c),
    )
}

/// Fills `out` with the `out.len()` cosine-weighted directions of vertex `vertex` about `n`:
/// sample k lies in its own stratum of the unit square (4 × 4 tiles of strata for consecutive
/// groups of 16, each two 2 × 4 tiles of 8, so a 16- or 8-ray packet is a narrow bundle),
/// jittered by [`hash32`] of a per-vertex key and k, mapped by Malley's method (uniform on the
/// disc, projected up). The loop has no branch and no division, so it vectorises.
pub fn cosine_directions(n: Vec3, seed: u64, vertex: u64, out: &mut [Vec3]) {
    let count = out.len();
    if count == 0 {
        return;
    }
    let (t, b) = onb(n);
    let key = mix(seed ^ mix(vertex.wrapping_mul(0x9E37_79B9_7F4A_7C15)));
    STRATA.with(|cache| {
        let mut cache = cache.borrow_mut();
        if cache.count != count {
            *cache = StrataTable::new(count);
        }
        let frame = [t, b, n];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the CPU has AVX-512F.
                unsafe { fill_avx512(&cache, frame, key, out) };
                return;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2.
                unsafe { fill_avx2(&cache, frame, key, out) };
                return;
            }
        }
        fill(&cache, frame, key, out);
    });
}

/// [`fill`] compiled for AVX-512 (16 samples per instruction instead of SSE's 4). No fused
/// multiply–add is formed (Rust does not contract), so the samples are bit-identical.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn fill_avx512(cache: &StrataTable, frame: [Vec3; 3], key: u64, out: &mut [Vec3]) {
    fill(cache, frame, key, out);
}

/// [`fill`] compiled for AVX2 (8 samples per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn fill_avx2(cache: &StrataTable, frame: [Vec3; 3], key: u64, out: &mut [Vec3]) {
    fill(cache, frame, key, out);
}

/// The sample loop of [`cosine_directions`]: `frame` is (tangent, bitangent, normal).
#[inline(always)]
fn fill(cache: &StrataTable, frame: [Vec3; 3], key: u64, out: &mut [Vec3]) {
    const UNIT: f32 = 1.0 / (1u32 << 24) as f32;
    let [t, b, n] = frame;
    let (key_r, key_c) = (key as u32, (key >> 32) as u32);
    let (inv_rows, inv_cols) = (cache.inv_rows, cache.inv_cols);
    for (k, (d, cell)) in out.iter_mut().zip(&cache.cells).enumerate() {
        let kk = k as u32;
        let jr = (hash32(key_r ^ kk.wrapping_mul(0x9E37_79B9)) >> 8) as f32 * UNIT;
        let jc = (hash32(key_c ^ kk.wrapping_mul(0x85EB_CA6B)) >> 8) as f32 * UNIT;
        let u1 = ((cell[0] + jr) * inv_rows).min(1.0);
        let u2 = (cell[1] + jc) * inv_cols;
        let r = u1.sqrt();
        let (s, c) = sin_cos_turns(u2);
        let z = (1.0 - u1).sqrt();
        *d = t * (r * c) + b * (r * s) + n * z;
    }
}

/// The stratum (row, column) of each sample for one sample count, in 4 × 4 (else 2 × 4) tiles
/// when the grid allows, computed once per count and thread.
struct StrataTable {
    count: usize,
    inv_rows: f32,
    inv_cols: f32,
    cells: Vec<[f32; 2]>,
}

impl StrataTable {
    fn new(count: usize) -> StrataTable {
        let (rows, cols) = strata(count);
        // 4 × 4 tiles (a 16-ray packet) whose halves are 2 × 4 tiles (an 8-ray packet) where
        // the grid allows, else 2 × 4 tiles, else rows.
        let tile_rows = if rows % 4 == 0 && cols % 4 == 0 {
            4
        } else if rows % 2 == 0 && cols % 4 == 0 {
            2
        } else {
            0
        };
        let cells = (0..count)
            .map(|k| {
                let (row, col) = if tile_rows > 0 {
                    let size = tile_rows * 4;
                    let (tile, w) = (k / size, k % size);
                    (
                        (tile / (cols / 4)) * tile_rows + w / 4,
                        (tile % (cols / 4)) * 4 + w % 4,
                    )
                } else {
                    (k / cols, k % cols)
                };
                [row as f32, col as f32]
            })
            .collect();
        StrataTable {
            count,
            inv_rows: 1.0 / rows as f32,
            inv_cols: 1.0 / cols as f32,
            cells,
        }
    }
}

thread_local! {
    static STRATA: std::cell::RefCell<StrataTable> = const {
        std::cell::RefCell::new(StrataTable {
            count: 0,
            inv_rows: 1.0,
            inv_cols: 1.0,
            cells: Vec::new(),
        })
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_sample_lies_in_its_own_stratum_in_tiles_of_eight() {
        // Invert Malley's map (u1 = sin²θ, u2 = φ / 2π in the normal's frame) and check that the
        // samples cover every stratum once, and that samples 8j..8j+8 form a 2 × 4 block
        // (and 16j..16j+16 a 4 × 4 one where the grid allows).
        let n = Vec3::new(-0.3, 0.8, 0.52).normalize();
        let (t, b) = onb(n);
        for count in [8usize, 24, 64, 512, 1000] {
            let (rows, cols) = strata(count);
            let mut d = vec![Vec3::ZERO; count];
            cosine_directions(n, 9, 17, &mut d);
            let mut seen = vec![false; count];
            let mut cells = Vec::new();
            for v in &d {
                let (x, y, z) = (v.dot(t), v.dot(b), v.dot(n));
                let u1 = (x * x + y * y).min(1.0 - 1e-7);
                assert!(z >= 0.0);
                let u2 = y.atan2(x).rem_euclid(std::f32::consts::TAU) / std::f32::consts::TAU;
                let (row, col) = (
                    (u1 * rows as f32) as usize,
                    (u2 * cols as f32) as usize % cols,
                );
                seen[row * cols + col] = true;
                cells.push((row, col));
            }
            // Jitter right at a stratum edge may round into the neighbour: allow a few.
            let missing = seen.iter().filter(|s| !**s).count();
            assert!(missing <= count / 100, "{count}: {missing} strata empty");
            if rows % 2 == 0 && cols % 4 == 0 {
                for tile in cells.chunks(8) {
                    let r0 = tile.iter().map(|c| c.0).min().unwrap();
                    let r1 = tile.iter().map(|c| c.0).max().unwrap();
                    assert!(r1 - r0 <= 2, "{count}: tile rows {r0}..{r1}");
                }
            }
            if rows % 4 == 0 && cols % 4 == 0 {
                // 16 consecutive samples (a 16-ray packet) form a 4 × 4 block: 4 rows, and
                // 4 columns (6 with jitter rounding over a stratum edge).
                for tile in cells.chunks(16) {
                    let r0 = tile.iter().map(|c| c.0).min().unwrap();
                    let r1 = tile.iter().map(|c| c.0).max().unwrap();
                    let c0 = tile.iter().map(|c| c.1).min().unwrap();
                    let c1 = tile.iter().map(|c| c.1).max().unwrap();
                    assert!(r1 - r0 <= 4, "{count}: tile rows {r0}..{r1}");
                    assert!(c1 - c0 <= 5, "{count}: tile columns {c0}..{c1}");
                }
            }
        }
    }

    #[test]
    fn branchless_sin_cos_matches_the_library() {
        for k in -8192..=8192 {
            let x = k as f32 / 4096.0;
            let (s, c) = sin_cos_turns(x);
            let (ws, wc) = (f64::from(x) * std::f64::consts::TAU).sin_cos();
            assert!(
                (f64::from(s) - ws).abs() < 3e-7 && (f64::from(c) - wc).abs() < 3e-7,
                "{x}: {s} {c} vs {ws} {wc}"
            );
        }
        for k in -40_000..=40_000 {
            let y = k as f32 * 1.25e-4;
            for y in [y, y + 0.5, f32::from_bits(0.5f32.to_bits() - 1) + y.trunc()] {
                assert_eq!(round_half_away(y), y.round(), "{y}");
            }
        }
    }

    #[test]
    fn truncation_is_rusts_cast_in_range_and_stays_defined_outside() {
        for y in [
            0.0f32,
            0.99,
            1.0,
            -0.99,
            -1.5,
            3.7,
            -3.7,
            1.0e9,
            -1.0e9,
            16_777_217.0,
        ] {
            assert_eq!(truncate_i32(y), y as i32, "{y}");
        }
        // Out of range and NaN: the clamp's bounds, never undefined behaviour.
        assert_eq!(truncate_i32(f32::INFINITY), 2_000_000_000);
        assert_eq!(truncate_i32(-3.0e9), -2_000_000_000);
        assert_eq!(truncate_i32(f32::NAN), -2_000_000_000);
        // And so a NaN angle gives NaN, as the library's sin/cos do.
        let (s, c) = sin_cos_turns(f32::NAN);
        assert!(s.is_nan() && c.is_nan());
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
