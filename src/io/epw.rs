//! EnergyPlus weather files (EPW): the LOCATION header and the hourly records, with the
//! format's missing-value sentinels, and which record holds an instant.
//!
//! Layout (EnergyPlus "Auxiliary Programs", Weather Converter): 8 header lines — `LOCATION,
//! city, state, country, source, WMO, latitude (°N), longitude (°E), time zone (hours from
//! GMT, + east), elevation (m)`, then DESIGN CONDITIONS, TYPICAL/EXTREME PERIODS, GROUND
//! TEMPERATURES, HOLIDAYS/DAYLIGHT SAVINGS, COMMENTS 1, COMMENTS 2, DATA PERIODS — then 8,760
//! (8,784 in a leap year) rows of 35 comma-separated fields. Velum reads fields (1-based)
//! 1–4 year, month, day, hour; 7 dry bulb (°C); 8 dew point (°C); 10 station pressure (Pa);
//! 14–16 global horizontal, direct normal, diffuse horizontal irradiance (Wh/m² over the hour,
//! i.e. mean W/m²); 17–19 the same as illuminances (lux); 23–24 total and opaque sky cover
//! (tenths). Missing values are the format's sentinels: 99.9 for temperatures, 999999 for
//! pressure and illuminances, 9999 for irradiances, 99 for sky cover (a value from the
//! sentinel up to 100 times it reads as missing; any other value outside the field's range,
//! 1e30 say, is an error naming the line, field and range). Each month/day/hour may appear
//! once: a second record for an hour is an error naming both lines.
//!
//! **Time.** Hour `h` (1–24) is the hour *ending* at `h`:00 local standard time (the file's
//! fixed offset, never daylight saving): the interval `(h−1, h]`. An instant is looked up by
//! converting it to local standard time and taking the record whose interval contains it (an
//! instant exactly on the hour belongs to the hour that ends then; 00:00 is hour 24 of the day
//! before). The record's month, day and hour are matched; its year is not (typical-year files
//! mix years). The sun for a record is taken at the interval's midpoint, `h − 0.5` (as
//! Radiance's `epw2wea` stamps it), see [`EpwRecord::sun_instant`].

use std::path::Path;

use chrono::{
    DateTime, Datelike, Duration, FixedOffset, NaiveDate, NaiveTime, TimeZone, Timelike, Utc,
};
use thiserror::Error;

/// Why an EPW file or record could not be used.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EpwError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io { file: String, message: String },
    /// The header is not an EPW header.
    #[error("{file}: line {line}: {message}")]
    Header {
        file: String,
        line: usize,
        message: String,
    },
    /// A field of a data row is malformed or out of range.
    #[error("{file}: line {line}, field {field} ({name}): `{text}` {message}")]
    Field {
        file: String,
        line: usize,
        field: usize,
        name: &'static str,
        text: String,
        message: &'static str,
    },
    /// A field's value is a number outside its accepted range (and not the format's
    /// missing-value marker).
    #[error(
        "{file}: line {line}, field {field} ({name}): `{text}` is outside the physical range [{lo}, {hi}] and is not the missing-value marker ({missing})"
    )]
    OutOfRange {
        file: String,
        line: usize,
        field: usize,
        name: &'static str,
        text: String,
        lo: f64,
        hi: f64,
        missing: f64,
    },
    /// Two records for the same month, day and hour.
    #[error(
        "{file}: line {line}: a second record for {month:02}-{day:02} hour {hour} (the first is line {first_line}); each hour may appear once"
    )]
    Duplicate {
        file: String,
        line: usize,
        first_line: usize,
        month: u32,
        day: u32,
        hour: u32,
    },
    /// A field needed for the sky is missing (the format's sentinel).
    #[error(
        "{file}: line {line}, field {field} ({name}): missing value ({text}); this hour cannot give a measured sky"
    )]
    Missing {
        file: String,
        line: usize,
        field: usize,
        name: &'static str,
        text: String,
    },
    /// No record for the instant asked.
    #[error(
        "{file}: no record for {month:02}-{day:02} hour {hour} (local standard time UTC{offset:+}); the file covers {first} to {last}"
    )]
    NoRecord {
        file: String,
        month: u32,
        day: u32,
        hour: u32,
        offset: f64,
        first: String,
        last: String,
    },
}

