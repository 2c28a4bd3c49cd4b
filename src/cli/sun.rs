//! `velum sun`: one position, a CSV batch, or the events of a local day.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use chrono::{DateTime, Utc};
use chrono_tz::Tz;
use clap::{Args, ValueEnum};
use serde_json::{Value, json};

use super::{PlaceArgs, WhenArgs};
use crate::io::atomic::write_atomically;
use crate::site::Site;
use crate::sun::batch::{BatchRefraction, run_batch, run_batch_to};
use crate::sun::{
    Algorithm, DayEvents, DayType, EventOptions, Refraction, SunOptions, SunPosition, day_events,
    solar_position,
};
use crate::time::format_utc_iso;

/// Refraction model names on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RefractionChoice {
    /// SPA's rule (cut-off at −0.83337°), comparable with SPA.
    Spa,
    /// SPA's formula tapered smoothly below the cut-off (no 0.6° jump; for rendering).
    Continuous,
    /// Geometric positions.
    None,
}

/// `velum sun`.
#[derive(Debug, Args)]
pub struct SunArgs {
    #[command(flatten)]
    pub place: PlaceArgs,
    #[command(flatten)]
    pub when: WhenArgs,
    /// Air pressure for refraction, hPa (default: the site's, else the standard atmosphere at its height; 0 = none).
    #[arg(long = "pressure-hpa")]
    pub pressure_hpa: Option<f64>,
    /// Air temperature for refraction, °C (default: the site's, else 12 °C).
    #[arg(long = "temperature-c", allow_negative_numbers = true)]
    pub temperature_c: Option<f64>,
    /// ΔT = TT − UT in seconds (default: Espenak–Meeus estimate for the date).
    #[arg(long = "delta-t-s", allow_negative_numbers = true)]
    pub delta_t_s: Option<f64>,
    /// Geometric positions only (same as --refraction none).
    #[arg(long)]
    pub no_refraction: bool,
    /// Refraction model for apparent values.
    #[arg(long, value_enum, default_value_t = RefractionChoice::Spa)]
    pub refraction: RefractionChoice,
    /// Solar-position algorithm.
    #[arg(long, value_enum, default_value_t = Algorithm::Spa)]
    pub algorithm: Algorithm,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Report the local day's sunrise, transit, sunset and twilights instead of one position.
    #[arg(long)]
    pub rise_set: bool,
    /// Observer horizon angle added to the −0.8333° rise/set altitude, degrees.
    #[arg(
        long = "horizon-deg",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        requires = "rise_set"
    )]
    pub horizon_deg: f64,
    /// CSV of instants and sites to compute (see README for the columns).
    #[arg(long)]
    pub batch: Option<PathBuf>,
    /// Output CSV for --batch (default: standard output). Written atomically.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

fn refraction_for(args: &SunArgs, site: &Site) -> Refraction {
    let pressure_hpa = args.pressure_hpa.unwrap_or_else(|| site.pressure_hpa());
    let temperature_c = args.temperature_c.unwrap_or_else(|| site.temperature_c());
    match (args.no_refraction, args.refraction) {
        (true, _) | (_, RefractionChoice::None) => Refraction::None,
        (_, RefractionChoice::Spa) => Refraction::Spa {
            pressure_hpa,
            temperature_c,
        },
        (_, RefractionChoice::Continuous) => Refraction::Continuous {
            pressure_hpa,
            temperature_c,
        },
    }
}

