//! Command-line interface: argument parsing and printing. Every subcommand calls library code;
//! nothing is computed here.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use chrono::{DateTime, NaiveDate, Utc};
use chrono_tz::Tz;
use clap::{Args, Parser, Subcommand, ValueEnum};
use serde_json::{Value, json};

use crate::io::atomic::write_atomically;
use crate::io::sun_batch::{BatchRefraction, run_batch};
use crate::site::{Site, bundled_sites, find_site, standard_pressure_hpa};
use crate::sun::{
    Algorithm, DayEvents, DayType, EventOptions, Refraction, SunOptions, SunPosition, day_events,
    solar_position,
};
use crate::time::{
    Fold, format_utc_iso, local_to_utc, parse_date, parse_time_of_day, parse_utc_iso, parse_zone,
};

/// Velum: sky and virtual light-probe generation and lighting studio.
#[derive(Debug, Parser)]
#[command(name = "velum", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Solar position (NREL SPA), batch positions from CSV, or the day's rise/transit/set.
    Sun(Box<SunArgs>),
    /// List the bundled site presets.
    Sites(SitesArgs),
}

/// Where: a preset site, optionally overridden, or a bare latitude/longitude.
#[derive(Debug, Clone, Args, Default)]
pub struct PlaceArgs {
    /// Site preset name (see `velum sites`) or a path to a site .toml file.
    #[arg(long)]
    pub site: Option<String>,
    /// Latitude in degrees north (overrides the site's).
    #[arg(long, allow_negative_numbers = true)]
    pub lat: Option<f64>,
    /// Longitude in degrees east (overrides the site's).
    #[arg(long, allow_negative_numbers = true)]
    pub lon: Option<f64>,
    /// Height above sea level in metres (overrides the site's).
    #[arg(long = "elevation-m", allow_negative_numbers = true)]
    pub elevation_m: Option<f64>,
    /// IANA time zone for local dates and times (overrides the site's; default UTC).
    #[arg(long)]
    pub tz: Option<String>,
}

impl PlaceArgs {
    /// Resolves the site: the preset with overrides, or a custom one from --lat/--lon.
    pub fn resolve(&self) -> Result<Site> {
        let mut site = match &self.site {
            Some(name) => find_site(name)?,
            None => {
                let (Some(lat), Some(lon)) = (self.lat, self.lon) else {
                    bail!("give --site NAME (see `velum sites`) or both --lat and --lon");
                };
                Site {
                    name: "custom".into(),
                    title: format!("{lat}°, {lon}°"),
                    latitude_deg: lat,
                    longitude_deg: lon,
                    elevation_m: 0.0,
                    time_zone: "UTC".into(),
                    pressure_hpa: None,
                    temperature_c: None,
                    source: None,
                }
            }
        };
        if let Some(lat) = self.lat {
            site.latitude_deg = lat;
        }
        if let Some(lon) = self.lon {
            site.longitude_deg = lon;
        }
        if let Some(h) = self.elevation_m {
            site.elevation_m = h;
            if self.site.is_some() && site.pressure_hpa.is_some() {
                // A site's own pressure belongs to its own height.
                site.pressure_hpa = Some(standard_pressure_hpa(h));
            }
        }
        if let Some(tz) = &self.tz {
            parse_zone(tz)?;
            site.time_zone = tz.clone();
        }
        site.observer().validate()?;
        Ok(site)
    }
}

/// When: a UTC instant, or a local date and time in the site's zone.
#[derive(Debug, Clone, Args, Default)]
pub struct WhenArgs {
    /// UTC instant, ISO 8601 with astronomical years (e.g. 2025-06-21T06:00:00Z, -0500-03-21T09:00Z).
    #[arg(long, conflicts_with_all = ["date", "time"], allow_hyphen_values = true)]
    pub utc: Option<String>,
    /// Local calendar date in the site's zone, YYYY-MM-DD.
    #[arg(long, allow_hyphen_values = true)]
    pub date: Option<String>,
    /// Local time of day in the site's zone, HH:MM[:SS] (default 12:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Which instant a repeated local time (DST fold) means.
    #[arg(long, value_enum, default_value_t = Fold::Earlier)]
    pub fold: Fold,
}

