//! [`BakeScene`], the geometry side of a bake built once and kept: ray caster, atlas, texels,
//! per-triangle data, and the coarser bounce layouts made on first use — so a sun-only re-bake
//! and a derived hypothesis ([`super::incremental`]) reuse them.

use std::sync::{Arc, Mutex};

use glam::Vec3;

use super::atlas::{self, Atlas, AtlasOptions};
use super::bounce_cache::BounceCache;
use super::bounce_grid::{BounceLayout, SceneGeometry, TexelLayout};
use super::dilate;
use super::error::BakeError;
use super::fill::FillPlan;
use super::lightmap_mesh;
use super::texels::{self, TexelSetup};
use crate::accel::{AccelKind, RayCaster, build, triangles_of};
use crate::scene::{Mesh, Role};

/// The share of the texel density an occluder's charts get: occluders (the ground, the hill,
/// masts) are lightmapped too, since an export lights every visible surface from its lightmap,
/// but they are large and seen from afar, so a quarter of the receivers' density (1/16 of the
/// texels per m²) keeps the bake's time near a receivers-only bake's.
pub const OCCLUDER_DENSITY: f32 = 0.25;

/// Each triangle's share of the texel density (by its part's role): 1 for receivers,
/// [`OCCLUDER_DENSITY`] for occluders. Every triangle is charted and baked.
pub fn chart_density(mesh: &Mesh) -> Vec<f32> {
    mesh.triangles
        .iter()
        .map(|t| match mesh.role(t[0] as usize) {
            Role::Receiver => 1.0,
            Role::Occluder => OCCLUDER_DENSITY,
        })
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
    /// Per texel: whether its origin is outside the geometry ([`texel_validity`]); the layers
    /// of an invalid texel are filled from its valid neighbours on the same side ([`Self::fill`]).
    pub texel_valid: Vec<bool>,
    /// How the invalid texels are filled ([`FillPlan`]: same chart, no wall between).
    pub fill: FillPlan,
    /// The chart whose rectangle holds each atlas pixel (the gutter's dilation stays in it).
    pub chart_of_pixel: Vec<u32>,
    /// Diffuse transmittance per triangle of a thin part ([`Mesh::thin_parts`]), `None` for
    /// solid ones.
    pub triangle_thin: Vec<Option<f32>>,
    /// Chart per triangle (`u32::MAX` outside the atlas).
    pub chart_of_triangle: Vec<u32>,
    /// What the atlas and texels were made from (for the coarser bounce layouts).
    pub geometry: SceneGeometry,
    /// Bounce layouts made so far, by density fraction (built on first use, then reused).
    bounce_layouts: Mutex<Vec<(f32, Arc<BounceLayout>)>>,
    /// Bounce caches made so far, by record spacing in texels (built on first use).
    bounce_caches: Mutex<Vec<(f32, Arc<BounceCache>)>>,
}

impl BakeScene {
    /// Builds the caster, atlas and texels of `mesh`.
    pub fn new(mesh: &Mesh, atlas_options: AtlasOptions) -> Result<BakeScene, BakeError> {
        let atlas = atlas::build_atlas(
            &mesh.positions,
            &mesh.normals,
            &mesh.triangles,
            &chart_density(mesh),
            atlas_options,
        )?;
        BakeScene::with_atlas(mesh, atlas)
    }

    /// Builds the caster and texels of `mesh` on a given `atlas` (one whose charts cover every
    /// triangle, e.g. [`atlas::extend_atlas`]'s): the scene a full bake on that layout uses.
    pub fn with_atlas(mesh: &Mesh, atlas: Atlas) -> Result<BakeScene, BakeError> {
        let covered = atlas.triangle_uv.len() == mesh.triangles.len()
            && atlas.triangle_uv.iter().all(Option::is_some);
        if !covered {
            return Err(BakeError::Options(
                "the atlas was not made for this mesh (its charts do not cover every triangle)"
                    .into(),
            ));
        }
        let eps = crate::offset::epsilon_m(mesh);
        let texels =
            texels::rasterise(&atlas, &mesh.positions, &mesh.normals, &mesh.triangles, eps);
        BakeScene::assemble(mesh, atlas, texels, eps)
    }

