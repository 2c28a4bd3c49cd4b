//! The cloud layer's medium: extinction (m⁻¹) at every point of a spherical shell over the
//! observer. A cumulus deck is a seeded 2-D coverage map (fractal value noise; its
//! (1 − coverage) quantile is the cloud edge) with a cumulus profile on it (flat bases, domed
//! tops that rise with the local coverage) eroded by 3-D detail noise; a stratus deck is a
//! homogeneous slab. The extinction is the clamp of a continuous density level (soft edges of
//! 6 % of the thickness at the sides and top, 3 % at the base). Also the shell's geometry (observer at the origin on the ground, +Y up, the
//! Earth's centre at −R·Y) and a conservative bound of the extinction over a segment (the
//! majorant that unbiased free-flight sampling needs).

use glam::{DVec3, Vec2, Vec3};

/// Mean Earth radius, m.
pub const EARTH_RADIUS_M: f64 = 6.371e6;

/// Horizontal scale of the coverage map's coarsest octave, m (cumulus cells of 1–3 km).
const COVERAGE_SCALE_M: f32 = 2500.0;
/// Scale of the detail noise's coarsest octave, m.
const DETAIL_SCALE_M: f32 = 420.0;
/// How much the detail noise erodes, in units of the layer's thickness.
const DETAIL_EROSION: f32 = 0.3;
/// Width of the soft edge, in units of the layer's thickness.
const EDGE: f32 = 0.06;
/// Height of the ramp at the cloud base, in units of the layer's thickness.
const BASE_RAMP: f32 = 0.03;
/// Outside a dome (units of the thickness) over which the detail noise's weight in the density
/// level fades out.
const ERODE_FADE: f32 = 0.1;
/// A stratus slab's density level per unit of the thickness inside its faces.
const SLAB_SHARPNESS: f32 = 1e4;

/// What the layer's clouds are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CloudShape {
    /// Scattered cumulus: flat bases, domed cauliflower tops.
    #[default]
    Cumulus,
    /// A homogeneous stratus slab between base and top (the extinction everywhere).
    Slab,
}

/// The medium of one cloud layer.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudField {
    /// Which clouds.
    pub shape: CloudShape,
    /// Base height above the observer, m.
    pub base_m: f32,
    /// Top height above the observer, m.
    pub top_m: f32,
    /// Extinction inside the cloud's core, m⁻¹ (the field never exceeds it).
    pub max_extinction_per_m: f32,
    seed: u32,
    /// Coverage-noise value at the cloud edge.
    threshold: f32,
}

fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 0x00ff_ffff as f32
}

fn hash3(x: i32, y: i32, z: i32, seed: u32) -> f32 {
    hash(x ^ (z.wrapping_mul(0x02f6_b1d3)), y.wrapping_add(z), seed)
}

fn smooth(f: f32) -> f32 {
    f * f * (3.0 - 2.0 * f)
}

fn value_noise(p: Vec2, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let (ux, uy) = (smooth(f.x), smooth(f.y));
    let (x, y) = (i.x as i32, i.y as i32);
    let a = hash(x, y, seed);
    let b = hash(x + 1, y, seed);
    let c = hash(x, y + 1, seed);
    let d = hash(x + 1, y + 1, seed);
    let lo = a + (b - a) * ux;
    let hi = c + (d - c) * ux;
    lo + (hi - lo) * uy
}

fn value_noise3(p: Vec3, seed: u32) -> f32 {
    let i = p.floor();
    let f = p - i;
    let (ux, uy, uz) = (smooth(f.x), smooth(f.y), smooth(f.z));
    let (x, y, z) = (i.x as i32, i.y as i32, i.z as i32);
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let plane = |z: i32| {
        let lo = lerp(hash3(x, y, z, seed), hash3(x + 1, y, z, seed), ux);
        let hi = lerp(hash3(x, y + 1, z, seed), hash3(x + 1, y + 1, z, seed), ux);
        lerp(lo, hi, uy)
    };
    lerp(plane(z), plane(z + 1), uz)
}

