//! `velum probe` (an HDR light probe for a site, instant and weather) and `velum sky sample`
//! (a model's radiance direction by direction).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use chrono::{DateTime, Datelike, Utc};
use clap::{Args, Subcommand};
use serde_json::json;

use super::progress::progress_bar;
use super::{PlaceArgs, WhenArgs};
use crate::color::luminance;
use crate::hdr::exposure::{ev100_from_average_luminance, exposure_scale};
use crate::hdr::tonemap::{Operator, tonemap_to_srgb8};
use crate::io::atomic::{OutputSet, write_bytes_atomically};
use crate::io::clobber::Outputs;
use crate::io::epw::EpwFile;
use crate::io::exr::{ExrPrecision, write_rgb};
use crate::io::ldr::{write_png_rgb8, write_radiance_hdr};
use crate::io::metadata::Metadata;
use crate::sky::cube::{FACE_NAMES, cube_face};
use crate::sky::measured::{epw_hour, epw_site};
use crate::sky::models::build_model;
use crate::sky::ozone::{DEFAULT_OZONE_DU, climatological_ozone_du};
use crate::sky::perez::MeasuredSky;
use crate::sky::physical::PhysicalQuality;
use crate::sky::probe::{Probe, ProbeQuality, ProbeRequest, make_probe, make_probe_with_progress};
use crate::sky::weather::{
    ALBEDO_RANGE, AOD_RANGE, CIE_TYPE_RANGE, CLOUD_COVER_RANGE, TURBIDITY_RANGE, find_weather,
};
use crate::sky::{DiscMode, SkyConditions};
use crate::sun::{Refraction, SunOptions, solar_position, world_direction};
use crate::time::{format_utc_iso, parse_date, parse_time_of_day};

/// The sky's inputs shared by `probe` and `sky sample`.
#[derive(Debug, Clone, Args)]
pub struct SkyArgs {
    #[command(flatten)]
    pub place: PlaceArgs,
    #[command(flatten)]
    pub when: WhenArgs,
    /// Weather preset (see presets/weather) or a .toml path; flags below override it.
    #[arg(long, default_value = "clear")]
    pub weather: String,
    /// Sky model: physical, hosek, hosek-spectral, preetham, cie.
    #[arg(long)]
    pub model: Option<String>,
    /// CIE standard general sky type, 1–15 (model cie).
    #[arg(long = "cie-type")]
    pub cie_type: Option<u8>,
    /// Turbidity as in Preetham/Hosek, (τ_Rayleigh + τ_aerosol)/τ_Rayleigh at 550 nm, 1–10.
    #[arg(long)]
    pub turbidity: Option<f64>,
    /// Aerosol optical depth at 550 nm (physical model; overrides turbidity).
    #[arg(long)]
    pub aod: Option<f64>,
    /// Precipitable water, cm (physical model's water-vapour absorption; default 1.4).
    #[arg(long = "precipitable-water-cm")]
    pub precipitable_water_cm: Option<f64>,
    /// Total ozone column, Dobson units (default: Van Heuklon's climatology for the site and
    /// day; 300 DU when the sun is given by --sun-elevation-deg).
    #[arg(long = "ozone-du", allow_negative_numbers = true)]
    pub ozone_du: Option<f64>,
    /// Ground albedo, 0–1.
    #[arg(long)]
    pub albedo: Option<f64>,
    /// Cloud cover fraction, 0–1.
    #[arg(long = "cloud-cover")]
    pub cloud_cover: Option<f64>,
    /// Global horizontal illuminance, lux, for models without an absolute level of their own.
    #[arg(long = "horizontal-illuminance-lux")]
    pub horizontal_illuminance_lux: Option<f64>,
    /// Replace the site/time sun: elevation in degrees (with --sun-azimuth-deg).
    #[arg(
        long = "sun-elevation-deg",
        allow_negative_numbers = true,
        requires = "sun_azimuth_deg"
    )]
    pub sun_elevation_deg: Option<f64>,
    /// Replace the site/time sun: azimuth in degrees clockwise from north.
    #[arg(
        long = "sun-azimuth-deg",
        allow_negative_numbers = true,
        requires = "sun_elevation_deg"
    )]
    pub sun_azimuth_deg: Option<f64>,
    /// Quality: draft, standard, high (physical: every pixel ray-marched), reference (path tracer).
    #[arg(long, value_enum, default_value_t = ProbeQuality::Standard)]
    pub quality: ProbeQuality,
    /// Measured direct normal irradiance, W/m² (model perez, with --dhi-wm2; like gendaylit -W).
    #[arg(long = "dni-wm2", allow_negative_numbers = true, requires = "dhi_wm2")]
    pub dni_wm2: Option<f64>,
    /// Measured diffuse horizontal irradiance, W/m² (model perez).
    #[arg(long = "dhi-wm2", allow_negative_numbers = true, requires = "dni_wm2")]
    pub dhi_wm2: Option<f64>,
    /// Measured direct normal illuminance, lux (model perez, with --dhi-lux; like gendaylit -L).
    #[arg(long = "dni-lux", allow_negative_numbers = true, requires = "dhi_lux")]
    pub dni_lux: Option<f64>,
    /// Measured diffuse horizontal illuminance, lux (model perez).
    #[arg(long = "dhi-lux", allow_negative_numbers = true, requires = "dni_lux")]
    pub dhi_lux: Option<f64>,
    /// EnergyPlus weather file: the record of the hour holding the instant sets the sky (model
    /// perez) and the file's station replaces --site; --date/--time are then in the file's
    /// local standard time (no daylight saving).
    #[arg(long)]
    pub epw: Option<PathBuf>,
}

