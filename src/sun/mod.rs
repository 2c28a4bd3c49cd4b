//! The sun: where it is, seen from a site at an instant, and when it rises and sets.
//!
//! Owns solar position ([`solar_position`], NREL SPA via `solar-positioning`, or the fast Grena3),
//! ΔT, refraction, the equation of time, the events of a local calendar day ([`day_events`]),
//! and `velum sun --batch`'s positions for every row of a CSV file ([`batch`]).
//! Hands the sky stage a [`SunPosition`] whose `direction` is in Velum's world frame (+X east,
//! +Y up, −Z north). Knows nothing of skies, images or meshes.

pub mod batch;
pub mod delta_t;
pub mod equation_of_time;
pub mod events;
pub mod nutation;
pub mod position;
pub mod refraction;

pub use events::{DayEvents, DayType, EventOptions, STANDARD_ALTITUDE_DEG, day_events};
pub use position::{Algorithm, SunOptions, SunPosition, solar_position, world_direction};
pub use refraction::Refraction;

/// Where the sun is seen from: a ground type ([`crate::site`]), validated here for the sun.
pub use crate::site::Observer;

use thiserror::Error;

impl Observer {
    /// Checks ranges and finiteness for the sun stage, naming the offending value.
    pub fn validate(&self) -> Result<(), SunError> {
        if !(-90.0..=90.0).contains(&self.latitude_deg) {
            return Err(SunError::Latitude(self.latitude_deg));
        }
        if !(-180.0..=180.0).contains(&self.longitude_deg) {
            return Err(SunError::Longitude(self.longitude_deg));
        }
        if !self.elevation_m.is_finite()
            || self.elevation_m < -1000.0
            || self.elevation_m > 100_000.0
        {
            return Err(SunError::Elevation(self.elevation_m));
        }
        Ok(())
    }
}

/// Largest |ΔT| accepted, seconds (the batch CSV's bound too).
pub const MAX_ABS_DELTA_T_S: f64 = 1e6;

/// `delta_t_s` if it is finite and within ±[`MAX_ABS_DELTA_T_S`], else [`SunError::DeltaT`].
pub fn check_delta_t(delta_t_s: f64) -> Result<f64, SunError> {
    if delta_t_s.is_finite() && delta_t_s.abs() <= MAX_ABS_DELTA_T_S {
        Ok(delta_t_s)
    } else {
        Err(SunError::DeltaT(delta_t_s))
    }
}

/// Why a sun computation was refused.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SunError {
    /// Latitude outside [−90, 90] or not a number.
    #[error("latitude {0}° is outside [-90, 90]")]
    Latitude(f64),
    /// Longitude outside [−180, 180] or not a number.
    #[error("longitude {0}° is outside [-180, 180]")]
    Longitude(f64),
    /// Elevation not finite or absurd.
    #[error("site elevation {0} m is outside [-1000, 100000]")]
    Elevation(f64),
    /// The instant is outside the algorithm's years.
    #[error("year {year} is outside {first}..={last}, the years {algorithm:?} is valid for")]
    YearOutOfRange {
        year: i32,
        algorithm: Algorithm,
        first: i32,
        last: i32,
    },
    /// UT is in range but TT = UT + ΔT is not (ΔT is ~15 h at year 6000).
    #[error(
        "terrestrial time UT + ΔT ({delta_t_s:.0} s) falls outside {first}..={last}, the years {algorithm:?} is valid for; give an earlier instant or a smaller --delta-t-s"
    )]
    TerrestrialTimeOutOfRange {
        delta_t_s: f64,
        algorithm: Algorithm,
        first: i32,
        last: i32,
    },
    /// ΔT not finite or beyond ±[`MAX_ABS_DELTA_T_S`] (the date arithmetic overflows far
    /// beyond; real values are under a day across the algorithms' years).
    #[error("ΔT {0} s: expected a finite number of seconds within ±1e6 s (about ±11.6 days)")]
    DeltaT(f64),
    /// A non-finite numeric input.
    #[error("{what} must be a finite number, got {value}")]
    NonFinite { what: &'static str, value: f64 },
    /// The solar-position engine refused the input.
    #[error("solar position: {0}")]
    Engine(String),
}
