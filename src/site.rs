//! Sites: named places on Earth with their time zone and typical air, read from
//! `presets/sites/*.toml` (bundled into the binary) or from a user's own TOML file.
//!
//! A site is everything the sun and sky stages need to know about *where*: latitude, longitude,
//! height, IANA zone for local times, and optionally the pressure and temperature that set
//! refraction (otherwise the standard atmosphere at the site's height). The point it is seen
//! from is an [`Observer`], and standard air is [`STANDARD_PRESSURE_HPA`] and
//! [`STANDARD_TEMPERATURE_C`]: ground types and constants the `sun` stage re-exports.
//! [`PlaceRequest`] is a place as a user names it: a preset with overrides, or a bare
//! latitude/longitude. Ground code: imports no stage (docs/ARCHITECTURE.md, "Module map").

use std::path::Path;

use chrono_tz::Tz;
use serde::Deserialize;
use thiserror::Error;

/// Standard pressure, hPa (SPA's default is 1010 in the formula's normalisation).
pub const STANDARD_PRESSURE_HPA: f64 = 1013.25;
/// Standard temperature, °C (SPA's worked example default).
pub const STANDARD_TEMPERATURE_C: f64 = 12.0;

/// A point on Earth the sun is seen from (`sun` re-exports it as `sun::Observer` and checks
/// its ranges, `Observer::validate`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    /// Geodetic latitude, degrees north, in [−90, 90].
    pub latitude_deg: f64,
    /// Longitude, degrees east, in [−180, 180].
    pub longitude_deg: f64,
    /// Height above sea level, metres (topocentric parallax).
    pub elevation_m: f64,
}

/// The bundled site presets: (file name, TOML text).
const BUNDLED: &[(&str, &str)] = &[
    (
        "aspendos.toml",
        include_str!("../presets/sites/aspendos.toml"),
    ),
    (
        "pompeii.toml",
        include_str!("../presets/sites/pompeii.toml"),
    ),
    ("geneva.toml", include_str!("../presets/sites/geneva.toml")),
    ("quito.toml", include_str!("../presets/sites/quito.toml")),
    (
        "longyearbyen.toml",
        include_str!("../presets/sites/longyearbyen.toml"),
    ),
    (
        "mcmurdo.toml",
        include_str!("../presets/sites/mcmurdo.toml"),
    ),
    (
        "kiritimati.toml",
        include_str!("../presets/sites/kiritimati.toml"),
    ),
    ("suva.toml", include_str!("../presets/sites/suva.toml")),
];

/// A place on Earth.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// Short name used on the command line (`--site aspendos`).
    pub name: String,
    /// One-line description.
    pub title: String,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Height above sea level, metres.
    pub elevation_m: f64,
    /// IANA time zone for local dates and times.
    pub time_zone: String,
    /// Typical station pressure, hPa (default: standard atmosphere at `elevation_m`).
    #[serde(default)]
    pub pressure_hpa: Option<f64>,
    /// Typical air temperature, °C (default 12 °C, SPA's default).
    #[serde(default)]
    pub temperature_c: Option<f64>,
    /// Where the figures come from.
    #[serde(default)]
    pub source: Option<String>,
}

/// Why a site could not be had.
#[derive(Debug, Error)]
pub enum SiteError {
    /// No preset of that name.
    #[error("no site preset named `{name}`; known sites: {known} (or give a path to a .toml file)")]
    Unknown { name: String, known: String },
    /// The file could not be read.
    #[error("cannot read site file {file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// The TOML does not parse or lacks fields.
    #[error("site file {file}: {message}")]
    Parse { file: String, message: String },
    /// A field is out of range.
    #[error("site file {file}: `{field}` = {value} is invalid: expected {expected}")]
    Invalid {
        file: String,
        field: &'static str,
        value: String,
        expected: &'static str,
    },
}

/// Pressure of the ICAO standard atmosphere at `elevation_m`, hPa.
pub fn standard_pressure_hpa(elevation_m: f64) -> f64 {
    STANDARD_PRESSURE_HPA * (1.0 - 2.255_77e-5 * elevation_m.clamp(-500.0, 11_000.0)).powf(5.255_88)
}

