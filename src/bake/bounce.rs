//! Diffuse bounces by gathering, radiosity-style: each iteration shoots cosine-weighted rays
//! from every texel (or point) as 8-ray closest-hit packets, and a ray that hits a receiver's front face picks up that
//! texel's exitance from the *previous* iteration, `ρ/π · E` (so the estimator is
//! `1/N Σ ρ E_hit`). Back faces are black (single-sided walls do not leak). Solid occluders are
//! lightmapped too ([`super::scene::OCCLUDER_DENSITY`]), so a ray that hits one reads its
//! texel, shadowed like any other: the unshadowed estimate of an occluder's direct light it
//! once took lit a column's back, in the wall's shadow, with the full sun, and the wall
//! behind took a bright halo of it. A thin occluder (a canvas,
//! [`crate::scene::Mesh::thin_parts`]), whose one texel cannot hold both faces, reflects in the
//! first iteration an unshadowed estimate of the light on each face (open sky and sun, as a
//! canvas mostly is) and passes its diffuse transmittance τ of the far face's: it leaves
//! `(ρ E_near + τ E_far) / π`.

use glam::Vec3;

use super::BakeScene;
use super::irradiance::SkyLight;
use crate::sampling::cosine_directions;
use crate::scene::Role;

/// What a gather ray reads: the previous iteration's irradiance image (atlas pixels) and,
/// for the first iteration, the sky to estimate occluders' direct light.
pub struct BounceSource<'a> {
    /// Irradiance per atlas pixel (dilated, so seams read covered values).
    pub irradiance: &'a [[f32; 3]],
    /// Present for the first iteration.
    pub sky: Option<(&'a SkyLight, [f32; 3])>,
}

/// Bounced irradiance gathered at one point (linear RGB).
pub fn gather(
    scene: &BakeScene,
    origin: Vec3,
    normal: Vec3,
    source: &BounceSource,
    samples: usize,
    seed: u64,
    id: u64,
) -> [f32; 3] {
    if samples == 0 {
        return [0.0; 3];
    }
    let mut dirs = vec![Vec3::ZERO; samples];
    cosine_directions(normal, seed ^ 0xB0B0, id, &mut dirs);
    let mut sum = [0.0f64; 3];
    let w = scene.atlas.width;
    let mut hits = vec![None; samples];
    scene
        .caster
        .closest_hit_from(origin, &dirs, f32::INFINITY, &mut hits);
    for (d, hit) in dirs.iter().zip(&hits) {
        let Some(hit) = hit else {
            continue;
        };
        let t = hit.triangle as usize;
        let n = scene.face_normals[t];
        let front = n.dot(*d) < 0.0;
        let albedo = scene.triangle_albedo[t];
        let thin = scene.triangle_thin[t];
        let e = if scene.triangle_role[t] == Role::Receiver || thin.is_none() {
            if !front {
                continue;
            }
            let Some(uv) = scene.atlas.triangle_uv[t] else {
                continue;
            };
            let p = uv[0] * (1.0 - hit.u - hit.v) + uv[1] * hit.u + uv[2] * hit.v;
            let (x, y) = (
                (p.x.max(0.0) as usize).min(w - 1),
                (p.y.max(0.0) as usize).min(scene.atlas.height - 1),
            );
            source.irradiance[y * w + x]
        } else if let Some((sky, e_sky_up)) = source.sky {
            let side = if front { n } else { -n };
            let direct = |side: Vec3| {
                let sun = sky.sun.irradiance_on(side);
                let f = 0.5 * (1.0 + side.y);
                [0, 1, 2].map(|c| sun[c] as f32 + e_sky_up[c] * f)
            };
            let near = direct(side);
            let tau = thin.unwrap_or(0.0);
            let far = direct(-side);
            for c in 0..3 {
                sum[c] += f64::from(albedo[c] * near[c] + tau * far[c]);
            }
            continue;
        } else {
            continue;
        };
        for c in 0..3 {
            sum[c] += f64::from(albedo[c] * e[c]);
        }
    }
    sum.map(|s| (s / samples as f64) as f32)
}