/// What the sky's inputs resolve to.
pub struct ResolvedSky {
    /// Model name.
    pub model: String,
    /// Conditions for the model.
    pub conditions: SkyConditions,
    /// What it is, for the metadata.
    pub metadata: Metadata,
}

impl SkyArgs {
    /// Resolves site, instant, sun and weather into a model name and its conditions.
    pub fn resolve(&self) -> Result<ResolvedSky> {
        let epw = self.read_epw()?;
        self.resolve_at(epw.as_ref(), None)
    }

    /// Reads the `--epw` file, if any.
    pub fn read_epw(&self) -> Result<Option<EpwFile>> {
        match &self.epw {
            Some(path) => Ok(Some(EpwFile::read(path)?)),
            None => Ok(None),
        }
    }

    /// The instant named by --utc or --date/--time (the latter in the EPW file's local standard
    /// time when there is one, else in the site's zone).
    pub fn named_instant(&self, epw: Option<&EpwFile>) -> Result<Option<DateTime<Utc>>> {
        match epw {
            Some(file) if self.when.utc.is_none() => match &self.when.date {
                Some(date) => {
                    let date = parse_date(date)?;
                    let time = parse_time_of_day(self.when.time.as_deref().unwrap_or("12:00"))?;
                    Ok(Some(file.from_local_standard(date.and_time(time))))
                }
                None if self.when.time.is_some() => bail!("--time needs --date"),
                None => Ok(None),
            },
            _ => self.when.instant(&self.place.resolve()?.zone()),
        }
    }

