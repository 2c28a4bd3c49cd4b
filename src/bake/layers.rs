//! The layer passes of a bake: a value per texel (sparsely, [`super::sparse`]) followed and
//! cancelled through the tracker ([`crate::control::Tracker`]), dilated into the atlas image;
//! the sun layer, the sky layer (keeping which rays were blocked), and the bounce iterations on
//! the coarser bounce layout ([`super::bounce_grid`]) or through the irradiance cache
//! ([`super::bounce_cache`]). Each may take a texel's value from a
//! base's bake instead of tracing it ([`super::incremental`]).

use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::atlas::Atlas;
use super::bounce_cache::BounceCache;
use super::bounce_grid::{self, BounceLayout};
use super::error::BakeError;
use super::irradiance::{self, SkyLight};
use super::options::BakeOptions;
use super::scene::BakeScene;
use super::sparse::{self, Sparsity};
use super::texels::{Texel, TexelSetup, footprint_origins};
use super::{bounce, dilate};
use crate::color::luminance;
use crate::control::Tracker;

/// `f` per texel of a layout (sparsely), `units` rays per texel for the tracker: the values in
/// texel order and which texels ran `f` (the rest were interpolated). `Err(Cancelled)` when
/// the tracker's flag was set.
pub(super) fn per_texel_values(
    texels: &TexelSetup,
    atlas: &Atlas,
    chart_of_triangle: &[u32],
    sparsity: Sparsity,
    tracker: &Tracker,
    units: u64,
    f: impl Fn(&Texel, u64) -> [f32; 3] + Sync,
) -> Result<(Vec<[f32; 3]>, Vec<bool>), BakeError> {
    use std::sync::atomic::{AtomicBool, Ordering};
    if tracker.cancelled() {
        return Err(BakeError::Cancelled);
    }
    let traced: Vec<AtomicBool> = (0..texels.texels.len())
        .map(|_| AtomicBool::new(false))
        .collect();
    let values = sparse::per_texel_sparse(
        texels,
        atlas.width,
        atlas.height,
        chart_of_triangle,
        sparsity,
        units as usize,
        |t, k| {
            if tracker.cancelled() {
                return [0.0; 3];
            }
            let v = f(t, k);
            tracker.add(units);
            traced[k as usize].store(true, Ordering::Relaxed);
            v
        },
    );
    if tracker.cancelled() {
        return Err(BakeError::Cancelled);
    }
    Ok((
        values,
        traced.into_iter().map(AtomicBool::into_inner).collect(),
    ))
}

/// How many are set.
pub(super) fn count(flags: &[bool]) -> usize {
    flags.iter().filter(|f| **f).count()
}

/// The atlas image of per-texel `values` of the scene's texels, dilated into the gutter.
pub(super) fn to_image(scene: &BakeScene, values: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let mut image = vec![[0.0f32; 3]; scene.atlas.width * scene.atlas.height];
    for (t, v) in scene.texels.texels.iter().zip(values) {
        image[t.pixel as usize] = *v;
    }
    // Invalid texels from their valid neighbours on the same side, then the gutter.
    scene.fill.apply(&mut image);
    let padding = scene.atlas.options.padding.max(1) + 1;
    dilate::dilate(
        &mut image,
        &scene.coverage(),
        &scene.chart_of_pixel,
        scene.atlas.width,
        scene.atlas.height,
        padding,
    );
    image
}

/// One layer: `f` per texel (sparsely), `units` rays per texel for the tracker; the image is
/// dilated. Also returns which texels ran `f` (the rest were interpolated).
/// `Err(Cancelled)` when the tracker's flag was set.
pub(super) fn per_texel(
    scene: &BakeScene,
    sparsity: Sparsity,
    tracker: &Tracker,
    units: u64,
    f: impl Fn(&Texel, u64) -> [f32; 3] + Sync,
) -> Result<(Vec<[f32; 3]>, Vec<bool>), BakeError> {
    let (values, traced) = per_texel_values(
        &scene.texels,
        &scene.atlas,
        &scene.chart_of_triangle,
        sparsity,
        tracker,
        units,
        f,
    )?;
    tracker.phase_done(units * scene.texels.texels.len() as u64);
    Ok((to_image(scene, &values), traced))
}

