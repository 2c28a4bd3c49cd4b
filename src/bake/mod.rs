//! Lightmaps: the UV atlas of the receivers ([`atlas`]), the texel setup ([`texels`]), direct
//! sun and sky irradiance ([`irradiance`]), diffuse bounces by gathering ([`bounce`]) on a
//! coarser texel layout ([`bounce_grid`]),
//! dilation ([`dilate`]), the files ([`output`]) and the `.glb` ([`glb`]) with the re-indexed
//! mesh's lightmap UVs ([`lightmap_mesh`]); [`bake_mesh`] does it all for a library caller. Layers are irradiance (linear RGB, Y in
//! lux): direct sun, direct sky, bounced, and their sum (docs/ARCHITECTURE.md, "Lighting terms").
//! [`BakeScene`] caches the atlas, texels, BVH and bounce layouts, so a sun-only re-bake
//! reuses them; a hypothesis that only adds parts is derived from its base's bake
//! ([`incremental`]).
//! Knows meshes, rays and the sky's light; nothing of the CLI or the studio.

pub mod atlas;
pub mod bounce;
pub mod bounce_grid;
pub mod control;
pub mod dilate;
pub mod glb;
pub mod incremental;
pub mod irradiance;
pub mod lightmap_mesh;
pub mod output;
pub mod sparse;
pub mod texels;

use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use control::Tracker;

pub use atlas::{Atlas, AtlasError, AtlasOptions};
pub use bounce_grid::{BounceLayout, SceneGeometry, TexelLayout};
pub use control::BakeControl;
pub use incremental::{Addition, HypothesisBake, NotDerivable, bake_hypothesis};
pub use irradiance::SkyLight;
pub use lightmap_mesh::{LightmapMesh, lightmap_mesh};
pub use sparse::Sparsity;
pub use texels::{Texel, TexelSetup};

use crate::accel::{AccelError, AccelKind, RayCaster, build, triangles_of};
use crate::color::luminance;
use crate::scene::{Mesh, Role};

/// Why a bake failed.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// Atlas.
    #[error(transparent)]
    Atlas(#[from] AtlasError),
    /// Ray casting.
    #[error(transparent)]
    Accel(#[from] AccelError),
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// The caller's cancel flag was set ([`BakeControl`]); nothing was produced.
    #[error("bake cancelled")]
    Cancelled,
}

/// Samples and bounces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BakeOptions {
    /// Stratified samples over the solar disc per texel.
    pub sun_samples: usize,
    /// Cosine-weighted sky rays per texel.
    pub sky_samples: usize,
    /// Gather rays per texel per bounce iteration.
    pub bounce_samples: usize,
    /// Largest number of bounce iterations (0: no bounce pass).
    pub bounces: usize,
    /// Stop iterating when an iteration adds less than this fraction of the total (luminance).
    pub tolerance: f32,
    /// Sample jitter seed.
    pub seed: u64,
    /// Sparse evaluation of the sky layer ([`sparse`]; stride 1: every texel).
    pub sky_sparsity: Sparsity,
    /// Sparse evaluation of each bounce iteration (on the bounce layout).
    pub bounce_sparsity: Sparsity,
    /// Texel density the bounce layer is gathered at, as a fraction of the lightmap's
    /// ([`bounce_grid`]; 1: at every lightmap texel; 1/3, the default: a third of the density,
    /// 1/9 of the gathers, transferred to the lightmap bilinearly within each chart).
    pub bounce_resolution: f32,
}

impl Default for BakeOptions {
    fn default() -> Self {
        BakeOptions {
            sun_samples: 64,
            sky_samples: 256,
            bounce_samples: 256,
            bounces: 1,
            tolerance: 1e-3,
            seed: 0x5EED_0001,
            sky_sparsity: Sparsity {
                stride: 2,
                tolerance: 0.1,
                noise: 2.0,
            },
            // Every texel of the coarse bounce layout: its charts are too small for the sparse
            // grid, which there costs more error than it saves (BENCHMARKS, 2026-12-13; at
            // full resolution, stride 4 was the default).
            bounce_sparsity: Sparsity {
                stride: 1,
                tolerance: 0.25,
                // Measured (BENCHMARKS, 2026-12-13): an allowance here costs the bounce layer
                // more error than the sky, whose interpolation error stays below its noise.
                noise: 0.0,
            },
            // A third of the density: 1/9 of the gathers (BENCHMARKS, 2026-12-13).
            bounce_resolution: 1.0 / 3.0,
        }
    }
}

