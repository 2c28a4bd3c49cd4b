//! Irradiance at given points (`velum illuminance`'s sensors), by the baker's own functions:
//! the sun and sky from the point, the bounce gathered from a bake of the same scene and light.
//!
//! [`irradiance_at_points`] evaluates one batch (the options' sample counts, as a texel gets).
//! [`sample_points`] repeats independent batches per point — each batch stratified on its own,
//! with its own jitter (seed), its sky drawn in proportion to the sky's brightness as well as
//! the cosine ([`super::sky_guide`]: where an awning leaves only gaps onto the bright
//! circumsolar sky, cosine-weighted rays alone need tens of thousands per point for 1 %) —
//! until the standard error of the point's total is within a target or a cap is reached. A
//! point's batches are drawn up to 16 at a time and their sky rays traced in one call, sorted
//! by direction (each ray's answer is its own, so nothing but the speed changes). The estimate is the mean of the batches and its standard error
//! `s/√n`, with `s²` the sample variance of the batches' totals (luminance of sun + sky +
//! bounce): batches are independent and identically distributed, so this is the textbook
//! estimator whatever the stratification inside a batch, and it includes the components'
//! covariance. It covers the points' own sampling; the baked source the bounce gathers read
//! (`velum illuminance --source-samples`) is one fixed draw shared by every batch, so its
//! noise is not in it.

use glam::Vec3;
use rayon::prelude::*;

use super::bounce;
use super::irradiance::{self, SkyLight};
use super::lightmaps::Lightmaps;
use super::options::BakeOptions;
use super::scene::BakeScene;
use super::sky_guide::{NormalGuide, SkyGuide, guided_sky_directions, guided_sky_sum, near_cells};
use crate::color::luminance;
use crate::sampling::mix;

/// A point to evaluate (`velum illuminance`): position and unit normal, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Metres.
    pub position: Vec3,
    /// Unit normal.
    pub normal: Vec3,
}

/// Irradiance at points, by the baker's own functions: (sun, sky, bounce) per point. The bounce
/// term gathers from `maps` (a bake of the same scene and light) when given: the first order
/// from its sun and sky layers, orders 2 to `options.bounces` from its bounce layer, which
/// should therefore hold `options.bounces − 1` iterations (`velum illuminance` bakes so).
pub fn irradiance_at_points(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    points: &[Point],
    maps: Option<&Lightmaps>,
) -> Vec<[[f32; 3]; 3]> {
    let direct = direct_total(maps);
    points
        .par_iter()
        .enumerate()
        .map(|(k, p)| one_batch(scene, light, options, p, k, 0, maps, direct.as_deref()))
        .collect()
}

/// The baked direct light (sun + sky) the first-order bounce gathers read.
fn direct_total(maps: Option<&Lightmaps>) -> Option<Vec<[f32; 3]>> {
    maps.map(|m| {
        (0..m.sun.len())
            .map(|i| [0, 1, 2].map(|c| m.sun[i][c] + m.sky[i][c]))
            .collect()
    })
}

/// The seed of batch `b` (batch 0: the options' own, as [`irradiance_at_points`] takes).
fn batch_seed(seed: u64, b: usize) -> u64 {
    if b == 0 {
        seed
    } else {
        seed ^ mix((b as u64).wrapping_mul(0xA076_1D64_78BD_642F))
    }
}

/// One batch at point `k`: (sun, sky, bounce), with batch `b`'s jitter; the sky by cosine rays
/// (a texel's estimator).
#[allow(clippy::too_many_arguments)]
fn one_batch(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    p: &Point,
    k: usize,
    b: usize,
    maps: Option<&Lightmaps>,
    direct: Option<&[[f32; 3]]>,
) -> [[f32; 3]; 3] {
    let seed = batch_seed(options.seed, b);
    let origin = p.position + p.normal * scene.texels.epsilon_m;
    let sky = irradiance::sky_irradiance(
        scene.caster.as_ref(),
        origin,
        p.normal,
        &light.panorama,
        options.sky_samples,
        seed,
        point_id(k),
    );
    let (sun, bounce) = sun_and_bounce(scene, light, options, p, k, b, maps, direct);
    [sun, sky, bounce]
}

