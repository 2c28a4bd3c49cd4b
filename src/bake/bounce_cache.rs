//! An irradiance cache for the bounce gather (Ward, Rubinstein & Clear 1988, with the
//! neighbour test of production lightmappers): the bounce is gathered at *records*, texels
//! picked a record spacing apart over the whole scene, and every texel takes the
//! Gaussian-weighted mean of the nearest records on its own plane that it can see. Bounced light
//! is smooth (a sum over a hemisphere of other surfaces), so this resolves it with fewer
//! gathers than texels, and each texel's value averages several records' rays — at a coarse
//! density a texel's own gather is too noisy (a shaded riser's bounce comes from a few sunlit
//! patches the rays hit or miss) and the noise shows as blotches a metre or two across.
//!
//! A record stands for a texel only where the two agree: normals within
//! [`NORMAL_COS`], the texel within [`PLANE_TOLERANCE`] of the record's plane, and no
//! geometry between their ray origins (a wall standing on a floor splits it; a riser and the
//! tread above it never mix). Charts do not matter: at 1 texel/m a seat row's faces are many
//! small charts on one plane, and their records are shared. A texel no record can stand for
//! gathers for itself. Knows texels and rays; no light.

use std::collections::HashMap;

use glam::Vec3;
use rayon::prelude::*;

use super::texels::TexelSetup;
use crate::accel::RayCaster;

/// Records a texel interpolates from, at most.
pub const TAPS: usize = 8;

/// Least cosine between a texel's normal and a record's it may take (about 18°).
pub const NORMAL_COS: f32 = 0.95;

/// Largest distance of a texel from a record's plane, as a fraction of the record spacing.
pub const PLANE_TOLERANCE: f32 = 0.1;

/// How far a texel looks for records, in record spacings; the Gaussian weight's σ is one
/// spacing.
pub const SEARCH_SPACINGS: f32 = 2.0;

/// The records and each texel's taps on them.
#[derive(Debug, Clone)]
pub struct BounceCache {
    /// Record spacing, metres.
    pub spacing_m: f32,
    /// The texel (index into the scene's texels) of each record.
    pub records: Vec<u32>,
    /// Per texel: up to [`TAPS`] taps, record `u32::MAX` where unused; none at all for a
    /// texel that gathers for itself.
    pub taps: Vec<[Tap; TAPS]>,
}

/// A texel's tap on a record: the record, its weight, and where it lies from the texel in the
/// texel's tangent plane, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tap {
    /// Record index (`u32::MAX`: unused).
    pub record: u32,
    /// Gaussian weight.
    pub weight: f32,
    /// Offset along the texel's tangent and bitangent, metres.
    pub offset: [f32; 2],
}

const NO_TAP: Tap = Tap {
    record: u32::MAX,
    weight: 0.0,
    offset: [0.0; 2],
};

type Cell = (i32, i32, i32);

fn cell_of(p: Vec3, size: f32) -> Cell {
    let c = (p / size).floor();
    (c.x as i32, c.y as i32, c.z as i32)
}

/// The records in the cells within `reach` cells of `cell` (a cube of them), cell by cell.
fn near(grid: &HashMap<Cell, Vec<u32>>, cell: Cell, reach: i32) -> impl Iterator<Item = u32> + '_ {
    let (cx, cy, cz) = cell;
    (-reach..=reach)
        .flat_map(move |dx| {
            (-reach..=reach).flat_map(move |dy| (-reach..=reach).map(move |dz| (dx, dy, dz)))
        })
        .filter_map(move |(dx, dy, dz)| grid.get(&(cx + dx, cy + dy, cz + dz)))
        .flat_map(|list| list.iter().copied())
}

/// Whether a record at `(rp, rn)` may stand for a texel at `(p, n)` within `radius`
/// (visibility apart).
fn compatible(rp: Vec3, rn: Vec3, p: Vec3, n: Vec3, radius: f32, plane_tol: f32) -> bool {
    let d = p - rp;
    d.length_squared() <= radius * radius
        && rn.dot(n) >= NORMAL_COS
        && rn.dot(d).abs() <= plane_tol
        && n.dot(-d).abs() <= plane_tol
}

