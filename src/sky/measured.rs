//! Measured weather for a sky: an EPW record turned into the site, the sun's instant and the
//! [`MeasuredSky`] the Perez model takes (see [`crate::io::epw`] for the time rule).

use chrono::{DateTime, Datelike, Utc};

use super::efficacy::precipitable_water_from_dew_point_cm;
use super::perez::MeasuredSky;
use crate::io::epw::{EpwError, EpwFile, EpwRecord};
use crate::site::Site;

/// One hour of an EPW file, ready for the sky stage.
#[derive(Debug, Clone)]
pub struct EpwHour {
    /// The record used.
    pub record: EpwRecord,
    /// The instant asked for.
    pub instant: DateTime<Utc>,
    /// The instant the sun is computed for (the record's hour midpoint).
    pub sun_instant: DateTime<Utc>,
    /// Direct/diffuse irradiance and illuminance of the record.
    pub measured: MeasuredSky,
}

/// The EPW file's station as a [`Site`] (its pressure and temperature are set per hour).
pub fn epw_site(file: &EpwFile) -> Site {
    let l = &file.location;
    let name = if l.city.is_empty() {
        "epw".to_string()
    } else {
        l.city.clone()
    };
    Site {
        name,
        title: format!(
            "{} {} {} (WMO {}), from {}",
            l.city, l.region, l.country, l.wmo, file.file
        ),
        latitude_deg: l.latitude_deg,
        longitude_deg: l.longitude_deg,
        elevation_m: l.elevation_m,
        time_zone: file.iana_zone(),
        pressure_hpa: None,
        temperature_c: None,
        source: Some(file.file.clone()),
    }
}

/// The hour of `file` that holds `instant`, its sun instant and measured sky.
pub fn epw_hour(file: &EpwFile, instant: &DateTime<Utc>) -> Result<EpwHour, EpwError> {
    let record = file.record_at(instant)?.clone();
    let (dni, dhi) = record.require(&file.file)?;
    let local_year = file.local_standard(instant).year();
    // The record's date in the instant's local year (hour 24 may sit on the day before).
    let sun_instant = record.sun_instant(local_year, file).unwrap_or(*instant);
    let measured = MeasuredSky {
        dni_wm2: Some(dni),
        dhi_wm2: Some(dhi),
        ghi_wm2: record.ghi_wm2,
        // A file's zero illuminances with non-zero irradiance are treated as not measured.
        dni_lux: record.dni_lux.filter(|v| *v > 0.0 || dni == 0.0),
        dhi_lux: record.dhi_lux.filter(|v| *v > 0.0 || dhi == 0.0),
        precipitable_water_cm: record.dew_point_c.map(precipitable_water_from_dew_point_cm),
        source: format!(
            "{} line {} ({:02}-{:02} hour {} LST, UTC{:+})",
            file.file,
            record.line,
            record.month,
            record.day,
            record.hour,
            file.location.time_zone_h
        ),
    };
    Ok(EpwHour {
        record,
        instant: *instant,
        sun_instant,
        measured,
    })
}
