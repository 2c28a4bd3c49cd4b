//! Sun stage: SPA (the reference, ±0.0003° by Reda & Andreas) against the fast Grena3, over
//! random sites and instants in Grena3's years (2010–2110). Error: the largest angle between
//! the two geometric directions, as a fraction of the solar disc's angular radius (0.2666°),
//! so "within 1 %" means the sun lands within 1 % of its own radius. Time: seconds per
//! position through [`crate::sun::solar_position`], as users call it.

use chrono::{DateTime, Utc};

use super::score::angle_deg;
use super::{Row, Stage, StageReport, TradeoffError, TradeoffOptions, timed};
use crate::sun::{Algorithm, Observer, Refraction, SunOptions, solar_position, world_direction};

/// Mean angular radius of the sun at 1 AU, degrees.
pub const SUN_RADIUS_DEG: f64 = 0.2666;

/// A splitmix64 step mapped to [0, 1).
pub(crate) fn unit(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// `n` random (instant, observer) pairs in 2010–2110, every latitude and longitude.
pub fn random_cases(n: usize, seed: u64) -> Vec<(DateTime<Utc>, Observer)> {
    let mut s = seed;
    let t0 = DateTime::parse_from_rfc3339("2010-01-02T00:00:00Z")
        .expect("fixed instant")
        .timestamp();
    let span = 100i64 * 365 * 86_400;
    (0..n)
        .map(|_| {
            let t = t0 + (unit(&mut s) * span as f64) as i64;
            let observer = Observer {
                latitude_deg: -89.9 + 179.8 * unit(&mut s),
                longitude_deg: -180.0 + 360.0 * unit(&mut s),
                elevation_m: 0.0,
            };
            (DateTime::from_timestamp(t, 0).expect("in range"), observer)
        })
        .collect()
}

fn directions(
    cases: &[(DateTime<Utc>, Observer)],
    algorithm: Algorithm,
) -> Result<Vec<glam::DVec3>, TradeoffError> {
    let options = SunOptions {
        algorithm,
        refraction: Refraction::None,
        delta_t_s: None,
    };
    cases
        .iter()
        .map(|(t, o)| {
            solar_position(t, o, &options)
                .map(|p| world_direction(p.elevation_deg, p.azimuth_deg))
                .map_err(|e| TradeoffError::stage(Stage::Sun, e))
        })
        .collect()
}

/// Measures the sun stage.
pub fn measure(options: &TradeoffOptions) -> Result<StageReport, TradeoffError> {
    let n = if options.quick { 2_000 } else { 100_000 };
    let cases = random_cases(n, 0x005E_ED5A);
    let min_s = if options.quick { 0.05 } else { 0.5 };
    let (spa, spa_s) = timed(min_s, || directions(&cases, Algorithm::Spa));
    let spa = spa?;
    let (grena, grena_s) = timed(min_s, || directions(&cases, Algorithm::Grena3));
    let grena = grena?;
    let errors: Vec<f64> = spa
        .iter()
        .zip(&grena)
        .map(|(a, b)| angle_deg(*a, *b))
        .collect();
    let max_deg = errors.iter().cloned().fold(0.0, f64::max);
    let mean_deg = errors.iter().sum::<f64>() / n as f64;
    let row = |setting: &str, knob: f64, s: f64, max: f64, mean: f64| Row {
        stage: "sun",
        series: "algorithm".into(),
        setting: setting.into(),
        knob_value: knob,
        time_s: s / n as f64,
        error: max / SUN_RADIUS_DEG,
        metric: "max angle to SPA / sun radius",
        extra: vec![
            ("max_deg", max),
            ("mean_deg", mean),
            ("positions_per_s", n as f64 / s),
        ],
    };
    let rows = vec![
        row("algorithm=grena3", 1.0, grena_s, max_deg, mean_deg),
        row("algorithm=spa", 2.0, spa_s, 0.0, 0.0),
    ];
    Ok(StageReport {
        stage: Stage::Sun,
        reference: format!(
            "NREL SPA (±0.0003°, Reda & Andreas 2008) at {n} random sites and instants in 2010–2110; \
             error is the largest angle to SPA over them, as a fraction of the sun's radius \
             ({SUN_RADIUS_DEG}°); time is per position"
        ),
        rows,
        notes: vec![format!(
            "Grena3 is at most {max_deg:.4}° (mean {mean_deg:.4}°) from SPA and {:.1}× as fast; \
             outside 2010–2110 only SPA is valid (velum refuses Grena3 there).",
            spa_s / grena_s.max(1e-12)
        )],
    })
}
