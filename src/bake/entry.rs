//! The bakes a caller asks for: every layer ([`bake`], [`bake_with`] followed and cancellable
//! through [`Control`]), a mesh from scratch ([`bake_mesh`]), the sun layer alone for a new sun
//! ([`rebake_sun`], [`bake_sun`]), the bounce iterations alone ([`bake_bounces`]).

use std::time::Instant;

use super::atlas::AtlasOptions;
use super::error::BakeError;
use super::irradiance::SkyLight;
use super::layers::{
    Reuse, SkyLayer, SkyReuse, bounce_layers, bounce_layout_of, count, planned_units, sky_layer,
    sun_layer,
};
use super::lightmap_mesh::{LightmapMesh, lightmap_mesh};
use super::lightmaps::{BakeTimings, Lightmaps, direct_key};
use super::options::{BakeOptions, check};
use super::scene::BakeScene;
use crate::control::{Control, Tracker};
use crate::scene::Mesh;

/// The direct-sun layer alone (what a time change re-bakes).
pub fn bake_sun(scene: &BakeScene, light: &SkyLight, options: &BakeOptions) -> Vec<[f32; 3]> {
    let units = options.sun_samples.max(1) as u64 * scene.texels.texels.len() as u64;
    let tracker = Tracker::new(Control::default(), units);
    sun_layer(scene, light, options, &tracker, &|_| None)
        .map(|(image, _)| image)
        .unwrap_or_default()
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
    let tracker = Tracker::new(Control::default(), planned_units(scene, options, n));
    match bounce_layers(scene, layout.as_deref(), direct, light, options, &tracker) {
        Ok((total, runs)) => (total, runs.len()),
        Err(_) => (vec![[0.0; 3]; direct.len()], 0),
    }
}

/// Bakes every layer.
pub fn bake(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
) -> Result<Lightmaps, BakeError> {
    bake_with(scene, light, options, Control::default())
}

/// [`bake`], followed and cancellable through `control`: returns [`BakeError::Cancelled`]
/// soon after the flag is set (checked before every texel), with no layers.
pub fn bake_with(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    control: Control,
) -> Result<Lightmaps, BakeError> {
    bake_reusing(scene, light, options, control, &|_| None, &|_, _, _| None)
}

/// [`bake_with`], taking the texels' sun and sky values from `sun_reuse` and `sky_reuse`
/// where they have one (the rest traced as usual); the bounce layer is always gathered.
pub(super) fn bake_reusing(
    scene: &BakeScene,
    light: &SkyLight,
    options: &BakeOptions,
    control: Control,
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
    control: Control,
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
