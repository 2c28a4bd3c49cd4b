//! The brackets side-car: a JSON file listing each bracket's file and exposure (time, and where
//! known f-number, ISO and EV100), written by `velum brackets` and read by `velum merge`.
//!
//! ```json
//! { "format": "velum-brackets/1", "response": "srgb", "f_number": 8, "iso": 100,
//!   "brackets": [ { "file": "ev-10.png", "exposure_time_s": 0.0039, "ev100": 14.0 } ] }
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::exposure::{check_ev100, check_exposure_time};
use crate::io::atomic::write_atomically;

/// The format tag written into every side-car.
pub const FORMAT: &str = "velum-brackets/1";

/// One bracket's entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BracketEntry {
    /// Image file, relative to the side-car's folder (or absolute).
    pub file: String,
    /// Shutter time, seconds.
    pub exposure_time_s: f64,
    /// EV100 of this bracket, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ev100: Option<f64>,
    /// Exposure compensation relative to the metered exposure, stops (virtual brackets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ev_offset: Option<f64>,
}

/// A brackets side-car.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// Always [`FORMAT`].
    pub format: String,
    /// Camera response the brackets were made with, where known (`srgb`, `filmic(...)`, a file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub response: Option<String>,
    /// Aperture f-number shared by the brackets, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_number: Option<f64>,
    /// ISO shared by the brackets, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso: Option<f64>,
    /// The HDR source of virtual brackets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The brackets.
    pub brackets: Vec<BracketEntry>,
}

/// Why a side-car could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum SidecarError {
    /// Filesystem error.
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// Not valid side-car JSON.
    #[error("{file}: not a brackets side-car: {message}")]
    Parse { file: String, message: String },
    /// A bracket's exposure time is not a positive number.
    #[error(
        "{file}: bracket {entry:?} has exposure_time_s {v}: expected a positive number of seconds from 1e-12 to 1e6",
        v = short_number(*value)
    )]
    BadTime {
        file: String,
        entry: String,
        value: f64,
    },
    /// A bracket's (or the side-car's) EV100, f-number or ISO is not usable.
    #[error("{file}: bracket {entry:?} has {key} {v}: expected {expected}", v = short_number(*value))]
    BadValue {
        file: String,
        entry: String,
        key: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// A number as written: plain where that is short, else in exponent form (1e-300, not 300
/// zeros).
fn short_number(v: f64) -> String {
    let plain = v.to_string();
    if plain.len() > 12 {
        format!("{v:e}")
    } else {
        plain
    }
}

impl Sidecar {
    /// Reads and checks a side-car.
    pub fn read(path: &Path) -> Result<Sidecar, SidecarError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SidecarError::Io {
            file: file.clone(),
            source,
        })?;
        let sidecar: Sidecar = serde_json::from_str(&text).map_err(|e| SidecarError::Parse {
            file: file.clone(),
            message: e.to_string(),
        })?;
        if sidecar.format != FORMAT {
            return Err(SidecarError::Parse {
                file,
                message: format!("format is {:?}, expected {FORMAT:?}", sidecar.format),
            });
        }
        for b in &sidecar.brackets {
            if check_exposure_time(b.exposure_time_s).is_err() {
                return Err(SidecarError::BadTime {
                    file,
                    entry: b.file.clone(),
                    value: b.exposure_time_s,
                });
            }
            if let Some(ev) = b.ev100
                && check_ev100(ev).is_err()
            {
                return Err(SidecarError::BadValue {
                    file,
                    entry: b.file.clone(),
                    key: "ev100",
                    value: ev,
                    expected: "a finite EV100 in [-20, 40]",
                });
            }
        }
        for (key, value) in [("f_number", sidecar.f_number), ("iso", sidecar.iso)] {
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0 && v < 1e7)
            {
                return Err(SidecarError::BadValue {
                    file,
                    entry: "(all)".into(),
                    key,
                    value: v,
                    expected: "a positive number below 1e7",
                });
            }
        }
        Ok(sidecar)
    }

    /// Writes the side-car as pretty JSON, atomically.
    pub fn write(&self, path: &Path) -> Result<(), SidecarError> {
        let text = serde_json::to_string_pretty(self).expect("side-car serialises");
        write_atomically(path, |w| std::io::Write::write_all(w, text.as_bytes())).map_err(
            |source| SidecarError::Io {
                file: path.display().to_string(),
                source,
            },
        )
    }

    /// The entry for an image path: matched by file name, then by the path as written.
    pub fn entry_for(&self, image: &Path) -> Option<&BracketEntry> {
        let name = image.file_name()?;
        self.brackets
            .iter()
            .find(|b| Path::new(&b.file).file_name() == Some(name))
    }

    /// Every bracket's path, resolved against the side-car's folder.
    pub fn paths(&self, sidecar_path: &Path) -> Vec<PathBuf> {
        let dir = sidecar_path.parent().unwrap_or(Path::new("."));
        self.brackets
            .iter()
            .map(|b| {
                let p = Path::new(&b.file);
                if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    dir.join(p)
                }
            })
            .collect()
    }
}