/// The LOCATION line.
#[derive(Debug, Clone, PartialEq)]
pub struct EpwLocation {
    /// City (field 2).
    pub city: String,
    /// State or province.
    pub region: String,
    /// Country.
    pub country: String,
    /// WMO station number.
    pub wmo: String,
    /// Latitude, degrees north.
    pub latitude_deg: f64,
    /// Longitude, degrees east.
    pub longitude_deg: f64,
    /// Local standard time offset from UTC, hours (+ east).
    pub time_zone_h: f64,
    /// Elevation, metres.
    pub elevation_m: f64,
}

/// One hourly record (None = the format's missing-value sentinel).
#[derive(Debug, Clone, PartialEq)]
pub struct EpwRecord {
    /// 1-based line number in the file.
    pub line: usize,
    /// Year as written.
    pub year: i32,
    /// Month 1–12.
    pub month: u32,
    /// Day 1–31.
    pub day: u32,
    /// Hour 1–24: the hour ending then, local standard time.
    pub hour: u32,
    /// Dry bulb temperature, °C.
    pub dry_bulb_c: Option<f64>,
    /// Dew point, °C.
    pub dew_point_c: Option<f64>,
    /// Station pressure, Pa.
    pub pressure_pa: Option<f64>,
    /// Global horizontal irradiance, W/m².
    pub ghi_wm2: Option<f64>,
    /// Direct normal irradiance, W/m².
    pub dni_wm2: Option<f64>,
    /// Diffuse horizontal irradiance, W/m².
    pub dhi_wm2: Option<f64>,
    /// Global horizontal illuminance, lux.
    pub ghi_lux: Option<f64>,
    /// Direct normal illuminance, lux.
    pub dni_lux: Option<f64>,
    /// Diffuse horizontal illuminance, lux.
    pub dhi_lux: Option<f64>,
    /// Total sky cover, tenths.
    pub total_sky_cover: Option<f64>,
    /// Opaque sky cover, tenths.
    pub opaque_sky_cover: Option<f64>,
}

/// A parsed EPW file.
#[derive(Debug, Clone, PartialEq)]
pub struct EpwFile {
    /// The file's name, for messages.
    pub file: String,
    /// The LOCATION line.
    pub location: EpwLocation,
    /// The hourly records in file order.
    pub records: Vec<EpwRecord>,
}

/// (1-based field, name, sentinel: a value from it up to [`SENTINEL_SPAN`] times it is
/// missing, valid range).
struct FieldSpec {
    field: usize,
    name: &'static str,
    missing_at: f64,
    range: (f64, f64),
}