const OCTAVES: u32 = 4;
const LACUNARITY: f32 = 2.03;
/// Σ 0.5ᵏ over the octaves: fbm's range is [0, 1] after dividing by it.
const FBM_NORM: f32 = 0.9375;

/// Fractal noise in [0, 1] at horizontal position `p` (metres).
fn fbm(p: Vec2, seed: u32) -> f32 {
    let mut sum = 0.0;
    let mut amplitude = 0.5;
    let mut q = p / COVERAGE_SCALE_M;
    for octave in 0..OCTAVES {
        sum += amplitude * value_noise(q, seed.wrapping_add(octave));
        q *= LACUNARITY;
        amplitude *= 0.5;
    }
    sum / FBM_NORM
}

/// An upper bound of [`fbm`] over the box `lo`–`hi`: value noise is a convex combination of its
/// lattice values, so per octave it is at most the largest lattice value touching the box.
fn fbm_upper_bound(lo: Vec2, hi: Vec2, seed: u32) -> f32 {
    let mut sum = 0.0;
    let mut amplitude = 0.5;
    let (mut qlo, mut qhi) = (lo / COVERAGE_SCALE_M, hi / COVERAGE_SCALE_M);
    for octave in 0..OCTAVES {
        let (x0, x1) = (qlo.x.floor() as i32, qhi.x.floor() as i32 + 1);
        let (y0, y1) = (qlo.y.floor() as i32, qhi.y.floor() as i32 + 1);
        let mut m = 0.0f32;
        if (x1 - x0) * (y1 - y0) > 64 {
            m = 1.0;
        } else {
            for x in x0..=x1 {
                for y in y0..=y1 {
                    m = m.max(hash(x, y, seed.wrapping_add(octave)));
                }
            }
        }
        sum += amplitude * m;
        qlo *= LACUNARITY;
        qhi *= LACUNARITY;
        amplitude *= 0.5;
    }
    sum / FBM_NORM
}

/// Detail noise in [0, 1] (two octaves of 3-D value noise).
fn detail(p: Vec3, seed: u32) -> f32 {
    let q = p / DETAIL_SCALE_M;
    (0.6 * value_noise3(q, seed ^ 0x51ed) + 0.4 * value_noise3(q * 2.31, seed ^ 0x2b79)) / 1.0
}

/// Height of `p` (metres, observer frame) above the observer's ground sphere, computed without
/// the cancellation of `|p + R·Y| − R`.
#[inline]
pub fn altitude_m(p: Vec3) -> f32 {
    let r = EARTH_RADIUS_M as f32;
    let q = p + Vec3::new(0.0, r, 0.0);
    (p.length_squared() + 2.0 * r * p.y) / (q.length() + r)
}

/// Distances along the ray `origin + t·direction` (unit direction) at which it crosses the
/// sphere of height `h` above the ground: `None` when it misses.
pub fn sphere_crossings(origin: DVec3, direction: DVec3, h: f64) -> Option<(f64, f64)> {
    let r = EARTH_RADIUS_M;
    let oc = origin + DVec3::new(0.0, r, 0.0);
    let b = oc.dot(direction);
    // |oc|² − (R + h)², without cancellation.
    let c = origin.length_squared() + 2.0 * r * origin.y - h * (2.0 * r + h);
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    Some((-b - s, -b + s))
}

