//! The sun's events on a local calendar day: rise, transit, set and the three twilights.
//!
//! Found by root search on SPA's topocentric elevation (`solar-positioning`'s bracketed search,
//! refined to 1 ms), not by SPA's A.2 interpolation, which is off by up to minutes and invents
//! short "days" near polar night. The day is the site's local calendar day in its IANA zone
//! (23 or 25 hours long across DST changes). Rise and set are the crossings of the sun's centre
//! through the standard altitude −0.8333° (refraction 34′ plus the solar radius 16′) plus an
//! optional observer horizon angle (mountains: positive). The transit is always reported;
//! when neither rise nor set happens the day is named polar day or polar night.

use chrono::{DateTime, Datelike, Duration, NaiveDate, Utc};
use chrono_tz::Tz;
use serde::Serialize;
use solar_positioning::{Horizon, Location, SolarEvents};

use super::{Observer, Refraction, SunError, SunOptions, delta_t, solar_position};

/// Standard altitude of the sun's centre at rise and set, degrees.
pub const STANDARD_ALTITUDE_DEG: f64 = -50.0 / 60.0;

/// What kind of day it is at the site.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DayType {
    /// The sun rises and/or sets.
    Normal,
    /// The sun stays above the rise/set altitude all day.
    PolarDay,
    /// The sun stays below the rise/set altitude all day.
    PolarNight,
}

/// How to search for events.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventOptions {
    /// ΔT in seconds; `None` uses the estimate at local noon.
    pub delta_t_s: Option<f64>,
    /// Observer horizon angle added to the standard altitude, degrees (positive: raised horizon).
    pub horizon_deg: f64,
}

/// A pair of crossings of one altitude: morning (rising) and evening (setting).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Crossings {
    /// First rising crossing of the day, if any.
    pub rising: Option<DateTime<Utc>>,
    /// Last setting crossing of the day, if any.
    pub setting: Option<DateTime<Utc>>,
    /// Every rising crossing (usually one; two near polar transitions).
    pub all_rising: Vec<DateTime<Utc>>,
    /// Every setting crossing.
    pub all_setting: Vec<DateTime<Utc>>,
    /// Whether the sun was above this altitude when the day began.
    pub above_at_start: bool,
}

/// The events of one local calendar day.
#[derive(Debug, Clone, PartialEq)]
pub struct DayEvents {
    /// The local calendar day.
    pub date: NaiveDate,
    /// The site's zone.
    pub time_zone: String,
    /// Regular day, polar day or polar night (for the rise/set altitude).
    pub day_type: DayType,
    /// Sunrise and sunset (standard altitude plus horizon angle).
    pub sun: Crossings,
    /// Upper transit (solar noon): the one in the day, or the nearest to local noon.
    pub transit: DateTime<Utc>,
    /// Geometric elevation of the sun at transit, degrees.
    pub transit_elevation_deg: f64,
    /// Civil twilight (−6°): dawn = rising crossing, dusk = setting crossing.
    pub civil: Crossings,
    /// Nautical twilight (−12°).
    pub nautical: Crossings,
    /// Astronomical twilight (−18°).
    pub astronomical: Crossings,
}

fn engine(e: solar_positioning::Error) -> SunError {
    SunError::Engine(e.to_string())
}

/// The events of local calendar day `date` in `zone` for `observer`.
pub fn day_events(
    date: NaiveDate,
    zone: &Tz,
    observer: &Observer,
    options: &EventOptions,
) -> Result<DayEvents, SunError> {
    observer.validate()?;
    crate::time::check_year(date.year()).map_err(|_| SunError::YearOutOfRange {
        year: date.year(),
        algorithm: super::Algorithm::Spa,
        first: crate::time::FIRST_YEAR,
        last: crate::time::LAST_YEAR,
    })?;
    if !options.horizon_deg.is_finite() || options.horizon_deg.abs() > 45.0 {
        return Err(SunError::NonFinite {
            what: "horizon angle (|h| ≤ 45°)",
            value: options.horizon_deg,
        });
    }
    let noon_utc = date
        .and_hms_opt(12, 0, 0)
        .map(|t| t.and_utc())
        .ok_or_else(|| SunError::Engine(format!("no noon on {date}")))?;
    let delta_t_s = match options.delta_t_s {
        Some(dt) => super::check_delta_t(dt)?,
        None => delta_t::estimate_at(&noon_utc),
    };
    let location = Location {
        latitude: observer.latitude_deg,
        longitude: observer.longitude_deg,
    };
    let search = SolarEvents::new();
    let horizons = [
        Horizon::Custom(STANDARD_ALTITUDE_DEG + options.horizon_deg),
        Horizon::CivilTwilight,
        Horizon::NauticalTwilight,
        Horizon::AstronomicalTwilight,
    ];
    let results = search
        .for_date_multiple(date, zone, location, delta_t_s, horizons)
        .map_err(engine)?;
    let crossings: Vec<Crossings> = results
        .iter()
        .map(|(_, ev)| Crossings {
            rising: ev.rises.first().map(|t| t.with_timezone(&Utc)),
            setting: ev.sets.last().map(|t| t.with_timezone(&Utc)),
            all_rising: ev.rises.iter().map(|t| t.with_timezone(&Utc)).collect(),
            all_setting: ev.sets.iter().map(|t| t.with_timezone(&Utc)).collect(),
            above_at_start: ev.state_at_start != solar_positioning::HorizonState::Below,
        })
        .collect();
    let (_, sun_events) = &results[0];
    let day_type = if sun_events.always_above() {
        DayType::PolarDay
    } else if sun_events.always_below() {
        DayType::PolarNight
    } else {
        DayType::Normal
    };
    let transit = match sun_events.transits.first() {
        Some(t) => t.with_timezone(&Utc),
        None => {
            // A 23-hour DST day can miss the transit: take the one nearest local noon.
            let start = noon_utc - Duration::hours(36);
            let end = noon_utc + Duration::hours(36);
            let mut best: Option<DateTime<Utc>> = None;
            let mut from = start;
            while let Some(t) = search
                .next_transit(&from, &end, observer.longitude_deg, delta_t_s)
                .map_err(engine)?
            {
                let closer = best.is_none_or(|b| (t - noon_utc).abs() < (b - noon_utc).abs());
                if closer {
                    best = Some(t);
                }
                from = t;
            }
            best.ok_or_else(|| SunError::Engine(format!("no transit found near {date}")))?
        }
    };
    let at_transit = solar_position(
        &transit,
        observer,
        &SunOptions {
            refraction: Refraction::None,
            delta_t_s: Some(delta_t_s),
            ..SunOptions::default()
        },
    )?;
    let mut it = crossings.into_iter();
    let (sun, civil, nautical, astronomical) = (
        it.next().unwrap_or_default(),
        it.next().unwrap_or_default(),
        it.next().unwrap_or_default(),
        it.next().unwrap_or_default(),
    );
    Ok(DayEvents {
        date,
        time_zone: zone.name().to_string(),
        day_type,
        sun,
        transit,
        transit_elevation_deg: at_transit.elevation_deg,
        civil,
        nautical,
        astronomical,
    })
}