const DRY_BULB: FieldSpec = FieldSpec {
    field: 7,
    name: "dry bulb temperature",
    missing_at: 99.9,
    range: (-70.0, 70.0),
};
const DEW_POINT: FieldSpec = FieldSpec {
    field: 8,
    name: "dew point temperature",
    missing_at: 99.9,
    range: (-70.0, 70.0),
};
const PRESSURE: FieldSpec = FieldSpec {
    field: 10,
    name: "atmospheric station pressure",
    missing_at: 999_999.0,
    range: (31_000.0, 120_000.0),
};
const GHI: FieldSpec = FieldSpec {
    field: 14,
    name: "global horizontal radiation",
    missing_at: 9999.0,
    range: (0.0, 1500.0),
};
const DNI: FieldSpec = FieldSpec {
    field: 15,
    name: "direct normal radiation",
    missing_at: 9999.0,
    range: (0.0, 1500.0),
};
const DHI: FieldSpec = FieldSpec {
    field: 16,
    name: "diffuse horizontal radiation",
    missing_at: 9999.0,
    range: (0.0, 1500.0),
};
const GHI_LUX: FieldSpec = FieldSpec {
    field: 17,
    name: "global horizontal illuminance",
    missing_at: 999_900.0,
    range: (0.0, 200_000.0),
};
const DNI_LUX: FieldSpec = FieldSpec {
    field: 18,
    name: "direct normal illuminance",
    missing_at: 999_900.0,
    range: (0.0, 200_000.0),
};
const DHI_LUX: FieldSpec = FieldSpec {
    field: 19,
    name: "diffuse horizontal illuminance",
    missing_at: 999_900.0,
    range: (0.0, 200_000.0),
};
const TOTAL_COVER: FieldSpec = FieldSpec {
    field: 23,
    name: "total sky cover",
    missing_at: 99.0,
    range: (0.0, 10.0),
};
const OPAQUE_COVER: FieldSpec = FieldSpec {
    field: 24,
    name: "opaque sky cover",
    missing_at: 99.0,
    range: (0.0, 10.0),
};

/// How far above a field's missing-value marker a value still reads as the marker (files
/// write 9999, 99999 or 999999 for a missing irradiance); a value beyond it (1e30) is out of
/// range, not missing.
const SENTINEL_SPAN: f64 = 100.0;

/// Fewest fields a data row may have (up to the opaque sky cover).
pub const MIN_FIELDS: usize = 24;

