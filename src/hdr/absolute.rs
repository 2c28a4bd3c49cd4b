//! Absolute calibration of a merged radiance map: from relative `E` (the response curve's own
//! units) to luminance in cd/m² (docs/ARCHITECTURE.md, "Units"), either from the camera's exposure or from a known
//! reference luminance.
//!
//! From the camera: a bracket of shutter `t` at `EV100` saturates (top code, curve signal
//! `exp(g(255))`) at `L_sat = 1.2 · 2^EV100` cd/m² (the saturation-based model of
//! `exposure`), so `L = E · t · L_sat · exp(−g_c(255))`, per channel `c`. With fixed aperture and
//! ISO, `t · L_sat = 1.2 · 100 · N² / S` is the same for every bracket. The top knot of a
//! recovered curve is measured from where the brackets clip (`saturation`), so this
//! calibration is good to a few hundredths of a stop on lossless brackets (measured in
//! `tests/hdr_merge.rs`); an analytic or measured curve makes it exact.

use super::exposure::saturation_luminance;
use super::response::ResponseCurve;

/// Per-channel scale taking merged `E` to cd/m², for a bracket of `time_s` at `ev100`.
pub fn scale_from_ev100(curve: &ResponseCurve, ev100: f64, time_s: f64) -> [f64; 3] {
    let k = time_s * saturation_luminance(ev100);
    std::array::from_fn(|c| k * (-curve.saturation_offset(c)).exp())
}

/// Scale that makes the mean luminance of `pixels[region]` equal `reference_cdm2` (same for
/// every channel, so colour is kept). `None` if the region is black.
pub fn scale_from_reference(
    pixels: &[[f32; 3]],
    width: usize,
    region: Option<[usize; 4]>,
    reference_cdm2: f64,
) -> Option<f64> {
    let height = pixels.len() / width.max(1);
    let [x0, y0, w, h] = region.unwrap_or([0, 0, width, height]);
    let mut sum = 0.0f64;
    let mut n = 0usize;
    for y in y0..(y0 + h).min(height) {
        for x in x0..(x0 + w).min(width) {
            sum += f64::from(crate::color::luminance(pixels[y * width + x]));
            n += 1;
        }
    }
    let mean = sum / n.max(1) as f64;
    (n > 0 && mean > 0.0 && reference_cdm2 > 0.0).then(|| reference_cdm2 / mean)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdr::response::Response;

    #[test]
    fn ev100_scale_inverts_the_bracket_model() {
        // A pixel at 0.18 L_sat in an sRGB bracket of 1/100 s at EV100 12.
        let curve = Response::Srgb.table();
        let ev = 12.0;
        let z = Response::Srgb.encode(0.18, 1).round();
        let l = Response::Srgb.decode(z, 1) * saturation_luminance(ev);
        let e = curve.g_at(z, 1).exp() / 0.01;
        let s = scale_from_ev100(&curve, ev, 0.01);
        assert!((e * s[1] / l - 1.0).abs() < 1e-6);
        let px = vec![[2.0f32; 3]; 4];
        assert!((scale_from_reference(&px, 2, None, 100.0).unwrap() - 50.0).abs() < 1e-4);
        assert!(scale_from_reference(&[[0.0; 3]], 1, None, 1.0).is_none());
    }
}
