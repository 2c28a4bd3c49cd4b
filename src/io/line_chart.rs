//! A small line chart rasterised to 8-bit RGB (no plotting crate): axes with ticks and labels,
//! one coloured polyline with point markers per series, a legend, a title. Text uses a 5 × 7
//! upper-case bitmap font drawn at 2× scale. For `velum shade-study`; knows nothing of light.

/// One line of the chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// (x, y) in data units, in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label above the y axis.
    pub y_label: String,
    /// Data range shown along x.
    pub x_range: (f64, f64),
    /// Data range shown along y.
    pub y_range: (f64, f64),
    /// Tick positions and their labels along x.
    pub x_ticks: Vec<(f64, String)>,
    /// Tick positions and their labels along y.
    pub y_ticks: Vec<(f64, String)>,
    /// The lines.
    pub series: Vec<Series>,
}

/// Line colours, in series order (Okabe–Ito, colour-blind safe).
pub const PALETTE: [[u8; 3]; 7] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [0, 0, 0],
];

const SCALE: usize = 2;
const GLYPH_W: usize = 6 * SCALE;

fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        'A' => [14, 17, 17, 31, 17, 17, 17],
        'B' => [30, 17, 17, 30, 17, 17, 30],
        'C' => [14, 17, 16, 16, 16, 17, 14],
        'D' => [30, 17, 17, 17, 17, 17, 30],
        'E' => [31, 16, 16, 30, 16, 16, 31],
        'F' => [31, 16, 16, 30, 16, 16, 16],
        'G' => [14, 17, 16, 23, 17, 17, 15],
        'H' => [17, 17, 17, 31, 17, 17, 17],
        'I' => [14, 4, 4, 4, 4, 4, 14],
        'J' => [7, 2, 2, 2, 2, 18, 12],
        'K' => [17, 18, 20, 24, 20, 18, 17],
        'L' => [16, 16, 16, 16, 16, 16, 31],
        'M' => [17, 27, 21, 21, 17, 17, 17],
        'N' => [17, 17, 25, 21, 19, 17, 17],
        'O' => [14, 17, 17, 17, 17, 17, 14],
        'P' => [30, 17, 17, 30, 16, 16, 16],
        'Q' => [14, 17, 17, 17, 21, 18, 13],
        'R' => [30, 17, 17, 30, 20, 18, 17],
        'S' => [15, 16, 16, 14, 1, 1, 30],
        'T' => [31, 4, 4, 4, 4, 4, 4],
        'U' => [17, 17, 17, 17, 17, 17, 14],
        'V' => [17, 17, 17, 17, 17, 10, 4],
        'W' => [17, 17, 17, 21, 21, 21, 10],
        'X' => [17, 17, 10, 4, 10, 17, 17],
        'Y' => [17, 17, 17, 10, 4, 4, 4],
        'Z' => [31, 1, 2, 4, 8, 16, 31],
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        '%' => [24, 25, 2, 4, 8, 19, 3],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        '/' => [0, 1, 2, 4, 8, 16, 0],
        '_' => [0, 0, 0, 0, 0, 0, 31],
        _ => [0; 7],
    }
}

struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.set(x, y, c);
            }
        }
    }

    /// A line `width` pixels wide (Bresenham, stamped with a square brush).
    fn line(&mut self, a: (i64, i64), b: (i64, i64), width: i64, c: [u8; 3]) {
        let (mut x, mut y) = a;
        let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
        let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
        let mut err = dx + dy;
        let r0 = (width - 1) / 2;
        loop {
            self.rect(x - r0, y - r0, x - r0 + width - 1, y - r0 + width - 1, c);
            if (x, y) == b {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            let gx = x + (k * GLYPH_W) as i64;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (16 >> col) != 0 {
                        let (px, py) = (gx + (col * SCALE) as i64, y + (row * SCALE) as i64);
                        self.rect(px, py, px + SCALE as i64 - 1, py + SCALE as i64 - 1, c);
                    }
                }
            }
        }
    }
}

/// Width in pixels of `s` as drawn.
pub fn text_width(s: &str) -> usize {
    s.chars().count() * GLYPH_W
}

