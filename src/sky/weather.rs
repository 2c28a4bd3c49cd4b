//! Weather presets (`presets/weather/*.toml`): a model and its parameters under one name.
//! Every field but `name` and `description` is optional; the command line overrides any of them.

use serde::Deserialize;

const BUNDLED: &[(&str, &str)] = &[
    (
        "clear.toml",
        include_str!("../../presets/weather/clear.toml"),
    ),
    (
        "clear-dry.toml",
        include_str!("../../presets/weather/clear-dry.toml"),
    ),
    ("hazy.toml", include_str!("../../presets/weather/hazy.toml")),
    (
        "very-hazy.toml",
        include_str!("../../presets/weather/very-hazy.toml"),
    ),
    (
        "partly-cloudy.toml",
        include_str!("../../presets/weather/partly-cloudy.toml"),
    ),
    (
        "overcast.toml",
        include_str!("../../presets/weather/overcast.toml"),
    ),
    ("dusk.toml", include_str!("../../presets/weather/dusk.toml")),
];

/// The preset a request without one gets (`--weather`'s default).
pub const DEFAULT_WEATHER: &str = "clear";

/// A weather preset.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Weather {
    /// Name used with `--weather`.
    pub name: String,
    /// One line saying what it represents.
    pub description: String,
    /// Sky model name (`physical`, `hosek`, `hosek-spectral`, `preetham`, `cie`).
    pub model: Option<String>,
    /// Turbidity as in Preetham/Hosek, 1–10.
    pub turbidity: Option<f64>,
    /// Aerosol optical depth at 550 nm.
    pub aod: Option<f64>,
    /// Ground albedo.
    pub albedo: Option<f64>,
    /// Cloud cover fraction.
    pub cloud_cover: Option<f64>,
    /// CIE standard sky type.
    pub cie_type: Option<u8>,
    /// Global horizontal illuminance, lux (absolute level for CIE/Preetham).
    pub horizontal_illuminance_lux: Option<f64>,
}

/// Why a preset could not be had.
#[derive(Debug, thiserror::Error)]
pub enum WeatherError {
    /// Unknown name.
    #[error("no weather preset named `{name}`; known: {known} (or give a path to a .toml file)")]
    Unknown { name: String, known: String },
    /// The file could not be read (the OS error is in the message, not chained as a source,
    /// so that it is not printed twice).
    #[error("cannot read weather file {file}: {error}")]
    Io { file: String, error: std::io::Error },
    /// Bad file.
    #[error("weather file {file}: {message}")]
    Parse { file: String, message: String },
    /// A key's value is out of range (or not a number).
    #[error("weather file {file}: `{key}` = {value} is invalid: expected {expected}")]
    Invalid {
        file: String,
        key: &'static str,
        value: String,
        expected: String,
    },
}

/// Turbidity's valid range (the key `turbidity` and `--turbidity`).
pub const TURBIDITY_RANGE: (f64, f64) = (1.0, 10.0);
/// Aerosol optical depth's valid range (`aod`, `--aod`).
pub const AOD_RANGE: (f64, f64) = (0.0, 5.0);
/// Ground albedo's valid range (`albedo`, `--albedo`).
pub const ALBEDO_RANGE: (f64, f64) = (0.0, 1.0);
/// Cloud cover's valid range (`cloud_cover`, `--cloud-cover`).
pub const CLOUD_COVER_RANGE: (f64, f64) = (0.0, 1.0);
/// The CIE standard general sky types (`cie_type`, `--cie-type`).
pub const CIE_TYPE_RANGE: (u8, u8) = (1, 15);

impl Weather {
    /// Checks every key against its valid range; `file` names the preset in messages.
    pub fn validate(&self, file: &str) -> Result<(), WeatherError> {
        let invalid = |key, value: String, expected: String| WeatherError::Invalid {
            file: file.to_string(),
            key,
            value,
            expected,
        };
        let ranges = [
            ("turbidity", self.turbidity, TURBIDITY_RANGE),
            ("aod", self.aod, AOD_RANGE),
            ("albedo", self.albedo, ALBEDO_RANGE),
            ("cloud_cover", self.cloud_cover, CLOUD_COVER_RANGE),
        ];
        for (key, value, (lo, hi)) in ranges {
            if let Some(v) = value
                && !(v.is_finite() && (lo..=hi).contains(&v))
            {
                return Err(invalid(
                    key,
                    v.to_string(),
                    format!("a number in [{lo}, {hi}]"),
                ));
            }
        }
        if let Some(t) = self.cie_type
            && !(CIE_TYPE_RANGE.0..=CIE_TYPE_RANGE.1).contains(&t)
        {
            return Err(invalid(
                "cie_type",
                t.to_string(),
                format!(
                    "a CIE standard sky type from {} to {}",
                    CIE_TYPE_RANGE.0, CIE_TYPE_RANGE.1
                ),
            ));
        }
        if let Some(e) = self.horizontal_illuminance_lux
            && !(e.is_finite() && e > 0.0)
        {
            return Err(invalid(
                "horizontal_illuminance_lux",
                e.to_string(),
                "a positive number of lux".into(),
            ));
        }
        if let Some(m) = &self.model
            && !super::models::MODEL_NAMES.contains(&m.as_str())
        {
            return Err(invalid(
                "model",
                format!("\"{m}\""),
                format!("one of {}", super::models::MODEL_NAMES.join(", ")),
            ));
        }
        Ok(())
    }
}

/// All bundled presets.
pub fn bundled_weather() -> Vec<Weather> {
    BUNDLED
        .iter()
        .filter_map(|(f, t)| parse(t, f).ok())
        .collect()
}

fn parse(text: &str, file: &str) -> Result<Weather, WeatherError> {
    let weather: Weather = toml::from_str(text).map_err(|e| WeatherError::Parse {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    weather.validate(file)?;
    Ok(weather)
}

/// A preset by name, or from a `.toml` path.
pub fn find_weather(name_or_path: &str) -> Result<Weather, WeatherError> {
    if name_or_path.ends_with(".toml") {
        let text = std::fs::read_to_string(name_or_path).map_err(|error| WeatherError::Io {
            file: name_or_path.to_string(),
            error,
        })?;
        return parse(&text, name_or_path);
    }
    for (file, text) in BUNDLED {
        let w = parse(text, file)?;
        if w.name == name_or_path {
            return Ok(w);
        }
    }
    Err(WeatherError::Unknown {
        name: name_or_path.to_string(),
        known: bundled_weather()
            .iter()
            .map(|w| w.name.clone())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_the_required_ones_exist() {
        for (file, text) in BUNDLED {
            let w = parse(text, file).unwrap();
            assert_eq!(format!("{}.toml", w.name), *file);
        }
        for name in [
            "clear",
            "clear-dry",
            "hazy",
            "very-hazy",
            "partly-cloudy",
            "overcast",
            "dusk",
        ] {
            assert!(find_weather(name).is_ok(), "{name}");
        }
        assert!(
            find_weather("sunny-ish")
                .unwrap_err()
                .to_string()
                .contains("clear")
        );
    }
}