impl WhenArgs {
    /// The instant named, if any.
    pub fn instant(&self, zone: &Tz) -> Result<Option<DateTime<Utc>>> {
        if let Some(utc) = &self.utc {
            return Ok(Some(parse_utc_iso(utc)?));
        }
        let Some(date) = &self.date else {
            if self.time.is_some() {
                bail!("--time needs --date");
            }
            return Ok(None);
        };
        let date = parse_date(date)?;
        let time = parse_time_of_day(self.time.as_deref().unwrap_or("12:00"))?;
        Ok(Some(local_to_utc(date, time, zone, self.fold)?))
    }

    /// The local calendar date named (from --date, or --utc's date in `zone`).
    pub fn local_date(&self, zone: &Tz) -> Result<Option<NaiveDate>> {
        if let Some(date) = &self.date {
            return Ok(Some(parse_date(date)?));
        }
        Ok(self
            .instant(zone)?
            .map(|t| t.with_timezone(zone).date_naive()))
    }
}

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
        allow_negative_numbers = true
    )]
    pub horizon_deg: f64,
    /// CSV of instants and sites to compute (see README for the columns).
    #[arg(long)]
    pub batch: Option<PathBuf>,
    /// Output CSV for --batch (default: standard output). Written atomically.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// `velum sites`.
#[derive(Debug, Args)]
pub struct SitesArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Parses the process arguments and runs the command.
pub fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Sun(args) => sun(&args),
        Command::Sites(args) => sites(&args),
    }
}

fn sites(args: &SitesArgs) -> Result<()> {
    let all = bundled_sites();
    let mut out = std::io::stdout().lock();
    if args.json {
        let list: Vec<Value> = all
            .iter()
            .map(|s| {
                json!({
                    "name": s.name, "title": s.title, "latitude_deg": s.latitude_deg,
                    "longitude_deg": s.longitude_deg, "elevation_m": s.elevation_m,
                    "time_zone": s.time_zone, "pressure_hpa": s.pressure_hpa(),
                    "temperature_c": s.temperature_c(),
                })
            })
            .collect();
        writeln!(out, "{}", serde_json::to_string_pretty(&list)?)?;
        return Ok(());
    }
    writeln!(
        out,
        "{:<14} {:>10} {:>11} {:>7}  {:<20} title",
        "name", "lat °", "lon °", "elev m", "time zone"
    )?;
    for s in &all {
        writeln!(
            out,
            "{:<14} {:>10.4} {:>11.4} {:>7.0}  {:<20} {}",
            s.name, s.latitude_deg, s.longitude_deg, s.elevation_m, s.time_zone, s.title
        )?;
    }
    Ok(())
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

fn sun(args: &SunArgs) -> Result<()> {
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
    let site = args.place.resolve()?;
    let zone = site.zone();
    if args.rise_set {
        let date = args
            .when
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
    let instant = args.when.instant(&zone)?.unwrap_or_else(Utc::now);
    let options = SunOptions {
        algorithm: args.algorithm,
        refraction: refraction_for(args, &site),
        delta_t_s: args.delta_t_s,
    };
    let position = solar_position(&instant, &site.observer(), &options)?;
    print_position(&site, &zone, &instant, &options, &position, args.json)
}

fn sun_batch(args: &SunArgs, batch: &std::path::Path) -> Result<()> {
    let name = batch.display().to_string();
    let input = std::fs::File::open(batch).with_context(|| format!("cannot open {name}"))?;
    let refraction = match (args.no_refraction, args.refraction) {
        (true, _) | (_, RefractionChoice::None) => BatchRefraction::None,
        (_, RefractionChoice::Spa) => BatchRefraction::Spa,
        (_, RefractionChoice::Continuous) => BatchRefraction::Continuous,
    };
    match &args.output {
        Some(out) => {
            let mut rows = 0;
            write_atomically(out, |w| -> Result<()> {
                rows = run_batch(input, &name, w, refraction, args.algorithm)?;
                Ok(())
            })?;
            eprintln!("{rows} positions written to {}", out.display());
        }
        None => {
            // Computed in full before the first byte goes out, so errors print alone.
            let mut buffer = Vec::new();
            run_batch(input, &name, &mut buffer, refraction, args.algorithm)?;
            std::io::stdout().lock().write_all(&buffer)?;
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
    let mut out = std::io::stdout().lock();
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
    let mut out = std::io::stdout().lock();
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
