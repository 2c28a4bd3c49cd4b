//! SH stage: bands 1–8, with and without a Hann window, against the irradiance of the probe
//! integrated directly over its pixels (no SH), at normals spread over the sphere (Fibonacci).
//!
//! Series: `sky` (disc-less sky and ground projected, scored against the same map's direct
//! irradiance), `sky, Hann`, `sun in SH` (disc burnt in and projected) and `sun in SH, Hann`,
//! and `sun separate` (sky SH plus the sun's exact term: docs/ARCHITECTURE.md, "Lighting terms") — the last
//! three against the burnt map's direct irradiance. Error: relative RMS of irradiance luminance
//! over the normals. Time: projection plus evaluation at every normal.
//!
//! The data-driven band choice ([`super::auto::irradiance_bands`]) is scored here too: its pick
//! for 1 % is reported next to the measured errors.

use glam::Vec3;

use super::score::relative_rms;
use super::{Row, Stage, StageReport, TradeoffError, TradeoffOptions, timed};
use crate::color::luminance;
use crate::panorama::Panorama;
use crate::sh::{Window, irradiance_at, project_panorama};
use crate::sky::probe::{ProbeQuality, ProbeRequest, make_probe};
use crate::sky::{DiscMode, SunLight};

/// `n` unit normals on a Fibonacci spiral.
pub fn fibonacci_normals(n: usize) -> Vec<Vec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let y = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = golden * k as f64;
            Vec3::new((r * phi.cos()) as f32, y as f32, (r * phi.sin()) as f32)
        })
        .collect()
}

fn err(e: impl std::fmt::Display) -> TradeoffError {
    TradeoffError::stage(Stage::Sh, e)
}

fn lum(c: [f64; 3]) -> f64 {
    f64::from(luminance(c.map(|x| x as f32)))
}

/// SH irradiance luminance of `p` at `normals` with `bands` and `window`, plus the sun's exact
/// term when given.
fn sh_irradiance(
    p: &Panorama,
    bands: usize,
    window: Window,
    sun: Option<&SunLight>,
    normals: &[Vec3],
) -> Result<Vec<f64>, TradeoffError> {
    let sh = window.apply(&project_panorama(p, bands).map_err(err)?);
    Ok(normals
        .iter()
        .map(|n| {
            let e = lum(irradiance_at(&sh, n.as_dvec3().to_array()));
            e + sun.map_or(0.0, |s| lum(s.irradiance_on(*n)))
        })
        .collect())
}

/// Measures the SH stage.
pub fn measure(options: &TradeoffOptions) -> Result<StageReport, TradeoffError> {
    let q = options.quick;
    let width = if q { 128 } else { 512 };
    let min_s = if q { 0.0 } else { 0.2 };
    let normals = fibonacci_normals(if q { 48 } else { 256 });
    let request = |disc| ProbeRequest {
        conditions: super::sky::conditions(),
        model: "physical".into(),
        quality: ProbeQuality::Standard,
        width,
        disc,
    };
    let sky = make_probe(&request(DiscMode::Omit)).map_err(err)?;
    let burnt = make_probe(&request(DiscMode::Burn)).map_err(err)?;
    let direct =
        |p: &Panorama| -> Vec<f64> { normals.iter().map(|n| lum(p.irradiance_on(*n))).collect() };
    let sky_ref = direct(&sky.panorama);
    let all_ref = direct(&burnt.panorama);
    let max_bands = 8;
    let mut rows = Vec::new();
    type Case<'a> = (&'a str, &'a Panorama, bool, Option<&'a SunLight>, &'a [f64]);
    let cases: [Case; 5] = [
        ("sky", &sky.panorama, false, None, &sky_ref),
        ("sky, Hann", &sky.panorama, true, None, &sky_ref),
        ("sun in SH", &burnt.panorama, false, None, &all_ref),
        ("sun in SH, Hann", &burnt.panorama, true, None, &all_ref),
        (
            "sun separate",
            &sky.panorama,
            false,
            Some(&sky.sun),
            &all_ref,
        ),
    ];
    for (series, pano, hann, sun, reference) in cases {
        for bands in 1..=max_bands {
            let window = if hann {
                Window::Hanning {
                    width: bands as f64,
                }
            } else {
                Window::None
            };
            let (e, time_s) = timed(min_s, || sh_irradiance(pano, bands, window, sun, &normals));
            rows.push(Row {
                stage: "sh",
                series: series.into(),
                setting: format!("bands={bands}{}", if hann { " window=hann" } else { "" }),
                knob_value: bands as f64,
                time_s,
                error: relative_rms(&e?, reference),
                metric: "relative RMS irradiance error vs direct integration",
                extra: vec![("coefficients", (bands * bands) as f64)],
            });
        }
    }
    let high = project_panorama(&sky.panorama, 16).map_err(err)?;
    let mut notes = Vec::new();
    for tol in [0.01, 0.001] {
        let pick = super::auto::irradiance_bands(&high, tol);
        let measured = rows
            .iter()
            .find(|r| r.series == "sky" && r.knob_value == pick as f64)
            .map(|r| r.error);
        notes.push(format!(
            "auto bands for {:.1} % irradiance error (sky, from band energies): {pick}; measured \
             error at that count: {}",
            tol * 100.0,
            measured.map_or("beyond the sweep".into(), |e| format!("{:.3} %", e * 100.0))
        ));
    }
    Ok(StageReport {
        stage: Stage::Sh,
        reference: format!(
            "irradiance by direct integration over the {width}×{} physical probe's pixels at {} \
             normals; time is projection plus evaluation",
            width / 2,
            normals.len()
        ),
        rows,
        notes,
    })
}
