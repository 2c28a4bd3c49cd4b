//! The Perez all-weather sky against hand-computed values of the published formula, its
//! normalisation to the measured diffuse illuminance, and its limits (night, overcast, bins).

use glam::Vec3;
use velum::sky::perez::{
    MeasuredSky, PerezSky, air_mass, clearness_bin, relative_luminance, shape_parameters,
    sky_brightness, sky_clearness,
};
use velum::sky::probe::{ProbeQuality, ProbeRequest, make_probe};
use velum::sky::{DiscMode, SkyConditions, SkyModel};
use velum::sun::world_direction;

fn conditions(elevation_deg: f64, azimuth_deg: f64, measured: MeasuredSky) -> SkyConditions {
    SkyConditions {
        sun_direction: world_direction(elevation_deg, azimuth_deg).as_vec3(),
        sun_elevation_deg: elevation_deg,
        sun_azimuth_deg: azimuth_deg,
        measured: Some(measured),
        ..SkyConditions::default()
    }
}

fn wm2(dni: f64, dhi: f64) -> MeasuredSky {
    MeasuredSky {
        dni_wm2: Some(dni),
        dhi_wm2: Some(dhi),
        source: "test".into(),
        ..MeasuredSky::default()
    }
}

#[test]
fn shape_parameters_match_hand_computation() {
    // Bin 4 (1.5 ≤ ε < 1.95), Δ = 0.3, Z = 30° = 0.523599 rad; each p = x1 + x2·Z + Δ(x3 + x4·Z):
    // a = −0.5484 − 0.6654·0.523599 + 0.3(−0.2672 + 0.7117·0.523599) = −0.896803 + 0.031634 = −0.865169
    // b = 0.7234 − 0.6219·0.523599 + 0.3(−5.6812 + 2.6297·0.523599) = 0.397776 − 1.291291 = −0.893514
    // c = 33.3389 − 18.3·0.523599 + 0.3(−62.25 + 52.0781·0.523599) = 23.757038 − 10.494587 = 13.262451
    // d = −3.5 + 0.0016·0.523599 + 0.3(1.1477 + 0.1062·0.523599) = −3.499162 + 0.360992 = −3.138170
    // e = 0.4659 − 0.3296·0.523599 + 0.3(−0.0876 − 0.0329·0.523599) = 0.293326 − 0.031448 = 0.261874
    let p = shape_parameters(1.7, 0.3, 30f64.to_radians());
    let want = [-0.865169, -0.893514, 13.262451, -3.138170, 0.261874];
    for (got, want) in p.iter().zip(want) {
        assert!((got - want).abs() < 2e-6, "{p:?}");
    }
    // Zenith (ζ = 0, γ = Z = 30°): (1 + a·e^b)(1 + c·e^{d·γ} + e·cos²γ)
    //   = (1 − 0.865169·0.409215)(1 + 13.262451·e^{−3.138170·0.523599} + 0.261874·0.75)
    //   = 0.645960 · (1 + 13.262451·0.193372 + 0.196406) = 0.645960 · 3.760986 = 2.429445
    let l = relative_luminance(&p, 1.0, 30f64.to_radians());
    assert!((l - 2.429445).abs() < 1e-5, "{l}");

    // Bin 8 (ε ≥ 6.2), Δ = 0.12, Z = 45°, element at ζ = 60°, γ = 90°:
    // a = −1.05 + 0.0289·0.785398 + 0.12(0.426 + 0.359·0.785398) = −0.942347
    // b = −0.325 + 0.1156·0.785398 + 0.12(0.7781 + 0.0025·0.785398) = −0.140600
    // L = (1 + a·e^{b/0.5})(1 + c·e^{d·π/2} + e·0) = 0.290103
    let p = shape_parameters(7.0, 0.12, 45f64.to_radians());
    assert!(
        (p[0] + 0.942347).abs() < 2e-6 && (p[1] + 0.140600).abs() < 2e-6,
        "{p:?}"
    );
    let l = relative_luminance(&p, 0.5, std::f64::consts::FRAC_PI_2);
    assert!((l - 0.290103).abs() < 1e-5, "{l}");

    // Bin 1 (ε < 1.065) uses the special forms of c and d; Δ = 0.25, Z = 60° = 1.047198 rad:
    // c = exp((0.25(2.8 + 0.6004·1.047198))^1.2375) − 1 = exp(0.855174^1.2375) − 1 = 1.285030
    // d = −exp(0.25(1.8734 + 0.6297·1.047198)) + 0.9738 + 0.25·0.2809 = −0.839613
    let p = shape_parameters(1.02, 0.25, 60f64.to_radians());
    assert!(
        (p[2] - 1.285030).abs() < 2e-6 && (p[3] + 0.839613).abs() < 2e-6,
        "{p:?}"
    );
    let l = relative_luminance(&p, 1.0, 60f64.to_radians());
    assert!((l - 2.147777).abs() < 1e-5, "{l}");
}

