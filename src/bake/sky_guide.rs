//! Sky irradiance at a point by importance sampling the sky's own brightness (`velum
//! illuminance`'s estimator, [`super::points`]): where most of the sky is blocked and what stays
//! open is the bright circumsolar sky (a seat under an awning seen through the cloth's gaps),
//! cosine-weighted rays mostly hit the cloth and the few that get through carry all the light,
//! so their count's noise is the answer's. Drawing rays in proportion to `L · cos θ` instead
//! sends them where the light comes from, and the estimate's noise is then only that of which
//! of them the geometry blocks.
//!
//! * [`SkyGuide`]: the panorama's luminance on a coarse equal-area grid (rows uniform in the
//!   direction's height `y`, columns in azimuth: every cell the same solid angle), built once
//!   per light.
//! * [`NormalGuide`]: per surface normal, the cells' `L · max(cos θ, 0)` at their centres as a
//!   cumulative table, built once per point.
//! * [`guided_sky_irradiance`] ([`guided_sky_directions`], then [`guided_sky_sum`]): a quarter
//!   of the rays cosine-weighted (`sampling`), the rest drawn from the table (stratified along
//!   its cumulative sum, uniform in solid angle inside the cell), combined by the balance
//!   heuristic over both strategies' sample counts (Veach 1997, §9.2: `E = Σ f(ω) / (n_cos
//!   p_cos(ω) + n_guide p_guide(ω))` over every ray): unbiased for any sky and normal, since
//!   the cosine rays cover what the coarse table misses (cells the surface's horizon cuts, a
//!   black cell with a bright pixel).
//! * The open table ([`NormalGuide::restrict_to`]): for a point whose pilot missed its
//!   target, the brightness table restricted to the cells the pilot's open rays reached and
//!   those within [`NEAR_CELLS`] of them; it then draws most rays ([`strategy_counts`]).

use glam::Vec3;

use crate::accel::RayCaster;
use crate::color::luminance;
use crate::panorama::Panorama;
use crate::sampling::{cosine_directions, jitter};

/// Rows (uniform in `y`) and columns (uniform in azimuth) of the guide's grid: cells of
/// 4π / 8192 sr (≈ 1.6° × 2.8° at the horizon).
const ROWS: usize = 64;
const COLS: usize = 128;
/// Sub-directions per cell side whose luminance is averaged into the cell's.
const SUB: usize = 4;

/// How far (in cells, each way) the open table reaches beyond the cells a pilot's open rays
/// reached. One cell left U20 of `cavea300.csv` (BENCHMARKS.md) at ≈ 15 % per batch: its
/// light comes partly through slivers between the masts seen edge-on, which the pilot hits at
/// a few places along their length, and the rest of each sliver, outside the table, was found
/// only by the few cosine and brightness rays, each then carrying a large share of a batch.
pub const NEAR_CELLS: usize = 2;

/// Each flagged cell of the guide's grid and its eight neighbours (azimuth wrapping).
fn dilate(flags: &[bool]) -> Vec<bool> {
    let mut near = vec![false; ROWS * COLS];
    for (c, _) in flags.iter().enumerate().filter(|(_, o)| **o) {
        let (row, col) = ((c / COLS) as i64, (c % COLS) as i64);
        for dr in -1..=1i64 {
            let r = row + dr;
            if (0..ROWS as i64).contains(&r) {
                for dc in -1..=1i64 {
                    let k = (col + dc).rem_euclid(COLS as i64);
                    near[(r * COLS as i64 + k) as usize] = true;
                }
            }
        }
    }
    near
}

/// The cells within [`NEAR_CELLS`] of a flagged one (the open table's cells).
pub fn near_cells(flags: &[bool]) -> Vec<bool> {
    let mut near = flags.to_vec();
    for _ in 0..NEAR_CELLS {
        near = dilate(&near);
    }
    near
}

/// The sky's luminance on the guide's grid (cell means, cd/m²).
#[derive(Debug, Clone)]
pub struct SkyGuide {
    lum: Vec<f32>,
}

/// Centre direction of `(y, φ)`.
fn direction(y: f32, phi: f32) -> Vec3 {
    let r = (1.0 - y * y).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), y, r * phi.sin())
}

