//! Where a recovered response curve saturates: the signal at which each channel's code first
//! reaches the top (255), measured from the brackets themselves.
//!
//! A recovered curve `g` is known up to a constant per channel (the `g(128) = 0` gauge). The
//! saturation-based camera model (`exposure`, `absolute`) ties the top code to `L_sat`, so an
//! absolute merge needs `g(255)` — the one knot the least squares cannot see: the hat weight
//! is zero there and nearly zero beside it, so the solve only extrapolates the curve's slope.
//! For a film-like shoulder that extrapolation runs low by up to half a stop, and differently
//! per channel (a colour cast). The brackets do know where clipping starts: a pixel-channel
//! whose code is 255 in bracket `j` had a signal above it, one at 254 or below had less. Its
//! signal in bracket `j` is `ln X = ln E + ln Δt_j`, with `ln E` merged from the *other*
//! brackets' well-exposed codes (mid-range, where `g` is well determined). The threshold that
//! best separates "clipped" from "not clipped" is the signal at the rounding boundary
//! (code 254.5); half a code of slope above it is `g(255)`. What this gains over the
//! extrapolated knot is measured in BENCHMARKS.md ("HDR: measured saturation knot").

use super::response::{LEVELS, ResponseCurve, hat_weight, make_non_decreasing};

/// Codes used to merge `ln E` for the anchor: well inside the curve, away from both ends.
const WELL_EXPOSED: std::ops::RangeInclusive<u8> = 16..=235;
/// At most this many pixels are visited (a regular subsample in memory order).
const MAX_PIXELS: usize = 1 << 18;
/// Fewer clipped or unclipped observations near the threshold than this: keep the solve's
/// extrapolated top knot.
const MIN_EACH: usize = 40;
/// Only observations within this many nats of the extrapolated top take part.
const WINDOW_NAT: f64 = 1.5;

/// The measured top knot per channel (`None` where the brackets do not show clipping often
/// enough to measure it), in the curve's own gauge.
pub fn measured_top(curve: &ResponseCurve, codes: &[&[u8]], times_s: &[f64]) -> [Option<f64>; 3] {
    let ln_t: Vec<f64> = times_s.iter().map(|t| t.ln()).collect();
    let pixels = codes.first().map_or(0, |c| c.len() / 3);
    let step = pixels.div_ceil(MAX_PIXELS).max(1);
    std::array::from_fn(|c| {
        let g = &curve.g[c];
        let top = g[LEVELS - 1];
        // (ln X in bracket j, clipped there?)
        let mut observations: Vec<(f64, bool)> = Vec::new();
        for k in (0..pixels).step_by(step) {
            let mut sum = 0.0;
            let mut weight = 0.0;
            for (j, bracket) in codes.iter().enumerate() {
                let z = bracket[3 * k + c];
                if WELL_EXPOSED.contains(&z) {
                    let w = hat_weight(usize::from(z));
                    sum += w * (g[usize::from(z)] - ln_t[j]);
                    weight += w;
                }
            }
            if weight <= 0.0 {
                continue;
            }
            for (j, bracket) in codes.iter().enumerate() {
                let z = bracket[3 * k + c];
                if z < 200 {
                    continue;
                }
                // The bracket being classified must not inform its own ln E (leave it out).
                let (s, w) = if WELL_EXPOSED.contains(&z) {
                    let wz = hat_weight(usize::from(z));
                    (sum - wz * (g[usize::from(z)] - ln_t[j]), weight - wz)
                } else {
                    (sum, weight)
                };
                if w <= 0.0 {
                    continue;
                }
                let ln_x = s / w + ln_t[j];
                if (ln_x - top).abs() <= WINDOW_NAT {
                    observations.push((ln_x, z == u8::MAX));
                }
            }
        }
        let threshold = separating_threshold(&mut observations)?;
        // Half a code of the curve's slope just below the top: from 254.5 to 255.
        let slope = (g[LEVELS - 2] - g[LEVELS - 4]) / 2.0;
        Some(threshold + 0.5 * slope.max(0.0))
    })
}

/// The threshold on `ln X` that misclassifies the fewest observations as clipped / not
/// clipped (the middle of the best run of thresholds). `None` if either class is too small.
fn separating_threshold(observations: &mut [(f64, bool)]) -> Option<f64> {
    let clipped = observations.iter().filter(|o| o.1).count();
    let unclipped = observations.len() - clipped;
    if clipped < MIN_EACH || unclipped < MIN_EACH {
        return None;
    }
    observations.sort_by(|a, b| a.0.total_cmp(&b.0));
    // errors(i) for a threshold just below observation i: clipped below + unclipped above.
    let mut errors = unclipped;
    let mut best = errors;
    let (mut first, mut last) = (0usize, 0usize);
    for (i, o) in observations.iter().enumerate() {
        if o.1 {
            errors += 1;
        } else {
            errors -= 1;
        }
        if errors < best {
            best = errors;
            first = i + 1;
            last = i + 1;
        } else if errors == best {
            last = i + 1;
        }
    }
    let at = |i: usize| {
        let n = observations.len();
        match i {
            0 => observations[0].0,
            i if i >= n => observations[n - 1].0,
            i => 0.5 * (observations[i - 1].0 + observations[i].0),
        }
    };
    Some(0.5 * (at(first) + at(last)))
}

/// Replaces each channel's top knot by the measured one, where it could be measured, keeping
/// the curve non-decreasing. Returns which channels were re-anchored.
pub fn anchor_top(curve: &mut ResponseCurve, codes: &[&[u8]], times_s: &[f64]) -> [bool; 3] {
    let tops = measured_top(curve, codes, times_s);
    std::array::from_fn(|c| match tops[c] {
        Some(top) if top.is_finite() => {
            let g = &mut curve.g[c];
            g[LEVELS - 1] = top.max(g[LEVELS - 2]);
            make_non_decreasing(g);
            true
        }
        _ => false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_separates_two_noisy_classes() {
        // Clipped above 0.0 with a little overlap: the threshold lands near 0.
        let mut obs: Vec<(f64, bool)> = (0..400)
            .map(|i| {
                let x = -1.0 + 2.0 * (i as f64 + 0.5) / 400.0;
                let flip = i % 37 == 0;
                (x, (x > 0.0) ^ flip)
            })
            .collect();
        let t = separating_threshold(&mut obs).unwrap();
        assert!(t.abs() < 0.02, "{t}");
        let mut few: Vec<(f64, bool)> = (0..30).map(|i| (i as f64, i > 15)).collect();
        assert!(separating_threshold(&mut few).is_none());
    }
}
