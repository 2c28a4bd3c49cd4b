//! The sun at the extremes: poles, antimeridian, the range's ends, the horizon, calendar seams,
//! and the fast algorithm's error and validity window.

use chrono::{DateTime, Duration, TimeZone, Utc};
use glam::DVec3;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use velum::sun::{Algorithm, Observer, Refraction, SunError, SunOptions, solar_position};
use velum::time::parse_utc_iso;

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

fn at(lat: f64, lon: f64) -> Observer {
    Observer {
        latitude_deg: lat,
        longitude_deg: lon,
        elevation_m: 0.0,
    }
}

fn spa(refraction: Refraction) -> SunOptions {
    SunOptions {
        refraction,
        delta_t_s: Some(69.0),
        ..SunOptions::default()
    }
}

const CONTINUOUS: Refraction = Refraction::Continuous {
    pressure_hpa: 1013.25,
    temperature_c: 10.0,
};

#[test]
fn poles_are_finite_and_the_limit_along_the_meridian() {
    for t in [
        "2025-06-21T12:00:00Z",
        "2025-12-21T03:00:00Z",
        "2025-03-20T09:01:00Z",
    ] {
        let t = parse_utc_iso(t).unwrap();
        for (pole, near) in [(90.0, 89.99999), (-90.0, -89.99999)] {
            for lon in [-180.0, -45.0, 0.0, 120.0, 180.0] {
                let p = solar_position(&t, &at(pole, lon), &spa(CONTINUOUS)).unwrap();
                let q = solar_position(&t, &at(near, lon), &spa(CONTINUOUS)).unwrap();
                assert!(p.azimuth_deg.is_finite() && p.zenith_deg.is_finite());
                assert!((p.direction.length() - 1.0).abs() < 1e-12);
                assert!(
                    angle_deg(p.direction, q.direction) < 1e-3,
                    "{pole} {lon} {t}"
                );
            }
        }
    }
}

#[test]
fn antimeridian_east_and_west_agree() {
    let t = parse_utc_iso("2025-01-01T00:00:00Z").unwrap();
    for lat in [-60.0, 0.0, 36.9] {
        let east = solar_position(&t, &at(lat, 180.0), &spa(Refraction::None)).unwrap();
        let west = solar_position(&t, &at(lat, -180.0), &spa(Refraction::None)).unwrap();
        assert!(angle_deg(east.direction, west.direction) < 1e-9);
    }
}

#[test]
fn range_ends_work_and_beyond_is_refused() {
    let site = at(36.9387, 31.1722);
    for ok in [
        "-2000-01-01T00:00:00Z",
        "6000-06-30T12:00:00Z",
        "0000-06-21T12:00:00Z",
    ] {
        let t = parse_utc_iso(ok).unwrap();
        let p = solar_position(&t, &site, &SunOptions::default()).unwrap();
        assert!(
            p.zenith_deg.is_finite() && p.delta_t_s > 1000.0,
            "{ok}: {p:?}"
        );
    }
    let t = Utc.with_ymd_and_hms(6001, 1, 1, 0, 0, 0).unwrap();
    assert!(matches!(
        solar_position(&t, &site, &SunOptions::default()),
        Err(SunError::YearOutOfRange { year: 6001, .. })
    ));
    // At the very end of 6000, TT = UT + ΔT (≈ 15 h) is already in 6001: refused, with ΔT named.
    let t = Utc.with_ymd_and_hms(6000, 12, 31, 12, 0, 0).unwrap();
    assert!(matches!(
        solar_position(&t, &site, &SunOptions::default()),
        Err(SunError::TerrestrialTimeOutOfRange { .. })
    ));
    let t = Utc.with_ymd_and_hms(-2001, 12, 31, 0, 0, 0).unwrap();
    assert!(solar_position(&t, &site, &SunOptions::default()).is_err());
    assert!(matches!(
        solar_position(&t, &at(-90.5, 0.0), &SunOptions::default()),
        Err(SunError::Latitude(_))
    ));
    assert!(matches!(
        solar_position(&t, &at(0.0, 180.5), &SunOptions::default()),
        Err(SunError::Longitude(_))
    ));
}

