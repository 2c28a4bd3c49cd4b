//! The sun against independent truth: NREL's published worked example, pvlib's separate SPA
//! port on 447 inputs across −2000…6000 (tests/data/make_spa_reference.py), and almanac
//! sunrise/sunset times.

use chrono::{NaiveDate, TimeZone, Utc};
use chrono_tz::Tz;
use glam::DVec3;
use velum::sun::batch::{BatchRefraction, run_batch};
use velum::sun::{
    Algorithm, DayType, EventOptions, Observer, Refraction, SunOptions, day_events, solar_position,
    world_direction,
};

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    // atan2 form: accurate for tiny angles, unlike acos of the dot product.
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

const GOLDEN: Observer = Observer {
    latitude_deg: 39.742476,
    longitude_deg: -105.1786,
    elevation_m: 1830.14,
};

#[test]
fn nrel_spa_worked_example() {
    // Reda & Andreas, NREL/TP-560-34302, and spa_tester.c: 2003-10-17 12:30:30 at UTC−7,
    // ΔT 67 s, 820 mbar, 11 °C, surface slope 30°, azimuth rotation −10° (from south).
    let t = Utc.with_ymd_and_hms(2003, 10, 17, 19, 30, 30).unwrap();
    let options = SunOptions {
        algorithm: Algorithm::Spa,
        refraction: Refraction::Spa {
            pressure_hpa: 820.0,
            temperature_c: 11.0,
        },
        delta_t_s: Some(67.0),
    };
    let p = solar_position(&t, &GOLDEN, &options).unwrap();
    assert!((p.apparent_zenith_deg - 50.111622).abs() < 1e-6, "{p:?}");
    assert!((p.azimuth_deg - 194.340241).abs() < 1e-6, "{p:?}");
    assert!((p.incidence_deg(30.0, 180.0 - 10.0) - 25.187000).abs() < 1e-6);
    assert!((p.earth_sun_distance_au - 0.996542).abs() < 1e-6);
    // The report prints 14.641503 min; pvlib's and Velum's SPA give 14.6415108 (Δ = 0.0005 s).
    assert!((p.equation_of_time_min - 14.641503).abs() < 1e-5, "{p:?}");

    // Sunrise 06:12:43 and sunset 17:20:19 local by SPA's A.2 interpolation, which is known to
    // differ from the true crossing of SPA's elevation by up to ~90 s on this very example.
    let zone: Tz = "Etc/GMT+7".parse().unwrap();
    let day = NaiveDate::from_ymd_opt(2003, 10, 17).unwrap();
    let options = EventOptions {
        delta_t_s: Some(67.0),
        horizon_deg: 0.0,
    };
    let e = day_events(day, &zone, &GOLDEN, &options).unwrap();
    let local_seconds = |t: chrono::DateTime<Utc>| {
        let l = t.with_timezone(&zone);
        chrono::Timelike::num_seconds_from_midnight(&l) as i64
    };
    let rise = local_seconds(e.sun.rising.unwrap());
    let set = local_seconds(e.sun.setting.unwrap());
    assert!(
        (rise - (6 * 3600 + 12 * 60 + 43)).abs() < 100,
        "sunrise {rise}"
    );
    assert!(
        (set - (17 * 3600 + 20 * 60 + 19)).abs() < 100,
        "sunset {set}"
    );
    assert_eq!(e.day_type, DayType::Normal);
}