/// The jitter stream of point `k`.
fn point_id(k: usize) -> u64 {
    k as u64 | (1u64 << 40)
}

/// Batch `b`'s sun and bounce at point `k` (as [`one_batch`]).
#[allow(clippy::too_many_arguments)]
fn sun_and_bounce(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    p: &Point,
    k: usize,
    b: usize,
    maps: Option<&Lightmaps>,
    direct: Option<&[[f32; 3]]>,
) -> ([f32; 3], [f32; 3]) {
    let seed = batch_seed(options.seed, b);
    let id = point_id(k);
    let origin = p.position + p.normal * scene.texels.epsilon_m;
    let sun = irradiance::sun_irradiance(
        scene.caster.as_ref(),
        origin,
        p.normal,
        &light.sun,
        options.sun_samples,
        seed,
        id,
    );
    let bounce = match (maps, direct) {
        (Some(m), Some(direct)) if options.bounces > 0 => {
            // First-order gather from the baked direct light, then the baked bounce for the rest.
            let e_sky_up = light.panorama.irradiance_on(Vec3::Y).map(|c| c as f32);
            let src = bounce::BounceSource {
                irradiance: direct,
                sky: Some((light, e_sky_up)),
            };
            let mut e = bounce::gather(
                scene,
                origin,
                p.normal,
                &src,
                options.bounce_samples,
                seed,
                id,
            );
            if options.bounces > 1 {
                let src2 = bounce::BounceSource {
                    irradiance: &m.bounce,
                    sky: None,
                };
                let e2 = bounce::gather(
                    scene,
                    origin,
                    p.normal,
                    &src2,
                    options.bounce_samples,
                    seed ^ 0x77,
                    id,
                );
                for c in 0..3 {
                    e[c] += e2[c];
                }
            }
            e
        }
        _ => [0.0; 3],
    };
    (sun, bounce)
}

/// How [`sample_points`] samples each point: batches of the options' sample counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSampling {
    /// Batches of the pilot (the fewest per point), from whose spread the number of batches
    /// the target needs is planned.
    pub min_batches: usize,
    /// Most batches per point.
    pub max_batches: usize,
    /// Stop once the standard error of the total is at most this fraction of it.
    pub target_rel_error: f64,
}

impl Default for PointSampling {
    /// A pilot of 16 batches (the variance from 15 degrees of freedom), then as many as the
    /// pilot says a standard error of 1 % of the total needs, at most 512 (`velum
    /// illuminance`'s 131 072 sky rays of 256-ray batches): of BENCHMARKS.md's 300 points
    /// under the velum, one whose pilot halves disagree about its open sky (so no open table)
    /// needs ≈ 430, the worst with the open table ≈ 200.
    fn default() -> Self {
        PointSampling {
            min_batches: 16,
            max_batches: 512,
            target_rel_error: 0.01,
        }
    }
}

/// One point's estimate from [`sample_points`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointEstimate {
    /// Sun, sky and bounce irradiance (linear RGB; Y in lux): the means over the batches.
    pub layers: [[f32; 3]; 3],
    /// Standard error of the total's luminance (lux): `s/√n` over the `n` batches' totals.
    pub std_error_lux: f64,
    /// Batches in the estimate.
    pub batches: usize,
    /// Batches of a first pilot that missed the target, discarded when its open sky became
    /// the open table (0 where the first pilot was kept).
    pub discarded_batches: usize,
}

impl PointEstimate {
    /// Luminance of sun + sky + bounce (lux).
    pub fn total_lux(&self) -> f64 {
        self.layers.iter().map(|l| f64::from(luminance(*l))).sum()
    }
}

/// The batches a plan takes beyond the pilot's `n (se/target)²`: the pilot's spread is itself
/// an estimate (±18 % in σ from 16 batches), and planning for the target exactly left a third
/// of the points that needed more than the pilot just over it.
const PLAN_MARGIN: f64 = 1.25;

