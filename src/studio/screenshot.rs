//! Window screenshots: egui's viewport screenshot command, whose image arrives in a callback a
//! frame later, collected in an inbox the app empties each frame ([`super::export::write_screenshot`]
//! writes them).

use std::sync::{Arc, Mutex};

use eframe::egui;

/// The inbox of requested screenshots.
#[derive(Default)]
pub struct Screenshots {
    inbox: Arc<Mutex<Vec<Arc<egui::ColorImage>>>>,
}

impl Screenshots {
    /// Asks for a screenshot of the next frame.
    pub fn request(&self, ctx: &egui::Context) {
        let inbox = self.inbox.clone();
        let repaint = ctx.clone();
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
            egui::ScreenshotCallback::new(move |image| {
                if let Ok(mut v) = inbox.lock() {
                    v.push(image);
                }
                repaint.request_repaint();
            }),
        ));
    }

    /// The screenshots that arrived since the last call.
    pub fn take(&self) -> Vec<Arc<egui::ColorImage>> {
        match self.inbox.lock() {
            Ok(mut v) => std::mem::take(&mut *v),
            Err(_) => Vec::new(),
        }
    }
}