impl BounceCache {
    /// Records `spacing_m` apart over the `valid` texels (greedily, in texel order: a texel
    /// becomes a record unless one it is compatible with lies within the spacing), and the
    /// visible taps of every texel.
    pub fn new(
        texels: &TexelSetup,
        valid: &[bool],
        caster: &dyn RayCaster,
        spacing_m: f32,
    ) -> BounceCache {
        let t = &texels.texels;
        let plane_tol = PLANE_TOLERANCE * spacing_m;
        let mut grid: HashMap<Cell, Vec<u32>> = HashMap::new();
        let mut records = Vec::new();
        for (k, tx) in t.iter().enumerate() {
            if !valid.get(k).copied().unwrap_or(true) {
                continue;
            }
            let (cx, cy, cz) = cell_of(tx.position, spacing_m);
            let covered = near(&grid, (cx, cy, cz), 1).any(|r| {
                let rt = &t[records[r as usize] as usize];
                compatible(
                    rt.position,
                    rt.normal,
                    tx.position,
                    tx.normal,
                    spacing_m,
                    plane_tol,
                )
            });
            if !covered {
                grid.entry((cx, cy, cz))
                    .or_default()
                    .push(records.len() as u32);
                records.push(k as u32);
            }
        }
        let radius = SEARCH_SPACINGS * spacing_m;
        let reach = SEARCH_SPACINGS.ceil() as i32;
        let sigma2 = spacing_m * spacing_m;
        let taps = t
            .par_iter()
            .enumerate()
            .map(|(k, tx)| {
                let mut out = [NO_TAP; TAPS];
                if !valid.get(k).copied().unwrap_or(true) {
                    return out;
                }
                let cell = cell_of(tx.position, spacing_m);
                let mut found: Vec<(f32, u32)> = near(&grid, cell, reach)
                    .filter_map(|r| {
                        let rt = &t[records[r as usize] as usize];
                        compatible(
                            rt.position,
                            rt.normal,
                            tx.position,
                            tx.normal,
                            radius,
                            plane_tol,
                        )
                        .then(|| ((rt.position - tx.position).length(), r))
                    })
                    .collect();
                found.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let mut j = 0;
                for &(d, r) in &found {
                    if j == TAPS {
                        break;
                    }
                    let rt = &t[records[r as usize] as usize];
                    let seg = rt.origin - tx.origin;
                    let len = seg.length();
                    if len > 0.0 {
                        let mut hidden = [false];
                        caster.occluded_from(tx.origin, &[seg / len], len, &mut hidden);
                        if hidden[0] {
                            continue;
                        }
                    }
                    let (tu, tv) = crate::sampling::onb(tx.normal);
                    let rel = rt.position - tx.position;
                    out[j] = Tap {
                        record: r,
                        weight: (-0.5 * d * d / sigma2).exp().max(1e-6),
                        offset: [rel.dot(tu), rel.dot(tv)],
                    };
                    j += 1;
                }
                out
            })
            .collect();
        BounceCache {
            spacing_m,
            records,
            taps,
        }
    }