pub fn run(args: &SunArgs) -> Result<()> {
    if let Some(dt) = args.delta_t_s
        && crate::sun::check_delta_t(dt).is_err()
    {
        bail!(
            "--delta-t-s {dt}: expected a finite ΔT within ±{} s (about ±11.6 days; today's is about 69 s)",
            crate::sun::MAX_ABS_DELTA_T_S
        );
    }
    if let Some(p) = args.pressure_hpa
        && !(0.0..=1100.0).contains(&p)
    {
        bail!("--pressure-hpa {p} is outside [0, 1100]");
    }
    if let Some(t) = args.temperature_c
        && !(-100.0..=60.0).contains(&t)
    {
        bail!("--temperature-c {t} is outside [-100, 60]");
    }
    if let Some(batch) = &args.batch {
        return sun_batch(args, batch);
    }
    let site = args.place.request().resolve()?;
    let zone = site.zone();
    if args.rise_set {
        let date = args
            .when
            .request()
            .local_date(&zone)?
            .ok_or_else(|| anyhow!("--rise-set needs --date YYYY-MM-DD (or --utc)"))?;
        let events = day_events(
            date,
            &zone,
            &site.observer(),
            &EventOptions {
                delta_t_s: args.delta_t_s,
                horizon_deg: args.horizon_deg,
            },
        )?;
        return print_events(&site, &zone, &events, args.json);
    }
    let instant = args.when.request().instant(&zone)?.unwrap_or_else(Utc::now);
    let options = SunOptions {
        algorithm: args.algorithm,
        refraction: refraction_for(args, &site),
        delta_t_s: args.delta_t_s,
    };
    let position = solar_position(&instant, &site.observer(), &options)?;
    print_position(&site, &zone, &instant, &options, &position, args.json)
}

fn sun_batch(args: &SunArgs, batch: &std::path::Path) -> Result<()> {
    crate::io::clobber::Outputs::new()
        .maybe("-o", args.output.as_ref())
        .check(&[batch])?;
    let name = batch.display().to_string();
    let input = std::fs::File::open(batch).with_context(|| format!("cannot read {name}"))?;
    let refraction = match (args.no_refraction, args.refraction) {
        (true, _) | (_, RefractionChoice::None) => BatchRefraction::None,
        (_, RefractionChoice::Spa) => BatchRefraction::Spa,
        (_, RefractionChoice::Continuous) => BatchRefraction::Continuous,
    };
    match &args.output {
        Some(out) => {
            let mut rows = 0;
            write_atomically(out, |w| -> Result<()> {
                rows = run_batch_to(
                    input,
                    &name,
                    w,
                    &out.display().to_string(),
                    refraction,
                    args.algorithm,
                )?;
                Ok(())
            })?;
            eprintln!("{rows} positions written to {}", out.display());
        }
        None => {
            // Computed in full before the first byte goes out, so errors print alone.
            let mut buffer = Vec::new();
            run_batch(input, &name, &mut buffer, refraction, args.algorithm)?;
            super::stdout::write_all(&buffer)?;
        }
    }
    Ok(())
}

fn local_text(t: &DateTime<Utc>, zone: &Tz) -> String {
    t.with_timezone(zone)
        .format("%Y-%m-%d %H:%M:%S %Z")
        .to_string()
}