impl EpwFile {
    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<EpwFile, EpwError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| EpwError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        // EPW files are ASCII or Latin-1 (city names); decode lossily.
        let text = String::from_utf8(bytes)
            .unwrap_or_else(|e| e.into_bytes().iter().map(|&b| b as char).collect());
        EpwFile::parse(&text, &file)
    }

    /// Parses EPW text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<EpwFile, EpwError> {
        let header = |line: usize, message: String| EpwError::Header {
            file: file.to_string(),
            line,
            message,
        };
        let lines: Vec<&str> = text.lines().collect();
        let first = lines.first().copied().unwrap_or("");
        let f: Vec<&str> = first.split(',').map(str::trim).collect();
        if !f[0].eq_ignore_ascii_case("LOCATION") {
            return Err(header(
                1,
                "expected the LOCATION line that starts every EPW file".into(),
            ));
        }
        if f.len() < 10 {
            return Err(header(
                1,
                format!("LOCATION has {} fields, expected 10", f.len()),
            ));
        }
        let num = |k: usize, name: &str, lo: f64, hi: f64| -> Result<f64, EpwError> {
            match f[k].parse::<f64>() {
                Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
                _ => Err(header(
                    1,
                    format!(
                        "LOCATION field {} ({name}): `{}` is not a number in [{lo}, {hi}]",
                        k + 1,
                        f[k]
                    ),
                )),
            }
        };
        let location = EpwLocation {
            city: f[1].to_string(),
            region: f[2].to_string(),
            country: f[3].to_string(),
            wmo: f[5].to_string(),
            latitude_deg: num(6, "latitude", -90.0, 90.0)?,
            longitude_deg: num(7, "longitude", -180.0, 180.0)?,
            time_zone_h: num(8, "time zone", -12.0, 14.0)?,
            elevation_m: num(9, "elevation", -1000.0, 9000.0)?,
        };
        let data_periods = lines
            .iter()
            .take(8)
            .position(|l| {
                l.trim_start()
                    .to_ascii_uppercase()
                    .starts_with("DATA PERIODS")
            })
            .ok_or_else(|| {
                header(
                    8,
                    "expected the DATA PERIODS line among the 8 header lines".into(),
                )
            })?;
        let mut records = Vec::with_capacity(8784);
        let mut seen = std::collections::HashMap::with_capacity(8784);
        for (k, raw) in lines.iter().enumerate().skip(data_periods + 1) {
            if raw.trim().is_empty() {
                continue;
            }
            let record = parse_record(raw, k + 1, file)?;
            // Lookups match month, day and hour (not the year): a second record for an hour
            // would be silently shadowed by the first.
            if let Some(&first_line) = seen.get(&(record.month, record.day, record.hour)) {
                return Err(EpwError::Duplicate {
                    file: file.to_string(),
                    line: record.line,
                    first_line,
                    month: record.month,
                    day: record.day,
                    hour: record.hour,
                });
            }
            seen.insert((record.month, record.day, record.hour), record.line);
            records.push(record);
        }
        if records.is_empty() {
            return Err(header(
                data_periods + 2,
                "no hourly records after the header".into(),
            ));
        }
        Ok(EpwFile {
            file: file.to_string(),
            location,
            records,
        })
    }

    /// The local standard time offset.
    pub fn offset(&self) -> FixedOffset {
        FixedOffset::east_opt((self.location.time_zone_h * 3600.0).round() as i32)
            .unwrap_or_else(|| FixedOffset::east_opt(0).expect("zero offset"))
    }

    /// An IANA name for the file's fixed offset (`Etc/GMT-3` for UTC+3), or UTC when the
    /// offset is not whole hours (display only: EPW times are handled with the exact offset).
    pub fn iana_zone(&self) -> String {
        let h = self.location.time_zone_h;
        if h == 0.0 {
            "UTC".into()
        } else if h.fract() == 0.0 {
            // POSIX sign: Etc/GMT-3 is three hours *ahead* of UTC.
            format!("Etc/GMT{:+}", -(h as i32))
        } else {
            "UTC".into()
        }
    }

    /// Local standard (wall, no DST) time of an instant in this file's zone.
    pub fn local_standard(&self, instant: &DateTime<Utc>) -> chrono::NaiveDateTime {
        instant.with_timezone(&self.offset()).naive_local()
    }

    /// The UTC instant of a local standard time in this file's zone.
    pub fn from_local_standard(&self, local: chrono::NaiveDateTime) -> DateTime<Utc> {
        self.offset()
            .from_local_datetime(&local)
            .single()
            .map(|t| t.with_timezone(&Utc))
            .unwrap_or_else(|| Utc.from_utc_datetime(&local))
    }

    /// The record whose hour `(h−1, h]` (local standard time) contains `instant`.
    pub fn record_at(&self, instant: &DateTime<Utc>) -> Result<&EpwRecord, EpwError> {
        let local = self.local_standard(instant);
        // Hour ending: ceil of the local hour; exactly on the hour belongs to the hour ending then.
        let on_the_hour = local.minute() == 0 && local.second() == 0 && local.nanosecond() == 0;
        let (date, hour) = if on_the_hour {
            if local.hour() == 0 {
                (local.date() - Duration::days(1), 24)
            } else {
                (local.date(), local.hour())
            }
        } else {
            (local.date(), local.hour() + 1)
        };
        self.records
            .iter()
            .find(|r| r.month == date.month() && r.day == date.day() && r.hour == hour)
            .ok_or_else(|| {
                let (a, b) = (&self.records[0], &self.records[self.records.len() - 1]);
                EpwError::NoRecord {
                    file: self.file.clone(),
                    month: date.month(),
                    day: date.day(),
                    hour,
                    offset: self.location.time_zone_h,
                    first: format!("{:02}-{:02} hour {}", a.month, a.day, a.hour),
                    last: format!("{:02}-{:02} hour {}", b.month, b.day, b.hour),
                }
            })
    }
}

