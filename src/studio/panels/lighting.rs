//! "Lighting": the lightmap texel density, baking (or going back to the shadow map), the bounce
//! count, and where each scene's sky and sun light come from.

use eframe::egui;

use crate::studio::state::StudioState;

/// Draws the panel.
pub fn ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.heading("Lighting");
    ui.horizontal(|ui| {
        ui.add(
            egui::Slider::new(&mut state.texels_choice, 0.5..=10.0)
                .text("texels/m")
                .logarithmic(true),
        );
    });
    ui.horizontal(|ui| {
        if ui.button("bake lightmaps").clicked() {
            state.bake_lightmaps();
        }
        if state.settings.texels_per_m > 0.0 && ui.button("shadow map only").clicked() {
            state.shadow_map_only();
        }
    });
    ui.add(egui::Slider::new(&mut state.settings.bounces, 0..=4).text("bounces"));
    for s in &state.scenes {
        let name = s.variant.hypothesis.as_deref().unwrap_or("scene");
        ui.small(format!(
            "{name}: {} · sun from {}",
            s.variant.transfer_label,
            match (&s.gpu, &s.variant.baked) {
                (Some(g), Some(_)) if g.sun_from_lightmap() => "the lightmap",
                _ => "the shadow map",
            }
        ));
    }
}