/// Which triangles of `mesh` receive (their part's role).
fn receivers(mesh: &Mesh) -> Vec<bool> {
    mesh.triangles
        .iter()
        .map(|t| mesh.role(t[0] as usize) == Role::Receiver)
        .collect()
}

/// The geometry side of a bake, built once: ray caster, atlas, texels, per-triangle data.
pub struct BakeScene {
    /// Ray caster over every triangle (occluders and receivers).
    pub caster: Box<dyn RayCaster>,
    /// The atlas.
    pub atlas: Atlas,
    /// The texels.
    pub texels: TexelSetup,
    /// Oriented face normal per triangle.
    pub face_normals: Vec<Vec3>,
    /// Albedo per triangle.
    pub triangle_albedo: Vec<[f32; 3]>,
    /// Role per triangle.
    pub triangle_role: Vec<Role>,
    /// Chart per triangle (`u32::MAX` outside the atlas).
    pub chart_of_triangle: Vec<u32>,
    /// What the atlas and texels were made from (for the coarser bounce layouts).
    pub geometry: SceneGeometry,
    /// Bounce layouts made so far, by density fraction (built on first use, then reused).
    bounce_layouts: Mutex<Vec<(f32, Arc<BounceLayout>)>>,
}

impl BakeScene {
    /// Builds the caster, atlas and texels of `mesh`.
    pub fn new(mesh: &Mesh, atlas_options: AtlasOptions) -> Result<BakeScene, BakeError> {
        let atlas = atlas::build_atlas(
            &mesh.positions,
            &mesh.normals,
            &mesh.triangles,
            &receivers(mesh),
            atlas_options,
        )?;
        BakeScene::with_atlas(mesh, atlas)
    }

    /// Builds the caster and texels of `mesh` on a given `atlas` (one whose charts cover its
    /// receivers, e.g. [`atlas::extend_atlas`]'s): the scene a full bake on that layout uses.
    pub fn with_atlas(mesh: &Mesh, atlas: Atlas) -> Result<BakeScene, BakeError> {
        let receiver = receivers(mesh);
        let covered = atlas.triangle_uv.len() == mesh.triangles.len()
            && receiver
                .iter()
                .zip(&atlas.triangle_uv)
                .all(|(r, uv)| uv.is_some() == *r);
        if !covered {
            return Err(BakeError::Options(
                "the atlas was not made for this mesh (its charts do not cover exactly the receivers)"
                    .into(),
            ));
        }
        let eps = crate::prt::offset::epsilon_m(mesh);
        let texels =
            texels::rasterise(&atlas, &mesh.positions, &mesh.normals, &mesh.triangles, eps);
        BakeScene::assemble(mesh, atlas, texels, eps)
    }

    /// The scene of `mesh` from its atlas and texels: caster over every triangle, per-triangle
    /// data, the geometry the bounce layouts are made from.
    fn assemble(
        mesh: &Mesh,
        atlas: Atlas,
        texels: TexelSetup,
        epsilon_m: f32,
    ) -> Result<BakeScene, BakeError> {
        let caster = build(
            AccelKind::Bvh,
            triangles_of(&mesh.positions, &mesh.triangles)?,
        )?;
        let first = |t: &[u32; 3]| t[0] as usize;
        let triangle_role: Vec<Role> = mesh.triangles.iter().map(|t| mesh.role(first(t))).collect();
        let triangle_albedo = mesh
            .triangles
            .iter()
            .map(|t| mesh.albedo(first(t)))
            .collect();
        let face_normals = mesh
            .triangles
            .iter()
            .map(|t| atlas::face_normal(&mesh.positions, &mesh.normals, *t))
            .collect();
        let receiver: Vec<bool> = triangle_role.iter().map(|r| *r == Role::Receiver).collect();
        let chart_of_triangle = lightmap_mesh::chart_of_triangle(&atlas, mesh.triangles.len());
        let geometry = SceneGeometry {
            positions: mesh.positions.clone(),
            normals: mesh.normals.clone(),
            triangles: mesh.triangles.clone(),
            receiver,
            epsilon_m,
        };
        Ok(BakeScene {
            chart_of_triangle,
            geometry,
            bounce_layouts: Mutex::new(Vec::new()),
            caster,
            atlas,
            texels,
            face_normals,
            triangle_albedo,
            triangle_role,
        })
    }