fn print_position(
    site: &Site,
    zone: &Tz,
    instant: &DateTime<Utc>,
    options: &SunOptions,
    p: &SunPosition,
    as_json: bool,
) -> Result<()> {
    let mut out = super::stdout::stdout();
    if as_json {
        let value = json!({
            "utc": format_utc_iso(instant),
            "site": site.name,
            "latitude_deg": site.latitude_deg,
            "longitude_deg": site.longitude_deg,
            "elevation_m": site.elevation_m,
            "algorithm": options.algorithm,
            "refraction": options.refraction,
            "delta_t_s": p.delta_t_s,
            "zenith_deg": p.zenith_deg,
            "apparent_zenith_deg": p.apparent_zenith_deg,
            "azimuth_deg": p.azimuth_deg,
            "elevation_deg": p.elevation_deg,
            "apparent_elevation_deg": p.apparent_elevation_deg,
            "equation_of_time_min": p.equation_of_time_min,
            "earth_sun_distance_au": p.earth_sun_distance_au,
            "declination_deg": p.declination_deg,
            "direction": [p.direction.x, p.direction.y, p.direction.z],
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "site        {} ({:.4}°, {:.4}°, {} m, {})",
        site.name, site.latitude_deg, site.longitude_deg, site.elevation_m, site.time_zone
    )?;
    writeln!(
        out,
        "instant     {}  (local {})",
        format_utc_iso(instant),
        local_text(instant, zone)
    )?;
    writeln!(
        out,
        "elevation   {:.6}° geometric, {:.6}° apparent",
        p.elevation_deg, p.apparent_elevation_deg
    )?;
    writeln!(
        out,
        "azimuth     {:.6}° (clockwise from north)",
        p.azimuth_deg
    )?;
    writeln!(
        out,
        "zenith      {:.6}° geometric, {:.6}° apparent",
        p.zenith_deg, p.apparent_zenith_deg
    )?;
    writeln!(out, "eq. of time {:+.6} min", p.equation_of_time_min)?;
    writeln!(out, "distance    {:.8} AU", p.earth_sun_distance_au)?;
    writeln!(out, "ΔT          {:.2} s", p.delta_t_s)?;
    writeln!(
        out,
        "direction   ({:+.6}, {:+.6}, {:+.6})  (x east, y up, z south)",
        p.direction.x, p.direction.y, p.direction.z
    )?;
    Ok(())
}

fn print_events(site: &Site, zone: &Tz, e: &DayEvents, as_json: bool) -> Result<()> {
    let iso = |t: &Option<DateTime<Utc>>| t.as_ref().map(format_utc_iso);
    let local = |t: &Option<DateTime<Utc>>| t.as_ref().map(|t| local_text(t, zone));
    let transit = Some(e.transit);
    let rows: [(&str, &str, Option<DateTime<Utc>>); 9] = [
        (
            "astronomical_dawn",
            "astronomical dawn (−18°)",
            e.astronomical.rising,
        ),
        ("nautical_dawn", "nautical dawn (−12°)", e.nautical.rising),
        ("civil_dawn", "civil dawn (−6°)", e.civil.rising),
        ("sunrise", "sunrise", e.sun.rising),
        ("transit", "transit (solar noon)", transit),
        ("sunset", "sunset", e.sun.setting),
        ("civil_dusk", "civil dusk", e.civil.setting),
        ("nautical_dusk", "nautical dusk", e.nautical.setting),
        (
            "astronomical_dusk",
            "astronomical dusk",
            e.astronomical.setting,
        ),
    ];
    let day_type = match e.day_type {
        DayType::Normal => "normal",
        DayType::PolarDay => "polar_day",
        DayType::PolarNight => "polar_night",
    };
    let mut out = super::stdout::stdout();
    if as_json {
        let mut map = serde_json::Map::new();
        map.insert("site".into(), json!(site.name));
        map.insert("date".into(), json!(e.date.to_string()));
        map.insert("time_zone".into(), json!(e.time_zone));
        map.insert("day_type".into(), json!(day_type));
        map.insert(
            "transit_elevation_deg".into(),
            json!(e.transit_elevation_deg),
        );
        for (key, _, t) in &rows {
            map.insert(format!("{key}_utc"), json!(iso(t)));
            map.insert(format!("{key}_local"), json!(local(t)));
        }
        map.insert(
            "sunrises_utc".into(),
            json!(
                e.sun
                    .all_rising
                    .iter()
                    .map(format_utc_iso)
                    .collect::<Vec<_>>()
            ),
        );
        map.insert(
            "sunsets_utc".into(),
            json!(
                e.sun
                    .all_setting
                    .iter()
                    .map(format_utc_iso)
                    .collect::<Vec<_>>()
            ),
        );
        writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&Value::Object(map))?
        )?;
        return Ok(());
    }
    writeln!(
        out,
        "{} on {} ({}): {}; transit elevation {:.4}°",
        site.name, e.date, e.time_zone, day_type, e.transit_elevation_deg
    )?;
    for (_, label, t) in &rows {
        match t {
            Some(t) => writeln!(
                out,
                "  {label:<26} {}  {}",
                local_text(t, zone),
                format_utc_iso(t)
            )?,
            None => writeln!(out, "  {label:<26} —")?,
        }
    }
    Ok(())
}
