//! The eframe application: the controls (left), the viewport (centre; two side by side in split
//! view), the probe panel (right) and the job bar (bottom), each a file of [`super::panels`],
//! over the studio's [`StudioState`]. The viewport is the shared renderer drawing offscreen into
//! textures that egui shows ([`super::views`]), so the window, `velum render` and the tests run
//! the same passes. Repaints only when something changed (lavapipe needs ~70–100 ms for the
//! theatre); background jobs (DSR, bakes, exports) never block the UI.

use std::time::Instant;

use eframe::egui;

use super::export::{export_dir, write_screenshot};
use super::panels::{self, Changed};
use super::screenshot::Screenshots;
use super::settings::StudioSettings;
use super::state::StudioState;
use super::views::Views;

/// The studio application.
pub struct StudioApp {
    /// The studio's state (settings, sky, scenes, camera, jobs).
    pub state: StudioState,
    views: Views,
    where_when: panels::where_when::WhereWhen,
    probe: panels::probe::Probe,
    new_camera_name: String,
    screenshots: Screenshots,
    /// Where the scripted screenshot goes (then the window closes).
    screenshot_to: Option<std::path::PathBuf>,
    screenshot_requested: bool,
    quit_at: Option<Instant>,
    started: Instant,
}

impl StudioApp {
    /// Builds the app for `settings`; the GPU objects are made on the first frame.
    pub fn new(settings: StudioSettings) -> StudioApp {
        StudioApp {
            state: StudioState::new(settings),
            views: Views::default(),
            where_when: Default::default(),
            probe: Default::default(),
            new_camera_name: String::new(),
            screenshots: Screenshots::default(),
            screenshot_to: None,
            screenshot_requested: false,
            quit_at: None,
            started: Instant::now(),
        }
    }

    /// Closes the window after `seconds` (smoke tests).
    pub fn quit_after(mut self, seconds: Option<f64>) -> StudioApp {
        self.quit_at = seconds.map(|s| Instant::now() + std::time::Duration::from_secs_f64(s));
        self
    }

    /// Takes a screenshot of the whole window into `path` once the viewport has rendered, then
    /// closes the window (README pictures, the Xvfb smoke test).
    pub fn screenshot_and_quit(mut self, path: Option<std::path::PathBuf>) -> StudioApp {
        self.screenshot_to = path;
        self
    }

    /// The left column: the seven control panels, then what they changed.
    fn controls(&mut self, ui: &mut egui::Ui) {
        let state = &mut self.state;
        let sun_now = state
            .sky
            .as_ref()
            .map(|s| (s.sun_elevation_deg, s.sun_azimuth_deg));
        let mut changed = Changed::default();
        changed |= panels::where_when::ui(
            ui,
            &mut state.settings,
            &mut state.daylapse,
            &mut self.where_when,
            sun_now,
        );
        ui.separator();
        changed |= panels::sky::ui(ui, &mut state.settings);
        ui.separator();
        changed |= panels::exposure::ui(
            ui,
            &mut state.settings,
            state.sky.as_ref(),
            state.metered_ev100,
        );
        ui.separator();
        changed |= panels::scene::ui(ui, &mut state.settings, self.views.has_wireframe());
        ui.separator();
        changed |= panels::camera::ui(ui, state, &mut self.new_camera_name);
        ui.separator();
        panels::lighting::ui(ui, state);
        ui.separator();
        panels::export::ui(ui, state, &self.screenshots);
        if changed.frame {
            state.redraw();
        }
        if changed.sky {
            state.recompute_sky();
        }
        if changed.scenes {
            state.load_scenes();
        }
    }

    /// Writes the screenshots that arrived (the scripted one closes the window).
    fn handle_screenshots(&mut self) {
        for image in self.screenshots.take() {
            let path = match self.screenshot_to.clone() {
                Some(p) => {
                    self.quit_at = Some(Instant::now());
                    p
                }
                None => export_dir().join("studio-screenshot.png"),
            };
            self.state.status = write_screenshot(&image, &path);
        }
    }
}

impl eframe::App for StudioApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.state.poll_jobs();
        self.handle_screenshots();
        self.state.tick_daylapse();
        if self.state.sky_dirty {
            self.state.recompute_sky();
        }
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::right("probe")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| panels::probe::ui(ui, &self.state, &mut self.probe));
            });
        egui::Panel::bottom("jobs").show(ui, |ui| panels::job_bar::ui(ui, &self.state));
        egui::CentralPanel::default().show(ui, |ui| {
            panels::viewport::ui(ui, frame, &mut self.state, &mut self.views)
        });
        if self.state.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if self.screenshot_to.is_some()
            && !self.screenshot_requested
            && self.state.frames_rendered >= 2
            && self.started.elapsed().as_secs_f64() > 2.0
            && self.state.lighting_complete()
        {
            self.screenshot_requested = true;
            self.screenshots.request(&ctx);
        }
        if self.screenshot_to.is_some() {
            if self.state.frames_rendered < 2 {
                self.state.redraw();
            }
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if let Some(t) = self.quit_at
            && Instant::now() >= t
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.quit_at.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
    }
}

/// The window's first size, points: fits a 1366×768 laptop screen less its bars.
pub const DEFAULT_WINDOW: [f32; 2] = [1280.0, 720.0];
/// The smallest the window can be made, points: the side panels and a usable viewport.
pub const MIN_WINDOW: [f32; 2] = [900.0, 560.0];

/// Opens the studio window (resizable, from [`DEFAULT_WINDOW`] down to [`MIN_WINDOW`]).
pub fn run_window(
    settings: StudioSettings,
    quit_after_s: Option<f64>,
    screenshot: Option<std::path::PathBuf>,
) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Velum studio")
            .with_inner_size(DEFAULT_WINDOW)
            .with_min_inner_size(MIN_WINDOW)
            .with_resizable(true),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "Velum studio",
        options,
        Box::new(move |_cc| {
            Ok(Box::new(
                StudioApp::new(settings)
                    .quit_after(quit_after_s)
                    .screenshot_and_quit(screenshot),
            ))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the studio window: {e}"))
}
