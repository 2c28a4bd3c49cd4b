//! The job bar (bottom): a progress bar with a cancel button per running DSR and bake, the
//! export's progress, and the status line.

use eframe::egui;

use crate::studio::jobs::Job;
use crate::studio::state::StudioState;

/// Draws the bar.
pub fn ui(ui: &mut egui::Ui, state: &StudioState) {
    ui.horizontal(|ui| {
        for s in &state.scenes {
            let name = s.variant.hypothesis.as_deref().unwrap_or("scene");
            for job in [
                s.dsr
                    .as_ref()
                    .map(|j| (j.label.clone(), j.fraction(), j.phase(), j as &dyn Cancel)),
                s.bake
                    .as_ref()
                    .map(|j| (j.label.clone(), j.fraction(), j.phase(), j as &dyn Cancel)),
            ]
            .into_iter()
            .flatten()
            {
                let (label, fraction, phase, cancel) = job;
                ui.add(
                    egui::ProgressBar::new(fraction)
                        .desired_width(160.0)
                        .text(format!("{name} {label}: {phase}")),
                );
                if ui.small_button("cancel").clicked() {
                    cancel.cancel_job();
                }
            }
        }
        if let Some(j) = &state.export {
            ui.add(
                egui::ProgressBar::new(j.fraction())
                    .desired_width(160.0)
                    .text(j.phase()),
            );
        }
        ui.label(&state.status);
    });
}

/// A job of any result type, cancellable.
trait Cancel {
    fn cancel_job(&self);
}

impl<T: Send + 'static> Cancel for Job<T> {
    fn cancel_job(&self) {
        self.cancel();
    }
}
