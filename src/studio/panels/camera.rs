//! "Camera": the scene's presets and saving the current view under a name.

use eframe::egui;

use super::Changed;
use crate::studio::state::StudioState;

/// Draws the panel; `new_name` is the name being typed.
pub fn ui(ui: &mut egui::Ui, state: &mut StudioState, new_name: &mut String) -> Changed {
    let mut changed = Changed::default();
    ui.heading("Camera");
    let mut chosen = None;
    egui::ComboBox::from_label("view")
        .selected_text("presets")
        .show_ui(ui, |ui| {
            for p in &state.cameras {
                if ui.selectable_label(false, &p.name).clicked() {
                    chosen = Some(p.camera);
                }
            }
        });
    if let Some(c) = chosen {
        state.camera = c;
        changed.frame = true;
    }
    ui.horizontal(|ui| {
        ui.add(
            egui::TextEdit::singleline(new_name)
                .hint_text("name")
                .desired_width(90.0),
        );
        if ui.button("save camera").clicked() && !new_name.trim().is_empty() {
            state.save_camera(new_name);
        }
    });
    ui.small("drag: orbit · right/shift-drag: pan · wheel: zoom · W A S D Q E: fly");
    changed
}
