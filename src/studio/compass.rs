//! The sun's path over the chosen local day, drawn on a small sky dome seen from above (zenith at
//! the centre, horizon as the rim, north up, east right: a stereographic-free polar plot with
//! radius ∝ zenith angle), with the current sun marked — so the time slider shows where the sun
//! is and where it goes.

use chrono::NaiveTime;
use eframe::egui;

use crate::site::find_site;
use crate::sun::{SunOptions, solar_position};
use crate::time::{Fold, local_to_utc, parse_date};

/// One point of the path: minutes after local midnight, apparent elevation and azimuth, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Local minutes.
    pub minutes: f64,
    /// Apparent elevation, degrees.
    pub elevation_deg: f64,
    /// Azimuth clockwise from north, degrees.
    pub azimuth_deg: f64,
}

/// The sun every `step_min` minutes of the local day `date` at `site`.
pub fn sun_path(site: &str, date: &str, step_min: u32) -> Result<Vec<PathPoint>, String> {
    let site = find_site(site).map_err(|e| e.to_string())?;
    let date = parse_date(date).map_err(|e| e.to_string())?;
    let zone = site.zone();
    let observer = site.observer();
    let options = SunOptions::default();
    let mut out = Vec::new();
    for m in (0..24 * 60).step_by(step_min.max(1) as usize) {
        let time = NaiveTime::from_hms_opt(m / 60, m % 60, 0).expect("valid time of day");
        // Skip local times a DST change removes.
        let Ok(instant) = local_to_utc(date, time, &zone, Fold::Earlier) else {
            continue;
        };
        let p = solar_position(&instant, &observer, &options).map_err(|e| e.to_string())?;
        out.push(PathPoint {
            minutes: f64::from(m),
            elevation_deg: p.apparent_elevation_deg,
            azimuth_deg: p.azimuth_deg,
        });
    }
    Ok(out)
}

/// Position on the dome plot of radius `radius` around `centre` (clamped to the rim below the
/// horizon).
fn dome_point(centre: egui::Pos2, radius: f32, elevation_deg: f64, azimuth_deg: f64) -> egui::Pos2 {
    let zenith = (90.0 - elevation_deg).clamp(0.0, 90.0) as f32 / 90.0;
    let a = (azimuth_deg as f32).to_radians();
    centre + egui::vec2(a.sin(), -a.cos()) * (zenith * radius)
}

/// Draws the dome with `path` and the sun at `now`.
pub fn draw(ui: &mut egui::Ui, path: &[PathPoint], now: Option<(f64, f64)>, size: f32) {
    let (response, painter) = ui.allocate_painter(egui::vec2(size, size), egui::Sense::hover());
    let rect = response.rect;
    let centre = rect.center();
    let radius = size * 0.42;
    let visuals = ui.visuals();
    let faint = visuals.weak_text_color();
    painter.circle_filled(centre, radius, egui::Color32::from_rgb(30, 50, 85));
    for ring in [30.0f32, 60.0] {
        painter.circle_stroke(
            centre,
            radius * (1.0 - ring / 90.0),
            egui::Stroke::new(0.5, faint),
        );
    }
    painter.circle_stroke(centre, radius, egui::Stroke::new(1.0, faint));
    for (label, az) in [("N", 0.0), ("E", 90.0), ("S", 180.0), ("W", 270.0)] {
        let p = dome_point(centre, radius * 1.13, 0.0, az);
        painter.text(
            p,
            egui::Align2::CENTER_CENTER,
            label,
            egui::FontId::proportional(11.0),
            faint,
        );
    }
    let above: Vec<egui::Pos2> = path
        .iter()
        .filter(|p| p.elevation_deg > 0.0)
        .map(|p| dome_point(centre, radius, p.elevation_deg, p.azimuth_deg))
        .collect();
    if above.len() > 1 {
        painter.add(egui::Shape::line(
            above,
            egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 200, 80)),
        ));
    }
    for p in path
        .iter()
        .filter(|p| p.elevation_deg > 0.0 && (p.minutes as i64) % 180 == 0)
    {
        let q = dome_point(centre, radius, p.elevation_deg, p.azimuth_deg);
        painter.circle_filled(q, 2.0, egui::Color32::from_rgb(255, 220, 140));
        painter.text(
            q + egui::vec2(0.0, -8.0),
            egui::Align2::CENTER_CENTER,
            format!("{}h", p.minutes as i64 / 60),
            egui::FontId::proportional(9.0),
            faint,
        );
    }
    if let Some((el, az)) = now {
        let q = dome_point(centre, radius, el, az);
        let colour = if el > 0.0 {
            egui::Color32::from_rgb(255, 240, 120)
        } else {
            egui::Color32::from_rgb(120, 120, 160)
        };
        painter.circle_filled(q, 6.0, colour);
        painter.circle_stroke(q, 6.0, egui::Stroke::new(1.0, egui::Color32::BLACK));
    }
}
