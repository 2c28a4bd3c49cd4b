//! Charts as pictures: the one chart engine every Velum chart goes through (plotters' bitmap
//! backend into memory, text in the bundled DejaVu Sans registered once, PNG encoding), and
//! the panel chart `velum shade-study` draws: panels stacked over one x axis, each with its
//! lines, a legend and an optional secondary y axis. Lines that can lie on each other stay
//! apart by more than colour: series k has its own colour (Okabe–Ito, colour-blind safe), dash
//! pattern and marker shape. Knows nothing of light; see docs/ARCHITECTURE.md, "Module map".

use std::sync::Once;

use image::{ExtendedColorType, ImageEncoder, codecs::png::PngEncoder};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// DejaVu Sans (Bitstream Vera licence, see assets/fonts/DejaVuSans-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the bundled font as plotters' "sans-serif" (once per process): no system font
/// library is needed.
pub fn register_sans_serif() {
    REGISTER.call_once(|| {
        // The bundled font is known to parse; a failure would show as missing text only.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Encodes 8-bit RGB pixels (`width × height × 3` bytes) as PNG.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut png = Vec::new();
    PngEncoder::new(&mut png)
        .write_image(rgb, width, height, ExtendedColorType::Rgb8)
        .map_err(|e| format!("PNG encoding: {e}"))?;
    Ok(png)
}

/// Line colours, in series order (Okabe–Ito, colour-blind safe).
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// How series k is drawn: dash pattern (segment, gap in pixels; `None` = solid) and marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Triangle,
    Square,
    Cross,
}

/// The dash pattern and marker of series `k`: solid circles, dashed triangles, dotted squares,
/// dash-dotted crosses, then round again with the next colours.
pub fn series_style(k: usize) -> (Option<(u32, u32)>, Marker) {
    match k % 4 {
        0 => (None, Marker::Circle),
        1 => (Some((12, 6)), Marker::Triangle),
        2 => (Some((3, 5)), Marker::Square),
        _ => (Some((16, 4)), Marker::Cross),
    }
}

/// One line of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// (x, y) in data units, in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// A second y axis on the right of a panel, drawn as one thin grey dotted line.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondaryAxis {
    /// Axis label (and legend entry).
    pub label: String,
    /// Data range shown.
    pub range: (f64, f64),
    /// The line, (x, y) in the secondary axis's units.
    pub points: Vec<(f64, f64)>,
}

/// One panel: its y axis and lines.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Caption above the panel.
    pub title: String,
    /// Label of the y axis.
    pub y_label: String,
    /// Data range shown along y.
    pub y_range: (f64, f64),
    /// Formats a y tick.
    pub y_format: fn(f64) -> String,
    /// The lines.
    pub series: Vec<Series>,
    /// An optional right-hand axis.
    pub secondary: Option<SecondaryAxis>,
}

/// Panels stacked over one x axis.
#[derive(Debug, Clone)]
pub struct PanelChart {
    /// Title above the panels.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Data range shown along x.
    pub x_range: (f64, f64),
    /// Formats an x tick.
    pub x_format: fn(f64) -> String,
    /// Top to bottom.
    pub panels: Vec<Panel>,
}

/// Draws `chart` into `width × height` 8-bit RGB pixels.
pub fn draw_panels(chart: &PanelChart, width: u32, height: u32) -> Result<Vec<u8>, String> {
    register_sans_serif();
    let mut buf = vec![0u8; width as usize * height as usize * 3];
    draw_into(chart, &mut buf, (width, height)).map_err(|e| format!("chart: {e}"))?;
    Ok(buf)
}

type DrawResult<'a> = Result<(), Box<dyn std::error::Error + 'a>>;

fn draw_into<'a>(chart: &PanelChart, buf: &'a mut [u8], size: (u32, u32)) -> DrawResult<'a> {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&chart.title, ("sans-serif", 24))?;
    let areas = root.split_evenly((chart.panels.len().max(1), 1));
    for (k, (panel, area)) in chart.panels.iter().zip(&areas).enumerate() {
        let last = k + 1 == chart.panels.len();
        draw_panel(chart, panel, area, last)?;
    }
    root.present()?;
    Ok(())
}