impl CloudField {
    /// The field of a layer of `shape` between `base_m` and `base_m + thickness_m`, covering
    /// `coverage` (0–1) of the sky, with core extinction `extinction_per_m`, pattern `seed`.
    pub fn new(
        shape: CloudShape,
        base_m: f64,
        thickness_m: f64,
        coverage: f64,
        extinction_per_m: f64,
        seed: u32,
    ) -> CloudField {
        // The noise is not uniform: take the threshold from its own distribution so that the
        // covered fraction of the map is the coverage asked for.
        let mut samples: Vec<f32> = (0..4096)
            .map(|k| {
                fbm(
                    Vec2::new((k % 64) as f32 * 1733.0, (k / 64) as f32 * 2111.0),
                    seed,
                )
            })
            .collect();
        samples.sort_by(f32::total_cmp);
        let coverage = coverage.clamp(0.0, 1.0);
        let threshold = if coverage <= 0.0 {
            f32::INFINITY
        } else if coverage >= 1.0 {
            f32::NEG_INFINITY
        } else {
            samples[((1.0 - coverage) * (samples.len() - 1) as f64).round() as usize]
        };
        CloudField {
            shape,
            base_m: base_m as f32,
            top_m: (base_m + thickness_m.max(1.0)) as f32,
            max_extinction_per_m: if coverage > 0.0 {
                extinction_per_m.max(0.0) as f32
            } else {
                0.0
            },
            seed,
            threshold,
        }
    }

    /// Whether the field is zero everywhere.
    pub fn is_empty(&self) -> bool {
        self.max_extinction_per_m <= 0.0
    }

    fn thickness(&self) -> f32 {
        self.top_m - self.base_m
    }

    /// Local coverage at horizontal position (x, z): ≤ 0 where the map is clear, 1 at its
    /// densest.
    pub fn coverage_at(&self, x: f32, z: f32) -> f32 {
        if self.threshold == f32::NEG_INFINITY {
            return 1.0;
        }
        let n = fbm(Vec2::new(x, z), self.seed);
        (n - self.threshold) / (1.0 - self.threshold).max(1e-3)
    }