/// The cell of a unit direction.
fn cell_of(d: Vec3) -> usize {
    let row = (((d.y + 1.0) * 0.5 * ROWS as f32) as usize).min(ROWS - 1);
    let u = d.z.atan2(d.x) / std::f32::consts::TAU + 0.5;
    let col = ((u * COLS as f32) as usize).min(COLS - 1);
    row * COLS + col
}

/// Lower corner of cell `c`: (y, φ).
fn corner(c: usize) -> (f32, f32) {
    let (row, col) = (c / COLS, c % COLS);
    (
        -1.0 + 2.0 * row as f32 / ROWS as f32,
        std::f32::consts::TAU * (col as f32 / COLS as f32 - 0.5),
    )
}

const DY: f32 = 2.0 / ROWS as f32;
const DPHI: f32 = std::f32::consts::TAU / COLS as f32;
/// Solid angle of one cell, sr.
const CELL_SR: f64 = 4.0 * std::f64::consts::PI / (ROWS * COLS) as f64;

impl SkyGuide {
    /// The guide of `sky`: each cell's luminance the mean of `SUB × SUB` lookups inside it.
    pub fn new(sky: &Panorama) -> SkyGuide {
        let lum = (0..ROWS * COLS)
            .map(|c| {
                let (y0, p0) = corner(c);
                let mut sum = 0.0f32;
                for a in 0..SUB {
                    for b in 0..SUB {
                        let y = y0 + DY * (a as f32 + 0.5) / SUB as f32;
                        let phi = p0 + DPHI * (b as f32 + 0.5) / SUB as f32;
                        sum += luminance(sky.sample(direction(y, phi)));
                    }
                }
                (sum / (SUB * SUB) as f32).max(0.0)
            })
            .collect();
        SkyGuide { lum }
    }

    /// The table for a surface of unit normal `normal`.
    pub fn for_normal(&self, normal: Vec3) -> NormalGuide {
        let mut cdf = Vec::with_capacity(ROWS * COLS);
        let mut total = 0.0f64;
        for (c, l) in self.lum.iter().enumerate() {
            let (y0, p0) = corner(c);
            let cos = normal.dot(direction(y0 + 0.5 * DY, p0 + 0.5 * DPHI));
            total += f64::from(l * cos.max(0.0));
            cdf.push(total);
        }
        if total > 0.0 {
            cdf.iter_mut().for_each(|v| *v /= total);
        }
        NormalGuide {
            cdf,
            usable: total > 0.0,
            open: None,
        }
    }
}

/// One normal's sampling tables ([`SkyGuide::for_normal`]): the sky's brightness times the
/// cosine, and, once [`NormalGuide::restrict_to`] has been given the cells a pilot's rays found
/// open, the same restricted to those cells and their neighbours.
#[derive(Debug, Clone)]
pub struct NormalGuide {
    /// Cumulative probability of the cells, ending at 1.
    cdf: Vec<f64>,
    /// False for a sky that gives this normal nothing in the table (then cosine rays only).
    usable: bool,
    /// The table over the open cells (cumulative, ending at 1), if any.
    open: Option<Vec<f64>>,
}

/// Probability of cell `c` in the cumulative table `cdf`.
fn p_of(cdf: &[f64], c: usize) -> f64 {
    cdf[c] - if c == 0 { 0.0 } else { cdf[c - 1] }
}

/// The draw for `u` in [0, 1) (the cumulative sum's position) and `v` (across the cell).
fn draw_from(cdf: &[f64], u: f64, v: f32) -> Vec3 {
    let c = cdf.partition_point(|&x| x <= u).min(cdf.len() - 1);
    let p = p_of(cdf, c);
    let t = if p > 0.0 {
        (((u - (cdf[c] - p)) / p) as f32).clamp(0.0, 0.999_999)
    } else {
        0.5
    };
    let (y0, p0) = corner(c);
    direction(y0 + DY * t, p0 + DPHI * v)
}

impl NormalGuide {
    /// Probability of cell `c`.
    #[cfg(test)]
    fn p(&self, c: usize) -> f64 {
        p_of(&self.cdf, c)
    }

    /// Density (per sr) of the brightness table's draws at unit direction `d`.
    fn pdf(&self, d: Vec3) -> f64 {
        p_of(&self.cdf, cell_of(d)) / CELL_SR
    }

