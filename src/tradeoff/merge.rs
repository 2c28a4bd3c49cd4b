//! Merge stage: LDR brackets of a known probe (physical sky with the sun burnt in, ~10⁷
//! dynamic range) shot through a film-like S-curve ([`Response::FILMIC`]) the merge does not
//! know, quantised and clipped to 8 bits; response recovered (Debevec–Malik) and merged; scored
//! against the probe itself.
//!
//! Error: solid-angle-weighted RMS of `ln E_merged − ln E_true` (nepers, ≈ relative error)
//! over every pixel and channel, after removing the one global offset a recovered response
//! cannot know (mean over pixels some bracket saw). Extra: the error of the total energy
//! (luminance × solid angle), which the sun dominates. Time: recovery plus merge (rendering the
//! brackets is the camera's job and is not counted).
//!
//! Series: bracket count over a fixed EV 10–31 span (count and spacing together), 2-EV
//! spacing from EV 10 with a growing span (does the span reach the sun?), the smoothness λ and
//! the sample count at 8 brackets 3 EV apart.

use super::{Row, Stage, StageReport, TradeoffError, TradeoffOptions, timed};
use crate::color::luminance;
use crate::hdr::brackets::{render_bracket, shutter_time_s};
use crate::hdr::ldr::LdrImage;
use crate::hdr::merge::{Weighting, merge};
use crate::hdr::response::{RecoverOptions, Response, recover_debevec};
use crate::panorama::{Panorama, row_solid_angle};
use crate::sky::DiscMode;
use crate::sky::probe::{ProbeQuality, ProbeRequest, make_probe};

fn err(e: impl std::fmt::Display) -> TradeoffError {
    TradeoffError::stage(Stage::Merge, e)
}

/// Scores of one merge: (log-radiance RMS, relative energy error, seconds).
fn run(
    truth: &Panorama,
    evs: &[f64],
    options: RecoverOptions,
    min_s: f64,
) -> Result<(f64, f64, f64), TradeoffError> {
    let (w, h) = (truth.width(), truth.height());
    let images: Vec<LdrImage> = evs
        .iter()
        .map(|&ev| {
            LdrImage::from_u8(
                &format!("ev{ev}"),
                w,
                h,
                render_bracket(truth.pixels(), ev, &Response::FILMIC),
            )
        })
        .collect();
    let times: Vec<f64> = evs
        .iter()
        .map(|&ev| shutter_time_s(ev, 8.0, 100.0))
        .collect();
    let codes: Vec<&[u8]> = images
        .iter()
        .map(|i| match &i.codes {
            crate::hdr::ldr::Codes::U8(c) => c.as_slice(),
            crate::hdr::ldr::Codes::U16(_) => unreachable!("8-bit brackets"),
        })
        .collect();
    let refs: Vec<&LdrImage> = images.iter().collect();
    let (merged, time_s) = timed(min_s, || {
        let curve = recover_debevec(&codes, &times, &options).map_err(err)?;
        merge(&refs, &times, &curve, Weighting::Hat).map_err(err)
    });
    let merged = merged?;
    // Global offset from pixels some bracket saw.
    let (mut off, mut off_w) = (0.0, 0.0);
    let weight = |k: usize| row_solid_angle(k / w, w, h);
    for (k, (m, t)) in merged.pixels.iter().zip(truth.pixels()).enumerate() {
        if merged.mask[k] != 0 {
            continue;
        }
        for c in 0..3 {
            if m[c] > 0.0 && t[c] > 0.0 {
                off += weight(k) * (f64::from(m[c]).ln() - f64::from(t[c]).ln());
                off_w += weight(k);
            }
        }
    }
    let off = if off_w > 0.0 { off / off_w } else { 0.0 };
    let (mut se, mut sw, mut e_m, mut e_t) = (0.0, 0.0, 0.0, 0.0);
    for (k, (m, t)) in merged.pixels.iter().zip(truth.pixels()).enumerate() {
        let wk = weight(k);
        for c in 0..3 {
            if t[c] > 0.0 {
                // A merged zero is "below a code": count it at the smallest positive f32.
                let lm = f64::from(m[c].max(f32::MIN_POSITIVE)).ln() - off;
                let d = lm - f64::from(t[c]).ln();
                se += wk * d * d;
                sw += wk;
            }
        }
        e_m += wk * f64::from(luminance(*m)) * (-off).exp();
        e_t += wk * f64::from(luminance(*t));
    }
    Ok((
        (se / sw.max(1e-300)).sqrt(),
        (e_m / e_t - 1.0).abs(),
        time_s,
    ))
}