#[test]
fn clearness_and_brightness_by_hand() {
    // DHI 100, DNI 600 W/m², Z = 30°: κZ³ = 1.041·0.523599³ = 0.149433;
    // ε = (700/100 + 0.149433)/(1 + 0.149433) = 7.149433/1.149433 = 6.219965
    let z = 30f64.to_radians();
    assert!((sky_clearness(100.0, 600.0, z) - 6.219965).abs() < 1e-6);
    // Kasten–Young m(30°) = 1/(0.866025 + 0.50572·66.07995^−1.6364) = 1.153992;
    // Δ = 100·1.153992/1367 = 0.084418
    assert!((air_mass(30.0) - 1.153992).abs() < 1e-6);
    assert!((sky_brightness(100.0, 30.0, 1.0) - 0.084418).abs() < 1e-6);
    // No beam: ε = 1 exactly, whatever Z.
    assert_eq!(sky_clearness(80.0, 0.0, 1.2), 1.0);
}

#[test]
fn bin_edges_select_the_next_row() {
    let edges = [1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200];
    for (k, e) in edges.iter().enumerate() {
        assert_eq!(clearness_bin(e - 1e-9), k, "{e}");
        assert_eq!(clearness_bin(*e), k + 1, "{e}");
        // The shape changes across the edge (different table rows).
        let below = shape_parameters(e - 1e-9, 0.2, 0.6);
        let at = shape_parameters(*e, 0.2, 0.6);
        assert_ne!(below, at, "{e}");
    }
    // Measured ε landing exactly on an edge: DHI 100, Z = 0 → ε = 1 + DNI/DHI.
    let m = wm2(95.0, 100.0).state(90.0, 1.0).unwrap();
    assert!((m.clearness - 1.95).abs() < 1e-12 && clearness_bin(m.clearness) == 4);
}

#[test]
fn probe_diffuse_illuminance_equals_the_measured_one() {
    for (el, dni, dhi) in [
        (60.0, 800.0, 100.0),
        (30.0, 500.0, 150.0),
        (10.0, 200.0, 80.0),
        (45.0, 0.0, 300.0),
        (75.0, 850.0, 90.0),
    ] {
        let mut m = wm2(dni, dhi);
        m.dhi_lux = Some(dhi * 118.0);
        let c = conditions(el, 135.0, m);
        let request = ProbeRequest {
            conditions: c.clone(),
            model: "perez".into(),
            quality: ProbeQuality::Standard,
            width: 512,
            disc: DiscMode::Burn,
        };
        let probe = make_probe(&request).unwrap();
        let want = dhi * 118.0;
        let got = probe.illuminance.e_sky_lux;
        assert!(
            (got / want - 1.0).abs() < 0.005,
            "{el} {dni} {dhi}: {got} vs {want}"
        );
        // The sun's normal illuminance is DNI × the direct efficacy.
        let sky = PerezSky::new(&c).unwrap();
        let s = sky.state();
        let e_n = probe.illuminance.direct_normal_lux;
        assert!(
            (e_n - dni * s.direct_efficacy).abs() <= 1e-3 * e_n.max(1.0),
            "{e_n}"
        );
    }
}