    /// The layout the bounce layer is gathered on at `resolution` (a fraction of the atlas's
    /// texel density; [`bounce_grid`]): `None` at 1 or above (the lightmap's own texels).
    /// Made on first use and kept.
    pub fn bounce_layout(&self, resolution: f32) -> Result<Option<Arc<BounceLayout>>, BakeError> {
        if !(resolution > 0.0 && resolution.is_finite()) {
            return Err(BakeError::Options(format!(
                "bounce resolution {resolution}: expected a positive fraction of the texel density (1 or more: every lightmap texel)"
            )));
        }
        if resolution >= 1.0 {
            return Ok(None);
        }
        let mut cache = self
            .bounce_layouts
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some((_, l)) = cache.iter().find(|(r, _)| *r == resolution) {
            return Ok(Some(l.clone()));
        }
        let options = AtlasOptions {
            texels_per_m: self.atlas.options.texels_per_m * resolution,
            ..self.atlas.options
        };
        let layout = TexelLayout::new(&self.geometry, options)?;
        let taps = layout.fine_taps(&self.geometry, self.caster.as_ref(), &self.texels);
        let footprints = layout.footprints(&taps);
        let layout = Arc::new(BounceLayout {
            layout,
            taps,
            footprints,
        });
        cache.push((resolution, layout.clone()));
        Ok(Some(layout))
    }

    /// Atlas pixels covered by a texel.
    pub fn coverage(&self) -> Vec<bool> {
        self.texels
            .texel_of_pixel
            .iter()
            .map(|&t| t != u32::MAX)
            .collect()
    }
}

/// Baked layers, one RGB irradiance image per term, atlas-sized, dilated.
#[derive(Debug, Clone)]
pub struct Lightmaps {
    /// Width, texels.
    pub width: usize,
    /// Height, texels.
    pub height: usize,
    /// Direct sun.
    pub sun: Vec<[f32; 3]>,
    /// Direct sky.
    pub sky: Vec<[f32; 3]>,
    /// Bounced (indirect light of both).
    pub bounce: Vec<[f32; 3]>,
    /// Bounce iterations run.
    pub bounce_iterations: usize,
    /// Per texel (texel order): whether the sky layer traced it (the others were interpolated,
    /// [`sparse`]); empty when the sky layer was not baked. A derived bake reuses a texel's sky
    /// only where it was traced ([`incremental`]).
    pub sky_traced: Vec<bool>,
    /// Per texel, `⌈sky_samples / 64⌉` words: bit `i` set when the texel's sky ray `i` was
    /// blocked (traced texels only). A derived bake tests only the open rays, and only against
    /// the added parts.
    pub sky_blocked: Vec<u64>,
    /// What the sun and sky layers depend on besides the geometry ([`direct_key`]): a derived
    /// bake refuses a base baked under another light or with other samples. 0 after a sun-only
    /// re-bake (its layers are then of two lights).
    pub direct_key: u64,
    /// Wall time of each phase.
    pub timings: BakeTimings,
}

/// Wall seconds per phase of a bake (for reports and benchmarks).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BakeTimings {
    /// Sun layer.
    pub sun_s: f64,
    /// Sky layer.
    pub sky_s: f64,
    /// Texels whose sky was traced (the others interpolated, [`sparse`]).
    pub sky_texels_traced: usize,
    /// Texels whose sun value was taken from the base's bake instead of traced (a hypothesis
    /// derived from its base, [`incremental`]; 0 in a full bake). The rest were recomputed.
    pub sun_texels_reused: usize,
    /// Of the `sky_texels_traced`, those whose rays were answered from the base's bake (the
    /// base's blocked rays, the open ones tested against the added parts alone).
    pub sky_texels_reused: usize,
    /// Each bounce iteration.
    pub bounce_s: Vec<f64>,
    /// Texels traced in each bounce iteration.
    pub bounce_texels_traced: Vec<usize>,
}

