//! `velum sh project PROBE.exr`: a probe's radiance SH coefficients as JSON, with the three.js
//! and Unity layouts when bands = 3, optionally without the solar disc.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand, ValueEnum};
use glam::Vec3;
use serde_json::{Value, json};

use crate::io::atomic::write_atomically;
use crate::io::clobber::Outputs;
use crate::io::exr::read_rgb;
use crate::io::metadata::MetaValue;
use crate::panorama::Panorama;
use crate::sh::export::{to_threejs, to_unity};
use crate::sh::sun::exclude_disc;
use crate::sh::{CONVENTION, Window, project_panorama};

/// `velum sh`.
#[derive(Debug, Args)]
pub struct ShArgs {
    #[command(subcommand)]
    pub command: ShCommand,
}

/// SH subcommands.
#[derive(Debug, Subcommand)]
pub enum ShCommand {
    /// Project an equirect EXR probe onto SH (radiance coefficients, Velum's convention).
    Project(ProjectArgs),
}

/// Window names on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WindowChoice {
    /// No window.
    None,
    /// Hann window, width = bands.
    Hanning,
    /// Lanczos σ-factors, width = bands.
    Lanczos,
}

/// `velum sh project`.
#[derive(Debug, Args)]
pub struct ProjectArgs {
    /// Equirect probe (OpenEXR, width = 2 × height; docs/ARCHITECTURE.md, "Panorama mapping").
    pub probe: PathBuf,
    /// Number of SH bands (coefficients = bands²).
    #[arg(long, default_value_t = 3)]
    pub bands: usize,
    /// Window against ringing, applied after projection and recorded in the output.
    #[arg(long, value_enum, default_value_t = WindowChoice::None)]
    pub window: WindowChoice,
    /// Replace the solar disc (from the probe's velum:sun_* metadata) by the sky around it first.
    #[arg(long)]
    pub exclude_sun: bool,
    /// Write the JSON here (atomically) instead of standard output.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs `velum sh`.
pub fn run(args: &ShArgs) -> Result<()> {
    match &args.command {
        ShCommand::Project(p) => project(p),
    }
}

fn number(meta: &crate::io::metadata::Metadata, key: &str) -> Option<f64> {
    match meta.get(key) {
        Some(MetaValue::Number(x)) => Some(*x),
        Some(MetaValue::Text(t)) => t.trim().parse().ok(),
        None => None,
    }
}

fn project(args: &ProjectArgs) -> Result<()> {
    if args.bands == 0 || args.bands > 64 {
        bail!("--bands {} is out of range: expected 1 to 64", args.bands);
    }
    Outputs::new()
        .maybe("--json", args.json.as_ref())
        .check(&[&args.probe])?;
    if let Some(p) = &args.json {
        super::require_extension("--json", p, &["json"], "the coefficients as JSON", "")?;
    }
    let image = read_rgb(&args.probe)?;
    let file = args.probe.display();
    let mut panorama = Panorama::from_pixels(image.width, image.height, image.pixels)
        .with_context(|| format!("{file}: not an equirect probe"))?;
    crate::sh::project::check_radiance(&panorama).map_err(|e| anyhow!("{file}: {e}"))?;
    let mut sun_json = Value::Null;
    if args.exclude_sun {
        let az = number(&image.metadata, "sun_azimuth_deg").ok_or_else(|| {
            anyhow!("{file}: --exclude-sun needs the velum:sun_azimuth_deg attribute, which the probe lacks")
        })?;
        let el = number(&image.metadata, "sun_elevation_deg").ok_or_else(|| {
            anyhow!("{file}: --exclude-sun needs the velum:sun_elevation_deg attribute, which the probe lacks")
        })?;
        let radius = number(&image.metadata, "sun_angular_radius_deg").unwrap_or(0.2666);
        if !(az.is_finite()
            && el.is_finite()
            && radius.is_finite()
            && (0.0..=45.0).contains(&radius))
        {
            bail!(
                "{file}: sun metadata azimuth {az}°, elevation {el}°, radius {radius}° is not usable"
            );
        }
        let (a, h) = (az.to_radians(), el.to_radians());
        let d = Vec3::new(
            (h.cos() * a.sin()) as f32,
            h.sin() as f32,
            (-h.cos() * a.cos()) as f32,
        );
        let r = exclude_disc(&mut panorama, d, radius);
        eprintln!(
            "excluded the sun: {} pixels within {:.4}° of azimuth {az}°, elevation {el}° replaced by the mean of {} surrounding pixels",
            r.pixels_replaced, r.cap_radius_deg, r.ring_pixels
        );
        sun_json = json!({
            "azimuth_deg": az, "elevation_deg": el, "angular_radius_deg": radius,
            "pixels_replaced": r.pixels_replaced, "cap_radius_deg": r.cap_radius_deg,
            "fill_rgb": r.fill_rgb,
        });
    }
    let mut coefficients = project_panorama(&panorama, args.bands)?;
    let width = args.bands as f64;
    let window = match args.window {
        WindowChoice::None => Window::None,
        WindowChoice::Hanning => Window::Hanning { width },
        WindowChoice::Lanczos => Window::Lanczos { width },
    };
    coefficients = window.apply(&coefficients);
    let mut out = json!({
        "bands": coefficients.bands,
        "convention": CONVENTION,
        "basis": "real orthonormal", "cs_phase": false, "kind": "radiance", "axes": "x east, y up, z south; SH polar axis z",
        "window": coefficients.window,
        "sun_excluded": sun_json,
        "source": args.probe.display().to_string(),
        "coefficients": coefficients.rgb,
    });
    if coefficients.bands == 3 {
        out["threejs"] = json!({
            "type": "SphericalHarmonics3",
            "note": "three.js basis, order and frame equal Velum's: SphericalHarmonics3.fromArray(sh) / LightProbe JSON object.sh",
            "sh": to_threejs(&coefficients)?,
        });
        out["unity"] = json!({
            "type": "SphericalHarmonicsL2",
            "note": "sh[channel, i] = coefficients of E/pi in Unity's basis (minus signs on 1,3,5,7) and axes (x negated, left-handed)",
            "sh": to_unity(&coefficients)?,
        });
    }
    let text = serde_json::to_string_pretty(&out)?;
    match &args.json {
        Some(path) => {
            write_atomically(path, |w| writeln!(w, "{text}"))
                .with_context(|| format!("writing {}", path.display()))?;
        }
        None => super::stdout::print_line(&text)?,
    }
    Ok(())
}
