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
    /// Bad file.
    #[error("weather file {file}: {message}")]
    Parse { file: String, message: String },
}

/// All bundled presets.
pub fn bundled_weather() -> Vec<Weather> {
    BUNDLED
        .iter()
        .filter_map(|(f, t)| parse(t, f).ok())
        .collect()
}

fn parse(text: &str, file: &str) -> Result<Weather, WeatherError> {
    toml::from_str(text).map_err(|e| WeatherError::Parse {
        file: file.to_string(),
        message: e.to_string(),
    })
}

/// A preset by name, or from a `.toml` path.
pub fn find_weather(name_or_path: &str) -> Result<Weather, WeatherError> {
    if name_or_path.ends_with(".toml") {
        let text = std::fs::read_to_string(name_or_path).map_err(|e| WeatherError::Parse {
            file: name_or_path.to_string(),
            message: e.to_string(),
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