    /// Extinction coefficient at `p` (metres, observer frame), m⁻¹: the core extinction times
    /// the [`CloudField::level`] clamped to [0, 1].
    #[inline]
    pub fn extinction(&self, p: Vec3) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        self.max_extinction_per_m * self.level(p).clamp(0.0, 1.0)
    }

    /// The density level at `p`: a function of position that is continuous everywhere (it has
    /// no jump at the cloud's edge, the layer's top or base, or where the coverage map runs
    /// out), ≤ 0 outside the cloud, rising through its soft edge to 1 and beyond inside. The
    /// extinction is its clamp to [0, 1]; a light march interpolates it linearly between its
    /// nodes and integrates the clamp exactly (`march.rs`), so that its optical depth moves
    /// smoothly with the point instead of in steps of whole samples.
    pub fn level(&self, p: Vec3) -> f32 {
        if self.is_empty() {
            return -1.0;
        }
        let alt = altitude_m(p);
        let h01 = (alt - self.base_m) / self.thickness();
        // The ramp at the base (negative below it); the layer's top.
        let base = h01 / BASE_RAMP;
        let top = (1.0 - h01) / EDGE;
        if self.shape == CloudShape::Slab {
            // Homogeneous between faces whose ramps are 10⁻⁴ of the thickness: sharp, and
            // still continuous.
            return SLAB_SHARPNESS * h01.min(1.0 - h01);
        }
        if top <= 0.0 {
            return top;
        }
        let s = self.coverage_at(p.x, p.z);
        // Domed tops: the local top rises with the coverage (a column at the map's edge is
        // thin, one at its peak reaches the layer's top); where the map is clear (s ≤ 0) the
        // level goes on falling with s, so that it stays continuous.
        let top01 = if s > 0.0 { s.min(1.0).sqrt() } else { s };
        let f0 = top01 - h01;
        // The detail noise erodes the dome; outside it its weight fades to 0 over
        // ERODE_FADE, which keeps the level continuous without looking the noise up far
        // from any cloud (the extinction, 0 there, is the same either way).
        let weight = (f0 / ERODE_FADE + 1.0).clamp(0.0, 1.0);
        let f = if weight > 0.0 {
            f0 - weight * DETAIL_EROSION * detail(p, self.seed)
        } else {
            f0
        };
        (f / EDGE).min(base)
    }

    /// An upper bound of [`CloudField::extinction`] over the straight segment `a`–`b`, m⁻¹:
    /// 0 where the segment provably misses every cloud, else the core extinction.
    pub fn majorant(&self, a: Vec3, b: Vec3) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        // The lowest point of the segment relative to the Earth's centre: the nearest point to
        // it on the segment (|p + R·Y| is convex along a line); the highest is an end.
        let (da, db) = (a.as_dvec3(), b.as_dvec3());
        let d = db - da;
        let len2 = d.length_squared();
        let centre = DVec3::new(0.0, -EARTH_RADIUS_M, 0.0);
        let t = if len2 > 0.0 {
            ((centre - da).dot(d) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let alt = |p: DVec3| (p - centre).length() - EARTH_RADIUS_M;
        let alt_min = alt(da + d * t) - 1.0;
        let alt_max = alt(da).max(alt(db)) + 1.0;
        if alt_max <= f64::from(self.base_m) || alt_min >= f64::from(self.top_m) {
            return 0.0;
        }
        if self.shape == CloudShape::Slab || self.threshold == f32::NEG_INFINITY {
            return self.max_extinction_per_m;
        }
        let lo = Vec2::new(a.x.min(b.x), a.z.min(b.z));
        let hi = Vec2::new(a.x.max(b.x), a.z.max(b.z));
        let s_max = (fbm_upper_bound(lo, hi, self.seed) - self.threshold)
            / (1.0 - self.threshold).max(1e-3);
        if s_max <= 0.0 {
            return 0.0;
        }
        let top_max =
            f64::from(self.base_m) + f64::from(self.thickness()) * f64::from(s_max.min(1.0).sqrt());
        if alt_min >= top_max {
            return 0.0;
        }
        self.max_extinction_per_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(coverage: f64) -> CloudField {
        CloudField::new(CloudShape::Cumulus, 1500.0, 1000.0, coverage, 0.05, 7)
    }

    #[test]
    fn coverage_fraction_is_roughly_what_was_asked() {
        for coverage in [0.2, 0.5, 0.8] {
            let f = field(coverage);
            let n = 4000;
            let covered = (0..n)
                .filter(|k| {
                    f.coverage_at((*k % 63) as f32 * 917.0, (*k / 63) as f32 * 1311.0) > 0.0
                })
                .count() as f64
                / n as f64;
            assert!((covered - coverage).abs() < 0.1, "{coverage}: {covered}");
        }
    }

    #[test]
    fn the_majorant_bounds_the_field() {
        let f = field(0.5);
        let mut state = 12345u64;
        let mut rand = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut zero_segments = 0;
        for _ in 0..3000 {
            let a = Vec3::new(
                rand() * 20000.0 - 10000.0,
                1400.0 + rand() * 1200.0,
                rand() * 20000.0 - 10000.0,
            );
            let b = a + Vec3::new(rand() - 0.5, rand() - 0.5, rand() - 0.5) * 400.0;
            let m = f.majorant(a, b);
            if m == 0.0 {
                zero_segments += 1;
            }
            for k in 0..=16 {
                let p = a.lerp(b, k as f32 / 16.0);
                assert!(f.extinction(p) <= m, "{a} {b}: {} > {m}", f.extinction(p));
            }
        }
        // It is also useful: many segments are provably empty.
        assert!(zero_segments > 600, "{zero_segments}");
    }

    #[test]
    fn shell_geometry() {
        let (t0, t1) = sphere_crossings(DVec3::ZERO, DVec3::Y, 1500.0).unwrap();
        assert!((t1 - 1500.0).abs() < 1e-6 && t0 < -1e7);
        // Horizontal ray: √(2Rh + h²).
        let (_, t) = sphere_crossings(DVec3::ZERO, DVec3::X, 1500.0).unwrap();
        assert!((t - (2.0 * EARTH_RADIUS_M * 1500.0 + 1500.0f64.powi(2)).sqrt()).abs() < 1e-3);
        let p = Vec3::new(1000.0, 2000.0, -300.0);
        let exact = (p.as_dvec3() + DVec3::new(0.0, EARTH_RADIUS_M, 0.0)).length() - EARTH_RADIUS_M;
        assert!((f64::from(altitude_m(p)) - exact).abs() < 0.01);
    }
}