    /// The brightness table's draw for `u` in [0, 1) and `v`.
    #[cfg(test)]
    fn draw(&self, u: f64, v: f32) -> Vec3 {
        draw_from(&self.cdf, u, v)
    }

    /// A flag per cell of the guide's grid, all clear: [`guided_sky_irradiance`] sets those
    /// its open rays reach.
    pub fn no_cells() -> Vec<bool> {
        vec![false; ROWS * COLS]
    }

    /// Adds the table over the cells flagged in `open` and those within [`NEAR_CELLS`] cells of
    /// them (the gaps a pilot's rays found, widened: a gap seen edge-on is a sliver the pilot
    /// hits only here and there along its length), weighted as the brightness table is.
    /// Returns whether it was added (some flagged cell has weight).
    pub fn restrict_to(&mut self, open: &[bool]) -> bool {
        let near = near_cells(open);
        let mut cdf = Vec::with_capacity(ROWS * COLS);
        let mut total = 0.0f64;
        for (c, n) in near.iter().enumerate() {
            if *n {
                total += p_of(&self.cdf, c);
            }
            cdf.push(total);
        }
        if !(self.usable && total > 0.0) {
            return false;
        }
        cdf.iter_mut().for_each(|v| *v /= total);
        self.open = Some(cdf);
        true
    }
}

/// How many of a batch's `samples` rays each strategy draws: (cosine, brightness, open).
/// Without an open table a quarter cosine-weighted and the rest from the brightness table;
/// with one, a sixteenth each cosine and brightness and the rest from the open cells (the
/// cosine and brightness rays are there for what the tables miss; each one that hits the
/// cloth is wasted, and an eighth each cost U20 twice the variance).
pub fn strategy_counts(guide: &NormalGuide, samples: usize) -> (usize, usize, usize) {
    let (n_cos, n_bright) = match (&guide.open, guide.usable) {
        (_, false) => (samples, 0),
        (None, true) => {
            let c = samples.div_ceil(4);
            (c, samples - c)
        }
        (Some(_), true) => {
            let c = samples.div_ceil(16);
            (c, c.min(samples - c))
        }
    };
    (n_cos, n_bright, samples - n_cos - n_bright)
}

/// The rays of one batch of [`guided_sky_irradiance`] into `dirs` (its length: the batch's
/// sample count), in the order of [`strategy_counts`], with jitter from (seed, id).
pub fn guided_sky_directions(
    normal: Vec3,
    guide: &NormalGuide,
    seed: u64,
    id: u64,
    dirs: &mut [Vec3],
) {
    let (n_cos, n_bright, n_open) = strategy_counts(guide, dirs.len());
    cosine_directions(normal, seed, id, &mut dirs[..n_cos]);
    for (k, d) in dirs[n_cos..n_cos + n_bright].iter_mut().enumerate() {
        let (a, b) = jitter(seed ^ 0x6b_5d, id, k as u64);
        *d = draw_from(&guide.cdf, (k as f64 + f64::from(a)) / n_bright as f64, b);
    }
    if let Some(open) = &guide.open {
        for (k, d) in dirs[n_cos + n_bright..].iter_mut().enumerate() {
            let (a, b) = jitter(seed ^ 0x0e_9a, id, k as u64);
            *d = draw_from(open, (k as f64 + f64::from(a)) / n_open as f64, b);
        }
    }
}

/// The estimate of one batch from its rays `dirs` ([`guided_sky_directions`]) and which of
/// them are blocked: the balance heuristic over the strategies' counts. `open_cells`, when
/// given, gets each open ray's share of the estimate (luminance, lux; a little more than
/// nothing for a black one) added to its cell.
pub fn guided_sky_sum(
    normal: Vec3,
    sky: &Panorama,
    guide: &NormalGuide,
    dirs: &[Vec3],
    hit: &[bool],
    mut open_cells: Option<&mut [f32]>,
) -> [f32; 3] {
    let (n_cos, n_bright, n_open) = strategy_counts(guide, dirs.len());
    let inv_pi = std::f64::consts::FRAC_1_PI;
    let mut sum = [0.0f64; 3];
    for (d, h) in dirs.iter().zip(hit) {
        let cos = f64::from(normal.dot(*d));
        if *h || cos <= 0.0 {
            continue;
        }
        let c = cell_of(*d);
        let mut density = n_cos as f64 * cos * inv_pi;
        if n_bright > 0 {
            density += n_bright as f64 * guide.pdf(*d);
        }
        if let Some(open) = &guide.open {
            density += n_open as f64 * p_of(open, c) / CELL_SR;
        }
        let l = sky.sample(*d);
        for c in 0..3 {
            sum[c] += f64::from(l[c]) * cos / density;
        }
        if let Some(cells) = open_cells.as_deref_mut() {
            cells[c] += (f64::from(luminance(l)) * cos / density) as f32 + f32::MIN_POSITIVE;
        }
    }
    sum.map(|s| s as f32)
}

