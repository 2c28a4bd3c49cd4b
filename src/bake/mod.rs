//! Lightmaps: the UV atlas of the receivers ([`atlas`]), the texel setup ([`texels`]), direct
//! sun and sky irradiance ([`irradiance`]), diffuse bounces by gathering ([`bounce`]) on a
//! coarser texel layout ([`bounce_grid`]) or through an irradiance cache ([`bounce_cache`]), dilation ([`dilate`]), the files ([`output`]) and the
//! `.glb` ([`glb`]) with the re-indexed mesh's lightmap UVs ([`lightmap_mesh`]) and its RGBM
//! lightmap ([`rgbm`]). Layers are
//! irradiance (linear RGB, Y in lux): direct sun, direct sky, bounced, and their sum
//! (docs/ARCHITECTURE.md, "Lighting terms").
//!
//! * [`scene`]: [`BakeScene`] caches the atlas, texels, BVH and bounce layouts, so a sun-only
//!   re-bake reuses them;
//! * [`options`]: [`BakeOptions`] and their checks; [`error`]: [`BakeError`];
//! * [`layers`]: the per-texel passes (sun, sky, bounce iterations), followed and cancelled
//!   through the ground [`crate::control::Control`];
//! * [`entry`]: what a caller asks for ([`bake`], [`bake_with`], [`bake_mesh`], [`rebake_sun`],
//!   …) and [`lightmaps`]: what it gets back ([`Lightmaps`]);
//! * [`points`]: irradiance at given points (`velum illuminance`);
//! * [`incremental`]: a hypothesis that only adds parts, derived from its base's bake.
//!
//! Knows meshes, rays and the sky's light; nothing of the CLI or the studio.

pub mod atlas;
pub mod bounce;
pub mod bounce_cache;
pub mod bounce_grid;
pub mod dilate;
pub mod entry;
pub mod error;
pub mod fill;
pub mod glb;
pub mod incremental;
pub mod irradiance;
pub mod layers;
pub mod lightmap_mesh;
pub mod lightmaps;
pub mod options;
pub mod output;
pub mod points;
pub mod rgbm;
pub mod scene;
pub mod sky_guide;
pub mod sparse;
pub mod texels;

pub use atlas::{Atlas, AtlasError, AtlasOptions};
pub use bounce_grid::{BounceLayout, SceneGeometry, TexelLayout};
pub use entry::{
    MeshBake, bake, bake_bounces, bake_mesh, bake_sun, bake_with, rebake_sun, rebake_sun_with,
};
pub use error::BakeError;
pub use incremental::{Addition, HypothesisBake, NotDerivable, bake_hypothesis};
pub use irradiance::SkyLight;
pub use lightmap_mesh::{LightmapMesh, lightmap_mesh};
pub use lightmaps::{BakeTimings, Lightmaps, direct_key};
pub use options::{BakeOptions, MAX_BOUNCES, MAX_SAMPLES};
pub use points::{Point, PointEstimate, PointSampling, irradiance_at_points, sample_points};
pub use scene::BakeScene;
pub use sparse::Sparsity;
pub use texels::{Texel, TexelSetup};

/// The bake's name for the one control of long jobs ([`crate::control::Control`]), shared with
/// `prt::compute_with`.
pub use crate::control::Control as BakeControl;