    /// The scene of `mesh` from its atlas and texels: caster over every triangle, per-triangle
    /// data, the geometry the bounce layouts are made from.
    pub(super) fn assemble(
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
        let triangle_thin: Vec<Option<f32>> =
            mesh.triangles.iter().map(|t| mesh.thin(first(t))).collect();
        let face_normals: Vec<Vec3> = mesh
            .triangles
            .iter()
            .map(|t| atlas::face_normal(&mesh.positions, &mesh.normals, *t))
            .collect();
        let density = chart_density(mesh);
        let chart_of_triangle = lightmap_mesh::chart_of_triangle(&atlas, mesh.triangles.len());
        let texel_valid = texel_validity(caster.as_ref(), &texels, &face_normals, &triangle_thin);
        let chart_of_pixel = dilate::chart_of_pixel(&atlas);
        let fill = FillPlan::new(
            &texels,
            &texel_valid,
            &chart_of_pixel,
            atlas.width,
            atlas.height,
            caster.as_ref(),
        );
        let geometry = SceneGeometry {
            positions: mesh.positions.clone(),
            normals: mesh.normals.clone(),
            triangles: mesh.triangles.clone(),
            density,
            epsilon_m,
        };
        Ok(BakeScene {
            chart_of_triangle,
            geometry,
            bounce_layouts: Mutex::new(Vec::new()),
            bounce_caches: Mutex::new(Vec::new()),
            caster,
            atlas,
            texels,
            face_normals,
            triangle_albedo,
            triangle_role,
            triangle_thin,
            texel_valid,
            fill,
            chart_of_pixel,
        })
    }

    /// The layout the bounce layer is gathered on at `resolution` (a fraction of the atlas's
    /// texel density; [`super::bounce_grid`]): `None` at 1 or above (the lightmap's own texels).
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

    /// The irradiance cache of the bounce gather with records `spacing` texels apart
    /// ([`super::bounce_cache`]): `None` for a spacing of 0 (every texel gathers). Made on first
    /// use and kept.
    pub fn bounce_cache(&self, spacing: f32) -> Option<Arc<BounceCache>> {
        if !(spacing > 0.0 && spacing.is_finite()) {
            return None;
        }
        let mut cache = self.bounce_caches.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, c)) = cache.iter().find(|(s, _)| *s == spacing) {
            return Some(c.clone());
        }
        let built = Arc::new(BounceCache::new(
            &self.texels,
            &self.texel_valid,
            self.caster.as_ref(),
            spacing / self.atlas.options.texels_per_m,
        ));
        cache.push((spacing, built.clone()));
        Some(built)
    }

    /// Atlas pixels covered by a texel (the rest, the gutter, are filled by dilation, chart by
    /// chart). An invalid texel ([`texel_validity`]) is covered too: its value is first
    /// replaced by [`Self::fill`]'s (its valid neighbours on the same side), or kept where no
    /// valid neighbour sees it.
    pub fn coverage(&self) -> Vec<bool> {
        self.texels
            .texel_of_pixel
            .iter()
            .map(|&t| t != u32::MAX)
            .collect()
    }
}

/// Rays per texel of the validity test.
pub const VALIDITY_RAYS: usize = 16;

/// Largest fraction of a texel's validity rays that may hit back faces of solid parts.
pub const BACKFACE_TOLERANCE: f32 = 0.1;

/// Texel validity from back-face hits, as production lightmappers test it: a texel whose origin
/// lies inside or behind geometry (a floor under a pier's foot, a wall behind an entablature,
/// a chart's edge texel reaching under a neighbour) sees the inside of that geometry, so more
/// than [`BACKFACE_TOLERANCE`] of its [`VALIDITY_RAYS`] cosine-weighted rays hit back faces
/// (thin parts have no back). Its light would leak from wherever those faces' lit sides are.
pub fn texel_validity(
    caster: &dyn crate::accel::RayCaster,
    texels: &TexelSetup,
    face_normals: &[Vec3],
    thin: &[Option<f32>],
) -> Vec<bool> {
    use rayon::prelude::*;
    texels
        .texels
        .par_iter()
        .enumerate()
        .map(|(k, t)| {
            let mut dirs = [Vec3::ZERO; VALIDITY_RAYS];
            crate::sampling::cosine_directions(t.normal, 0xBAC4, k as u64, &mut dirs);
            let mut hits = vec![None; VALIDITY_RAYS];
            caster.closest_hit_from(t.origin, &dirs, f32::INFINITY, &mut hits);
            let back = dirs
                .iter()
                .zip(&hits)
                .filter(|(d, h)| {
                    h.is_some_and(|h| {
                        let tri = h.triangle as usize;
                        thin[tri].is_none() && face_normals[tri].dot(**d) > 0.0
                    })
                })
                .count();
            (back as f32) <= BACKFACE_TOLERANCE * VALIDITY_RAYS as f32
        })
        .collect()
}
