//! A sky as a user asks for it ([`SkyRequest`]: site, instant, weather preset, model and
//! overrides, measured weather or an EPW file, or the sun by angle) and what it resolves to
//! ([`ResolvedSky`]: a model name and its [`SkyConditions`], with the metadata saying where
//! each came from). The one place that turns a request into conditions: `velum probe`, `velum
//! sky sample`, `velum bake` and the studio all resolve through it. Defaults are
//! [`SkyConditions::default`]'s and the weather preset's; the messages name the command
//! line's flags (docs/ARCHITECTURE.md, "Requests").

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use chrono::{DateTime, Datelike, Utc};

use super::SkyConditions;
use super::measured::{epw_hour, epw_site};
use super::models::DEFAULT_MODEL;
use super::ozone::climatological_ozone_du;
use super::perez::MeasuredSky;
use super::probe::ProbeQuality;
use super::weather::{
    ALBEDO_RANGE, AOD_RANGE, CIE_TYPE_RANGE, CLOUD_COVER_RANGE, DEFAULT_WEATHER, TURBIDITY_RANGE,
    find_weather,
};
use crate::io::epw::EpwFile;
use crate::io::metadata::Metadata;
use crate::site::PlaceRequest;
use crate::sun::{Refraction, SunOptions, solar_position, world_direction};
use crate::time::{WhenRequest, format_utc_iso, parse_date};

/// A sky as a user asks for it; `None` leaves a value to the weather preset, the site and
/// instant, or [`SkyConditions::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct SkyRequest {
    /// Where (replaced by the EPW file's station when there is one).
    pub place: PlaceRequest,
    /// When (in the EPW file's local standard time when there is one).
    pub when: WhenRequest,
    /// Weather preset name or a .toml path.
    pub weather: String,
    /// Sky model name (default: measured weather's Perez, else the preset's, else physical).
    pub model: Option<String>,
    /// CIE standard general sky type, 1–15.
    pub cie_type: Option<u8>,
    /// Turbidity, 1–10.
    pub turbidity: Option<f64>,
    /// Aerosol optical depth at 550 nm.
    pub aod: Option<f64>,
    /// Precipitable water, cm.
    pub precipitable_water_cm: Option<f64>,
    /// Total ozone column, Dobson units (default: the climatology for the site and day).
    pub ozone_du: Option<f64>,
    /// Ground albedo, 0–1.
    pub albedo: Option<f64>,
    /// Cloud cover fraction, 0–1.
    pub cloud_cover: Option<f64>,
    /// Global horizontal illuminance, lux.
    pub horizontal_illuminance_lux: Option<f64>,
    /// The sun's elevation, degrees (with its azimuth: replaces the site and instant).
    pub sun_elevation_deg: Option<f64>,
    /// The sun's azimuth, degrees clockwise from north.
    pub sun_azimuth_deg: Option<f64>,
    /// Quality of the probe.
    pub quality: ProbeQuality,
    /// Measured direct normal irradiance, W/m².
    pub dni_wm2: Option<f64>,
    /// Measured diffuse horizontal irradiance, W/m².
    pub dhi_wm2: Option<f64>,
    /// Measured direct normal illuminance, lux.
    pub dni_lux: Option<f64>,
    /// Measured diffuse horizontal illuminance, lux.
    pub dhi_lux: Option<f64>,
    /// EnergyPlus weather file.
    pub epw: Option<PathBuf>,
}

impl Default for SkyRequest {
    fn default() -> Self {
        SkyRequest {
            place: PlaceRequest::default(),
            when: WhenRequest::default(),
            weather: DEFAULT_WEATHER.into(),
            model: None,
            cie_type: None,
            turbidity: None,
            aod: None,
            precipitable_water_cm: None,
            ozone_du: None,
            albedo: None,
            cloud_cover: None,
            horizontal_illuminance_lux: None,
            sun_elevation_deg: None,
            sun_azimuth_deg: None,
            quality: ProbeQuality::default(),
            dni_wm2: None,
            dhi_wm2: None,
            dni_lux: None,
            dhi_lux: None,
            epw: None,
        }
    }
}

/// What a sky request resolves to.
#[derive(Debug, Clone)]
pub struct ResolvedSky {
    /// Model name.
    pub model: String,
    /// Conditions for the model.
    pub conditions: SkyConditions,
    /// What it is, for the metadata.
    pub metadata: Metadata,
}

impl SkyRequest {
    /// Resolves site, instant, sun and weather into a model name and its conditions.
    pub fn resolve(&self) -> Result<ResolvedSky> {
        let epw = self.read_epw()?;
        self.resolve_at(epw.as_ref(), None)
    }

    /// Reads the EPW file, if any.
    pub fn read_epw(&self) -> Result<Option<EpwFile>> {
        match &self.epw {
            Some(path) => Ok(Some(EpwFile::read(path)?)),
            None => Ok(None),
        }
    }

    /// The instant named by the UTC instant or the date and time (the latter in the EPW
    /// file's local standard time when there is one, else in the site's zone).
    pub fn named_instant(&self, epw: Option<&EpwFile>) -> Result<Option<DateTime<Utc>>> {
        match epw {
            Some(file) if self.when.utc.is_none() => match &self.when.date {
                Some(date) => {
                    let date = parse_date(date)?;
                    let time = self.when.time_of_day()?;
                    Ok(Some(file.from_local_standard(date.and_time(time))))
                }
                None if self.when.time.is_some() => bail!("--time needs --date"),
                None => Ok(None),
            },
            _ => Ok(self.when.instant(&self.place.resolve()?.zone())?),
        }
    }

    /// As [`SkyRequest::resolve`], with the EPW file already read and the instant given (a
    /// sequence step) instead of taken from the request's.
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
                self.place.check()?;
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
            (None, None) => (
                SkyConditions::default().ozone_du,
                "default (no site and day)",
            ),
        };
        metadata.text("ozone_source", ozone_source);
        let defaults = SkyConditions::default();
        let conditions = SkyConditions {
            sun_direction: world_direction(elevation, azimuth).as_vec3(),
            ozone_du,
            sun_elevation_deg: elevation,
            sun_azimuth_deg: azimuth,
            earth_sun_distance_au: distance,
            turbidity: self
                .turbidity
                .or(weather.turbidity)
                .unwrap_or(defaults.turbidity),
            aod_550: self.aod.or(weather.aod),
            ground_albedo: self
                .albedo
                .or(weather.albedo)
                .unwrap_or(defaults.ground_albedo),
            altitude_m: altitude,
            cie_type: self
                .cie_type
                .or(weather.cie_type)
                .unwrap_or(defaults.cie_type),
            horizontal_illuminance_lux: self
                .horizontal_illuminance_lux
                .or(weather.horizontal_illuminance_lux),
            cloud_cover: self
                .cloud_cover
                .or(weather.cloud_cover)
                .unwrap_or(defaults.cloud_cover),
            measured,
            precipitable_water_cm: self
                .precipitable_water_cm
                .unwrap_or(defaults.precipitable_water_cm),
            ..defaults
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
            .unwrap_or_else(|| DEFAULT_MODEL.to_string());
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

    /// Checks each numeric value that is given against its range, naming the flag (the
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

    /// The measured weather given by value (not by EPW file), if any.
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
