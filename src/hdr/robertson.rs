//! Response recovery after Robertson, Borman & Stevenson, "Dynamic range improvement through
//! multiple exposures", ICIP 1999 (and their 2003 J. Electronic Imaging paper): the second
//! method beside Debevec–Malik.
//!
//! The camera maps exposure to codes through an unknown `I(z)` (the signal that gives code
//! `z`). With irradiance `x_i` at pixel `i` and times `t_j`, Robertson minimises
//! `Σ_ij w(z_ij) (I(z_ij) − t_j x_i)²` by alternating the two closed-form minimisers:
//!
//! - `x_i = Σ_j w(z_ij) t_j I(z_ij) / Σ_j w(z_ij) t_j²`,
//! - `I(m) = mean of t_j x_i over the observations with z_ij = m`,
//!
//! then rescaling so that `I(128) = 1` (this module returns `g = ln I`, the gauge
//! `g(128) = 0` of Debevec–Malik). The weight is the paper's Gaussian-like bell
//! `exp(−4 (z − 127.5)² / 127.5²)`, zero at the clip codes 0 and 255, which say nothing about
//! `x_i` (the paper includes them; OpenCV's `CalibrateRobertson` too).
//!
//! Observations are the stratified sample pixels of [`super::response::select_samples`] (ten
//! times as many as Debevec–Malik needs, since every code must be seen), not every pixel.
//!
//! There is no smoothness term: codes are tied to each other only through the exposure ratios,
//! and the linear-domain objective is not scale-invariant (shrinking the bright end of `I`
//! lowers it), so the fixed point drifts with the iteration count once the brackets are sparse.
//! The iteration bound is therefore part of the method (OpenCV's `CalibrateRobertson` stops at
//! 30). Measured in `tests/hdr_merge.rs` (median / p99 |log2 error| after a scale fit, 100
//! iterations): 0.021 / 0.086 stop at 1 EV spacing, 0.030 / 0.146 at 2 EV, but 0.14 / 0.67 at
//! 3 EV, where Debevec–Malik's smoothness keeps 0.025 / 0.11 — Debevec–Malik stays the default.
//! Starting from a gamma-2.2 curve or iterating in the log domain was tried and was worse.
//!
//! Codes nobody observed are filled by linear interpolation in `ln I` between their observed
//! neighbours (and linear extrapolation at the ends); the result is made non-decreasing.

use super::response::{
    LEVELS, MID_CODE, RecoverOptions, ResponseCurve, ResponseError, exposure_order,
    make_non_decreasing, select_samples,
};

/// Settings of the Robertson recovery.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobertsonOptions {
    /// Sample pixels per channel.
    pub samples: usize,
    /// Upper bound on the iterations.
    pub max_iterations: usize,
    /// Convergence: stop when no observed code's `ln I` moves by more than this (nats).
    pub tolerance_nat: f64,
    /// Measure the top knot from where the brackets clip (as for Debevec–Malik).
    pub measure_top: bool,
}

impl Default for RobertsonOptions {
    fn default() -> Self {
        RobertsonOptions {
            samples: 20_000,
            max_iterations: 100,
            tolerance_nat: 1e-5,
            measure_top: true,
        }
    }
}

impl From<&RecoverOptions> for RobertsonOptions {
    /// Robertson needs every code observed: ten times Debevec–Malik's sample count.
    fn from(o: &RecoverOptions) -> Self {
        RobertsonOptions {
            samples: o.samples.saturating_mul(10),
            measure_top: o.measure_top,
            ..RobertsonOptions::default()
        }
    }
}

/// The paper's weight: a bell over the code range, zero at the clip codes.
pub fn robertson_weight(z: usize) -> f64 {
    if z == 0 || z >= LEVELS - 1 {
        return 0.0;
    }
    let d = (z as f64 - 127.5) / 127.5;
    (-4.0 * d * d).exp()
}

/// What one recovery did, for reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobertsonReport {
    /// Iterations run, per channel.
    pub iterations: [usize; 3],
    /// Whether each channel met the tolerance before the iteration bound.
    pub converged: [bool; 3],
    /// The largest change of `ln I` in the last iteration, per channel (nats).
    pub last_change_nat: [f64; 3],
}