/// The sun moves at most 360°/day ≈ 0.0042°/s (plus parallax): one second apart across a seam
/// the direction moves by less than 0.005°, and never NaN.
#[test]
fn continuous_across_midnight_leap_days_and_year_boundaries() {
    let seams = [
        "2024-02-29T23:59:59Z",
        "2023-12-31T23:59:59Z",
        "1999-12-31T23:59:59Z",
        "0000-12-31T23:59:59Z",
        "-0001-12-31T23:59:59Z",
        "1582-10-14T23:59:59Z",
    ];
    for seam in seams {
        let t = parse_utc_iso(seam).unwrap();
        for obs in [at(36.9, 31.2), at(78.2, 15.6), at(-33.9, 151.2)] {
            let a = solar_position(&t, &obs, &spa(CONTINUOUS)).unwrap();
            let b = solar_position(&(t + Duration::seconds(1)), &obs, &spa(CONTINUOUS)).unwrap();
            let moved = angle_deg(a.direction, b.direction);
            assert!(moved < 0.005, "{seam} {obs:?}: {moved}");
        }
    }
}

#[test]
fn azimuth_wraps_at_north_without_a_jump_in_direction() {
    // Midnight sun at Longyearbyen: the sun crosses due north near 23:00 UTC.
    let obs = at(78.2232, 15.6267);
    let start = parse_utc_iso("2025-06-21T22:30:00Z").unwrap();
    let mut last: Option<(f64, DVec3)> = None;
    let mut wrapped = false;
    for s in 0..3600 {
        let p = solar_position(&(start + Duration::seconds(s)), &obs, &spa(CONTINUOUS)).unwrap();
        assert!((0.0..360.0).contains(&p.azimuth_deg));
        if let Some((az, dir)) = last {
            wrapped |= az > 350.0 && p.azimuth_deg < 10.0;
            assert!(angle_deg(dir, p.direction) < 0.005);
        }
        last = Some((p.azimuth_deg, p.direction));
    }
    assert!(wrapped, "the sun should cross north in this hour");
}