    /// As [`SkyArgs::resolve`], with the EPW file already read and the instant given (a
    /// sequence step) instead of taken from --utc/--date/--time.
    pub fn resolve_at(
        &self,
        epw: Option<&EpwFile>,
        at: Option<DateTime<Utc>>,
    ) -> Result<ResolvedSky> {
        let weather =
            find_weather(&self.weather).with_context(|| format!("--weather {}", self.weather))?;
        self.check_flags()?;
        let mut metadata = Metadata::default();
        metadata.text("weather", weather.name.clone());
        let mut measured = self.measured_from_flags()?;
        let (elevation, azimuth, distance, altitude, climatology_ozone_du) = match (
            self.sun_elevation_deg,
            self.sun_azimuth_deg,
        ) {
            (Some(el), Some(az)) => {
                if !(-90.0..=90.0).contains(&el) {
                    bail!("--sun-elevation-deg {el}: expected a number in [-90, 90]");
                }
                if !az.is_finite() {
                    bail!(
                        "--sun-azimuth-deg {az}: expected a finite number of degrees clockwise from north"
                    );
                }
                // The sun's place replaces the site and the instant: a flag of either would be
                // silently ignored, so it is refused (--elevation-m, the observer's height, stays).
                let unused = self
                    .place
                    .any_given()
                    .or(self.when.any_given())
                    .or(self.epw.as_ref().map(|_| "--epw"));
                if let Some(flag) = unused {
                    bail!(
                        "{flag} has no effect when the sun is given by --sun-elevation-deg and --sun-azimuth-deg: leave out one or the other"
                    );
                }
                self.place.check_flags()?;
                metadata.text("sun_source", "given on the command line");
                let altitude = self.place.elevation_m.unwrap_or(0.0);
                (el, az.rem_euclid(360.0), 1.0, altitude, None)
            }
            _ => {
                let mut site = match epw {
                    Some(file) => epw_site(file),
                    None => self.place.resolve()?,
                };
                let zone = site.zone();
                let instant: DateTime<Utc> = match at {
                    Some(t) => t,
                    None => self.named_instant(epw)?.ok_or_else(|| anyhow!("give --date D --time HH:MM (site-local) or --utc ISO, or --sun-elevation-deg/--sun-azimuth-deg"))?,
                };
                // With an EPW file: the hour's record, and the sun at the hour's midpoint.
                let mut sun_instant = instant;
                if let Some(file) = epw {
                    let hour = epw_hour(file, &instant)?;
                    sun_instant = hour.sun_instant;
                    site.pressure_hpa = hour.record.pressure_pa.map(|p| p / 100.0);
                    site.temperature_c = hour.record.dry_bulb_c;
                    metadata
                        .text("epw_file", file.file.clone())
                        .number("epw_line", hour.record.line as f64)
                        .text(
                            "epw_hour",
                            format!(
                                "{:02}-{:02} hour {} (the hour ending then, local standard time UTC{:+})",
                                hour.record.month, hour.record.day, hour.record.hour, file.location.time_zone_h
                            ),
                        )
                        .text("sun_utc", format_utc_iso(&sun_instant));
                    if let Some(cover) = hour.record.total_sky_cover {
                        metadata.number("epw_total_sky_cover_tenths", cover);
                    }
                    measured = Some(hour.measured);
                }
                let options = SunOptions {
                    refraction: Refraction::Continuous {
                        pressure_hpa: site.pressure_hpa(),
                        temperature_c: site.temperature_c(),
                    },
                    ..SunOptions::default()
                };
                let p = solar_position(&sun_instant, &site.observer(), &options)?;
                metadata
                    .text("site", site.name.clone())
                    .number("latitude_deg", site.latitude_deg)
                    .number("longitude_deg", site.longitude_deg)
                    .number("site_elevation_m", site.elevation_m)
                    .text("utc", format_utc_iso(&instant))
                    .text(
                        "local_time",
                        instant
                            .with_timezone(&zone)
                            .format("%Y-%m-%d %H:%M:%S %Z")
                            .to_string(),
                    )
                    .text("sun_source", "NREL SPA, continuous refraction")
                    .number("delta_t_s", p.delta_t_s);
                let local_day = instant.with_timezone(&zone).ordinal();
                (
                    p.apparent_elevation_deg,
                    p.azimuth_deg,
                    p.earth_sun_distance_au,
                    site.elevation_m.max(0.0),
                    Some(climatological_ozone_du(
                        site.latitude_deg,
                        site.longitude_deg,
                        local_day,
                    )),
                )
            }
        };
        let (ozone_du, ozone_source) = match (self.ozone_du, climatology_ozone_du) {
            (Some(given), _) => (given, "--ozone-du"),
            (None, Some(climate)) => (climate, "Van Heuklon 1979 climatology for the site and day"),
            (None, None) => (DEFAULT_OZONE_DU, "default (no site and day)"),
        };
        metadata.text("ozone_source", ozone_source);
        let conditions = SkyConditions {
            sun_direction: world_direction(elevation, azimuth).as_vec3(),
            ozone_du,
            sun_elevation_deg: elevation,
            sun_azimuth_deg: azimuth,
            earth_sun_distance_au: distance,
            turbidity: self.turbidity.or(weather.turbidity).unwrap_or(3.0),
            aod_550: self.aod.or(weather.aod),
            ground_albedo: self.albedo.or(weather.albedo).unwrap_or(0.2),
            altitude_m: altitude,
            cie_type: self.cie_type.or(weather.cie_type).unwrap_or(12),
            horizontal_illuminance_lux: self
                .horizontal_illuminance_lux
                .or(weather.horizontal_illuminance_lux),
            cloud_cover: self.cloud_cover.or(weather.cloud_cover).unwrap_or(0.0),
            measured,
            precipitable_water_cm: self
                .precipitable_water_cm
                .unwrap_or(crate::sky::atmosphere::TURBIDITY_WATER_VAPOUR_CM),
            ..SkyConditions::default()
        };
        // Flags were checked by `check_flags` and the preset's keys by `find_weather`, each
        // naming its source; the climatology and the defaults are in range.
        // Measured weather (flags or --epw) means the Perez sky unless --model says otherwise.
        let preset_model = if conditions.measured.is_some() {
            Some("perez".to_string())
        } else {
            weather.model
        };
        let model = self
            .model
            .clone()
            .or(preset_model)
            .unwrap_or_else(|| "physical".to_string());
        if model == "perez" && conditions.measured.is_none() {
            bail!(
                "--model perez needs measured weather: --dni-wm2 D --dhi-wm2 H, --dni-lux D --dhi-lux H, or --epw FILE"
            );
        }
        metadata.number("cloud_cover", conditions.cloud_cover);
        Ok(ResolvedSky {
            model,
            conditions,
            metadata,
        })
    }
}

