//! Virtual brackets (the paper's first route to a light probe): LDR exposures of an HDR
//! radiance map through a camera response, quantised to 8 bits and clipped, exactly what a
//! renderer or a camera would write, plus the exposure of each for the side-car.
//!
//! A bracket at EV100 `ev` records, per channel, the code `round(f(L · exposure_scale(ev)))`,
//! with `f` the response (signal 1 = saturation, `exposure::saturation_luminance`). With the
//! aperture and ISO fixed, the shutter time is `t = N² · 100 / (S · 2^ev)`.

use rayon::prelude::*;

use super::exposure::exposure_scale;
use super::response::Response;

/// Why an EV range could not be parsed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EvRangeError {
    /// Not `START:END:STEP` or a comma list.
    #[error(
        "EV range {text:?}: {message} (expected START:END:STEP, e.g. -10:+4:2, or a list -2,0,2)"
    )]
    Bad { text: String, message: String },
}

/// Parses `START:END:STEP` (inclusive, e.g. `-10:+4:2`) or a comma list (`-2,0,2`) of EV
/// offsets, in stops.
pub fn parse_ev_range(text: &str) -> Result<Vec<f64>, EvRangeError> {
    let bad = |message: &str| EvRangeError::Bad {
        text: text.to_string(),
        message: message.to_string(),
    };
    let num = |s: &str| -> Result<f64, EvRangeError> {
        s.trim()
            .trim_start_matches('+')
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("{s:?} is not a number")))
    };
    let parts: Vec<&str> = text.split(':').collect();
    let values = match parts.len() {
        1 => text.split(',').map(num).collect::<Result<Vec<_>, _>>()?,
        2 | 3 => {
            let (a, b) = (num(parts[0])?, num(parts[1])?);
            let step = if parts.len() == 3 {
                num(parts[2])?
            } else {
                1.0
            };
            if step <= 0.0 {
                return Err(bad("STEP must be positive"));
            }
            let (lo, hi) = (a.min(b), a.max(b));
            let n = ((hi - lo) / step + 1e-9).floor() as usize;
            if n > 64 {
                return Err(bad("more than 64 brackets"));
            }
            (0..=n).map(|k| lo + k as f64 * step).collect()
        }
        _ => return Err(bad("too many ':'")),
    };
    if values.is_empty() {
        return Err(bad("no exposures"));
    }
    Ok(values)
}

/// Shutter time (s) of EV100 `ev100` at f-number `f_number` and ISO `iso`.
pub fn shutter_time_s(ev100: f64, f_number: f64, iso: f64) -> f64 {
    f_number * f_number * 100.0 / (iso * 2f64.powf(ev100))
}

/// The shutter time of a bracket at `ev100`, refused (with the value) where `ev100` is outside
/// [`super::exposure::EV100_RANGE`] or the time outside
/// [`super::exposure::EXPOSURE_TIME_RANGE_S`] (a side-car `merge` could not read).
pub fn checked_shutter_time_s(
    ev100: f64,
    f_number: f64,
    iso: f64,
) -> Result<f64, super::exposure::ExposureError> {
    super::exposure::check_ev100(ev100)?;
    super::exposure::check_exposure_time(shutter_time_s(ev100, f_number, iso))
}

/// Renders one 8-bit bracket (interleaved RGB) of linear RGB `pixels` (cd/m²) at `ev100`.
pub fn render_bracket(pixels: &[[f32; 3]], ev100: f64, response: &Response) -> Vec<u8> {
    let scale = exposure_scale(ev100);
    let mut out = vec![0u8; pixels.len() * 3];
    out.par_chunks_mut(3)
        .zip(pixels.par_iter())
        .for_each(|(o, p)| {
            for c in 0..3 {
                let z = response.encode(f64::from(p[c]) * scale, c);
                o[c] = z.round().clamp(0.0, 255.0) as u8;
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(
            parse_ev_range("-10:+4:2").unwrap(),
            vec![-10.0, -8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0]
        );
        assert_eq!(parse_ev_range("-2,0,2").unwrap(), vec![-2.0, 0.0, 2.0]);
        assert!(parse_ev_range("1:2:0").is_err());
        assert!(
            parse_ev_range("a:2")
                .unwrap_err()
                .to_string()
                .contains("\"a\"")
        );
    }

    #[test]
    fn bracket_clips_and_quantises() {
        let px = [[0.0, 1.2, 1e9]];
        // EV100 0: saturation at 1.2 cd/m².
        let b = render_bracket(&px, 0.0, &Response::Srgb);
        assert_eq!(b, vec![0, 255, 255]);
        let b = render_bracket(&px, 1.0, &Response::Srgb);
        assert_eq!(b[1], (255.0 * crate::color::srgb_encode(0.5)).round() as u8);
        assert!((shutter_time_s(14.0, 8.0, 100.0) - 64.0 / 16384.0).abs() < 1e-12);
    }
}