impl Lightmaps {
    /// sun + sky + bounce.
    pub fn total(&self) -> Vec<[f32; 3]> {
        (0..self.sun.len())
            .map(|i| [0, 1, 2].map(|c| self.sun[i][c] + self.sky[i][c] + self.bounce[i][c]))
            .collect()
    }
}

/// Most samples per texel of any layer.
pub const MAX_SAMPLES: usize = 1 << 16;

/// Most bounce iterations.
pub const MAX_BOUNCES: usize = 64;

impl BakeOptions {
    /// Refuses options that give an all-zero or meaningless layer (no sky or bounce samples,
    /// a sparse stride of 0, a non-finite or negative noise allowance or tolerance) or an
    /// unbounded amount of work, naming the option and its value. `sun_samples` 0 is allowed:
    /// it leaves the sun out (a sky-only bake).
    pub fn check(&self) -> Result<(), BakeError> {
        for (name, n) in [
            ("sun_samples", self.sun_samples),
            ("sky_samples", self.sky_samples),
            ("bounce_samples", self.bounce_samples),
        ] {
            let needed = match name {
                "sun_samples" => false,
                "bounce_samples" => self.bounces > 0,
                _ => true,
            };
            if (needed && n == 0) || n > MAX_SAMPLES {
                return Err(BakeError::Options(format!(
                    "{name} {n}: expected 1 to {MAX_SAMPLES} samples per texel (0 gives an all-zero layer)"
                )));
            }
        }
        if self.bounces > MAX_BOUNCES {
            return Err(BakeError::Options(format!(
                "bounces {}: expected 0 to {MAX_BOUNCES}",
                self.bounces
            )));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(BakeError::Options(format!(
                "tolerance {}: expected a finite fraction ≥ 0",
                self.tolerance
            )));
        }
        for (name, sp) in [
            ("sky_sparsity", self.sky_sparsity),
            ("bounce_sparsity", self.bounce_sparsity),
        ] {
            if sp.stride == 0 || sp.stride > 64 {
                return Err(BakeError::Options(format!(
                    "{name} stride {}: expected 1 (every texel) to 64 texels",
                    sp.stride
                )));
            }
            if !(sp.noise.is_finite() && sp.noise >= 0.0) {
                return Err(BakeError::Options(format!(
                    "{name} noise {}: expected a finite allowance ≥ 0 (standard errors)",
                    sp.noise
                )));
            }
            if !(sp.tolerance.is_finite() && sp.tolerance >= 0.0) {
                return Err(BakeError::Options(format!(
                    "{name} tolerance {}: expected a finite fraction ≥ 0",
                    sp.tolerance
                )));
            }
        }
        if !(self.bounce_resolution.is_finite() && self.bounce_resolution > 0.0) {
            return Err(BakeError::Options(format!(
                "bounce resolution {}: expected a positive fraction of the texel density",
                self.bounce_resolution
            )));
        }
        Ok(())
    }
}

fn check(options: &BakeOptions) -> Result<(), BakeError> {
    options.check()
}