impl SkyArgs {
    /// Checks each numeric sky flag that is given against its range, naming the flag (the
    /// weather file's keys are checked, naming the file and key, when it is read).
    fn check_flags(&self) -> Result<()> {
        let ranges = [
            ("--turbidity", self.turbidity, TURBIDITY_RANGE),
            ("--aod", self.aod, AOD_RANGE),
            ("--albedo", self.albedo, ALBEDO_RANGE),
            ("--cloud-cover", self.cloud_cover, CLOUD_COVER_RANGE),
            (
                "--precipitable-water-cm",
                self.precipitable_water_cm,
                (0.0, 10.0),
            ),
            ("--ozone-du", self.ozone_du, (0.0, 1000.0)),
        ];
        for (flag, value, (lo, hi)) in ranges {
            if let Some(v) = value {
                check_range(flag, v, lo, hi)?;
            }
        }
        if let Some(t) = self.cie_type
            && !(CIE_TYPE_RANGE.0..=CIE_TYPE_RANGE.1).contains(&t)
        {
            bail!(
                "--cie-type {t} is outside [{}, {}]",
                CIE_TYPE_RANGE.0,
                CIE_TYPE_RANGE.1
            );
        }
        if let Some(e) = self.horizontal_illuminance_lux
            && !(e.is_finite() && e > 0.0)
        {
            bail!("--horizontal-illuminance-lux {e}: expected a positive number of lux");
        }
        Ok(())
    }

    fn measured_from_flags(&self) -> Result<Option<MeasuredSky>> {
        if self.dni_wm2.is_none() && self.dni_lux.is_none() {
            return Ok(None);
        }
        if self.epw.is_some() {
            bail!(
                "--epw gives the measured sky; leave out --dni-wm2/--dhi-wm2/--dni-lux/--dhi-lux"
            );
        }
        Ok(Some(MeasuredSky {
            dni_wm2: self.dni_wm2,
            dhi_wm2: self.dhi_wm2,
            dni_lux: self.dni_lux,
            dhi_lux: self.dhi_lux,
            source: "command line".into(),
            ..MeasuredSky::default()
        }))
    }
}

fn check_range(flag: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        bail!("{flag} {value} is outside [{lo}, {hi}]")
    }
}

/// `velum probe`.
#[derive(Debug, Clone, Args)]
pub struct ProbeArgs {
    #[command(flatten)]
    pub sky: SkyArgs,
    /// Panorama width in pixels (height = width / 2).
    #[arg(long, default_value_t = 2048)]
    pub width: usize,
    /// Burn the sun disc into the panorama (energy-conserving) or leave it out (for PRT/SH).
    #[arg(long = "sun-disc", value_enum, default_value_t = DiscMode::Burn)]
    pub sun_disc: DiscMode,
    /// Output EXR (f32 RGB, absolute units, metadata in the header).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Tone-mapped PNG preview.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Radiance .hdr copy.
    #[arg(long)]
    pub hdr: Option<PathBuf>,
    /// Directory for six cube faces (px nx py ny pz nz .exr).
    #[arg(long)]
    pub cube: Option<PathBuf>,
    /// JSON side-car with the metadata and illuminances.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Exposure of the PNG preview, EV100 (default: metered on the sky).
    #[arg(long, allow_negative_numbers = true)]
    pub ev100: Option<f64>,
    /// No progress or summary on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Sequence mode: first instant, `YYYY-MM-DDTHH:MM` local (the EPW file's standard time, or
    /// the site's zone) or an ISO UTC instant; -o is then a directory.
    #[arg(long, requires = "to", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Sequence mode: last instant (inclusive).
    #[arg(long, requires = "from", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Sequence mode: step, e.g. 1h, 30m, 1d.
    #[arg(long, default_value = "1h", requires = "from")]
    pub every: String,
    /// Sequence mode: do only shard i of n (0-based; step k belongs to shard k mod n).
    #[arg(long, requires = "from")]
    pub shard: Option<String>,
}