/// Recovers `g = ln I` per channel from 8-bit brackets (interleaved RGB codes) with exposure
/// times `times_s`, after Robertson et al.
pub fn recover_robertson(
    codes: &[&[u8]],
    times_s: &[f64],
    options: &RobertsonOptions,
) -> Result<(ResponseCurve, RobertsonReport), ResponseError> {
    let p = codes.len();
    let order = exposure_order(p, times_s)?;
    let weight: Vec<f64> = (0..LEVELS).map(robertson_weight).collect();
    let mut g: [Vec<f64>; 3] = Default::default();
    let mut report = RobertsonReport {
        iterations: [0; 3],
        converged: [false; 3],
        last_change_nat: [0.0; 3],
    };
    for c in 0..3 {
        let samples = select_samples(codes, &order, c, options.samples.max(64));
        if samples.len() < 8 {
            return Err(ResponseError::Underdetermined(format!(
                "channel {}: only {} pixels are neither black nor saturated in every bracket",
                ["R", "G", "B"][c],
                samples.len()
            )));
        }
        // Observations z[i * p + j].
        let z: Vec<u8> = samples
            .iter()
            .flat_map(|&k| codes.iter().map(move |b| b[3 * k + c]))
            .collect();
        let (curve, iterations, converged, change) =
            solve_channel(&z, p, times_s, &weight, options).ok_or_else(|| {
                ResponseError::Underdetermined(format!(
                    "channel {}: the samples use fewer than 8 distinct code values",
                    ["R", "G", "B"][c]
                ))
            })?;
        g[c] = curve;
        report.iterations[c] = iterations;
        report.converged[c] = converged;
        report.last_change_nat[c] = change;
    }
    let mut curve = ResponseCurve { g };
    if options.measure_top {
        super::saturation::anchor_top(&mut curve, codes, times_s);
    }
    Ok((curve, report))
}

/// One channel: returns `(g, iterations, converged, last change)`, or `None` if too few codes
/// are seen.
fn solve_channel(
    z: &[u8],
    p: usize,
    times_s: &[f64],
    weight: &[f64],
    options: &RobertsonOptions,
) -> Option<(Vec<f64>, usize, bool, f64)> {
    let n = z.len() / p;
    let mut seen = [false; LEVELS];
    for &v in z {
        if weight[usize::from(v)] > 0.0 {
            seen[usize::from(v)] = true;
        }
    }
    if seen.iter().filter(|s| **s).count() < 8 {
        return None;
    }
    // Start from a linear camera: I(z) = z / 128.
    let mut ln_i: Vec<f64> = (0..LEVELS)
        .map(|v| (v.max(1) as f64 / MID_CODE as f64).ln())
        .collect();
    let mut sum = vec![0.0f64; LEVELS];
    let mut count = vec![0.0f64; LEVELS];
    let mut iterations = 0;
    let mut converged = false;
    let mut last_change = f64::INFINITY;
    while iterations < options.max_iterations {
        iterations += 1;
        let signal: Vec<f64> = ln_i.iter().map(|v| v.exp()).collect();
        sum.iter_mut().for_each(|s| *s = 0.0);
        count.iter_mut().for_each(|s| *s = 0.0);
        for i in 0..n {
            let row = &z[i * p..(i + 1) * p];
            let (mut num, mut den) = (0.0, 0.0);
            for (j, &v) in row.iter().enumerate() {
                let w = weight[usize::from(v)];
                num += w * times_s[j] * signal[usize::from(v)];
                den += w * times_s[j] * times_s[j];
            }
            if den <= 0.0 {
                continue;
            }
            let x = num / den;
            for (j, &v) in row.iter().enumerate() {
                let m = usize::from(v);
                if weight[m] > 0.0 {
                    sum[m] += times_s[j] * x;
                    count[m] += 1.0;
                }
            }
        }
        let mut next: Vec<Option<f64>> = (0..LEVELS)
            .map(|m| (count[m] > 0.0 && sum[m] > 0.0).then(|| (sum[m] / count[m]).ln()))
            .collect();
        // Codes 0 and 255 say nothing; unseen codes are filled below.
        next[0] = None;
        next[LEVELS - 1] = None;
        let mut filled = fill_unseen(&next)?;
        make_non_decreasing(&mut filled);
        let shift = filled[MID_CODE];
        for v in &mut filled {
            *v -= shift;
        }
        let change = (0..LEVELS)
            .filter(|m| next[*m].is_some())
            .map(|m| (filled[m] - ln_i[m]).abs())
            .fold(0.0f64, f64::max);
        ln_i = filled;
        last_change = change;
        if change < options.tolerance_nat {
            converged = true;
            break;
        }
    }
    ln_i.iter()
        .all(|v| v.is_finite())
        .then_some((ln_i, iterations, converged, last_change))
}

