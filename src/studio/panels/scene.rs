//! "Scene": the hypothesis, split view with a second one, what each pixel shows (with the
//! false-colour legend) and the wireframe.

use eframe::egui;

use super::Changed;
use crate::studio::renderer::Layer;
use crate::studio::session::FALSE_COLOUR_LOG10_LUX;
use crate::studio::settings::StudioSettings;

/// Draws the panel; the wireframe checkbox is enabled where `wireframe_available`.
pub fn ui(ui: &mut egui::Ui, settings: &mut StudioSettings, wireframe_available: bool) -> Changed {
    let mut changed = Changed::default();
    ui.heading("Scene");
    let hypotheses: Vec<String> = match crate::scene::preset::theatre_preset(&settings.scene) {
        Ok(Some(p)) => p.hypothesis.keys().cloned().collect(),
        _ => Vec::new(),
    };
    ui.label(format!("scene: {}", settings.scene));
    if !hypotheses.is_empty() {
        let current = settings
            .hypothesis
            .clone()
            .unwrap_or_else(|| "present-state".into());
        egui::ComboBox::from_label("hypothesis")
            .selected_text(current.clone())
            .show_ui(ui, |ui| {
                for h in &hypotheses {
                    if ui.selectable_label(current == *h, h).clicked() {
                        settings.hypothesis = Some(h.clone());
                        changed.scenes = true;
                    }
                }
            });
        let mut split = settings.split_hypothesis.is_some();
        if ui
            .checkbox(&mut split, "split view: compare with")
            .changed()
        {
            settings.split_hypothesis = split.then(|| {
                hypotheses
                    .iter()
                    .find(|h| Some(*h) != settings.hypothesis.as_ref())
                    .cloned()
                    .unwrap_or_else(|| hypotheses[0].clone())
            });
            changed.scenes = true;
        }
        if let Some(other) = settings.split_hypothesis.clone() {
            egui::ComboBox::from_label("second hypothesis")
                .selected_text(other.clone())
                .show_ui(ui, |ui| {
                    for h in &hypotheses {
                        if ui.selectable_label(other == *h, h).clicked() {
                            settings.split_hypothesis = Some(h.clone());
                            changed.scenes = true;
                        }
                    }
                });
        }
    }
    egui::ComboBox::from_label("layer")
        .selected_text(settings.layer.label())
        .show_ui(ui, |ui| {
            for l in Layer::ALL {
                if ui
                    .selectable_label(settings.layer == l, l.label())
                    .clicked()
                {
                    settings.layer = l;
                    changed.frame = true;
                }
            }
        });
    if settings.layer == Layer::FalseColour {
        false_colour_legend(ui);
    }
    ui.add_enabled_ui(wireframe_available, |ui| {
        if ui.checkbox(&mut settings.wireframe, "wireframe").changed() {
            changed.frame = true;
        }
    });
    changed
}

/// The false-colour scale: the shader's Turbo map over log10 lux.
fn false_colour_legend(ui: &mut egui::Ui) {
    let (lo, hi) = FALSE_COLOUR_LOG10_LUX;
    let (response, painter) =
        ui.allocate_painter(egui::vec2(ui.available_width(), 28.0), egui::Sense::hover());
    let r = response.rect;
    let steps = 64;
    for k in 0..steps {
        let t = k as f32 / steps as f32;
        let x0 = r.left() + r.width() * t;
        let x1 = r.left() + r.width() * (t + 1.0 / steps as f32);
        let c = turbo(t + 0.5 / steps as f32);
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(x0, r.top()), egui::pos2(x1, r.top() + 12.0)),
            0.0,
            egui::Color32::from_rgb(
                (c[0] * 255.0) as u8,
                (c[1] * 255.0) as u8,
                (c[2] * 255.0) as u8,
            ),
        );
    }
    for decade in 0..=5 {
        let t = (decade as f32 - lo) / (hi - lo);
        let x = r.left() + r.width() * t;
        painter.text(
            egui::pos2(x, r.top() + 14.0),
            egui::Align2::CENTER_TOP,
            format!("1e{decade}"),
            egui::FontId::proportional(9.0),
            ui.visuals().text_color(),
        );
    }
    ui.small("illuminance on the surface, lux (log scale)");
}

/// The Turbo colour map (polynomial fit), as `shaders/scene.wgsl`'s `turbo`.
pub fn turbo(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    let v4 = [1.0, t, t * t, t * t * t];
    let v2 = [v4[2] * v4[2], v4[3] * v4[2]];
    let dot4 = |c: [f32; 4]| c[0] * v4[0] + c[1] * v4[1] + c[2] * v4[2] + c[3] * v4[3];
    let dot2 = |c: [f32; 2]| c[0] * v2[0] + c[1] * v2[1];
    [
        dot4([0.135_721_38, 4.615_392_6, -42.660_323, 132.131_08]) + dot2([-152.942_39, 59.286_38]),
        dot4([0.091_402_61, 2.194_188_4, 4.842_966_6, -14.185_033])
            + dot2([4.277_298_6, 2.829_566]),
        dot4([0.106_673_3, 12.641_946, -60.582_047, 110.362_77]) + dot2([-89.903_11, 27.348_25]),
    ]
    .map(|c| c.clamp(0.0, 1.0))
}
