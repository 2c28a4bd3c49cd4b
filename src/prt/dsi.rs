//! Interreflected transfer (Sloan et al. 2002, §5): each bounce gathers, along the same sample
//! directions, the exit transfer of the surface hit — its albedo (the *neighbour's*, from its
//! part's material) times its previous-bounce transfer, interpolated with the hit's barycentric
//! coordinates — and adds `(1/N) Σ_k ρ_hit T^{b−1}(hit)` to the vertex. The result is RGB
//! (coloured neighbours). Back faces contribute nothing; occluders, which carry DUO only, are
//! lit as unshadowed when hit in the first bounce (they receive no shadows by definition of
//! the role) and pass nothing on after it.

use glam::Vec3;
use rayon::prelude::*;

use super::{PrtOptions, Transfer};
use crate::accel::RayCaster;
use crate::control::Tracker;
use crate::sampling::cosine_directions;
use crate::scene::Mesh;

/// Turns the scalar `transfer` into RGB and adds `bounces` bounces for the `shadowed`
/// vertices. Returns the rays cast. Each vertex's rays are added to `tracker`, each bounce is
/// one of its phases; once its flag is set, the remaining work is skipped (the caller drops
/// the result).
#[allow(clippy::too_many_arguments)]
pub fn interreflect(
    caster: &dyn RayCaster,
    mesh: &Mesh,
    origins: &[Vec3],
    shadowed: &[bool],
    options: &PrtOptions,
    bounces: usize,
    tracker: &Tracker,
    transfer: &mut Transfer,
) -> u64 {
    let n = options.bands * options.bands;
    let nv = mesh.positions.len();
    // RGB copy of the direct transfer.
    let mut total = vec![0.0f32; nv * 3 * n];
    for v in 0..nv {
        for c in 0..3 {
            total[(v * 3 + c) * n..(v * 3 + c + 1) * n]
                .copy_from_slice(&transfer.coefficients[v * n..(v + 1) * n]);
        }
    }
    let mut previous = total.clone();
    let rays = options.rays;
    let mut cast = 0u64;
    for bounce in 0..bounces {
        let next: Vec<f32> = (0..nv)
            .into_par_iter()
            .map_init(
                || vec![Vec3::ZERO; rays],
                |dirs, v| {
                    let mut out = vec![0.0f32; 3 * n];
                    if !shadowed[v] || tracker.cancelled() {
                        return out;
                    }
                    cosine_directions(
                        mesh.normals[v],
                        options.seed ^ (0xB0_u64 + bounce as u64),
                        v as u64,
                        dirs,
                    );
                    for d in dirs.iter() {
                        let Some(hit) = caster.closest_hit(origins[v], *d, f32::INFINITY) else {
                            continue;
                        };
                        let tri = mesh.triangles[hit.triangle as usize];
                        let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
                        if (b - a).cross(c - a).dot(*d) > 0.0 {
                            continue; // back face
                        }
                        let w = [1.0 - hit.u - hit.v, hit.u, hit.v];
                        let albedo = mesh.albedo(tri[0] as usize);
                        for ch in 0..3 {
                            for k in 0..3 {
                                let src = &previous[(tri[k] as usize * 3 + ch) * n
                                    ..(tri[k] as usize * 3 + ch + 1) * n];
                                for i in 0..n {
                                    out[ch * n + i] += albedo[ch] * w[k] * src[i];
                                }
                            }
                        }
                    }
                    let inv = 1.0 / rays as f32;
                    out.iter_mut().for_each(|x| *x *= inv);
                    tracker.add(rays as u64);
                    out
                },
            )
            .flatten()
            .collect();
        let bounce_rays = (shadowed.iter().filter(|&&s| s).count() * rays) as u64;
        cast += bounce_rays;
        tracker.phase_done(bounce_rays);
        for (t, x) in total.iter_mut().zip(&next) {
            *t += x;
        }
        // Bounce b + 1 gathers only what bounce b added (occluders, which gather nothing, add 0).
        previous = next;
    }
    transfer.coefficients = total;
    transfer.channels = 3;
    for (k, s) in transfer.kind_per_vertex.iter_mut().zip(shadowed) {
        if *s {
            *k = 2;
        }
    }
    cast
}