impl Site {
    /// Parses a site from TOML text; `file` names it in messages.
    pub fn from_toml(text: &str, file: &str) -> Result<Site, SiteError> {
        let site: Site = toml::from_str(text).map_err(|e| SiteError::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        site.validate(file)?;
        Ok(site)
    }

    /// Reads a site from a TOML file.
    pub fn from_file(path: &Path) -> Result<Site, SiteError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SiteError::Io {
            file: file.clone(),
            source,
        })?;
        Site::from_toml(&text, &file)
    }

    fn validate(&self, file: &str) -> Result<(), SiteError> {
        let invalid = |field, value: String, expected| SiteError::Invalid {
            file: file.to_string(),
            field,
            value,
            expected,
        };
        if !(-90.0..=90.0).contains(&self.latitude_deg) {
            return Err(invalid(
                "latitude_deg",
                self.latitude_deg.to_string(),
                "a number in [-90, 90]",
            ));
        }
        if !(-180.0..=180.0).contains(&self.longitude_deg) {
            return Err(invalid(
                "longitude_deg",
                self.longitude_deg.to_string(),
                "a number in [-180, 180]",
            ));
        }
        if !(-1000.0..=100_000.0).contains(&self.elevation_m) {
            return Err(invalid(
                "elevation_m",
                self.elevation_m.to_string(),
                "metres in [-1000, 100000]",
            ));
        }
        if crate::time::parse_zone(&self.time_zone).is_err() {
            return Err(invalid(
                "time_zone",
                self.time_zone.clone(),
                "an IANA time zone such as Europe/Istanbul",
            ));
        }
        if let Some(p) = self.pressure_hpa
            && !(0.0..=1100.0).contains(&p)
        {
            return Err(invalid("pressure_hpa", p.to_string(), "hPa in [0, 1100]"));
        }
        if let Some(t) = self.temperature_c
            && !(-100.0..=60.0).contains(&t)
        {
            return Err(invalid("temperature_c", t.to_string(), "°C in [-100, 60]"));
        }
        Ok(())
    }

    /// The site's zone (validated when the site was read).
    pub fn zone(&self) -> Tz {
        crate::time::parse_zone(&self.time_zone).unwrap_or(Tz::UTC)
    }

    /// The observer for the sun stage.
    pub fn observer(&self) -> Observer {
        Observer {
            latitude_deg: self.latitude_deg,
            longitude_deg: self.longitude_deg,
            elevation_m: self.elevation_m,
        }
    }

    /// Pressure for refraction: the site's own, else the standard atmosphere at its height.
    pub fn pressure_hpa(&self) -> f64 {
        self.pressure_hpa
            .unwrap_or_else(|| standard_pressure_hpa(self.elevation_m))
    }

    /// Temperature for refraction, °C.
    pub fn temperature_c(&self) -> f64 {
        self.temperature_c.unwrap_or(STANDARD_TEMPERATURE_C)
    }
}

/// Every bundled site, in file order.
pub fn bundled_sites() -> Vec<Site> {
    BUNDLED
        .iter()
        .filter_map(|(file, text)| Site::from_toml(text, file).ok())
        .collect()
}