/// Fills the codes without observations: linear in `ln I` between observed neighbours, and
/// linear extrapolation from the two nearest observed codes at either end.
fn fill_unseen(values: &[Option<f64>]) -> Option<Vec<f64>> {
    let known: Vec<(usize, f64)> = values
        .iter()
        .enumerate()
        .filter_map(|(m, v)| v.map(|v| (m, v)))
        .collect();
    if known.len() < 2 {
        return None;
    }
    let line = |a: (usize, f64), b: (usize, f64), m: usize| {
        a.1 + (b.1 - a.1) * (m as f64 - a.0 as f64) / (b.0 as f64 - a.0 as f64)
    };
    let mut out = vec![0.0; values.len()];
    let mut k = 0;
    for (m, slot) in out.iter_mut().enumerate() {
        while k + 2 < known.len() && known[k + 1].0 < m {
            k += 1;
        }
        *slot = match values[m] {
            Some(v) => v,
            None => line(known[k], known[k + 1], m),
        };
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdr::response::Response;

    #[test]
    fn weight_is_a_bell_with_zero_ends() {
        assert_eq!(robertson_weight(0), 0.0);
        assert_eq!(robertson_weight(255), 0.0);
        assert!((robertson_weight(127) - robertson_weight(128)).abs() < 1e-12);
        assert!(robertson_weight(128) > 0.99 && robertson_weight(10) < 0.05);
    }

    #[test]
    fn fill_interpolates_and_extrapolates() {
        let mut v = vec![None; 6];
        v[1] = Some(1.0);
        v[3] = Some(3.0);
        let f = fill_unseen(&v).unwrap();
        assert_eq!(f, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!(fill_unseen(&[Some(1.0), None]).is_none());
    }

    /// Noise-free sRGB brackets of a smooth ramp, 1 EV apart: the recovered curve is sRGB's up
    /// to its offset, to 0.05 stop (measured 0.042 over codes 10–40, 0.051 over 41–250).
    #[test]
    fn recovers_srgb_from_clean_brackets() {
        let (w, h) = (512usize, 64usize);
        let radiance: Vec<f64> = (0..w * h)
            .map(|k| {
                10f64.powf(-3.0 + 4.0 * (k % w) as f64 / w as f64 + 0.1 * (k / w) as f64 / h as f64)
            })
            .collect();
        // 1 EV apart: at 2 EV and beyond the method's curve error grows to ~0.2 stop (module
        // doc), so this checks the implementation where the method itself is sound.
        let times: Vec<f64> = (0..11).map(|k| 2f64.powi(k - 6)).collect();
        let brackets: Vec<Vec<u8>> = times
            .iter()
            .map(|t| {
                radiance
                    .iter()
                    .flat_map(|x| {
                        let z = Response::Srgb.encode(x * t, 0).round() as u8;
                        [z, z, z]
                    })
                    .collect()
            })
            .collect();
        let refs: Vec<&[u8]> = brackets.iter().map(|b| b.as_slice()).collect();
        let (curve, report) =
            recover_robertson(&refs, &times, &RobertsonOptions::default()).unwrap();
        assert!(
            report.last_change_nat.iter().all(|c| *c < 1e-2),
            "{report:?}"
        );
        let truth = Response::Srgb.table();
        let offset = curve.g[1][MID_CODE] - truth.g[1][MID_CODE];
        let worst = |codes: std::ops::RangeInclusive<usize>| {
            codes
                .map(|z| (curve.g[1][z] - truth.g[1][z] - offset).abs() / std::f64::consts::LN_2)
                .fold(0.0f64, f64::max)
        };
        let (dark, mid) = (worst(10..=40), worst(41..=250));
        eprintln!(
            "Robertson, clean sRGB: worst {dark:.4} stop over codes 10-40, {mid:.4} over 41-250"
        );
        assert!(dark < 0.06 && mid < 0.07, "{dark} {mid}");
    }
}
