//! "Sky": the weather preset, the sky model, and overrides of its turbidity, ground albedo and
//! cloud cover.

use eframe::egui;

use super::{Changed, optional_slider};
use crate::studio::settings::StudioSettings;

/// Draws the panel.
pub fn ui(ui: &mut egui::Ui, settings: &mut StudioSettings) -> Changed {
    let mut sky_changed = false;
    ui.heading("Sky");
    egui::ComboBox::from_label("weather")
        .selected_text(settings.weather.clone())
        .show_ui(ui, |ui| {
            for w in crate::sky::weather::bundled_weather() {
                if ui
                    .selectable_label(settings.weather == w.name, &w.name)
                    .clicked()
                {
                    settings.weather = w.name.clone();
                    sky_changed = true;
                }
            }
        });
    let model_text = settings
        .model
        .clone()
        .unwrap_or_else(|| "(weather's)".into());
    egui::ComboBox::from_label("model")
        .selected_text(model_text)
        .show_ui(ui, |ui| {
            if ui
                .selectable_label(settings.model.is_none(), "(weather's)")
                .clicked()
            {
                settings.model = None;
                sky_changed = true;
            }
            for m in crate::sky::models::MODEL_NAMES {
                if m == "perez" {
                    continue;
                }
                if ui
                    .selectable_label(settings.model.as_deref() == Some(m), m)
                    .clicked()
                {
                    settings.model = Some(m.to_string());
                    sky_changed = true;
                }
            }
        });
    sky_changed |= optional_slider(ui, "turbidity", &mut settings.turbidity, 1.0..=10.0, 3.0);
    sky_changed |= optional_slider(ui, "ground albedo", &mut settings.albedo, 0.0..=1.0, 0.2);
    sky_changed |= optional_slider(ui, "cloud cover", &mut settings.cloud_cover, 0.0..=1.0, 0.0);
    Changed {
        sky: sky_changed,
        ..Changed::default()
    }
}
