//! The PNG preview of linear pixels: a meter picks the exposure, an operator tone-maps to 8-bit
//! sRGB. Every writer of a preview (`velum probe --png`, a sequence's contact sheet, `velum
//! merge --png`, a bake's layer PNGs, `velum tonemap`) goes through [`preview`]; what differs
//! is only the metering rule, a [`Meter`] (docs/ARCHITECTURE.md, "Previews").

use super::exposure::{
    auto_ev100, ev100_from_average_luminance, exposure_scale, log_average_luminance,
};
use super::tonemap::{Operator, tonemap_to_srgb8};
use crate::color::luminance;
use crate::panorama::row_solid_angle;

/// How a preview's exposure is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Meter<'a> {
    /// A given EV100 (the user's `--ev100`).
    Ev100(f64),
    /// An exposure scale already metered (on another image: a bake's layers share the
    /// total's).
    Scale(f32),
    /// A reflected-light meter on the whole image: the log-average luminance, weighted by
    /// solid angle when the image is an equirect panorama ([`auto_ev100`]).
    LogAverage,
    /// A meter on the sky of an equirect panorama: its upper half, each pixel capped at
    /// `cap_cdm2` (the disc left out), weighted by solid angle, then opened up one stop — the
    /// meter places the average at 12.5 % grey, which a filmic curve renders dim;
    /// photographers open up a stop for skies.
    Sky { cap_cdm2: f32 },
    /// The brightest of several regions (a contact sheet's tiles' skies), each log-averaged
    /// uniformly, opened up one stop as [`Meter::Sky`]; no region (or a black one) meters
    /// as 10⁻³ cd/m².
    Brightest(&'a [&'a [[f32; 3]]]),
    /// `target` over the 99th percentile of the lit pixels' luminance (a lightmap in lux).
    Percentile99 { target: f32 },
}

/// A metered exposure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metered {
    /// EV100, where the meter works in EV100 (not for [`Meter::Scale`] and
    /// [`Meter::Percentile99`]).
    pub ev100: Option<f64>,
    /// Multiplier from the pixels' units to the tone curve's input.
    pub scale: f32,
}

/// An 8-bit sRGB preview.
#[derive(Debug, Clone, PartialEq)]
pub struct Preview {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major RGB bytes.
    pub rgb8: Vec<u8>,
    /// The exposure it was made at.
    pub exposure: Metered,
}

impl Preview {
    /// Paints the pixels where `mask` is true in one flat colour (a contact sheet's missing
    /// tiles).
    pub fn paint(&mut self, mask: &[bool], rgb: [u8; 3]) {
        for (k, m) in mask.iter().enumerate() {
            if *m {
                self.rgb8[3 * k..3 * k + 3].copy_from_slice(&rgb);
            }
        }
    }
}

/// The exposure `meter` picks for `pixels` (row-major, `width` wide).
pub fn meter(pixels: &[[f32; 3]], width: usize, rule: &Meter) -> Metered {
    let from_ev = |ev100: f64| Metered {
        ev100: Some(ev100),
        scale: exposure_scale(ev100) as f32,
    };
    match *rule {
        Meter::Ev100(ev) => from_ev(ev),
        Meter::Scale(scale) => Metered { ev100: None, scale },
        Meter::LogAverage => from_ev(auto_ev100(pixels, width)),
        Meter::Sky { cap_cdm2 } => from_ev(sky_ev100(pixels, width, cap_cdm2)),
        Meter::Brightest(regions) => {
            let best = regions
                .iter()
                .map(|r| log_average_luminance(r, None))
                .fold(0.0, f64::max);
            from_ev(ev100_from_average_luminance(best.max(1e-3)) - 1.0)
        }
        Meter::Percentile99 { target } => Metered {
            ev100: None,
            scale: target / percentile99_luminance(pixels),
        },
    }
}

/// Meters `pixels` (row-major, `width` wide) by `rule` and tone-maps them with `operator`.
pub fn preview(pixels: &[[f32; 3]], width: usize, rule: &Meter, operator: Operator) -> Preview {
    let exposure = meter(pixels, width, rule);
    Preview {
        width,
        height: pixels.len() / width.max(1),
        rgb8: tonemap_to_srgb8(pixels, exposure.scale, operator),
        exposure,
    }
}

/// [`Meter::Sky`]'s EV100, row by row (a large probe needs no copy).
fn sky_ev100(pixels: &[[f32; 3]], width: usize, cap_cdm2: f32) -> f64 {
    let height = pixels.len() / width.max(1);
    let (mut sum, mut total) = (0.0f64, 0.0f64);
    for (j, row) in pixels.chunks(width.max(1)).take(height / 2).enumerate() {
        let weight = row_solid_angle(j, width, height);
        for px in row {
            let y = f64::from(luminance(px.map(|c| c.min(cap_cdm2)))).max(1e-6);
            sum += weight * y.ln();
            total += weight;
        }
    }
    let average = if total > 0.0 {
        (sum / total).exp()
    } else {
        0.0
    };
    ev100_from_average_luminance(average) - 1.0
}

/// The 99th percentile of the lit (positive) pixels' luminance, at least 10⁻⁶ (1 when none
/// is lit).
fn percentile99_luminance(pixels: &[[f32; 3]]) -> f32 {
    let mut lum: Vec<f32> = pixels
        .iter()
        .map(|p| luminance(*p))
        .filter(|l| *l > 0.0)
        .collect();
    lum.sort_by(f32::total_cmp);
    lum.get(lum.len() * 99 / 100)
        .copied()
        .unwrap_or(1.0)
        .max(1e-6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meters_agree_with_their_rules() {
        let pixels = vec![[100.0f32, 100.0, 100.0]; 8 * 4];
        let ev = meter(&pixels, 8, &Meter::Ev100(10.0));
        assert_eq!(ev.scale, exposure_scale(10.0) as f32);
        let sky = meter(&pixels, 8, &Meter::Sky { cap_cdm2: 1e9 });
        let whole = meter(&pixels, 8, &Meter::LogAverage);
        // A uniform panorama: the sky's meter is the whole image's, opened up one stop.
        assert!((sky.ev100.unwrap() - (whole.ev100.unwrap() - 1.0)).abs() < 1e-9);
        let lux = meter(&pixels, 8, &Meter::Percentile99 { target: 1.5 });
        assert!((lux.scale - 1.5 / 100.0).abs() < 1e-6);
        let none = meter(&pixels, 8, &Meter::Brightest(&[]));
        assert_eq!(none.ev100, Some(ev100_from_average_luminance(1e-3) - 1.0));
        let mut p = preview(&pixels, 8, &Meter::Scale(0.0), Operator::Aces);
        p.paint(&[true], [40, 40, 40]);
        assert_eq!(
            (p.width, p.height, &p.rgb8[..4]),
            (8, 4, &[40, 40, 40, 0][..])
        );
    }
}
