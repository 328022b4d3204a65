//! Line charts as PNG for the benchmark's figures, drawn with the map images' bitmap font. No
//! plotting crate: the figures are a few polylines, axes and labels, and the font and image are
//! the map drawings' own.

use tlo2m_mapping::MapImage;
use tlo2m_mapping::font::{GLYPH_HEIGHT, draw_text, text_width};

/// Colours of the series, in order (colour-blind-safe Okabe–Ito palette).
pub const PALETTE: [[u8; 3]; 7] = [
    [0, 114, 178],
    [230, 159, 0],
    [0, 158, 115],
    [204, 121, 167],
    [213, 94, 0],
    [86, 180, 233],
    [120, 120, 120],
];

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Points (x, y), drawn in order; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Mark each point with a square.
    pub markers: bool,
}

/// A line chart.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label of the y axis (drawn above it).
    pub y_label: String,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
    /// Lines.
    pub series: Vec<Series>,
    /// Vertical reference lines (x, label).
    pub x_marks: Vec<(f64, String)>,
    /// Labelled ticks of the x axis (x, label), for categories; empty: numbered ticks. Labels
    /// alternate between two rows so that neighbours do not overlap.
    pub x_ticks: Vec<(f64, String)>,
}

const W: usize = 760;
const H: usize = 460;
const LEFT: usize = 70;
const RIGHT: usize = 200;
const TOP: usize = 50;
const BOTTOM: usize = 60;
const INK: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];

/// A "nice" tick step giving about `n` ticks over `span`.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    format!("{v:.decimals$}")
}

fn text(img: &mut MapImage, s: &str, x: usize, y: usize, color: [u8; 3]) {
    draw_text(s, x, y, 1, |px, py| img.set(px, py, color));
}

/// A straight line, one pixel wide (Bresenham), `thick` pixels thick by offsetting.
fn line(img: &mut MapImage, a: (f64, f64), b: (f64, f64), color: [u8; 3], thick: i64) {
    let (mut x0, mut y0) = (a.0.round() as i64, a.1.round() as i64);
    let (x1, y1) = (b.0.round() as i64, b.1.round() as i64);
    let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
    let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
    let mut err = dx + dy;
    loop {
        for ox in 0..thick {
            for oy in 0..thick {
                let (px, py) = (x0 + ox - thick / 2, y0 + oy - thick / 2);
                if px >= 0 && py >= 0 {
                    img.set(px as usize, py as usize, color);
                }
            }
        }
        if x0 == x1 && y0 == y1 {
            break;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x0 += sx;
        }
        if e2 <= dx {
            err += dx;
            y0 += sy;
        }
    }
}