fn draw_panel<'a>(
    chart: &PanelChart,
    panel: &Panel,
    area: &DrawingArea<BitMapBackend<'a>, Shift>,
    last: bool,
) -> DrawResult<'a> {
    let (x0, x1) = chart.x_range;
    let (y0, y1) = panel.y_range;
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(if last { 44 } else { 26 })
        .y_label_area_size(70);
    // Every panel reserves the right-hand axis if any has one, so their x axes line up.
    if chart.panels.iter().any(|p| p.secondary.is_some()) {
        builder.right_y_label_area_size(64);
    }
    let plot = builder.build_cartesian_2d(x0..x1, y0..y1)?;
    let (secondary_range, secondary_label) = match &panel.secondary {
        Some(s) => (s.range, s.label.clone()),
        None => ((0.0, 1.0), String::new()),
    };
    let mut plot = plot.set_secondary_coord(x0..x1, secondary_range.0..secondary_range.1);
    plot.configure_mesh()
        .x_desc(if last { chart.x_label.as_str() } else { "" })
        .y_desc(panel.y_label.as_str())
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&|v| (chart.x_format)(*v))
        .y_label_formatter(&|v| (panel.y_format)(*v))
        .draw()?;
    if let Some(s) = &panel.secondary {
        plot.configure_secondary_axes()
            .y_desc(secondary_label.as_str())
            .y_label_formatter(&|v| format!("{v:.0}"))
            .axis_desc_style(("sans-serif", 15))
            .label_style(("sans-serif", 13))
            .draw()?;
        let grey = RGBColor(120, 120, 120);
        plot.draw_secondary_series(DottedLineSeries::new(s.points.clone(), 0, 6, move |c| {
            Circle::new(c, 1, grey.filled())
        }))?
        .label(s.label.as_str())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], grey.stroke_width(1)));
    }
    for (k, series) in panel.series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let (dash, marker) = series_style(k);
        let style = color.stroke_width(2);
        let pts = series.points.clone();
        let drawn = match dash {
            None => plot.draw_series(LineSeries::new(pts.clone(), style))?,
            Some((on, off)) => {
                plot.draw_series(DashedLineSeries::new(pts.clone(), on, off, style))?
            }
        };
        let anno = drawn.label(series.name.as_str());
        // Legend entries: the line's stroke and its marker, at the entry's anchor.
        let line = move |x: i32, y: i32| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (28, 0)], color.stroke_width(2))
        };
        // One arm per shape: each marker is its own element type.
        match marker {
            Marker::Circle => {
                anno.legend(move |(x, y)| line(x, y) + Circle::new((14, 0), 4, color.filled()));
                plot.draw_series(pts.iter().map(|p| Circle::new(*p, 4, color.filled())))?;
            }
            Marker::Triangle => {
                anno.legend(move |(x, y)| {
                    line(x, y) + TriangleMarker::new((14, 0), 5, color.filled())
                });
                plot.draw_series(
                    pts.iter()
                        .map(|p| TriangleMarker::new(*p, 5, color.filled())),
                )?;
            }
            Marker::Square => {
                anno.legend(move |(x, y)| {
                    line(x, y) + Rectangle::new([(10, -4), (18, 4)], color.filled())
                });
                plot.draw_series(pts.iter().map(|p| {
                    EmptyElement::at(*p) + Rectangle::new([(-4, -4), (4, 4)], color.filled())
                }))?;
            }
            Marker::Cross => {
                anno.legend(move |(x, y)| {
                    line(x, y) + Cross::new((14, 0), 4, color.stroke_width(2))
                });
                plot.draw_series(pts.iter().map(|p| Cross::new(*p, 4, color.stroke_width(2))))?;
            }
        }
    }
    plot.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_panel_chart() -> PanelChart {
        let line = |k: f64| (0..10).map(|i| (f64::from(i), k)).collect::<Vec<_>>();
        PanelChart {
            title: "test".into(),
            x_label: "x".into(),
            x_range: (0.0, 9.0),
            x_format: |v| format!("{v:.0}"),
            panels: vec![
                Panel {
                    title: "a".into(),
                    y_label: "y".into(),
                    y_range: (0.0, 1.0),
                    y_format: |v| format!("{v:.1}"),
                    // Two lines on top of each other.
                    series: vec![
                        Series {
                            name: "one".into(),
                            points: line(0.5),
                        },
                        Series {
                            name: "two".into(),
                            points: line(0.5),
                        },
                    ],
                    secondary: Some(SecondaryAxis {
                        label: "elevation".into(),
                        range: (0.0, 90.0),
                        points: line(45.0),
                    }),
                },
                Panel {
                    title: "b".into(),
                    y_label: "z".into(),
                    y_range: (0.0, 10.0),
                    y_format: |v| format!("{v:.0}"),
                    series: vec![Series {
                        name: "one".into(),
                        points: line(5.0),
                    }],
                    secondary: None,
                },
            ],
        }
    }

    #[test]
    fn each_series_has_its_own_dash_and_marker_for_four_series() {
        let styles: Vec<_> = (0..4).map(series_style).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(styles[i], styles[j], "{i} and {j}");
            }
        }
    }

    #[test]
    fn lines_that_coincide_still_show_both_colours() {
        let rgb = draw_panels(&two_panel_chart(), 640, 480).unwrap();
        let has = |c: RGBColor| rgb.chunks(3).any(|p| p == [c.0, c.1, c.2]);
        // The second series' dashes leave gaps where the first shows, and its markers differ.
        assert!(has(PALETTE[0]) && has(PALETTE[1]));
        assert!(encode_png(&rgb, 640, 480).unwrap().starts_with(b"\x89PNG"));
    }
}