/// One bounce layer (atlas image) of `gather(origin, normal, samples, id)`: on the coarse
/// texels of `coarse`, each the mean over its footprint's lightmap texels (the samples shared out
/// among their origins), then interpolated back to every lightmap texel (a texel the coarse
/// layout does not cover gathers itself); or on the scene's own texels when `coarse` is `None`.
/// Also returns the texels (coarse, or lightmap) gathered for.
fn bounce_layer(
    scene: &BakeScene,
    coarse: Option<&BounceLayout>,
    cache: Option<&BounceCache>,
    sparsity: Sparsity,
    tracker: &Tracker,
    samples: usize,
    gather: impl Fn(Vec3, Vec3, usize, u64) -> [f32; 3] + Sync,
) -> Result<(Vec<[f32; 3]>, usize), BakeError> {
    let units = samples as u64;
    if let (None, Some(cache)) = (coarse, cache) {
        return cached_bounce_layer(scene, cache, tracker, samples, gather);
    }
    let Some(BounceLayout {
        layout,
        taps,
        footprints,
    }) = coarse
    else {
        let (image, traced) = per_texel(scene, sparsity, tracker, units, |t, k| {
            gather(t.origin, t.normal, samples, k)
        })?;
        return Ok((image, count(&traced)));
    };
    let fine = &scene.texels.texels;
    let (values, traced) = per_texel_values(
        &layout.texels,
        &layout.atlas,
        &layout.chart_of_triangle,
        sparsity,
        tracker,
        units,
        |t, c| {
            let members = footprints.of(c as usize);
            if members.is_empty() {
                return gather(t.origin, t.normal, samples, c | (1 << 42));
            }
            let mut sum = [0.0f32; 3];
            for (i, &f) in members.iter().enumerate() {
                let n = bounce_grid::share(samples, members.len(), i);
                if n == 0 {
                    continue;
                }
                let o = &fine[f as usize];
                let v = gather(o.origin, o.normal, n, u64::from(f));
                for ch in 0..3 {
                    sum[ch] += v[ch] * n as f32;
                }
            }
            sum.map(|s| s / samples as f32)
        },
    )?;
    let extra = std::sync::atomic::AtomicUsize::new(0);
    let image_values: Vec<[f32; 3]> = fine
        .par_iter()
        .enumerate()
        .map(|(k, t)| {
            taps.sample(k, &values).unwrap_or_else(|| {
                extra.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                gather(t.origin, t.normal, samples, k as u64 | (1 << 41))
            })
        })
        .collect();
    if tracker.cancelled() {
        return Err(BakeError::Cancelled);
    }
    tracker.phase_done(units * layout.texels.texels.len() as u64);
    Ok((
        to_image(scene, &image_values),
        count(&traced) + extra.into_inner(),
    ))
}

/// [`bounce_layer`] through the irradiance cache: gathered at the records, each texel the
/// weighted mean of its taps (a texel without taps gathers for itself; an invalid one is filled
/// afterwards, [`to_image`]).
fn cached_bounce_layer(
    scene: &BakeScene,
    cache: &BounceCache,
    tracker: &Tracker,
    samples: usize,
    gather: impl Fn(Vec3, Vec3, usize, u64) -> [f32; 3] + Sync,
) -> Result<(Vec<[f32; 3]>, usize), BakeError> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let units = samples as u64;
    let fine = &scene.texels.texels;
    if tracker.cancelled() {
        return Err(BakeError::Cancelled);
    }
    let values: Vec<[f32; 3]> = cache
        .records
        .par_iter()
        .map(|&k| {
            if tracker.cancelled() {
                return [0.0; 3];
            }
            let t = &fine[k as usize];
            let v = gather(t.origin, t.normal, samples, u64::from(k));
            tracker.add(units);
            v
        })
        .collect();
    let extra = AtomicUsize::new(0);
    let image_values: Vec<[f32; 3]> = fine
        .par_iter()
        .enumerate()
        .map(|(k, t)| {
            if !scene.texel_valid[k] {
                return [0.0; 3];
            }
            cache.sample(k, &values).unwrap_or_else(|| {
                extra.fetch_add(1, Ordering::Relaxed);
                gather(t.origin, t.normal, samples, k as u64)
            })
        })
        .collect();
    if tracker.cancelled() {
        return Err(BakeError::Cancelled);
    }
    tracker.phase_done(units * cache.records.len() as u64);
    Ok((
        to_image(scene, &image_values),
        cache.records.len() + extra.into_inner(),
    ))
}

/// The irradiance cache a bake's bounce gathers through: where it gathers at every lightmap
/// texel (no coarse layout) and the options ask for records.
pub(super) fn bounce_cache_of(
    scene: &BakeScene,
    options: &BakeOptions,
) -> Option<Arc<BounceCache>> {
    if options.bounces == 0 || options.bounce_samples == 0 || options.bounce_resolution < 1.0 {
        return None;
    }
    scene.bounce_cache(options.bounce_record_spacing)
}