impl Chart {
    /// Draws the chart.
    pub fn draw(&self) -> MapImage {
        let mut img = MapImage::filled(W, H, [255, 255, 255]);
        let (pw, ph) = ((W - LEFT - RIGHT) as f64, (H - TOP - BOTTOM) as f64);
        let (x0, x1) = self.x;
        let (y0, y1) = self.y;
        let xs = |x: f64| LEFT as f64 + (x - x0) / (x1 - x0).max(1e-12) * pw;
        let ys = |y: f64| TOP as f64 + ph - (y - y0) / (y1 - y0).max(1e-12) * ph;
        // Grid and ticks.
        let xstep = tick_step(x1 - x0, 6.0);
        let mut t = (x0 / xstep).ceil() * xstep;
        let numbered = std::iter::from_fn(|| {
            let here = t;
            t += xstep;
            (self.x_ticks.is_empty() && here <= x1 + 1e-9).then(|| (here, label(here, xstep)))
        });
        let ticks: Vec<(f64, String)> = numbered.chain(self.x_ticks.iter().cloned()).collect();
        for (k, (x, l)) in ticks.iter().enumerate() {
            let px = xs(*x);
            line(&mut img, (px, TOP as f64), (px, (TOP as f64) + ph), GRID, 1);
            let lx = (px as usize).saturating_sub(text_width(l, 1) / 2);
            let row = if self.x_ticks.is_empty() { 0 } else { (k % 2) * (GLYPH_HEIGHT + 4) };
            text(&mut img, l, lx, TOP + ph as usize + 8 + row, INK);
        }
        let ystep = tick_step(y1 - y0, 5.0);
        let mut t = (y0 / ystep).ceil() * ystep;
        while t <= y1 + 1e-9 {
            let py = ys(t);
            line(&mut img, (LEFT as f64, py), (LEFT as f64 + pw, py), GRID, 1);
            let l = label(t, ystep);
            let lx = LEFT.saturating_sub(text_width(&l, 1) + 6);
            text(&mut img, &l, lx, (py as usize).saturating_sub(GLYPH_HEIGHT / 2), INK);
            t += ystep;
        }
        // Axes.
        let (left, bottom) = (LEFT as f64, TOP as f64 + ph);
        line(&mut img, (left, TOP as f64), (left, bottom), INK, 1);
        line(&mut img, (left, bottom), (left + pw, bottom), INK, 1);
        for (x, l) in &self.x_marks {
            if (x0..=x1).contains(x) {
                let px = xs(*x);
                let mut y = TOP as f64;
                while y < bottom {
                    line(&mut img, (px, y), (px, (y + 4.0).min(bottom)), [150, 150, 150], 1);
                    y += 8.0;
                }
                text(&mut img, l, px as usize + 4, TOP + 4, [110, 110, 110]);
            }
        }
        // Series.
        for (k, s) in self.series.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|&(x, y)| (xs(x.clamp(x0, x1)), ys(y.clamp(y0, y1))))
                .collect();
            for w in pts.windows(2) {
                line(&mut img, w[0], w[1], c, 2);
            }
            if s.markers {
                for &(px, py) in &pts {
                    for dy in -3i64..=3 {
                        for dx in -3i64..=3 {
                            let (x, y) = (px as i64 + dx, py as i64 + dy);
                            if x >= 0 && y >= 0 {
                                img.set(x as usize, y as usize, c);
                            }
                        }
                    }
                }
            }
            // Legend entry.
            let ly = TOP + 10 + 18 * k;
            let lx = LEFT + pw as usize + 20;
            line(&mut img, (lx as f64, ly as f64 + 3.0), (lx as f64 + 22.0, ly as f64 + 3.0), c, 3);
            text(&mut img, &s.name, lx + 30, ly, INK);
        }
        // Labels.
        let tw = text_width(&self.title, 2);
        text_scaled(&mut img, &self.title, (W.saturating_sub(tw)) / 2, 14, 2);
        let xl = text_width(&self.x_label, 1);
        text(&mut img, &self.x_label, LEFT + (pw as usize).saturating_sub(xl) / 2, H - 24, INK);
        text(&mut img, &self.y_label, 8, TOP - 16, INK);
        img
    }
}

fn text_scaled(img: &mut MapImage, s: &str, x: usize, y: usize, scale: usize) {
    draw_text(s, x, y, scale, |px, py| img.set(px, py, INK));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_draws_its_lines_inside_the_plot_and_ticks_are_round() {
        assert_eq!(tick_step(1.0, 5.0), 0.2);
        assert_eq!(tick_step(180.0, 6.0), 20.0);
        assert_eq!(tick_step(3.0, 6.0), 0.5);
        let chart = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x: (0.0, 1.0),
            y: (0.0, 1.0),
            series: vec![Series { name: "a".into(), points: vec![(0.0, 0.0), (1.0, 1.0)], markers: true }],
            x_marks: vec![],
            x_ticks: vec![],
        };
        let img = chart.draw();
        assert_eq!((img.width, img.height), (W, H));
        // The diagonal passes through the plot's centre in the first series colour.
        let (cx, cy) = (LEFT + (W - LEFT - RIGHT) / 2, TOP + (H - TOP - BOTTOM) / 2);
        let near = (0..5)
            .any(|d| img.pixel(cx + d, cy) == Some(PALETTE[0]) || img.pixel(cx - d, cy) == Some(PALETTE[0]));
        assert!(near, "the line misses the centre");
    }
}