/// Finds a site by preset name, or reads it from a path ending in `.toml`.
pub fn find_site(name_or_path: &str) -> Result<Site, SiteError> {
    if name_or_path.ends_with(".toml") {
        return Site::from_file(Path::new(name_or_path));
    }
    let wanted = name_or_path.trim().to_ascii_lowercase();
    for (file, text) in BUNDLED {
        let site = Site::from_toml(text, file)?;
        if site.name == wanted {
            return Ok(site);
        }
    }
    Err(SiteError::Unknown {
        name: name_or_path.to_string(),
        known: bundled_sites()
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// Why a requested place could not be had. The messages name the command line's flags.
#[derive(Debug, Error)]
pub enum PlaceError {
    /// An override out of range or not finite.
    #[error("{flag} {value}: expected a number in [{lo}, {hi}] {unit}")]
    Override {
        flag: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        unit: &'static str,
    },
    /// Neither a site nor a latitude and longitude.
    #[error("give --site NAME (see `velum sites`) or both --lat and --lon")]
    NoPlace,
    /// The site could not be had.
    #[error(transparent)]
    Site(#[from] SiteError),
    /// The time zone override is not a zone.
    #[error("--tz {zone}")]
    Zone {
        zone: String,
        #[source]
        source: crate::time::TimeError,
    },
    /// The place is not one the sun's position can be computed for.
    #[error(transparent)]
    Observer(#[from] crate::sun::SunError),
}

/// Where, as a user names it: a site preset (or .toml path) with overrides, or a bare
/// latitude/longitude (`--site`, `--lat`, `--lon`, `--elevation-m`, `--tz`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlaceRequest {
    /// Site preset name or a path to a site .toml file.
    pub site: Option<String>,
    /// Latitude in degrees north (overrides the site's).
    pub latitude_deg: Option<f64>,
    /// Longitude in degrees east (overrides the site's).
    pub longitude_deg: Option<f64>,
    /// Height above sea level in metres (overrides the site's).
    pub elevation_m: Option<f64>,
    /// IANA time zone (overrides the site's; default UTC).
    pub time_zone: Option<String>,
}

impl PlaceRequest {
    /// Resolves the site: the preset with overrides, or a custom one from latitude/longitude.
    pub fn resolve(&self) -> Result<Site, PlaceError> {
        self.check()?;
        let mut site = match &self.site {
            Some(name) => find_site(name)?,
            None => {
                let (Some(lat), Some(lon)) = (self.latitude_deg, self.longitude_deg) else {
                    return Err(PlaceError::NoPlace);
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
        if let Some(lat) = self.latitude_deg {
            site.latitude_deg = lat;
        }
        if let Some(lon) = self.longitude_deg {
            site.longitude_deg = lon;
        }
        if let Some(h) = self.elevation_m {
            site.elevation_m = h;
            if self.site.is_some() && site.pressure_hpa.is_some() {
                // A site's own pressure belongs to its own height.
                site.pressure_hpa = Some(standard_pressure_hpa(h));
            }
        }
        if let Some(tz) = &self.time_zone {
            crate::time::parse_zone(tz).map_err(|source| PlaceError::Zone {
                zone: tz.clone(),
                source,
            })?;
            site.time_zone = tz.clone();
        }
        site.observer().validate()?;
        Ok(site)
    }

    /// Refuses NaN and out-of-range overrides by their flag, before any site is read.
    pub fn check(&self) -> Result<(), PlaceError> {
        let ranges = [
            ("--lat", self.latitude_deg, -90.0, 90.0, "degrees"),
            ("--lon", self.longitude_deg, -180.0, 180.0, "degrees"),
            ("--elevation-m", self.elevation_m, -1000.0, 100_000.0, "m"),
        ];
        for (flag, value, lo, hi, unit) in ranges {
            if let Some(v) = value
                && !(v.is_finite() && (lo..=hi).contains(&v))
            {
                return Err(PlaceError::Override {
                    flag,
                    value: v,
                    lo,
                    hi,
                    unit,
                });
            }
        }
        Ok(())
    }

    /// The first flag of the place that was given, if any (`--elevation-m` aside: it is also
    /// the observer's height when the sun is given by angle).
    pub fn any_given(&self) -> Option<&'static str> {
        [
            ("--site", self.site.is_some()),
            ("--lat", self.latitude_deg.is_some()),
            ("--lon", self.longitude_deg.is_some()),
            ("--tz", self.time_zone.is_some()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bundled_preset_parses_and_is_named_after_its_file() {
        for (file, text) in BUNDLED {
            let site = Site::from_toml(text, file).unwrap();
            assert_eq!(format!("{}.toml", site.name), *file);
        }
        assert_eq!(bundled_sites().len(), BUNDLED.len());
    }

    #[test]
    fn unknown_site_lists_known_ones() {
        let err = find_site("atlantis").unwrap_err().to_string();
        assert!(
            err.contains("aspendos") && err.contains("atlantis"),
            "{err}"
        );
    }

    #[test]
    fn bad_fields_are_named() {
        let text = "name='x'\ntitle='x'\nlatitude_deg=91.0\nlongitude_deg=0.0\nelevation_m=0.0\ntime_zone='UTC'";
        let err = Site::from_toml(text, "x.toml").unwrap_err().to_string();
        assert!(err.contains("latitude_deg") && err.contains("91"), "{err}");
        let text = "name='x'\ntitle='x'\nlatitude_deg=1.0\nlongitude_deg=0.0\nelevation_m=0.0\ntime_zone='Mars/Olympus'";
        let err = Site::from_toml(text, "x.toml").unwrap_err().to_string();
        assert!(err.contains("time_zone"), "{err}");
    }

    #[test]
    fn standard_pressure_falls_with_height() {
        assert!((standard_pressure_hpa(0.0) - 1013.25).abs() < 1e-9);
        // ICAO: 795.0 hPa at 2000 m.
        assert!((standard_pressure_hpa(2000.0) - 795.0).abs() < 0.5);
    }
}