/// Planned rays of a bake (the tracker's units): sun, sky and each bounce iteration (on
/// `bounce_texels` texels).
pub(super) fn planned_units(scene: &BakeScene, options: &BakeOptions, bounce_texels: usize) -> u64 {
    let bounces = if options.bounce_samples == 0 {
        0
    } else {
        options.bounces
    };
    let direct = options.sun_samples.max(1) + options.sky_samples.max(1);
    (direct * scene.texels.texels.len() + bounces * options.bounce_samples * bounce_texels) as u64
}

/// The bounce layout of `options` (none when bounces are off or at full resolution) and the
/// number of texels each bounce iteration gathers at.
pub(super) fn bounce_layout_of(
    scene: &BakeScene,
    options: &BakeOptions,
) -> Result<(Option<Arc<BounceLayout>>, usize), BakeError> {
    let layout = if options.bounces == 0 || options.bounce_samples == 0 {
        None
    } else {
        scene.bounce_layout(options.bounce_resolution)?
    };
    let n = match (&layout, bounce_cache_of(scene, options)) {
        (Some(l), _) => l.layout.texels.texels.len(),
        (None, Some(c)) => c.records.len(),
        (None, None) => scene.texels.texels.len(),
    };
    Ok((layout, n))
}

/// Where a bake may take a texel's value instead of tracing it: `Some(value)` for texel `k`,
/// exactly what tracing it would give (a hypothesis derived from its base's bake,
/// [`super::incremental`]); a full bake reuses nothing.
pub(super) type Reuse<'a> = &'a (dyn Fn(usize) -> Option<[f32; 3]> + Sync);

/// `f`, or the reused value where `reuse` has one; counts the reused texels in `reused`.
fn or_reused<'a>(
    reuse: Reuse<'a>,
    reused: &'a std::sync::atomic::AtomicUsize,
    f: impl Fn(&Texel, u64) -> [f32; 3] + Sync + 'a,
) -> impl Fn(&Texel, u64) -> [f32; 3] + Sync + 'a {
    move |t, k| match reuse(k as usize) {
        Some(v) => {
            reused.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            v
        }
        None => f(t, k),
    }
}

/// The sun layer (every texel, or its reused value): the image and the texels reused.
pub(super) fn sun_layer(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    tracker: &Tracker,
    reuse: Reuse,
) -> Result<(Vec<[f32; 3]>, usize), BakeError> {
    let dense = Sparsity {
        stride: 1,
        tolerance: 0.0,
        noise: 0.0,
    };
    let units = options.sun_samples.max(1) as u64;
    let reused = std::sync::atomic::AtomicUsize::new(0);
    let (image, _) = per_texel(
        scene,
        dense,
        tracker,
        units,
        or_reused(reuse, &reused, |t, k| {
            let n = options.sun_footprint.max(1);
            if n == 1 {
                return irradiance::sun_irradiance(
                    scene.caster.as_ref(),
                    t.origin,
                    t.normal,
                    &light.sun,
                    options.sun_samples,
                    options.seed,
                    k,
                );
            }
            let g = &scene.geometry;
            let origins =
                footprint_origins(t, &scene.atlas, &g.positions, &g.triangles, g.epsilon_m, n);
            let per = options.sun_samples.div_ceil(origins.len()).max(1);
            let mut sum = [0.0f32; 3];
            for (i, o) in origins.iter().enumerate() {
                let e = irradiance::sun_irradiance(
                    scene.caster.as_ref(),
                    *o,
                    t.normal,
                    &light.sun,
                    per,
                    options.seed,
                    k * origins.len() as u64 + i as u64,
                );
                for c in 0..3 {
                    sum[c] += e[c];
                }
            }
            sum.map(|s| s / origins.len() as f32)
        }),
    )?;
    Ok((image, reused.into_inner()))
}

/// Where a sky pass may answer a texel's rays without casting them through the whole scene:
/// `Some(blocked)` for texel `k` with rays `dirs` from `origin`, exactly the scene caster's
/// answers (a hypothesis derived from its base: the base's answers, the open rays tested
/// against the added parts alone, [`super::incremental`]); a full bake answers none.
pub(super) type SkyReuse<'a> = &'a (dyn Fn(usize, Vec3, &[Vec3]) -> Option<Vec<bool>> + Sync);