/// Measures the merge stage.
pub fn measure(options: &TradeoffOptions) -> Result<StageReport, TradeoffError> {
    let q = options.quick;
    let width = if q { 128 } else { 512 };
    let min_s = if q { 0.0 } else { 0.3 };
    let probe = make_probe(&ProbeRequest {
        conditions: super::sky::conditions(),
        model: "physical".into(),
        quality: ProbeQuality::Standard,
        width,
        disc: DiscMode::Burn,
    })
    .map_err(err)?;
    let truth = probe.panorama;
    let (lo, hi) = (10.0, 31.0);
    let mut rows = Vec::new();
    let mut push = |series: &str,
                    setting: String,
                    knob: f64,
                    evs: &[f64],
                    o: RecoverOptions|
     -> Result<(), TradeoffError> {
        let (e, energy, s) = run(&truth, evs, o, min_s)?;
        rows.push(Row {
            stage: "merge",
            series: series.into(),
            setting,
            knob_value: knob,
            time_s: s,
            error: e,
            metric: "RMS log-radiance error (nepers)",
            extra: vec![("energy_rel_err", energy), ("brackets", evs.len() as f64)],
        });
        Ok(())
    };
    let default = RecoverOptions::default();
    let counts: &[usize] = if q {
        &[3, 5, 8, 11]
    } else {
        &[3, 4, 5, 6, 8, 11, 15, 22]
    };
    for &n in counts {
        let step = (hi - lo) / (n - 1) as f64;
        let evs: Vec<f64> = (0..n).map(|k| lo + step * k as f64).collect();
        push(
            "brackets over EV 10-31",
            format!("brackets={n} spacing={step:.2}EV"),
            n as f64,
            &evs,
            default,
        )?;
    }
    let spans: &[usize] = if q {
        &[2, 5, 8, 11]
    } else {
        &[2, 4, 6, 8, 10, 11]
    };
    for &n in spans {
        let evs: Vec<f64> = (0..n).map(|k| lo + 2.0 * k as f64).collect();
        push(
            "2-EV spacing from EV 10",
            format!("brackets={n} top=EV{}", lo + 2.0 * (n - 1) as f64),
            n as f64,
            &evs,
            default,
        )?;
    }
    let evs: Vec<f64> = (0..8).map(|k| lo + 3.0 * k as f64).collect();
    let lambdas: &[f64] = if q {
        &[1.0, 30.0, 300.0]
    } else {
        &[0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0]
    };
    for &lambda in lambdas {
        push(
            "lambda (8 brackets, 3 EV)",
            format!("lambda={lambda}"),
            lambda,
            &evs,
            RecoverOptions { lambda, ..default },
        )?;
    }
    let samples: &[usize] = if q {
        &[50, 500, 2000]
    } else {
        &[25, 50, 100, 250, 500, 1000, 2000, 8000]
    };
    for &n in samples {
        push(
            "samples (8 brackets, 3 EV)",
            format!("samples={n}"),
            n as f64,
            &evs,
            RecoverOptions {
                samples: n,
                ..default
            },
        )?;
    }
    Ok(StageReport {
        stage: Stage::Merge,
        reference: format!(
            "the {width}×{} physical probe with its sun burnt in, bracketed through a filmic \
             S-curve (contrast 1.6) at f/8 ISO 100; time is response recovery plus merge",
            width / 2
        ),
        rows,
        notes: vec![],
    })
}