/// Batches for a standard error of `target` given `se` over `n` batches: `n (se/target)²`
/// (`n σ²/n_needed = target²`) times [`PLAN_MARGIN`], at least `n` and at most `cap`.
fn plan(n: usize, se: f64, target: f64, cap: usize) -> usize {
    if se <= target {
        return n.min(cap);
    }
    let need = PLAN_MARGIN * n as f64 * (se / target).powi(2);
    if need.is_finite() {
        (need.ceil() as usize).clamp(n.min(cap), cap)
    } else {
        cap
    }
}

/// Plans after the pilot's, each from all the batches so far, for a point still short of its
/// target: the pilot's spread is a 15-degree-of-freedom estimate, and a heavy-tailed point's
/// (a sliver of bright sky hit now and then) is often low. Few, so that the stopping rests
/// little on the batches it stops on.
const REPLANS: usize = 2;

/// The share of the pilot's variance the sky's own must reach for the open table to be tried:
/// below it the noise is the bounce gathers', which the open table does not change, and a
/// second pilot would be spent for nothing.
const SKY_SHARE: f64 = 0.25;

/// The largest share of the pilot's open light that a table built from one half of the pilot
/// may miss of the other's ([`missed_by_open_table`]) for the open table to be used.
const MAX_MISSED: f64 = 0.05;

/// The cells either half of the pilot found open.
fn either(cells: &[Vec<f32>; 2]) -> Vec<bool> {
    cells[0]
        .iter()
        .zip(&cells[1])
        .map(|(a, b)| *a > 0.0 || *b > 0.0)
        .collect()
}

/// How much of the light one half of the pilot found lies outside the open table the other
/// half would build (its cells and those near them), as a share of that half's open light;
/// the mean of both ways. The open table draws all but an eighth of the rays; light outside it
/// is found only by the few others, each then carrying a large share of its batch, and a
/// pilot of 16 batches may see none of it: the estimate comes out low with a small stated
/// error (a thin band of sky round a low canopy's rim, which the pilot hits at a few
/// places only). Where the halves disagree, the open table is not used.
fn missed_by_open_table(cells: &[Vec<f32>; 2]) -> f64 {
    let missed = |from: &[f32], of: &[f32]| {
        let near = near_cells(&from.iter().map(|v| *v > 0.0).collect::<Vec<_>>());
        let total: f64 = of.iter().map(|v| f64::from(*v)).sum();
        let out: f64 = of
            .iter()
            .zip(&near)
            .filter(|(_, n)| !**n)
            .map(|(v, _)| f64::from(*v))
            .sum();
        if total > 0.0 { out / total } else { 1.0 }
    };
    0.5 * (missed(&cells[0], &cells[1]) + missed(&cells[1], &cells[0]))
}

/// Batches whose sky rays [`sample_points`] traces in one call (sorted by direction, so that
/// the BVH's 8-ray packets hold neighbouring rays): the answers are each ray's own, so the
/// batches stay independent.
const GROUP: usize = 16;

/// A thread's buffers for [`sample_points`], reused from point to point.
#[derive(Default)]
struct Scratch {
    dirs: Vec<Vec3>,
    hit: Vec<bool>,
    order: Vec<(u32, u32)>,
    sorted: Vec<Vec3>,
    sorted_hit: Vec<bool>,
    /// The pilot's open rays' shares of the estimate per guide cell: its first half's, its
    /// second half's.
    cells: [Vec<f32>; 2],
}