/// `velum sky`.
#[derive(Debug, Args)]
pub struct SkyCommand {
    #[command(subcommand)]
    pub action: SkyAction,
}

/// `velum sky …` actions.
#[derive(Debug, Subcommand)]
pub enum SkyAction {
    /// Sky radiance for directions from a CSV (`az_deg,el_deg`): adds `L_cdm2,R,G,B`.
    Sample(SampleArgs),
}

/// `velum sky sample`.
#[derive(Debug, Args)]
pub struct SampleArgs {
    #[command(flatten)]
    pub sky: SkyArgs,
    /// CSV with columns az_deg,el_deg.
    #[arg(long)]
    pub dirs: PathBuf,
    /// Output CSV (default standard output).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// Runs `velum probe`.
pub fn run_probe(args: &ProbeArgs) -> Result<()> {
    if let Some(ev) = args.ev100
        && crate::hdr::exposure::check_ev100(ev).is_err()
    {
        bail!("--ev100 {ev}: expected a finite EV100 in [-20, 40]");
    }
    if args.from.is_none() {
        super::require_extension(
            "-o",
            &args.output,
            &["exr"],
            "the OpenEXR probe",
            " (other formats: --png FILE.png for a preview, --hdr FILE.hdr for Radiance, --cube DIR for cube faces)",
        )?;
        if let Some(p) = &args.png {
            super::require_extension("--png", p, &["png"], "a PNG preview", "")?;
        }
        if let Some(p) = &args.hdr {
            super::require_extension("--hdr", p, &["hdr"], "a Radiance HDR copy", "")?;
        }
    }
    if args.from.is_some() {
        return super::sequence::run_sequence(args);
    }
    planned_outputs(args).check(&sky_inputs(&args.sky))?;
    let epw = args.sky.read_epw()?;
    render_and_write(args, epw.as_ref(), None)
}

/// Resolves, renders and writes one probe (the instant `at` replaces the command line's).
pub fn render_and_write(
    args: &ProbeArgs,
    epw: Option<&EpwFile>,
    at: Option<DateTime<Utc>>,
) -> Result<()> {
    let (resolved, request) = resolve_request(args, epw, at)?;
    render_request(args, &resolved, &request)
}

/// The sky and the probe request that `args` (at the instant `at`, if given) ask for.
pub fn resolve_request(
    args: &ProbeArgs,
    epw: Option<&EpwFile>,
    at: Option<DateTime<Utc>>,
) -> Result<(ResolvedSky, ProbeRequest)> {
    let resolved = args.sky.resolve_at(epw, at)?;
    let request = ProbeRequest {
        conditions: resolved.conditions.clone(),
        model: resolved.model.clone(),
        quality: args.sky.quality,
        width: args.width,
        disc: args.sun_disc,
    };
    Ok((resolved, request))
}

/// Renders a resolved request and writes the outputs `args` name.
pub fn render_request(
    args: &ProbeArgs,
    resolved: &ResolvedSky,
    request: &ProbeRequest,
) -> Result<()> {
    let started = std::time::Instant::now();
    // The reference path tracer takes minutes: a bar over its rows (the other qualities take
    // seconds and render without one).
    let mut probe = if args.sky.quality == ProbeQuality::Reference {
        let bar = progress_bar(
            args.quiet,
            0,
            "reference sky {bar:40} {pos}/{len} rows, {elapsed} elapsed, ETA {eta}",
        );
        // Rows finish out of order on several threads: count calls, not the `done` they report.
        let probe = make_probe_with_progress(request, &|_, rows| {
            bar.set_length(rows as u64);
            bar.inc(1);
        });
        bar.finish_and_clear();
        probe
    } else {
        make_probe(request)
    }?;
    probe.metadata.extend(&resolved.metadata);
    let render_s = started.elapsed().as_secs_f64();
    let (_, valid) = probe.panorama.max_and_validity();
    if !valid {
        bail!(
            "internal error: the {} model produced NaN or negative radiance",
            resolved.model
        );
    }
    write_outputs(args, &probe)?;
    if !args.quiet {
        let i = &probe.illuminance;
        eprintln!(
            "{} sky, sun {:.2}° at {:.2}°: E_total {:.0} lx (sun {:.0}, sky {:.0}), zenith {:.0} cd/m², sun {:.3e} cd/m²; {}×{} in {:.2} s → {}",
            resolved.model,
            resolved.conditions.sun_elevation_deg,
            resolved.conditions.sun_azimuth_deg,
            i.e_total_lux,
            i.e_sun_lux,
            i.e_sky_lux,
            i.zenith_cdm2,
            i.sun_cdm2,
            probe.panorama.width(),
            probe.panorama.height(),
            render_s,
            args.output.display()
        );
    }
    Ok(())
}

/// EV100 of the PNG preview: given, or metered on the sky (disc excluded) with +1 EV of
/// exposure compensation — the meter places the average at 12.5 % grey, which a filmic curve
/// renders dim; photographers open up a stop for skies.
fn preview_ev100(probe: &Probe, given: Option<f64>) -> f64 {
    given.unwrap_or_else(|| {
        // Meter on the upper hemisphere without the disc (each pixel capped at 50× the
        // zenith), weighted by solid angle; row by row, so a large probe needs no copy.
        let p = &probe.panorama;
        let w = p.width();
        let cap = (probe.illuminance.zenith_cdm2 * 50.0).max(1e-3) as f32;
        let (mut sum, mut total) = (0.0f64, 0.0f64);
        for (j, row) in p.pixels().chunks(w).take(p.height() / 2).enumerate() {
            let weight = p.pixel_solid_angle(j);
            for px in row {
                let y = f64::from(luminance(px.map(|c| c.min(cap)))).max(1e-6);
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
    })
}

/// The files `velum probe` writes, by flag (the cube's six faces in their directory).
fn planned_outputs(args: &ProbeArgs) -> Outputs {
    let mut out = Outputs::new();
    out.file("-o", &args.output)
        .maybe("--hdr", args.hdr.as_ref())
        .maybe("--png", args.png.as_ref())
        .maybe("--json", args.json.as_ref());
    if let Some(dir) = &args.cube {
        out.in_dir("--cube", dir, FACE_NAMES.iter().map(|n| format!("{n}.exr")));
    }
    out
}

/// The files the sky's flags read: --epw, and --site/--weather when they name files.
pub fn sky_inputs(sky: &SkyArgs) -> Vec<PathBuf> {
    let mut inputs: Vec<PathBuf> = sky.epw.iter().cloned().collect();
    inputs.extend(super::named_files([
        sky.place.site.as_deref(),
        Some(&sky.weather),
    ]));
    inputs
}

/// Writes the probe's files as one set: all of them, or (on any error) none.
fn write_outputs(args: &ProbeArgs, probe: &Probe) -> Result<()> {
    let set = OutputSet::open();
    write_output_files(args, probe)?;
    set.commit()?;
    Ok(())
}

fn write_output_files(args: &ProbeArgs, probe: &Probe) -> Result<()> {
    let p = &probe.panorama;
    let (w, h) = (p.width(), p.height());
    write_rgb(
        &args.output,
        w,
        h,
        p.pixels(),
        &probe.metadata,
        ExrPrecision::F32,
        true,
    )?;
    if let Some(path) = &args.hdr {
        write_radiance_hdr(path, w, h, p.pixels())?;
    }
    if let Some(dir) = &args.cube {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let size = (w / 4).max(1);
        let mut meta = probe.metadata.clone();
        meta.text("cube_convention", "OpenGL/OpenEXR faces +X -X +Y -Y +Z -Z in Velum's world frame (+X east, +Y up, +Z south)");
        for (index, name) in FACE_NAMES.iter().enumerate() {
            let face = cube_face(p, index, size);
            let mut m = meta.clone();
            m.text("cube_face", *name);
            write_rgb(
                &dir.join(format!("{name}.exr")),
                size,
                size,
                &face,
                &m,
                ExrPrecision::F32,
                false,
            )?;
        }
    }
    let ev100 = preview_ev100(probe, args.ev100);
    if let Some(path) = &args.png {
        let bytes = tonemap_to_srgb8(p.pixels(), exposure_scale(ev100) as f32, Operator::Aces);
        write_png_rgb8(path, w, h, &bytes)?;
    }
    if let Some(path) = &args.json {
        let mut value = probe.metadata.to_json();
        let i = &probe.illuminance;
        if let Some(map) = value.as_object_mut() {
            map.insert("width".into(), json!(w));
            map.insert("height".into(), json!(h));
            map.insert("E_sun_lux".into(), json!(i.e_sun_lux));
            map.insert("E_sky_lux".into(), json!(i.e_sky_lux));
            map.insert("E_total_lux".into(), json!(i.e_total_lux));
            map.insert("direct_normal_lux".into(), json!(i.direct_normal_lux));
            map.insert("zenith_luminance_cdm2".into(), json!(i.zenith_cdm2));
            map.insert("sun_luminance_cdm2".into(), json!(i.sun_cdm2));
            map.insert("sun_solid_angle_sr".into(), json!(probe.sun.solid_angle_sr));
            map.insert(
                "sun_direction".into(),
                json!([
                    probe.sun.direction.x,
                    probe.sun.direction.y,
                    probe.sun.direction.z
                ]),
            );
            map.insert(
                "png_exposure".into(),
                json!({"ev100": ev100, "operator": "aces", "metered": args.ev100.is_none()}),
            );
        }
        write_bytes_atomically(path, serde_json::to_string_pretty(&value)?.as_bytes())?;
    }
    Ok(())
}

/// Runs `velum sky …`.
pub fn run_sky(command: &SkyCommand) -> Result<()> {
    match &command.action {
        SkyAction::Sample(args) => sample(args),
    }
}

fn sample(args: &SampleArgs) -> Result<()> {
    let mut inputs = sky_inputs(&args.sky);
    inputs.push(args.dirs.clone());
    Outputs::new()
        .maybe("-o", args.output.as_ref())
        .check(&inputs)?;
    let resolved = args.sky.resolve()?;
    let quality = if args.sky.quality == ProbeQuality::High {
        PhysicalQuality::Quality
    } else {
        PhysicalQuality::Lut
    };
    let model = build_model(&resolved.model, &resolved.conditions, quality)?;
    let name = args.dirs.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(&args.dirs)
        .with_context(|| format!("cannot read {name}"))?;
    let header = reader
        .headers()
        .with_context(|| format!("cannot read {name}"))?
        .clone();
    let col = |c: &str| header.iter().position(|h| h == c);
    let (Some(az_col), Some(el_col)) = (col("az_deg"), col("el_deg")) else {
        bail!("{name}: the header must contain az_deg and el_deg");
    };
    let mut out_rows = Vec::new();
    for (n, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{name}: row {}", n + 1))?;
        let parse = |k: usize, what: &str, lo: f64, hi: f64| -> Result<f64> {
            let text = record.get(k).unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if (lo..=hi).contains(&v) => Ok(v),
                _ => bail!(
                    "{name}: row {}, column `{what}`: `{text}` is invalid: expected a number in [{lo}, {hi}]",
                    n + 1
                ),
            }
        };
        let az = parse(az_col, "az_deg", -360.0, 720.0)?;
        let el = parse(el_col, "el_deg", -90.0, 90.0)?;
        let rgb = if el >= 0.0 {
            crate::sky::render::sanitise(model.radiance(world_direction(el, az).as_vec3()))
        } else {
            [0.0; 3]
        };
        let mut row = record.clone();
        row.push_field(&crate::color::luminance(rgb).to_string());
        for c in rgb {
            row.push_field(&c.to_string());
        }
        out_rows.push(row);
    }
    let mut buffer = Vec::new();
    {
        let mut writer = csv::Writer::from_writer(&mut buffer);
        let mut h = header.clone();
        for c in ["L_cdm2", "R", "G", "B"] {
            h.push_field(c);
        }
        writer.write_record(&h)?;
        for r in &out_rows {
            writer.write_record(r)?;
        }
        writer.flush()?;
    }
    match &args.output {
        Some(path) => write_bytes_atomically(Path::new(path), &buffer)?,
        None => super::stdout::write_all(&buffer)?,
    }
    Ok(())
}
