//! The viewports (centre): one per scene side by side (two in split view), each with its
//! hypothesis' name, driven by the mouse (orbit, pan, zoom) and the keys (fly).

use eframe::egui;

use crate::studio::camera::Camera;
use crate::studio::state::StudioState;
use crate::studio::views::Views;

/// Draws the viewports, rendering them first if anything changed.
pub fn ui(ui: &mut egui::Ui, frame: &eframe::Frame, state: &mut StudioState, views: &mut Views) {
    let full = ui.available_size();
    let n = state.scenes.len().max(1) as f32;
    let size = egui::vec2((full.x / n - 4.0 * (n - 1.0)).max(16.0), full.y.max(16.0));
    if let Some(rs) = frame.wgpu_render_state() {
        let ppp = ui.ctx().pixels_per_point();
        views.render(state, rs, size, ppp);
    } else {
        ui.label("no wgpu render state: start with the wgpu renderer");
        return;
    }
    let shown: Vec<(egui::TextureId, String)> = views
        .views
        .iter()
        .zip(&state.scenes)
        .map(|(v, s)| {
            let label = s
                .variant
                .hypothesis
                .clone()
                .unwrap_or_else(|| state.settings.scene.clone());
            (v.texture, label)
        })
        .collect();
    ui.horizontal(|ui| {
        for (texture, label) in shown {
            let response =
                ui.add(egui::Image::new((texture, size)).sense(egui::Sense::click_and_drag()));
            ui.painter().text(
                response.rect.left_top() + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                label,
                egui::FontId::proportional(14.0),
                egui::Color32::WHITE,
            );
            if camera_input(ui, &response, &mut state.camera) {
                state.redraw();
            }
        }
    });
}

/// Orbits, pans, zooms and flies `camera` by the pointer and keys over `response`; whether it
/// moved.
fn camera_input(ui: &egui::Ui, response: &egui::Response, camera: &mut Camera) -> bool {
    let mut moved = false;
    let d = response.drag_delta();
    let shift = ui.input(|i| i.modifiers.shift);
    if response.dragged_by(egui::PointerButton::Primary) && !shift && d != egui::Vec2::ZERO {
        camera.orbit(d.x * 0.3, d.y * 0.3);
        moved = true;
    } else if (response.dragged_by(egui::PointerButton::Secondary)
        || (shift && response.dragged_by(egui::PointerButton::Primary)))
        && d != egui::Vec2::ZERO
    {
        camera.pan(-d.x * 0.002, d.y * 0.002);
        moved = true;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            camera.zoom((scroll * 0.002).clamp(-0.5, 0.5));
            moved = true;
        }
        let (f, r, u, dt) = ui.input(|i| {
            let k = |key| if i.key_down(key) { 1.0f32 } else { 0.0 };
            (
                k(egui::Key::W) - k(egui::Key::S),
                k(egui::Key::D) - k(egui::Key::A),
                k(egui::Key::E) - k(egui::Key::Q),
                i.stable_dt.min(0.1),
            )
        });
        if f != 0.0 || r != 0.0 || u != 0.0 {
            let speed = 15.0 * dt;
            camera.fly(f * speed, r * speed, u * speed);
            moved = true;
            ui.ctx().request_repaint();
        }
    }
    moved
}
