//! The window's panels, one file each (as egui's demo has one file per window): each draws its
//! widgets over the part of the state it edits and says what the app must redo ([`Changed`]).
//! The left column is [`where_when`], [`sky`], [`exposure`], [`scene`], [`camera`],
//! [`lighting`] and [`export`]; the right one [`probe`]; the bottom bar [`job_bar`]; the centre
//! [`viewport`].

use eframe::egui;

pub mod camera;
pub mod export;
pub mod exposure;
pub mod job_bar;
pub mod lighting;
pub mod probe;
pub mod scene;
pub mod sky;
pub mod viewport;
pub mod where_when;

/// What a panel changed, for the app to redo after the controls.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[must_use]
pub struct Changed {
    /// The sky must be recomputed (site, date, time, weather, model, overrides).
    pub sky: bool,
    /// The scenes must be reloaded (hypothesis, split view).
    pub scenes: bool,
    /// The views must be redrawn (exposure, tone map, layer, wireframe, camera).
    pub frame: bool,
}

impl std::ops::BitOrAssign for Changed {
    fn bitor_assign(&mut self, other: Changed) {
        self.sky |= other.sky;
        self.scenes |= other.scenes;
        self.frame |= other.frame;
    }
}

/// A checkbox that turns an override on (at `default`) with its slider.
fn optional_slider(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut Option<f64>,
    range: std::ops::RangeInclusive<f64>,
    default: f64,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut on = value.is_some();
        if ui.checkbox(&mut on, label).changed() {
            *value = on.then_some(default);
            changed = true;
        }
        match value {
            Some(v) => changed |= ui.add(egui::Slider::new(v, range)).changed(),
            None => {
                ui.weak("(weather's)");
            }
        }
    });
    changed
}
