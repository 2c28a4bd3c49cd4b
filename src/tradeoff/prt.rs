//! PRT stage: rays per vertex against a high-ray reference, BVH against the uniform grid, and
//! what each transfer kind leaves out (DUO: shadows; DSR: interreflections) against DSI.
//!
//! Score: the relit exit luminance of every receiver vertex, `albedo · Σ_i T_i L_i` under the
//! physical sky's 3-band SH (disc-less: docs/ARCHITECTURE.md, "Lighting terms"), relative RMS against the reference
//! transfer's. Time: [`crate::prt::compute`] end to end (structure build and casting).
//! The fitted Monte Carlo constant `k` (error ≈ k/√rays) feeds
//! [`super::auto::rays_for_error`].

use super::score::relative_rms;
use super::{Row, Stage, StageReport, TradeoffError, TradeoffOptions, timed};
use crate::accel::AccelKind;
use crate::color::luminance;
use crate::prt::{PrtOptions, Transfer, TransferKind, compute};
use crate::scene::{Mesh, Role};
use crate::sh::ShCoefficients;
use crate::sky::DiscMode;
use crate::sky::probe::{ProbeQuality, ProbeRequest, make_probe};

fn err(e: impl std::fmt::Display) -> TradeoffError {
    TradeoffError::stage(Stage::Prt, e)
}

/// Relit exit luminance of the receivers.
pub fn relit_receivers(mesh: &Mesh, t: &Transfer, sky: &ShCoefficients) -> Vec<f64> {
    let n = (t.bands * t.bands).min(sky.rgb.len());
    (0..mesh.positions.len())
        .filter(|&v| mesh.role(v) == Role::Receiver)
        .map(|v| {
            let albedo = mesh.albedo(v);
            let rgb: [f32; 3] = std::array::from_fn(|c| {
                let tc = t.vertex(v, c);
                let s: f64 = (0..n).map(|i| f64::from(tc[i]) * sky.rgb[i][c]).sum();
                (f64::from(albedo[c]) * s) as f32
            });
            f64::from(luminance(rgb))
        })
        .collect()
}

/// Measures the PRT stage.
pub fn measure(options: &TradeoffOptions) -> Result<StageReport, TradeoffError> {
    let q = options.quick;
    let mesh = super::scene(options).map_err(err)?;
    let probe = make_probe(&ProbeRequest {
        conditions: super::sky::conditions(),
        model: "physical".into(),
        quality: ProbeQuality::Standard,
        width: 128,
        disc: DiscMode::Omit,
    })
    .map_err(err)?;
    let sky = crate::sh::project_panorama(&probe.panorama, 3).map_err(err)?;
    let (ref_rays, rays_list): (usize, &[usize]) = if q {
        (2048, &[16, 64, 256])
    } else {
        (16_384, &[16, 64, 256, 1024, 4096])
    };
    let min_s = if q { 0.0 } else { 0.3 };
    let base = PrtOptions::default();
    let run = |o: PrtOptions| compute(&mesh, &o).map_err(err);
    let (reference, _) = run(PrtOptions {
        rays: ref_rays,
        transfer: TransferKind::Auto,
        ..base
    })?;
    let reference = relit_receivers(&mesh, &reference, &sky);
    let mut rows = Vec::new();
    let mut k_fit = Vec::new();
    for accel in [AccelKind::Bvh, AccelKind::Grid] {
        for &rays in rays_list {
            let o = PrtOptions {
                rays,
                accel,
                ..base
            };
            let (out, time_s) = timed(min_s, || run(o));
            let (t, report) = out?;
            let e = relative_rms(&relit_receivers(&mesh, &t, &sky), &reference);
            if accel == AccelKind::Bvh {
                k_fit.push(e * (rays as f64).sqrt());
            }
            rows.push(Row {
                stage: "prt",
                series: format!("rays ({accel:?})").to_lowercase(),
                setting: format!("rays={rays} accel={accel:?}").to_lowercase(),
                knob_value: rays as f64,
                time_s,
                error: e,
                metric: "relative RMS relit receiver luminance vs high-ray reference",
                extra: vec![
                    ("rays_per_s", report.rays_per_s),
                    ("build_s", report.build_s),
                ],
            });
        }
    }
    // Transfer kinds against DSI with two bounces at the reference ray count.
    let mid = rays_list[rays_list.len() - 1];
    let (dsi_ref, _) = run(PrtOptions {
        rays: ref_rays,
        transfer: TransferKind::Dsi,
        bounces: 2,
        ..base
    })?;
    let dsi_ref = relit_receivers(&mesh, &dsi_ref, &sky);
    let kinds = [
        ("transfer=duo", TransferKind::Duo, 0, 0.0),
        ("transfer=dsr", TransferKind::Dsr, 0, 1.0),
        ("transfer=dsi bounces=1", TransferKind::Dsi, 1, 2.0),
        ("transfer=dsi bounces=2", TransferKind::Dsi, 2, 3.0),
    ];
    for (setting, transfer, bounces, knob) in kinds {
        let o = PrtOptions {
            rays: mid,
            transfer,
            bounces,
            ..base
        };
        let (out, time_s) = timed(min_s, || run(o));
        let (t, _) = out?;
        rows.push(Row {
            stage: "prt",
            series: "transfer kind".into(),
            setting: format!("{setting} rays={mid}"),
            knob_value: knob,
            time_s,
            error: relative_rms(&relit_receivers(&mesh, &t, &sky), &dsi_ref),
            metric: "relative RMS relit receiver luminance vs DSI 2 bounces",
            extra: vec![],
        });
    }
    k_fit.sort_by(f64::total_cmp);
    let k = k_fit[k_fit.len() / 2];
    let skippable = super::auto::unshadowable_vertices(&mesh);
    let receivers = (0..mesh.positions.len())
        .filter(|&v| mesh.role(v) == Role::Receiver)
        .count();
    Ok(StageReport {
        stage: Stage::Prt,
        reference: format!(
            "{} vertices ({receivers} receivers), {} triangles; reference: the same transfer \
             at {ref_rays} rays per vertex (kinds: DSI, 2 bounces, {ref_rays} rays); sky: 3-band \
             SH of the physical probe",
            mesh.positions.len(),
            mesh.triangles.len()
        ),
        rows,
        notes: vec![
            format!(
                "Monte Carlo constant: relit error ≈ {k:.2}/√rays on this scene (median over the \
                 BVH sweep), so 1 % needs {} rays and 5 % {} (auto::rays_for_error).",
                super::auto::rays_for_error(k, 0.01),
                super::auto::rays_for_error(k, 0.05)
            ),
            format!(
                "{} of {receivers} receiver vertices can be shadowed by nothing (the whole \
                 scene's bounds lie below their tangent plane): auto gives them DUO, no rays.",
                skippable
                    .iter()
                    .zip(0..)
                    .filter(|(s, v)| **s && mesh.role(*v) == Role::Receiver)
                    .count()
            ),
        ],
    })
}