/// `f` per texel of a layout (sparsely), `units` rays per texel for the tracker: the values in
/// texel order and which texels ran `f` (the rest were interpolated). `Err(Cancelled)` when
/// the tracker's flag was set.
fn per_texel_values(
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
fn count(flags: &[bool]) -> usize {
    flags.iter().filter(|f| **f).count()
}

/// The atlas image of per-texel `values` of the scene's texels, dilated into the gutter.
fn to_image(scene: &BakeScene, values: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let mut image = vec![[0.0f32; 3]; scene.atlas.width * scene.atlas.height];
    for (t, v) in scene.texels.texels.iter().zip(values) {
        image[t.pixel as usize] = *v;
    }
    let padding = scene.atlas.options.padding.max(1) + 1;
    dilate::dilate(
        &mut image,
        &scene.coverage(),
        scene.atlas.width,
        scene.atlas.height,
        padding,
    );
    image
}

/// One layer: `f` per texel (sparsely), `units` rays per texel for the tracker; the image is
/// dilated. Also returns which texels ran `f` (the rest were interpolated).
/// `Err(Cancelled)` when the tracker's flag was set.
fn per_texel(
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
    tracker.layer_done(units * scene.texels.texels.len() as u64);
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
    sparsity: Sparsity,
    tracker: &Tracker,
    samples: usize,
    gather: impl Fn(Vec3, Vec3, usize, u64) -> [f32; 3] + Sync,
) -> Result<(Vec<[f32; 3]>, usize), BakeError> {
    let units = samples as u64;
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
    tracker.layer_done(units * layout.texels.texels.len() as u64);
    Ok((
        to_image(scene, &image_values),
        count(&traced) + extra.into_inner(),
    ))
}

/// Planned rays of a bake (the tracker's units): sun, sky and each bounce iteration (on
/// `bounce_texels` texels).
fn planned_units(scene: &BakeScene, options: &BakeOptions, bounce_texels: usize) -> u64 {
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
fn bounce_layout_of(
    scene: &BakeScene,
    options: &BakeOptions,
) -> Result<(Option<Arc<BounceLayout>>, usize), BakeError> {
    let layout = if options.bounces == 0 || options.bounce_samples == 0 {
        None
    } else {
        scene.bounce_layout(options.bounce_resolution)?
    };
    let n = layout
        .as_ref()
        .map_or(scene.texels.texels.len(), |l| l.layout.texels.texels.len());
    Ok((layout, n))
}

/// The direct-sun layer alone (what a time change re-bakes).
pub fn bake_sun(scene: &BakeScene, light: &SkyLight, options: &BakeOptions) -> Vec<[f32; 3]> {
    let units = options.sun_samples.max(1) as u64 * scene.texels.texels.len() as u64;
    let tracker = Tracker::new(BakeControl::default(), units);
    sun_layer(scene, light, options, &tracker, &|_| None)
        .map(|(image, _)| image)
        .unwrap_or_default()
}

/// Where a bake may take a texel's value instead of tracing it: `Some(value)` for texel `k`,
/// exactly what tracing it would give (a hypothesis derived from its base's bake,
/// [`incremental`]); a full bake reuses nothing.
type Reuse<'a> = &'a (dyn Fn(usize) -> Option<[f32; 3]> + Sync);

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
fn sun_layer(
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
            irradiance::sun_irradiance(
                scene.caster.as_ref(),
                t.origin,
                t.normal,
                &light.sun,
                options.sun_samples,
                options.seed,
                k,
            )
        }),
    )?;
    Ok((image, reused.into_inner()))
}

/// Where a sky pass may answer a texel's rays without casting them through the whole scene:
/// `Some(blocked)` for texel `k` with rays `dirs` from `origin`, exactly the scene caster's
/// answers (a hypothesis derived from its base: the base's answers, the open rays tested
/// against the added parts alone, [`incremental`]); a full bake answers none.
type SkyReuse<'a> = &'a (dyn Fn(usize, Vec3, &[Vec3]) -> Option<Vec<bool>> + Sync);

/// The sky layer of a bake.
struct SkyLayer {
    image: Vec<[f32; 3]>,
    /// Per texel: traced (else interpolated).
    traced: Vec<bool>,
    /// Per texel, `⌈samples / 64⌉` words of blocked-ray bits (traced texels only).
    blocked: Vec<u64>,
    /// Texels whose rays `reuse` answered.
    reused: usize,
}

/// The sky layer (sparsely): each traced texel's rays answered by `reuse` where it can, else
/// cast; which rays were blocked is kept ([`Lightmaps::sky_blocked`]).
fn sky_layer(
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
        tracker.layer_done(units * n as u64);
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
        crate::prt::sampling::cosine_directions(t.normal, options.seed, k as u64, &mut dirs);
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

/// A fingerprint of what the sun and sky layers depend on besides the geometry: the light
/// (sun and panorama) and the direct options (samples, seed, sky sparsity).
pub fn direct_key(light: &SkyLight, options: &BakeOptions) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let sun = &light.sun;
    let s = options.sky_sparsity;
    (
        options.sun_samples,
        options.sky_samples,
        options.seed,
        s.stride,
    )
        .hash(&mut h);
    for x in [s.tolerance, s.noise]
        .into_iter()
        .chain(sun.direction.to_array())
    {
        x.to_bits().hash(&mut h);
    }
    for x in [sun.angular_radius_rad, sun.solid_angle_sr, sun.limb.u]
        .into_iter()
        .chain(sun.radiance_rgb)
    {
        x.to_bits().hash(&mut h);
    }
    let p = &light.panorama;
    (p.width(), p.height()).hash(&mut h);
    for px in p.pixels() {
        px.map(f32::to_bits).hash(&mut h);
    }
    h.finish()
}