    /// Texel `k`'s value from the records' `values`: the intercept of a weighted linear fit
    /// over its taps in its tangent plane (moving least squares: records placed greedily lie
    /// unevenly round a texel, and a plain weighted mean would shift a gradient — the shade's
    /// bounce falling away from an opening — by the taps' mean offset), ridge-regularised
    /// towards the weighted mean where the taps lie along a line (a riser's strip), and kept
    /// within the taps' range; `None` where it has no taps (it gathers for itself).
    pub fn sample(&self, k: usize, values: &[[f32; 3]]) -> Option<[f32; 3]> {
        let taps = &self.taps[k];
        let used = taps.iter().take_while(|t| t.record != u32::MAX).count();
        if used == 0 {
            return None;
        }
        let taps = &taps[..used];
        let (mut sw, mut sx, mut sy, mut sxx, mut sxy, mut syy) =
            (0f64, 0f64, 0f64, 0f64, 0f64, 0f64);
        for t in taps {
            let (w, x, y) = (
                f64::from(t.weight),
                f64::from(t.offset[0]),
                f64::from(t.offset[1]),
            );
            sw += w;
            sx += w * x;
            sy += w * y;
            sxx += w * x * x;
            sxy += w * x * y;
            syy += w * y * y;
        }
        let ridge = RIDGE * sw * f64::from(self.spacing_m).powi(2);
        let m = [[sw, sx, sy], [sx, sxx + ridge, sxy], [sy, sxy, syy + ridge]];
        let det = det3(&m);
        let mut out = [0.0f32; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let (mut sv, mut sxv, mut syv) = (0f64, 0f64, 0f64);
            let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
            for t in taps {
                let v = values[t.record as usize][c];
                lo = lo.min(v);
                hi = hi.max(v);
                let w = f64::from(t.weight) * f64::from(v);
                sv += w;
                sxv += w * f64::from(t.offset[0]);
                syv += w * f64::from(t.offset[1]);
            }
            let mean = sv / sw;
            // Cramer's rule for the intercept (the first unknown).
            let a = if det.abs() > 1e-12 * sw * sw * sw {
                let mut ma = m;
                ma[0][0] = sv;
                ma[1][0] = sxv;
                ma[2][0] = syv;
                det3(&ma) / det
            } else {
                mean
            };
            *o = (a as f32).clamp(lo, hi);
        }
        Some(out)
    }
}

/// The fit's ridge, a fraction of the weights' sum times the spacing squared: small beside a
/// spread of taps (their second moment is about half of that), it keeps a strip's slope across
/// the strip at zero.
const RIDGE: f64 = 0.05;

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::{AtlasOptions, BakeScene};
    use crate::scene::generate::plane;

    #[test]
    fn records_are_spaced_and_every_texel_on_a_plane_has_taps() {
        // A 20 m plane at 4 texels/m with records 1 m apart: about one record per m² (the
        // greedy cover of a square grid by discs of radius 1), and every texel takes its
        // nearest records, its own first when it is one.
        let scene = BakeScene::new(
            &plane(20.0, 4),
            AtlasOptions {
                texels_per_m: 4.0,
                ..AtlasOptions::default()
            },
        )
        .unwrap();
        let cache = BounceCache::new(
            &scene.texels,
            &scene.texel_valid,
            scene.caster.as_ref(),
            1.0,
        );
        let n = cache.records.len();
        assert!((250..=700).contains(&n), "{n} records over 400 m²");
        for (k, taps) in cache.taps.iter().enumerate() {
            assert!(taps[0].record != u32::MAX, "texel {k} has no record");
        }
        for (r, &k) in cache.records.iter().enumerate() {
            assert_eq!(cache.taps[k as usize][0].record, r as u32);
        }
        // The fit gives back a constant, and a linear field within 2 % where the taps surround
        // the texel (away from the plane's edge).
        let values = vec![[3.0f32; 3]; n];
        for k in 0..cache.taps.len() {
            let v = cache.sample(k, &values).unwrap();
            assert!((v[0] - 3.0).abs() < 1e-5);
        }
        let f = |p: Vec3| 30.0 + p.x + 0.5 * p.z;
        let values: Vec<[f32; 3]> = cache
            .records
            .iter()
            .map(|&k| [f(scene.texels.texels[k as usize].position); 3])
            .collect();
        for (k, t) in scene.texels.texels.iter().enumerate() {
            if t.position.x.abs() < 7.0 && t.position.z.abs() < 7.0 {
                let v = cache.sample(k, &values).unwrap()[0];
                assert!(
                    (v / f(t.position) - 1.0).abs() < 0.02,
                    "{v} at {}",
                    t.position
                );
            }
        }
    }
}
