//! `velum sun --batch`: solar positions for every row of a CSV file.
//!
//! Input: a header with at least [`REQUIRED_COLUMNS`]; other columns are carried through
//! unchanged. Output: the input plus [`OUTPUT_COLUMNS`], with full f64 precision (shortest
//! round-trip decimal). The apparent values use SPA's own refraction rule (pressure 0 = none)
//! unless the continuous model is asked for. Every row is checked before anything is written, so
//! a bad row names itself and leaves no output behind. Rows are computed in parallel.

use std::io::{Read, Write};

use rayon::prelude::*;
use thiserror::Error;

use super::{Algorithm, Observer, Refraction, SunOptions, solar_position};
use crate::time::parse_utc_iso;

/// Columns every input must have.
pub const REQUIRED_COLUMNS: [&str; 7] = [
    "utc_iso",
    "latitude_deg",
    "longitude_deg",
    "elevation_m",
    "pressure_hpa",
    "temperature_c",
    "delta_t_s",
];

/// Columns appended to the output.
pub const OUTPUT_COLUMNS: [&str; 5] = [
    "zenith_deg",
    "apparent_zenith_deg",
    "azimuth_deg",
    "apparent_elevation_deg",
    "equation_of_time_min",
];

/// Which refraction rule the apparent columns follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BatchRefraction {
    /// SPA's rule with its −0.83337° cut-off (compares with SPA exactly).
    #[default]
    Spa,
    /// Velum's continuous model (no jump at the cut-off).
    Continuous,
    /// No refraction: apparent = geometric.
    None,
}

/// Why a batch failed.
#[derive(Debug, Error)]
pub enum BatchError {
    /// The CSV itself is malformed.
    #[error("{file}: {message}")]
    Csv { file: String, message: String },
    /// The header lacks required columns.
    #[error("{file}: missing column(s) {missing}; the header must contain {required}")]
    MissingColumns {
        file: String,
        missing: String,
        required: String,
    },
    /// A value does not parse or is out of range.
    #[error("{file}: row {row} (line {line}), column `{column}`: `{value}` is invalid: {expected}")]
    Value {
        file: String,
        row: usize,
        line: u64,
        column: &'static str,
        value: String,
        expected: String,
    },
    /// Writing the output failed.
    #[error("writing output: {0}")]
    Io(#[from] std::io::Error),
    /// Writing the output failed (named: a file, or standard output).
    #[error("cannot write {output}: {message}")]
    Write { output: String, message: String },
}

struct Row {
    fields: csv::StringRecord,
    line: u64,
}

/// Reads `input` (named `file` in messages), computes every row, then writes `output`.
/// Returns the number of rows.
pub fn run_batch(
    input: impl Read,
    file: &str,
    output: impl Write,
    refraction: BatchRefraction,
    algorithm: Algorithm,
) -> Result<usize, BatchError> {
    run_batch_to(input, file, output, "the output", refraction, algorithm)
}

/// As [`run_batch`], with the output named `output_name` in messages (errors reading name the
/// input `file`, errors writing the output: a full disk is never blamed on the input).
pub fn run_batch_to(
    input: impl Read,
    file: &str,
    output: impl Write,
    output_name: &str,
    refraction: BatchRefraction,
    algorithm: Algorithm,
) -> Result<usize, BatchError> {
    let csv_error = |e: csv::Error| BatchError::Csv {
        file: file.to_string(),
        message: if e.is_io_error() {
            format!("cannot read: {e}")
        } else {
            e.to_string()
        },
    };
    let write_error = |message: String| BatchError::Write {
        output: output_name.to_string(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let header = reader.headers().map_err(csv_error)?.clone();
    let index_of = |name: &str| header.iter().position(|h| h == name);
    let missing: Vec<&str> = REQUIRED_COLUMNS
        .iter()
        .copied()
        .filter(|c| index_of(c).is_none())
        .collect();
    if !missing.is_empty() {
        return Err(BatchError::MissingColumns {
            file: file.to_string(),
            missing: missing.join(", "),
            required: REQUIRED_COLUMNS.join(","),
        });
    }
    let columns: [usize; 7] = REQUIRED_COLUMNS.map(|c| index_of(c).unwrap_or_default());
    let mut rows = Vec::new();
    for record in reader.records() {
        let fields = record.map_err(csv_error)?;
        let line = fields.position().map_or(0, |p| p.line());
        rows.push(Row { fields, line });
    }
    let results: Vec<Result<[f64; 5], BatchError>> = rows
        .par_iter()
        .enumerate()
        .map(|(i, row)| compute_row(row, i + 1, file, &columns, refraction, algorithm))
        .collect();
    let mut values = Vec::with_capacity(results.len());
    for r in results {
        values.push(r?);
    }
    let mut writer = csv::Writer::from_writer(output);
    let mut out_header = header.clone();
    for c in OUTPUT_COLUMNS {
        out_header.push_field(c);
    }
    writer
        .write_record(&out_header)
        .map_err(|e| write_error(e.to_string()))?;
    for (row, v) in rows.iter().zip(values) {
        let mut record = row.fields.clone();
        for x in v {
            record.push_field(&x.to_string());
        }
        writer
            .write_record(&record)
            .map_err(|e| write_error(e.to_string()))?;
    }
    writer.flush().map_err(|e| write_error(e.to_string()))?;
    Ok(rows.len())
}

fn compute_row(
    row: &Row,
    row_number: usize,
    file: &str,
    columns: &[usize; 7],
    refraction: BatchRefraction,
    algorithm: Algorithm,
) -> Result<[f64; 5], BatchError> {
    let field = |k: usize| row.fields.get(columns[k]).unwrap_or("");
    let invalid = |k: usize, expected: String| BatchError::Value {
        file: file.to_string(),
        row: row_number,
        line: row.line,
        column: REQUIRED_COLUMNS[k],
        value: field(k).to_string(),
        expected,
    };
    let number = |k: usize, lo: f64, hi: f64, unit: &str| -> Result<f64, BatchError> {
        let text = field(k);
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() && (lo..=hi).contains(&x) => Ok(x),
            _ => Err(invalid(
                k,
                format!("expected a number in [{lo}, {hi}] {unit}"),
            )),
        }
    };
    let instant = parse_utc_iso(field(0)).map_err(|e| invalid(0, e.to_string()))?;
    let observer = Observer {
        latitude_deg: number(1, -90.0, 90.0, "degrees")?,
        longitude_deg: number(2, -180.0, 180.0, "degrees")?,
        elevation_m: number(3, -1000.0, 100_000.0, "m")?,
    };
    let pressure_hpa = number(4, 0.0, 1100.0, "hPa")?;
    let temperature_c = number(5, -100.0, 60.0, "°C")?;
    // An empty ΔT means "use Velum's estimate".
    let delta_t_s = if field(6).is_empty() {
        None
    } else {
        Some(number(6, -1e6, 1e6, "s")?)
    };
    let refraction = match refraction {
        BatchRefraction::Spa => Refraction::Spa {
            pressure_hpa,
            temperature_c,
        },
        BatchRefraction::Continuous => Refraction::Continuous {
            pressure_hpa,
            temperature_c,
        },
        BatchRefraction::None => Refraction::None,
    };
    let options = SunOptions {
        algorithm,
        refraction,
        delta_t_s,
    };
    let p = solar_position(&instant, &observer, &options).map_err(|e| invalid(0, e.to_string()))?;
    Ok([
        p.zenith_deg,
        p.apparent_zenith_deg,
        p.azimuth_deg,
        p.apparent_elevation_deg,
        p.equation_of_time_min,
    ])
}