/// Bounce iterations over `direct` (sun + sky per pixel): returns the summed bounce layer
/// and the iterations run. `light` lets occluders reflect their direct light in iteration 1.
pub fn bake_bounces(
    scene: &BakeScene,
    direct: &[[f32; 3]],
    light: Option<&SkyLight>,
    options: &BakeOptions,
) -> (Vec<[f32; 3]>, usize) {
    let Ok((layout, n)) = bounce_layout_of(scene, options) else {
        return (vec![[0.0; 3]; direct.len()], 0);
    };
    let tracker = Tracker::new(BakeControl::default(), planned_units(scene, options, n));
    match bounce_layers(scene, layout.as_deref(), direct, light, options, &tracker) {
        Ok((total, runs)) => (total, runs.len()),
        Err(_) => (vec![[0.0; 3]; direct.len()], 0),
    }
}

/// One bounce iteration's wall seconds and traced texels.
type IterationStats = (f64, usize);

/// The bounce iterations: summed layer, and each iteration's wall seconds and traced texels.
fn bounce_layers(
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

/// Bakes every layer.
pub fn bake(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
) -> Result<Lightmaps, BakeError> {
    bake_with(scene, light, options, BakeControl::default())
}

/// [`bake`], followed and cancellable through `control`: returns [`BakeError::Cancelled`]
/// soon after the flag is set (checked before every texel), with no layers.
pub fn bake_with(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    control: BakeControl,
) -> Result<Lightmaps, BakeError> {
    bake_reusing(scene, light, options, control, &|_| None, &|_, _, _| None)
}

/// [`bake_with`], taking the texels' sun and sky values from `sun_reuse` and `sky_reuse`
/// where they have one (the rest traced as usual); the bounce layer is always gathered.
fn bake_reusing(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    control: BakeControl,
    sun_reuse: Reuse,
    sky_reuse: SkyReuse,
) -> Result<Lightmaps, BakeError> {
    check(options)?;
    let (layout, bounce_texels) = bounce_layout_of(scene, options)?;
    let tracker = Tracker::new(control, planned_units(scene, options, bounce_texels));
    let start = Instant::now();
    let (sun, sun_reused) = sun_layer(scene, light, options, &tracker, sun_reuse)?;
    let sun_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let SkyLayer {
        image: sky,
        traced: sky_traced,
        blocked: sky_blocked,
        reused: sky_reused,
    } = sky_layer(scene, light, options, &tracker, sky_reuse)?;
    let sky_s = start.elapsed().as_secs_f64();
    let direct: Vec<[f32; 3]> = sun
        .iter()
        .zip(&sky)
        .map(|(a, b)| [a[0] + b[0], a[1] + b[1], a[2] + b[2]])
        .collect();
    let (bounce, runs) = bounce_layers(
        scene,
        layout.as_deref(),
        &direct,
        Some(light),
        options,
        &tracker,
    )?;
    tracker.finish();
    Ok(Lightmaps {
        width: scene.atlas.width,
        height: scene.atlas.height,
        sun,
        sky,
        bounce,
        bounce_iterations: runs.len(),
        timings: BakeTimings {
            sun_s,
            sky_s,
            sky_texels_traced: count(&sky_traced),
            sun_texels_reused: sun_reused,
            sky_texels_reused: sky_reused,
            bounce_s: runs.iter().map(|r| r.0).collect(),
            bounce_texels_traced: runs.iter().map(|r| r.1).collect(),
        },
        sky_traced,
        sky_blocked,
        direct_key: direct_key(light, options),
    })
}

/// A baked mesh: the geometry (kept for sun-only re-bakes), the mesh re-indexed with its
/// per-vertex lightmap UVs (TEXCOORD_1), and the layers (`maps.width × maps.height`).
pub struct MeshBake {
    /// Caster, atlas and texels.
    pub scene: BakeScene,
    /// Vertices with `uv1`.
    pub mesh: LightmapMesh,
    /// Sun, sky and bounce irradiance layers, atlas-sized.
    pub maps: Lightmaps,
}

/// Bakes `mesh` under `light`: atlas, texels, layers, and the re-indexed mesh with its UVs.
pub fn bake_mesh(
    mesh: &Mesh,
    atlas_options: AtlasOptions,
    light: &SkyLight,
    options: &BakeOptions,
) -> Result<MeshBake, BakeError> {
    let scene = BakeScene::new(mesh, atlas_options)?;
    let maps = bake(&scene, light, options)?;
    let mesh = lightmap_mesh(mesh, &scene.atlas);
    Ok(MeshBake { scene, mesh, maps })
}

/// Re-bakes only the sun layer of `maps` for a new sun (time change), reusing the scene's
/// atlas, texels and BVH. The bounce layer keeps the old sun's indirect light.
pub fn rebake_sun(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    maps: &mut Lightmaps,
) {
    let start = Instant::now();
    maps.sun = bake_sun(scene, light, options);
    maps.timings.sun_s = start.elapsed().as_secs_f64();
    // Its sun and sky layers are now of two lights: no longer a base to derive from.
    maps.direct_key = 0;
}

/// [`rebake_sun`], followed and cancellable through `control`; `maps` is left as it was when
/// cancelled.
pub fn rebake_sun_with(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    maps: &mut Lightmaps,
    control: BakeControl,
) -> Result<(), BakeError> {
    check(options)?;
    let units = options.sun_samples.max(1) as u64 * scene.texels.texels.len() as u64;
    let tracker = Tracker::new(control, units);
    let start = Instant::now();
    maps.sun = sun_layer(scene, light, options, &tracker, &|_| None)?.0;
    maps.timings.sun_s = start.elapsed().as_secs_f64();
    maps.direct_key = 0;
    tracker.finish();
    Ok(())
}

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
    let eps = scene.texels.epsilon_m;
    let direct_total = maps.map(|m| {
        (0..m.sun.len())
            .map(|i| [0, 1, 2].map(|c| m.sun[i][c] + m.sky[i][c]))
            .collect::<Vec<_>>()
    });
    points
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let id = k as u64 | (1u64 << 40);
            let origin = p.position + p.normal * eps;
            let sun = irradiance::sun_irradiance(
                scene.caster.as_ref(),
                origin,
                p.normal,
                &light.sun,
                options.sun_samples,
                options.seed,
                id,
            );
            let sky = irradiance::sky_irradiance(
                scene.caster.as_ref(),
                origin,
                p.normal,
                &light.panorama,
                options.sky_samples,
                options.seed,
                id,
            );
            let bounce = match (maps, &direct_total) {
                (Some(m), Some(direct)) if options.bounces > 0 => {
                    // First-order gather from the baked direct light, then the baked bounce for the rest.
                    let e_sky_up = light.panorama.irradiance_on(Vec3::Y).map(|c| c as f32);
                    let src = bounce::BounceSource {
                        irradiance: direct,
                        sky: Some((light, e_sky_up)),
                    };
                    let mut b = bounce::gather(
                        scene,
                        origin,
                        p.normal,
                        &src,
                        options.bounce_samples,
                        options.seed,
                        id,
                    );
                    if options.bounces > 1 {
                        let src2 = bounce::BounceSource {
                            irradiance: &m.bounce,
                            sky: None,
                        };
                        let b2 = bounce::gather(
                            scene,
                            origin,
                            p.normal,
                            &src2,
                            options.bounce_samples,
                            options.seed ^ 0x77,
                            id,
                        );
                        for c in 0..3 {
                            b[c] += b2[c];
                        }
                    }
                    b
                }
                _ => [0.0; 3],
            };
            [sun, sky, bounce]
        })
        .collect()
}