/// Direct sky irradiance (linear RGB; Y in lux) at `origin` with unit normal `normal` under the
/// disc-less `sky`, `samples` rays drawn by the strategies (module doc; [`strategy_counts`])
/// with jitter from (seed, id). `guide`: `normal`'s tables of `sky`'s [`SkyGuide`].
/// `open_cells` as for [`guided_sky_sum`]. One batch of
/// [`guided_sky_directions`] traced and summed by [`guided_sky_sum`] (`bake::sample_points`
/// traces many batches' rays at once, with the same answers).
#[allow(clippy::too_many_arguments)]
pub fn guided_sky_irradiance(
    caster: &dyn RayCaster,
    origin: Vec3,
    normal: Vec3,
    sky: &Panorama,
    guide: &NormalGuide,
    samples: usize,
    seed: u64,
    id: u64,
    open_cells: Option<&mut [f32]>,
) -> [f32; 3] {
    if samples == 0 {
        return [0.0; 3];
    }
    let mut dirs = vec![Vec3::ZERO; samples];
    guided_sky_directions(normal, guide, seed, id, &mut dirs);
    let mut hit = vec![false; samples];
    caster.occluded_from(origin, &dirs, f32::INFINITY, &mut hit);
    guided_sky_sum(normal, sky, guide, &dirs, &hit, open_cells)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_found_where_they_are_drawn() {
        for c in [0usize, 1, COLS - 1, COLS, 4000, ROWS * COLS - 1] {
            let (y0, p0) = corner(c);
            for (t, v) in [(0.01f32, 0.01f32), (0.5, 0.5), (0.99, 0.99)] {
                let d = direction(y0 + DY * t, p0 + DPHI * v);
                assert_eq!(cell_of(d), c, "cell {c} at {t}, {v}");
            }
        }
    }

    #[test]
    fn the_table_integrates_to_one_and_favours_the_bright_cells() {
        // A sky of 1 cd/m² with a 100 cd/m² cap 10° around a direction 60° from the zenith.
        let s = Vec3::new(0.0, 0.5, 0.75f32.sqrt());
        let sky = Panorama::from_fn(256, |d| {
            if d.dot(s) > 10f32.to_radians().cos() {
                [100.0; 3]
            } else {
                [1.0; 3]
            }
        })
        .unwrap();
        let g = SkyGuide::new(&sky).for_normal(Vec3::Y);
        assert!((g.cdf[ROWS * COLS - 1] - 1.0).abs() < 1e-9);
        // The cap (1.5 % of the hemisphere's solid angle) holds most of the table's weight.
        let in_cap: f64 = (0..ROWS * COLS)
            .filter(|&c| {
                let (y0, p0) = corner(c);
                direction(y0 + 0.5 * DY, p0 + 0.5 * DPHI).dot(s) > 10f32.to_radians().cos()
            })
            .map(|c| g.p(c))
            .sum();
        assert!(in_cap > 0.5, "{in_cap}");
        // Draws stay in the cells they were drawn from and the density integrates to 1.
        let total: f64 = (0..ROWS * COLS).map(|c| g.p(c)).sum();
        assert!((total - 1.0).abs() < 1e-9);
        for k in 0..64 {
            let u = (k as f64 + 0.5) / 64.0;
            let d = g.draw(u, 0.5);
            assert!(g.pdf(d) > 0.0);
            assert!((d.length() - 1.0).abs() < 1e-5);
        }
    }
}