impl EpwRecord {
    /// The UTC instant the sun is computed for: the hour's midpoint, `h − 0.5` local standard
    /// time, on the calendar date of `year` (the record's own year is not used).
    pub fn sun_instant(&self, year: i32, file: &EpwFile) -> Option<DateTime<Utc>> {
        let date = NaiveDate::from_ymd_opt(year, self.month, self.day)?;
        let start = date.and_time(NaiveTime::from_hms_opt(0, 0, 0)?);
        let local = start + Duration::minutes(i64::from(self.hour) * 60 - 30);
        Some(file.from_local_standard(local))
    }

    /// Fails with the line and field when a value the sky needs is missing.
    pub fn require(&self, file: &str) -> Result<(f64, f64), EpwError> {
        let need = |v: Option<f64>, spec: &FieldSpec| {
            v.ok_or_else(|| EpwError::Missing {
                file: file.to_string(),
                line: self.line,
                field: spec.field,
                name: spec.name,
                text: format!("{}", spec.missing_at),
            })
        };
        Ok((need(self.dni_wm2, &DNI)?, need(self.dhi_wm2, &DHI)?))
    }
}

fn parse_record(raw: &str, line: usize, file: &str) -> Result<EpwRecord, EpwError> {
    let fields: Vec<&str> = raw.split(',').map(str::trim).collect();
    let err =
        |field: usize, name: &'static str, text: &str, message: &'static str| EpwError::Field {
            file: file.to_string(),
            line,
            field,
            name,
            text: text.to_string(),
            message,
        };
    if fields.len() < MIN_FIELDS {
        return Err(err(
            fields.len(),
            "record length",
            raw.get(..raw.len().min(40)).unwrap_or(""),
            "has too few fields: an EPW data row has 35 (at least 24 are needed)",
        ));
    }
    let int = |k: usize, name: &'static str, lo: i64, hi: i64| -> Result<i64, EpwError> {
        let t = fields[k - 1];
        match t.parse::<i64>() {
            Ok(v) if (lo..=hi).contains(&v) => Ok(v),
            _ => Err(err(k, name, t, "is not an integer in range")),
        }
    };
    let year = int(1, "year", -9999, 9999)? as i32;
    let month = int(2, "month", 1, 12)? as u32;
    let day = int(3, "day", 1, 31)? as u32;
    let hour = int(4, "hour", 1, 24)? as u32;
    if NaiveDate::from_ymd_opt(2024, month, day).is_none() {
        return Err(err(3, "day", fields[2], "is not a day of that month"));
    }
    let value = |spec: &FieldSpec| -> Result<Option<f64>, EpwError> {
        let t = fields[spec.field - 1];
        if t.is_empty() {
            return Ok(None);
        }
        let v: f64 = t
            .parse()
            .map_err(|_| err(spec.field, spec.name, t, "is not a number"))?;
        if !v.is_finite() {
            return Err(err(spec.field, spec.name, t, "is not a number"));
        }
        if v >= spec.missing_at && v <= spec.missing_at * SENTINEL_SPAN {
            return Ok(None);
        }
        if v < spec.range.0 || v > spec.range.1 {
            return Err(EpwError::OutOfRange {
                file: file.to_string(),
                line,
                field: spec.field,
                name: spec.name,
                text: t.to_string(),
                lo: spec.range.0,
                hi: spec.range.1,
                missing: spec.missing_at,
            });
        }
        Ok(Some(v))
    };
    Ok(EpwRecord {
        line,
        year,
        month,
        day,
        hour,
        dry_bulb_c: value(&DRY_BULB)?,
        dew_point_c: value(&DEW_POINT)?,
        pressure_pa: value(&PRESSURE)?,
        ghi_wm2: value(&GHI)?,
        dni_wm2: value(&DNI)?,
        dhi_wm2: value(&DHI)?,
        ghi_lux: value(&GHI_LUX)?,
        dni_lux: value(&DNI_LUX)?,
        dhi_lux: value(&DHI_LUX)?,
        total_sky_cover: value(&TOTAL_COVER)?,
        opaque_sky_cover: value(&OPAQUE_COVER)?,
    })
}
