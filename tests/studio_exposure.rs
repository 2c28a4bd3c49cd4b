//! Auto-exposure of rendered views (`studio::metering`, `hdr::auto_exposure`), headless on the
//! studio's renderer (Mesa's lavapipe where there is no GPU): night at Longyearbyen reads dark
//! but not black, day reads bright, `--ev100` wins, and the exposure a view was drawn at is
//! the one the rule gives for the picture drawn. Under `CI=true` a missing adapter fails
//! instead of skipping.

use velum::hdr::auto_exposure::NIGHT_EV100;
use velum::studio::gpu::{headless, required_by_ci};
use velum::studio::headless::{RenderRequest, Shot, render};
use velum::studio::metering::{TOLERANCE_EV, meter_view};
use velum::studio::settings::{Exposure, StudioSettings};

fn gpu_available() -> bool {
    match headless() {
        Ok(_) => true,
        Err(e) if required_by_ci() => panic!("CI=true and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            false
        }
    }
}

/// The theatre from its first camera, DUO only and no bake (the test is about exposure).
fn shoot(site: &str, date: &str, minutes: f64, exposure: Exposure) -> Shot {
    let settings = StudioSettings {
        site: site.into(),
        date: date.into(),
        minutes,
        exposure,
        prt_rays: 0,
        texels_per_m: 0.0,
        ..StudioSettings::default()
    };
    render(&RenderRequest {
        settings,
        width: 160,
        height: 90,
        bands: 3,
        timed_frames: 0,
        supersample: 1,
    })
    .expect("render")
}

fn mean_srgb(shot: &Shot) -> f64 {
    let sum: u64 = shot
        .rgba8
        .chunks_exact(4)
        .map(|p| u64::from(p[0]) + u64::from(p[1]) + u64::from(p[2]))
        .sum();
    sum as f64 / (3 * shot.rgba8.len() / 4) as f64
}

#[test]
fn night_is_dark_but_not_black_and_day_is_bright() {
    if !gpu_available() {
        return;
    }
    // Longyearbyen, 21 December: noon with the sun at −11.7° (nautical twilight, 0.02 lx) and
    // midnight at −35° (only the night sky's 5·10⁻⁴ lx).
    let noon = shoot("longyearbyen", "2025-12-21", 12.0 * 60.0, Exposure::Auto);
    let midnight = shoot("longyearbyen", "2025-12-21", 0.0, Exposure::Auto);
    let day = shoot("aspendos", "2025-06-21", 12.0 * 60.0, Exposure::Auto);
    let (n, m, d) = (mean_srgb(&noon), mean_srgb(&midnight), mean_srgb(&day));
    let ev = |s: &Shot| s.ev100.unwrap();
    eprintln!(
        "mean sRGB: twilight noon {n:.1} (EV100 {:.2}), midnight {m:.1} (EV100 {:.2}), Aspendos noon {d:.1} (EV100 {:.2})",
        ev(&noon),
        ev(&midnight),
        ev(&day)
    );
    // Both nights are below the floor, so the night rule set their exposure: twilight sits
    // 2–3 stops under the key (its meter said −6.2, half of that below −2 is −4.1): an average
    // exposed at 0.02–0.045 of saturation, 25–45 in sRGB after ACES, the sky brighter, the
    // shade darker: a mean of 20–70. Midnight sits ~5 stops under: exposed ~0.005, sRGB ~3,
    // the night sky ~17: a mean of 1.5–15, never 0.
    assert!(ev(&noon) < NIGHT_EV100 && ev(&midnight) < ev(&noon));
    assert!((20.0..70.0).contains(&n), "twilight noon mean sRGB {n}");
    assert!((1.5..15.0).contains(&m), "midnight mean sRGB {m}");
    // Daylight is metered at the key: a bright picture, far above either night.
    assert!(ev(&day) > 10.0, "day EV100 {}", ev(&day));
    assert!(d > n + 40.0, "day {d} vs twilight {n}");
    // Each view was drawn at the exposure the rule gives for the picture drawn (settled).
    for shot in [&noon, &midnight, &day] {
        let again = meter_view(&shot.hdr, shot.inputs.exposure_scale, 0.0);
        assert!(
            (again - ev(shot)).abs() <= TOLERANCE_EV,
            "{again} vs {}",
            ev(shot)
        );
    }
}

#[test]
fn ev100_always_wins_over_the_meter() {
    if !gpu_available() {
        return;
    }
    // The same twilight at a fixed EV100 of −10 (six stops more exposure than the meter's):
    // drawn at exactly that exposure, and much brighter.
    let manual = shoot(
        "longyearbyen",
        "2025-12-21",
        12.0 * 60.0,
        Exposure::Manual(-10.0),
    );
    let auto = shoot("longyearbyen", "2025-12-21", 12.0 * 60.0, Exposure::Auto);
    assert_eq!(manual.ev100, Some(-10.0));
    let scale = velum::hdr::exposure::exposure_scale(-10.0) as f32;
    assert!((manual.inputs.exposure_scale / scale - 1.0).abs() < 1e-6);
    assert!(mean_srgb(&manual) > mean_srgb(&auto) + 40.0);
}