impl Scratch {
    /// Occlusion of `self.dirs` from `origin` into `self.hit`, traced in direction order.
    fn trace(&mut self, caster: &dyn crate::accel::RayCaster, origin: Vec3) {
        let n = self.dirs.len();
        // A 64 × 64 grid over the direction's x and z (y's sign apart): rays in one cell are
        // within a few degrees of one another.
        let key = |d: Vec3| {
            let q = |v: f32| ((v + 1.0) * 32.0).clamp(0.0, 63.0) as u32;
            (u32::from(d.y < 0.0) << 12) | (q(d.x) << 6) | q(d.z)
        };
        self.order.clear();
        self.order.extend(
            self.dirs
                .iter()
                .enumerate()
                .map(|(i, d)| (key(*d), i as u32)),
        );
        self.order.sort_unstable();
        self.sorted.clear();
        self.sorted
            .extend(self.order.iter().map(|(_, i)| self.dirs[*i as usize]));
        self.sorted_hit.clear();
        self.sorted_hit.resize(n, false);
        caster.occluded_from(origin, &self.sorted, f32::INFINITY, &mut self.sorted_hit);
        self.hit.clear();
        self.hit.resize(n, false);
        for ((_, i), h) in self.order.iter().zip(&self.sorted_hit) {
            self.hit[*i as usize] = *h;
        }
    }
}

