//! The studio's window, driven headless with egui_kittest on the wgpu renderer (Mesa's lavapipe
//! where there is no GPU): the time slider moves the sun the way SPA says and changes the
//! picture; the hypothesis picker adds the velum's parts and changes the picture; split view
//! shows two viewports. Under `CI=true` a missing adapter fails instead of skipping.

use eframe::egui;
use eframe::egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use velum::studio::app::StudioApp;
use velum::studio::gpu::{headless, required_by_ci};
use velum::studio::settings::StudioSettings;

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

fn settings() -> StudioSettings {
    StudioSettings {
        // DUO only and no bake: the UI test exercises the UI, not the ray caster.
        prt_rays: 0,
        texels_per_m: 0.0,
        minutes: 9.0 * 60.0,
        ..StudioSettings::default()
    }
}

fn harness(s: StudioSettings) -> Harness<'static, StudioApp> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(move |_cc| StudioApp::new(s))
}

/// Fraction of pixels that differ by more than 8 levels in any channel.
fn changed_fraction(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let differ = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
        .count();
    differ as f64 / a.pixels().len() as f64
}

#[test]
fn time_slider_moves_the_sun_and_relights_the_theatre() {
    if !gpu_available() {
        return;
    }
    let mut h = harness(settings());
    h.run_steps(3);
    let before = h.render().expect("render");
    let sun_before = h.state().state.sky.as_ref().expect("sky").sun.direction;
    let frames_before = h.state().state.frames_rendered;
    assert!(frames_before >= 1, "the viewport rendered");
    // Aspendos, 21 June: 09:00 local (UTC+3) the sun is in the east-south-east; 15:00 in the west.
    h.get_by_role_and_label(Role::Slider, "time")
        .set_value_accesskit(15.0 * 60.0);
    h.run_steps(3);
    let app = &h.state().state;
    assert!(
        (app.settings.minutes - 900.0).abs() < 1e-9,
        "minutes {}",
        app.settings.minutes
    );
    let sky = app.sky.as_ref().expect("sky");
    eprintln!("sky change (preview probe + SH): {:.0} ms", sky.elapsed_ms);
    assert!(
        sky.sun_azimuth_deg > 240.0 && sky.sun_azimuth_deg < 280.0,
        "15:00 azimuth {}",
        sky.sun_azimuth_deg
    );
    assert!(
        sky.sun.direction.x < 0.0 && sun_before.x > 0.0,
        "the sun went from east to west"
    );
    assert!(
        app.frames_rendered > frames_before,
        "a new frame was rendered"
    );
    let after = h.render().expect("render");
    let changed = changed_fraction(&before, &after);
    assert!(changed > 0.05, "only {changed:.3} of the pixels changed");
}

#[test]
fn hypothesis_picker_adds_the_velum() {
    if !gpu_available() {
        return;
    }
    let mut h = harness(settings());
    h.run_steps(3);
    let before = h.render().expect("render");
    let triangles_before = h.state().state.scenes[0].variant.mesh.triangles.len();
    h.get_by_role_and_label(Role::ComboBox, "hypothesis")
        .click();
    h.run_steps(2);
    h.get_by_label("velum-izenour").click();
    h.run_steps(3);
    let app = &h.state().state;
    assert_eq!(app.settings.hypothesis.as_deref(), Some("velum-izenour"));
    let mesh = &app.scenes[0].variant.mesh;
    assert!(
        mesh.triangles.len() > triangles_before,
        "the velum adds parts"
    );
    assert!(
        mesh.parts.iter().any(|p| p.name.contains("velum")),
        "a velum part is loaded"
    );
    let after = h.render().expect("render");
    assert!(
        changed_fraction(&before, &after) > 0.01,
        "the picture changed"
    );
}

#[test]
fn split_view_shows_two_hypotheses_under_one_sky() {
    if !gpu_available() {
        return;
    }
    let mut s = settings();
    s.split_hypothesis = Some("roof-lanckoronski".into());
    let mut h = harness(s);
    h.run_steps(3);
    let app = &h.state().state;
    assert_eq!(app.scenes.len(), 2);
    assert_eq!(
        app.scenes[1].variant.hypothesis.as_deref(),
        Some("roof-lanckoronski")
    );
    assert!(app.frames_rendered >= 1);
}

/// The window at `width` × `height` points (a 1000-px-high screen's window).
fn harness_sized(s: StudioSettings, width: f32, height: f32) -> Harness<'static, StudioApp> {
    Harness::builder()
        .with_size(egui::vec2(width, height))
        .wgpu()
        .build_eframe(move |_cc| StudioApp::new(s))
}

/// Saves `image` under `$VELUM_UI_SHOTS/name.png` when that variable is set (to look at).
fn keep(image: &image::RgbaImage, name: &str) {
    if let Some(dir) = std::env::var_os("VELUM_UI_SHOTS") {
        let _ = image.save(std::path::Path::new(&dir).join(format!("{name}.png")));
    }
}