#[test]
fn matches_pvlib_spa_on_447_inputs_across_the_whole_range() {
    let text = include_str!("data/spa_reference_pvlib.csv");
    let mut out = Vec::new();
    let n = run_batch(
        text.as_bytes(),
        "spa_reference_pvlib.csv",
        &mut out,
        BatchRefraction::Spa,
        Algorithm::Spa,
    )
    .unwrap();
    assert_eq!(n, 447);
    let mut reader = csv::Reader::from_reader(out.as_slice());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut worst = [0.0f64; 3];
    for record in reader.records() {
        let r = record.unwrap();
        let get = |name: &str| r[col(name)].parse::<f64>().unwrap();
        let zenith = (get("zenith_deg") - get("pvlib_zenith_deg")).abs();
        let apparent = (get("apparent_zenith_deg") - get("pvlib_apparent_zenith_deg")).abs();
        let ours = world_direction(get("apparent_elevation_deg"), get("azimuth_deg"));
        let theirs = world_direction(
            get("pvlib_apparent_elevation_deg"),
            get("pvlib_azimuth_deg"),
        );
        let direction = angle_deg(ours, theirs);
        let eot = (get("equation_of_time_min") - get("pvlib_equation_of_time_min")).abs();
        assert!(zenith < 1e-6, "zenith off by {zenith}° at {:?}", r);
        assert!(
            apparent < 1e-6,
            "apparent zenith off by {apparent}° at {:?}",
            r
        );
        assert!(direction < 1e-6, "direction off by {direction}° at {:?}", r);
        assert!(eot < 1e-6, "equation of time off by {eot} min at {:?}", r);
        worst = [
            worst[0].max(zenith),
            worst[1].max(direction),
            worst[2].max(eot),
        ];
    }
    eprintln!(
        "worst vs pvlib: zenith {:e}°, direction {:e}°, EoT {:e} min",
        worst[0], worst[1], worst[2]
    );
}

/// (place, latitude, longitude, zone, sunrise (h, min), sunset (h, min)).
type AlmanacDay = (&'static str, f64, f64, &'static str, (u32, u32), (u32, u32));

/// Published sunrise/sunset (USNO / timeanddate, rounded to the minute) for the 2025 June solstice.
#[test]
fn almanac_sunrise_and_sunset() {
    let cases: [AlmanacDay; 3] = [
        (
            "London",
            51.5074,
            -0.1278,
            "Europe/London",
            (4, 43),
            (21, 21),
        ),
        (
            "Washington DC",
            38.8951,
            -77.0364,
            "America/New_York",
            (5, 43),
            (20, 37),
        ),
        (
            "Sydney",
            -33.8688,
            151.2093,
            "Australia/Sydney",
            (7, 0),
            (16, 54),
        ),
    ];
    for (name, lat, lon, zone, rise, set) in cases {
        let zone: Tz = zone.parse().unwrap();
        let obs = Observer {
            latitude_deg: lat,
            longitude_deg: lon,
            elevation_m: 0.0,
        };
        let day = NaiveDate::from_ymd_opt(2025, 6, 21).unwrap();
        let e = day_events(day, &zone, &obs, &EventOptions::default()).unwrap();
        let minutes = |t: chrono::DateTime<Utc>| {
            let l = t.with_timezone(&zone);
            chrono::Timelike::num_seconds_from_midnight(&l) as f64 / 60.0
        };
        let r = minutes(e.sun.rising.unwrap());
        let s = minutes(e.sun.setting.unwrap());
        let want_r = f64::from(rise.0 * 60 + rise.1);
        let want_s = f64::from(set.0 * 60 + set.1);
        assert!(
            (r - want_r).abs() <= 1.0,
            "{name} sunrise {r} min vs {want_r}"
        );
        assert!(
            (s - want_s).abs() <= 1.0,
            "{name} sunset {s} min vs {want_s}"
        );
    }
}