/// The sky layer of a bake.
pub(super) struct SkyLayer {
    pub(super) image: Vec<[f32; 3]>,
    /// Per texel: traced (else interpolated).
    pub(super) traced: Vec<bool>,
    /// Per texel, `⌈samples / 64⌉ words of blocked-ray bits (traced texels only).
    pub(super) blocked: Vec<u64>,
    /// Texels whose rays `reuse` answered.
    pub(super) reused: usize,
}

/// The sky layer (sparsely): each traced texel's rays answered by `reuse` where it can, else
/// cast; which rays were blocked is kept ([`super::Lightmaps::sky_blocked`]).
pub(super) fn sky_layer(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    tracker: &Tracker,
    reuse: SkyReuse,
) -> Result<SkyLayer, BakeError> {
    use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
    let (samples, n) = (options.sky_samples, scene.texels.texels.len());
    let units = samples.max(1) as u64;
    if samples == 0 {
        // No sky term (e.g. a sun-only bake): nothing to trace or dilate.
        tracker.phase_done(units * n as u64);
        return Ok(SkyLayer {
            image: vec![[0.0f32; 3]; scene.atlas.width * scene.atlas.height],
            traced: Vec::new(),
            blocked: Vec::new(),
            reused: 0,
        });
    }
    let words = samples.div_ceil(64);
    let blocked: Vec<AtomicU64> = (0..n * words).map(|_| AtomicU64::new(0)).collect();
    let reused = AtomicUsize::new(0);
    let (image, traced) = per_texel(scene, options.sky_sparsity, tracker, units, |t, k| {
        let k = k as usize;
        let mut dirs = vec![Vec3::ZERO; samples];
        crate::sampling::cosine_directions(t.normal, options.seed, k as u64, &mut dirs);
        let hit = match reuse(k, t.origin, &dirs) {
            Some(hit) => {
                reused.fetch_add(1, Ordering::Relaxed);
                hit
            }
            None => {
                let mut hit = vec![false; samples];
                scene
                    .caster
                    .occluded_from(t.origin, &dirs, f32::INFINITY, &mut hit);
                hit
            }
        };
        for (i, _) in hit.iter().enumerate().filter(|(_, h)| **h) {
            blocked[k * words + i / 64].fetch_or(1 << (i % 64), Ordering::Relaxed);
        }
        irradiance::sky_sum(&light.panorama, &dirs, &hit)
    })?;
    Ok(SkyLayer {
        image,
        traced,
        blocked: blocked.into_iter().map(AtomicU64::into_inner).collect(),
        reused: reused.into_inner(),
    })
}

/// One bounce iteration's wall seconds and traced texels.
pub(super) type IterationStats = (f64, usize);

/// The bounce iterations: summed layer, and each iteration's wall seconds and traced texels.
pub(super) fn bounce_layers(
    scene: &BakeScene,
    layout: Option<&BounceLayout>,
    direct: &[[f32; 3]],
    light: Option<&SkyLight>,
    options: &BakeOptions,
    tracker: &Tracker,
) -> Result<(Vec<[f32; 3]>, Vec<IterationStats>), BakeError> {
    let mut total = vec![[0.0f32; 3]; direct.len()];
    let mut times = Vec::new();
    if options.bounces == 0 || options.bounce_samples == 0 {
        return Ok((total, times));
    }
    let e_sky_up = light
        .map(|l| l.panorama.irradiance_on(Vec3::Y).map(|c| c as f32))
        .unwrap_or([0.0; 3]);
    let cache = bounce_cache_of(scene, options);
    let mut previous = direct.to_vec();
    for it in 0..options.bounces {
        let start = Instant::now();
        let source = bounce::BounceSource {
            irradiance: &previous,
            sky: if it == 0 {
                light.map(|l| (l, e_sky_up))
            } else {
                None
            },
        };
        let seed = options.seed.wrapping_add(it as u64 * 0x9E37);
        let (next, traced) = bounce_layer(
            scene,
            layout,
            cache.as_deref(),
            options.bounce_sparsity,
            tracker,
            options.bounce_samples,
            |origin, normal, n, k| bounce::gather(scene, origin, normal, &source, n, seed, k),
        )?;
        times.push((start.elapsed().as_secs_f64(), traced));
        let (mut added, mut sum) = (0.0f64, 0.0f64);
        for i in 0..total.len() {
            for c in 0..3 {
                total[i][c] += next[i][c];
            }
            added += f64::from(luminance(next[i]));
            sum += f64::from(luminance(total[i])) + f64::from(luminance(direct[i]));
        }
        previous = next;
        if sum <= 0.0 || added <= f64::from(options.tolerance) * sum {
            break;
        }
    }
    Ok((total, times))
}