/// Irradiance at points in independent batches of `options`' sample counts (module doc): per
/// point a pilot of `sampling.min_batches`; if its standard error is above
/// `sampling.target_rel_error` of the total and the sky is a good part of its spread
/// ([`SKY_SHARE`]), the pilot is discarded, its open sky cells
/// becoming the open table ([`super::sky_guide`]), and a fresh pilot of the new estimator
/// taken; then as many batches in all as the pilot's spread says the target needs (with a
/// margin), and, should the target still be missed, up to [`REPLANS`] times more as many as
/// all the batches say — at most `sampling.max_batches` in all, a discarded pilot included. The estimate and its
/// standard error are over the kept batches. `maps` as for [`irradiance_at_points`].
pub fn sample_points(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    sampling: &PointSampling,
    points: &[Point],
    maps: Option<&Lightmaps>,
) -> Vec<PointEstimate> {
    let direct = direct_total(maps);
    let sky_guide = SkyGuide::new(&light.panorama);
    let min = sampling.min_batches.max(2);
    let max = sampling.max_batches.max(min);
    let s = options.sky_samples;
    points
        .par_iter()
        .enumerate()
        .map_init(Scratch::default, |scratch, (k, p)| {
            let origin = p.position + p.normal * scene.texels.epsilon_m;
            let mut guide = sky_guide.for_normal(p.normal);
            // The cells the pilot's open sky rays reach, for the open table.
            for c in &mut scratch.cells {
                c.clear();
                c.resize(NormalGuide::no_cells().len(), 0.0);
            }
            let (mut restarted, mut spent) = (false, 0usize);
            let mut sum = [[0.0f64; 3]; 3];
            // Welford's running mean and squared deviations of the batches' total luminance.
            let (mut mean, mut m2) = (0.0f64, 0.0f64);
            // The same of the sky's part alone (whether the open table can help).
            let (mut sky_mean, mut sky_m2) = (0.0f64, 0.0f64);
            let mut n = 0usize;
            let se_of = |m2: f64, n: usize| (m2.max(0.0) / (n - 1).max(1) as f64 / n as f64).sqrt();
            // Until the pilot (the first `min` batches) is done, then as many as it says the
            // target needs: the decision rests on the pilot alone, so the later batches'
            // spread is not what stopped the sampling (stopping at the first batch whose
            // running error happens to be small reports errors too small); at most
            // `REPLANS` more plans, from all the batches, where one fell short. A pilot that misses the
            // target is discarded once, its open sky cells becoming the open table
            // (`sky_guide`), and a fresh pilot of the new estimator plans the rest.
            let (mut planned, mut replans) = (min, 0usize);
            loop {
                // The batches up to the next decision, their sky rays traced together.
                let cap = max - spent;
                let until = if n < min { min } else { planned.min(cap) };
                let group = until.saturating_sub(n).clamp(1, GROUP);
                scratch.dirs.clear();
                scratch.dirs.resize(group * s, Vec3::ZERO);
                for (j, dirs) in scratch.dirs.chunks_mut(s.max(1)).enumerate() {
                    let seed = batch_seed(options.seed, spent + n + j);
                    guided_sky_directions(p.normal, &guide, seed, point_id(k), dirs);
                }
                scratch.trace(scene.caster.as_ref(), origin);
                for j in 0..group {
                    let rays = j * s..(j + 1) * s;
                    let sky = guided_sky_sum(
                        p.normal,
                        &light.panorama,
                        &guide,
                        &scratch.dirs[rays.clone()],
                        &scratch.hit[rays],
                        (!restarted).then_some(&mut scratch.cells[usize::from(n >= min / 2)][..]),
                    );
                    let b = spent + n;
                    let (sun, bounce) =
                        sun_and_bounce(scene, light, options, p, k, b, maps, direct.as_deref());
                    let mut total = 0.0f64;
                    for (s, l) in sum.iter_mut().zip([sun, sky, bounce]) {
                        for c in 0..3 {
                            s[c] += f64::from(l[c]);
                        }
                        total += f64::from(luminance(l));
                    }
                    n += 1;
                    let delta = total - mean;
                    mean += delta / n as f64;
                    m2 += delta * (total - mean);
                    let y = f64::from(luminance(sky));
                    let delta = y - sky_mean;
                    sky_mean += delta / n as f64;
                    sky_m2 += delta * (y - sky_mean);
                }
                let target = sampling.target_rel_error * mean.abs();
                if n == min && !restarted {
                    let se = se_of(m2, n);
                    // Only where the sky is a good part of the spread (not a point whose
                    // bounce gathers are the noise) and there is room for two more pilots.
                    let sky_noisy = sky_m2 >= SKY_SHARE * m2;
                    if se > target
                        && sky_noisy
                        && max >= n + 2 * min
                        && missed_by_open_table(&scratch.cells) <= MAX_MISSED
                        && guide.restrict_to(&either(&scratch.cells))
                    {
                        (restarted, spent) = (true, n);
                        (sum, mean, m2, n) = ([[0.0; 3]; 3], 0.0, 0.0, 0);
                        continue;
                    }
                }
                if n == min {
                    planned = plan(n, se_of(m2, n), target, cap);
                }
                if n >= planned.min(cap) {
                    let se = se_of(m2, n);
                    if se > target && replans < REPLANS && n < cap {
                        replans += 1;
                        planned = plan(n, se, target, cap);
                        if planned > n {
                            continue;
                        }
                    }
                    break;
                }
            }
            PointEstimate {
                layers: sum.map(|l| l.map(|v| (v / n as f64) as f32)),
                std_error_lux: se_of(m2, n),
                batches: n,
                discarded_batches: spent,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::AtlasOptions;
    use crate::scene::generate::plane;

    /// The grouped, direction-sorted trace answers each ray as tracing it alone does: over a
    /// ground plane, exactly the rays below the horizon are blocked, wherever the sort puts
    /// them.
    #[test]
    fn sorted_group_trace_keeps_each_rays_answer() {
        let scene = BakeScene::new(&plane(20.0, 4), AtlasOptions::default()).unwrap();
        let dirs = (0..4096u64)
            .map(|k| {
                let (a, b) = crate::sampling::jitter(7, 1, k);
                let (z, phi) = (2.0 * a - 1.0, std::f32::consts::TAU * b);
                let r = (1.0 - z * z).max(0.0).sqrt();
                Vec3::new(r * phi.cos(), z, r * phi.sin())
            })
            .collect();
        let mut scratch = Scratch {
            dirs,
            ..Scratch::default()
        };
        let origin = Vec3::new(0.3, 0.01, -0.2);
        scratch.trace(scene.caster.as_ref(), origin);
        let mut alone = vec![false; scratch.dirs.len()];
        scene
            .caster
            .occluded_from(origin, &scratch.dirs, f32::INFINITY, &mut alone);
        assert_eq!(scratch.hit, alone);
        for (d, h) in scratch.dirs.iter().zip(&scratch.hit) {
            if d.y.abs() > 1e-3 {
                assert_eq!(*h, d.y < 0.0, "{d}");
            }
        }
    }
}