/// Renders `chart` as `width × height` RGB8 pixels (row-major, top row first).
pub fn render(chart: &LineChart, width: usize, height: usize) -> Vec<u8> {
    let mut cv = Canvas {
        w: width,
        h: height,
        rgb: vec![255; width * height * 3],
    };
    let (ink, grid) = ([30, 30, 30], [225, 225, 225]);
    let longest_y = chart
        .y_ticks
        .iter()
        .map(|t| text_width(&t.1))
        .max()
        .unwrap_or(0);
    let legend_rows = chart.series.len().div_ceil(2);
    let (left, right) = ((longest_y + 24) as i64, width as i64 - 40);
    let (top, bottom) = (64i64, height as i64 - 60 - 22 * legend_rows as i64);
    let px = |x: f64| {
        let (a, b) = chart.x_range;
        left + ((x - a) / (b - a) * (right - left) as f64).round() as i64
    };
    let py = |y: f64| {
        let (a, b) = chart.y_range;
        bottom - ((y - a) / (b - a) * (bottom - top) as f64).round() as i64
    };
    cv.text(left, 12, &chart.title, ink);
    cv.text(left, 38, &chart.y_label, ink);
    for (v, label) in &chart.y_ticks {
        let y = py(*v);
        cv.line((left, y), (right, y), 1, grid);
        cv.line((left - 6, y), (left, y), 1, ink);
        let tw = text_width(label) as i64;
        cv.text(left - 10 - tw, y - 7, label, ink);
    }
    for (v, label) in &chart.x_ticks {
        let x = px(*v);
        cv.line((x, top), (x, bottom), 1, grid);
        cv.line((x, bottom), (x, bottom + 6), 1, ink);
        let tw = text_width(label) as i64;
        cv.text(x - tw / 2, bottom + 12, label, ink);
    }
    cv.line((left, top), (left, bottom), 2, ink);
    cv.line((left, bottom), (right, bottom), 2, ink);
    let xl = &chart.x_label;
    cv.text(
        (left + right) / 2 - text_width(xl) as i64 / 2,
        bottom + 34,
        xl,
        ink,
    );
    for (k, s) in chart.series.iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let pts: Vec<(i64, i64)> = s.points.iter().map(|&(x, y)| (px(x), py(y))).collect();
        for w in pts.windows(2) {
            cv.line(w[0], w[1], 3, c);
        }
        for &(x, y) in &pts {
            cv.rect(x - 3, y - 3, x + 3, y + 3, c);
        }
        let (col, row) = ((k % 2) as i64, (k / 2) as i64);
        let lx = left + col * (right - left) / 2;
        let ly = bottom + 62 + row * 22;
        cv.line((lx, ly + 6), (lx + 30, ly + 6), 3, c);
        cv.text(lx + 40, ly, &s.name, ink);
    }
    cv.rgb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_land_where_their_data_map_and_text_is_drawn() {
        let chart = LineChart {
            title: "TEST".into(),
            x_label: "X".into(),
            y_label: "Y".into(),
            x_range: (0.0, 10.0),
            y_range: (0.0, 1.0),
            x_ticks: vec![(0.0, "0".into()), (10.0, "10".into())],
            y_ticks: vec![(0.0, "0%".into()), (1.0, "100%".into())],
            series: vec![
                Series {
                    name: "a".into(),
                    points: vec![(0.0, 0.0), (10.0, 1.0)],
                },
                Series {
                    name: "b".into(),
                    points: vec![(0.0, 1.0), (10.0, 0.0)],
                },
            ],
        };
        let (w, h) = (400, 300);
        let img = render(&chart, w, h);
        assert_eq!(img.len(), w * h * 3);
        let at = |x: usize, y: usize| {
            let i = 3 * (y * w + x);
            [img[i], img[i + 1], img[i + 2]]
        };
        // Plot box from the layout above: left = 4 glyphs + 24, one legend row.
        let (left, right, top, bottom) = (text_width("100%") + 24, w - 40, 64usize, h - 60 - 22);
        // Series a's midpoint (5, 0.5) and series b's quarter point (2.5, 0.75).
        let mid = ((left + right) / 2, (top + bottom) / 2);
        let c = at(mid.0, mid.1);
        assert!(c == PALETTE[0] || c == PALETTE[1], "{c:?} at the crossing");
        let q = (left + (right - left) / 4, bottom - (3 * (bottom - top)) / 4);
        assert_eq!(at(q.0, q.1), PALETTE[1]);
        // Empty plot area far from both lines stays white.
        assert_eq!(at(mid.0, top + 5), [255, 255, 255]);
        // Title ink in the top band.
        assert!((12..26).any(|y| (left..left + 48).any(|x| at(x, y) == [30, 30, 30])));
    }
}