#[test]
fn spa_refraction_jumps_at_the_horizon_and_continuous_does_not() {
    // Find the instant the geometric centre crosses SPA's cut-off at Aspendos by bisection.
    let obs = at(36.9387, 31.1722);
    let cutoff = velum::sun::refraction::SPA_CUTOFF_DEG;
    let geometric = |t: DateTime<Utc>| solar_position(&t, &obs, &spa(Refraction::None)).unwrap();
    let (mut lo, mut hi) = (
        parse_utc_iso("2025-06-21T02:00:00Z").unwrap(),
        parse_utc_iso("2025-06-21T03:00:00Z").unwrap(),
    );
    while hi - lo > Duration::milliseconds(1) {
        let mid = lo + (hi - lo) / 2;
        if geometric(mid).elevation_deg < cutoff {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let spa_rule = spa(Refraction::Spa {
        pressure_hpa: 1013.25,
        temperature_c: 10.0,
    });
    let before = solar_position(&lo, &obs, &spa_rule)
        .unwrap()
        .apparent_elevation_deg;
    let after = solar_position(&hi, &obs, &spa_rule)
        .unwrap()
        .apparent_elevation_deg;
    assert!(
        after - before > 0.5,
        "SPA's rule should jump: {before} → {after}"
    );
    let before = solar_position(&lo, &obs, &spa(CONTINUOUS))
        .unwrap()
        .apparent_elevation_deg;
    let after = solar_position(&hi, &obs, &spa(CONTINUOUS))
        .unwrap()
        .apparent_elevation_deg;
    assert!(
        (after - before).abs() < 1e-4,
        "continuous: {before} → {after}"
    );
}

#[test]
fn zenith_at_the_subsolar_point_is_finite() {
    // Quito at the March equinox transit: the sun is within a few tenths of a degree of zenith.
    let t = parse_utc_iso("2025-03-20T17:21:00Z").unwrap();
    let p = solar_position(&t, &at(-0.1807, -78.4678), &spa(Refraction::None)).unwrap();
    assert!(p.zenith_deg < 0.5 && p.azimuth_deg.is_finite(), "{p:?}");
    // Exactly overhead: put the observer at the sun's own declination and hour angle 0.
    let obs = at(p.declination_deg, -78.4678);
    let q = solar_position(&t, &obs, &spa(Refraction::None)).unwrap();
    assert!(q.direction.is_finite() && q.zenith_deg < 0.5);
}

#[test]
fn grena3_is_within_a_hundredth_of_a_degree_of_spa_and_refuses_outside_its_years() {
    let mut worst = 0.0f64;
    let mut worst_distance = 0.0f64;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let instants = (
        2010i32..=2110,
        1u32..=12,
        1u32..=28,
        0u32..86_400,
        -89.0f64..89.0,
        -180.0f64..180.0,
    );
    for _ in 0..2000 {
        let (y, m, d, s, lat, lon) = instants.new_tree(&mut runner).unwrap().current();
        let t = Utc.with_ymd_and_hms(y, m, d, 0, 0, 0).unwrap() + Duration::seconds(s.into());
        let obs = at(lat, lon);
        let exact = solar_position(&t, &obs, &spa(Refraction::None)).unwrap();
        let fast_opts = SunOptions {
            algorithm: Algorithm::Grena3,
            ..spa(Refraction::None)
        };
        let fast = solar_position(&t, &obs, &fast_opts).unwrap();
        worst = worst.max(angle_deg(exact.direction, fast.direction));
        assert!((exact.equation_of_time_min - fast.equation_of_time_min).abs() < 0.05);
        worst_distance =
            worst_distance.max((exact.earth_sun_distance_au - fast.earth_sun_distance_au).abs());
    }
    assert!(worst < 0.01, "Grena3 worst error {worst}°");
    eprintln!("Grena3 vs SPA: direction {worst}°, Earth–Sun distance {worst_distance} AU");
    assert!(worst_distance < 3e-4, "distance {worst_distance} AU");
    let grena = SunOptions {
        algorithm: Algorithm::Grena3,
        ..SunOptions::default()
    };
    for year in [2009, 2111, -500] {
        let t = Utc.with_ymd_and_hms(year, 6, 1, 0, 0, 0).unwrap();
        assert!(matches!(
            solar_position(&t, &at(0.0, 0.0), &grena),
            Err(SunError::YearOutOfRange { .. })
        ));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(256) })]
    /// Any valid input gives finite values in their ranges and a unit direction.
    #[test]
    fn never_nan_anywhere_in_range(
        days in -1_449_900i64..1_470_000, // 1970 − 1 449 900 d ≈ −2000-04; +1 470 000 d ≈ 6000-08
        secs in 0i64..86_400,
        lat in -90.0f64..=90.0,
        lon in -180.0f64..=180.0,
        elevation in 0.0f64..9000.0,
    ) {
        let t = Utc.with_ymd_and_hms(1970, 1, 1, 0, 0, 0).unwrap()
            + Duration::days(days) + Duration::seconds(secs);
        let obs = Observer { latitude_deg: lat, longitude_deg: lon, elevation_m: elevation };
        for refraction in [Refraction::default(), CONTINUOUS, Refraction::None] {
            let options = SunOptions { refraction, ..SunOptions::default() };
            let p = solar_position(&t, &obs, &options).unwrap();
            prop_assert!((0.0..=180.0).contains(&p.zenith_deg));
            prop_assert!((0.0..360.0).contains(&p.azimuth_deg));
            prop_assert!(p.apparent_elevation_deg >= p.elevation_deg - 1e-12);
            prop_assert!(p.equation_of_time_min.abs() < 20.0);
            prop_assert!((0.98..1.02).contains(&p.earth_sun_distance_au));
            prop_assert!((p.direction.length() - 1.0).abs() < 1e-12);
        }
    }
}