#[test]
fn illuminance_input_round_trips_and_efficacies_are_plausible() {
    let m = wm2(700.0, 120.0);
    let s = m.state(50.0, 1.0).unwrap();
    // Diffuse efficacy of a clear, dark-blue sky is high in Perez 1990 (~135 lm/W here); the
    // global efficacy stays in the familiar 100–130 lm/W.
    assert!(
        (100.0..=155.0).contains(&s.diffuse_efficacy),
        "{}",
        s.diffuse_efficacy
    );
    let g = velum::sky::efficacy::EfficacyInputs {
        clearness: s.clearness,
        brightness: s.brightness,
        zenith_rad: 40f64.to_radians(),
        precipitable_water_cm: 2.0,
    }
    .global_lm_per_w();
    assert!((100.0..=130.0).contains(&g), "{g}");
    assert!(
        (80.0..=110.0).contains(&s.direct_efficacy),
        "{}",
        s.direct_efficacy
    );
    // The same sky given as illuminances finds the same irradiances (gendaylit -L iteration).
    let lux = MeasuredSky {
        dni_lux: Some(s.dni_lux),
        dhi_lux: Some(s.dhi_lux),
        ..MeasuredSky::default()
    };
    let t = lux.state(50.0, 1.0).unwrap();
    assert!(
        (t.dni_wm2 / 700.0 - 1.0).abs() < 0.01 && (t.dhi_wm2 / 120.0 - 1.0).abs() < 0.01,
        "{t:?}"
    );
}

#[test]
fn inconsistent_inputs_are_refused_with_reasons() {
    let err = |m: MeasuredSky| m.state(40.0, 1.0).unwrap_err().to_string();
    assert!(err(wm2(-5.0, 100.0)).contains("negative"));
    assert!(err(wm2(500.0, f64::NAN)).contains("not a number"));
    assert!(err(wm2(2000.0, 100.0)).contains("exceeds"));
    let mut m = wm2(300.0, 400.0);
    m.ghi_wm2 = Some(200.0);
    assert!(err(m).contains("cannot exceed"));
    assert!(err(wm2(500.0, 0.0)).contains("diffuse part"));
    assert!(err(MeasuredSky::default()).contains("--dni-wm2"));
}

#[test]
fn night_is_dark_and_twilight_keeps_its_diffuse_light() {
    // Sun below the horizon, nothing measured: black sky, dark sun, no error.
    let c = conditions(-20.0, 300.0, wm2(0.0, 0.0));
    let sky = PerezSky::new(&c).unwrap();
    assert_eq!(sky.radiance(Vec3::Y), [0.0; 3]);
    assert_eq!(sky.sun().normal_illuminance_lux(), 0.0);
    // Sun just below with DHI > 0 and a (spurious) DNI: beam dropped, the diffuse level kept.
    let c = conditions(-1.0, 300.0, wm2(50.0, 20.0));
    let sky = PerezSky::new(&c).unwrap();
    assert!(sky.state().dni_dropped && sky.sun().normal_illuminance_lux() == 0.0);
    let probe = make_probe(&ProbeRequest {
        conditions: c,
        model: "perez".into(),
        quality: ProbeQuality::Standard,
        width: 256,
        disc: DiscMode::Burn,
    })
    .unwrap();
    let want = sky.state().dhi_lux;
    assert!((probe.illuminance.e_sky_lux / want - 1.0).abs() < 0.005);
}

#[test]
fn overcast_record_is_close_to_the_cie_overcast_shape() {
    // ε = 1 (no beam), Δ ≈ 0.25 at Z = 50°: away from the sun (Perez keeps a faint
    // brightening around it even in bin 1) the luminance falls from zenith to horizon much as
    // the CIE overcast sky, L(ζ)/L(0) = (1 + 2 cos ζ)/3: within 20% up to ζ = 60°; near the
    // horizon Perez's overcast is brighter (within 35% at ζ = 75°).
    let c = conditions(40.0, 180.0, wm2(0.0, 250.0));
    let sky = PerezSky::new(&c).unwrap();
    assert_eq!(clearness_bin(sky.state().clearness), 0);
    let zenith = sky.luminance_cdm2(Vec3::Y);
    for zeta_deg in [20.0, 40.0, 60.0, 75.0] {
        for az in [0.0, 45.0, 90.0] {
            let d = world_direction(90.0 - zeta_deg, az).as_vec3();
            let got = sky.luminance_cdm2(d) / zenith;
            let cie = (1.0 + 2.0 * f64::to_radians(zeta_deg).cos()) / 3.0;
            let tolerance = if zeta_deg > 70.0 { 0.35 } else { 0.2 };
            assert!(
                (got / cie - 1.0).abs() < tolerance,
                "ζ {zeta_deg} az {az}: {got} vs CIE {cie}"
            );
        }
    }
}