#[test]
fn on_a_1000_px_screen_every_panel_is_reachable_and_the_date_shows_once() {
    if !gpu_available() {
        return;
    }
    let mut s = settings();
    s.layer = velum::studio::renderer::Layer::FalseColour;
    let mut h = harness_sized(s, 1280.0, 960.0);
    h.run_steps(3);
    keep(&h.render().expect("render"), "studio-1280x960-top");
    // The date appears once: in the typed field, not again on the calendar button.
    assert!(
        h.query_all_by_value("2025-06-21").count() >= 1,
        "the date field"
    );
    assert_eq!(
        h.query_all_by_label_contains("2025-06-21").count(),
        0,
        "a second date"
    );
    assert!(
        h.query_by_label("calendar").is_some(),
        "the calendar button"
    );
    // The lighting status and the exports, at the bottom of the scrolling left column, can be
    // scrolled into the window.
    for label in ["bake lightmaps", "settings TOML"] {
        let node = h.get_by_label(label);
        node.scroll_to_me();
        h.run_steps(2);
        let rect = h.get_by_label(label).rect();
        assert!(
            rect.top() >= 0.0 && rect.bottom() <= 960.0,
            "{label} at {rect:?}, outside the 960-point window"
        );
    }
    keep(&h.render().expect("render"), "studio-1280x960-scrolled");
}

#[test]
fn studio_and_render_expose_the_same_view_alike() {
    if !gpu_available() {
        return;
    }
    // The window's viewport meters its picture; `velum render` of the same view (camera,
    // size, sky) must come to the same EV100.
    let s = settings();
    let mut h = harness(s.clone());
    h.run_steps(4);
    let app = &h.state().state;
    let studio_ev = app.metered_ev100.expect("the viewport metered its view");
    let (w, h_px) = app.metered_size;
    let mut cli = s;
    cli.camera = Some(app.camera);
    let shot = velum::studio::headless::render(&velum::studio::headless::RenderRequest {
        settings: cli,
        width: w,
        height: h_px,
        bands: velum::studio::state::STUDIO_BANDS,
        timed_frames: 0,
        supersample: 1,
    })
    .expect("render");
    let cli_ev = shot.ev100.expect("metered");
    eprintln!("studio EV100 {studio_ev:.3}, velum render EV100 {cli_ev:.3} ({w}×{h_px})");
    assert!(
        (studio_ev - cli_ev).abs() < 0.1,
        "studio {studio_ev} vs render {cli_ev}"
    );
}

#[test]
fn studio_camera_flag_picks_the_preset_and_a_bogus_one_is_refused() {
    use clap::Parser;
    let parse = |camera: &str| {
        let cli = velum::cli::Cli::try_parse_from(["velum", "studio", "--camera", camera])
            .expect("flags parse");
        match cli.command {
            velum::cli::Command::Studio(args) => args.view.settings(),
            _ => panic!("not the studio"),
        }
    };
    let err = parse("bogus").expect_err("a bogus camera is refused");
    let text = format!("{err:#}");
    assert!(
        text.contains("--camera bogus") && text.contains("'from the orchestra'"),
        "{text}"
    );
    let settings = parse("from the orchestra").expect("a preset");
    let camera = settings.camera.expect("the preset's camera");
    if !gpu_available() {
        return;
    }
    let mut h = harness(StudioSettings {
        prt_rays: 0,
        ..settings
    });
    h.run_steps(2);
    assert_eq!(
        h.state().state.camera,
        camera,
        "the window opens on the preset"
    );
}

/// Opening the studio starts the coarse bake on load, lit by the sky (computed first), so the
/// default picture carries the bounced light without a button: a floor beside a wall in the
/// sun receives bounce from the wall. No GPU needed (the state, not the window).
#[test]
fn the_studio_bakes_the_bounced_light_on_load() {
    use velum::studio::state::StudioState;
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("corner.obj");
    // A 6 m floor and a 6 m × 3 m wall along its north edge, facing south (+Z up, Y north).
    std::fs::write(
        &obj,
        "v -3 -3 0\nv 3 -3 0\nv 3 3 0\nv -3 3 0\nv -3 3 3\nv 3 3 3\n\
         vn 0 0 1\nvn 0 -1 0\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\nf 4//2 3//2 6//2\nf 4//2 6//2 5//2\n",
    )
    .unwrap();
    let settings = StudioSettings {
        scene: obj.to_string_lossy().into_owned(),
        hypothesis: None,
        prt_rays: 0,
        minutes: 12.0 * 60.0,
        ..StudioSettings::default()
    };
    assert!(settings.texels_per_m > 0.0, "the default bakes");
    let mut state = StudioState::new(settings);
    assert_eq!(state.scenes.len(), 1, "{}", state.status);
    assert!(!state.lighting_complete(), "a bake runs from the start");
    let t0 = std::time::Instant::now();
    while !state.lighting_complete() {
        assert!(t0.elapsed().as_secs() < 300, "the bake did not arrive");
        std::thread::sleep(std::time::Duration::from_millis(50));
        state.poll_jobs();
    }
    let baked = state.scenes[0]
        .variant
        .baked
        .as_ref()
        .expect("baked on load");
    let bounce_max = baked
        .maps
        .bounce
        .iter()
        .map(|p| p[1])
        .fold(0.0f32, f32::max);
    assert!(bounce_max > 100.0, "bounce {bounce_max} lux");
}