#[test]
fn rise_and_set_are_within_two_seconds_of_the_spa_horizon_crossing() {
    let sites = [
        (36.9387, 31.1722),
        (46.2044, 6.1432),
        (-0.1807, -78.4678),
        (65.0, 25.0),
        (-60.0, -170.0),
        (1.8721, -157.4278),
    ];
    let geometric = SunOptions {
        refraction: Refraction::None,
        delta_t_s: Some(69.0),
        ..SunOptions::default()
    };
    let h0 = velum::sun::STANDARD_ALTITUDE_DEG;
    for (lat, lon) in sites {
        let obs = Observer {
            latitude_deg: lat,
            longitude_deg: lon,
            elevation_m: 0.0,
        };
        for (m, d) in [(1, 15), (3, 20), (6, 21), (9, 23), (12, 21)] {
            let day = NaiveDate::from_ymd_opt(2025, m, d).unwrap();
            let options = EventOptions {
                delta_t_s: Some(69.0),
                horizon_deg: 0.0,
            };
            let e = day_events(day, &Tz::UTC, &obs, &options).unwrap();
            for (t, rising) in e
                .sun
                .all_rising
                .iter()
                .map(|t| (t, true))
                .chain(e.sun.all_setting.iter().map(|t| (t, false)))
            {
                let before = solar_position(&(*t - chrono::Duration::seconds(2)), &obs, &geometric)
                    .unwrap()
                    .elevation_deg;
                let after = solar_position(&(*t + chrono::Duration::seconds(2)), &obs, &geometric)
                    .unwrap()
                    .elevation_deg;
                let brackets = if rising {
                    before < h0 && after > h0
                } else {
                    before > h0 && after < h0
                };
                assert!(
                    brackets,
                    "{lat},{lon} {day}: {before} .. {after} around {t}"
                );
            }
        }
    }
}

#[test]
fn polar_day_and_night_are_named_with_a_transit() {
    let longyearbyen = Observer {
        latitude_deg: 78.2232,
        longitude_deg: 15.6267,
        elevation_m: 10.0,
    };
    let mcmurdo = Observer {
        latitude_deg: -77.8419,
        longitude_deg: 166.6863,
        elevation_m: 10.0,
    };
    let svalbard: Tz = "Arctic/Longyearbyen".parse().unwrap();
    let antarctica: Tz = "Antarctica/McMurdo".parse().unwrap();
    let june = NaiveDate::from_ymd_opt(2025, 6, 21).unwrap();
    let december = NaiveDate::from_ymd_opt(2025, 12, 21).unwrap();
    let opts = EventOptions::default();
    let cases = [
        (longyearbyen, svalbard, june, DayType::PolarDay),
        (longyearbyen, svalbard, december, DayType::PolarNight),
        (mcmurdo, antarctica, december, DayType::PolarDay),
        (mcmurdo, antarctica, june, DayType::PolarNight),
    ];
    for (obs, zone, day, want) in cases {
        let e = day_events(day, &zone, &obs, &opts).unwrap();
        assert_eq!(e.day_type, want, "{obs:?} {day}");
        assert!(e.sun.rising.is_none() && e.sun.setting.is_none());
        // Transit always reported; at the solstice its elevation is 90 − |φ − δ|.
        let expected = 90.0 - (obs.latitude_deg - if day == june { 23.44 } else { -23.44 }).abs();
        assert!(
            (e.transit_elevation_deg - expected).abs() < 0.05,
            "{} vs {expected}",
            e.transit_elevation_deg
        );
    }
}

#[test]
fn kiritimati_local_day_starts_fourteen_hours_before_utc() {
    let obs = Observer {
        latitude_deg: 1.8721,
        longitude_deg: -157.4278,
        elevation_m: 5.0,
    };
    let zone: Tz = "Pacific/Kiritimati".parse().unwrap();
    let day = NaiveDate::from_ymd_opt(2025, 6, 21).unwrap();
    let e = day_events(day, &zone, &obs, &EventOptions::default()).unwrap();
    let rise = e.sun.rising.unwrap();
    assert_eq!(
        rise.date_naive(),
        NaiveDate::from_ymd_opt(2025, 6, 20).unwrap()
    );
    assert_eq!(rise.with_timezone(&zone).date_naive(), day);
    assert!(e.transit > rise && e.sun.setting.unwrap() > e.transit);
}
