//! A Fig. 1-style picture of an O2M: occupancy in grey, free space white, unknown pale, each cell
//! where a class is likely in that class's colour, the map's reference pose as a red arrow, and a
//! legend naming what is drawn (with the embedded [`font`](crate::font)).
//!
//! The map is drawn as the agent sees it from above: row 0 (ahead, −Z) at the top, column 0 (left,
//! −X) on the left. Write the result with `tlo2m_sequence::write_png_rgb8`.

use crate::font::{GLYPH_HEIGHT, draw_text, text_width};
use crate::o2m::{Channel, O2m, most_likely_class_at, probability_from_log_odds};
use tlo2m_core::ObjectClass;

/// Colour of cells never seen.
pub const UNKNOWN_COLOR: [u8; 3] = [214, 222, 235];
/// Colour of free cells.
pub const FREE_COLOR: [u8; 3] = [255, 255, 255];
/// Colour of a barely occupied cell (p just above ½); certain cells fade to [`OCCUPIED_COLOR`].
pub const OCCUPIED_LIGHT_COLOR: [u8; 3] = [170, 170, 170];
/// Colour of a certainly occupied cell.
pub const OCCUPIED_COLOR: [u8; 3] = [60, 60, 60];
/// Colour of the reference-pose marker.
pub const AGENT_COLOR: [u8; 3] = [220, 20, 20];
/// Colour of legend text and swatch borders.
const INK: [u8; 3] = [20, 20, 20];
/// Legend background.
const PAPER: [u8; 3] = [255, 255, 255];
/// Radius of the reference-pose marker, metres (the agent's cylinder is 0.18 m).
const AGENT_MARKER_M: f64 = 0.15;

/// An 8-bit sRGB image, row-major, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

impl MapImage {
    /// An image filled with one colour.
    pub fn filled(width: usize, height: usize, color: [u8; 3]) -> Self {
        Self { width, height, rgb: color.repeat(width * height) }
    }

    /// The colour at (x, y), `None` outside.
    pub fn pixel(&self, x: usize, y: usize) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y * self.width + x);
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }

    /// Sets (x, y); pixels outside are ignored.
    pub fn set(&mut self, x: usize, y: usize, color: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = 3 * (y * self.width + x);
            self.rgb[i..i + 3].copy_from_slice(&color);
        }
    }

    fn fill_rect(&mut self, x0: usize, y0: usize, w: usize, h: usize, color: [u8; 3]) {
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                self.set(x, y, color);
            }
        }
    }
}

fn lerp(a: [u8; 3], b: [u8; 3], t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    std::array::from_fn(|k| (a[k] as f32 + (b[k] as f32 - a[k] as f32) * t).round() as u8)
}

/// The colour of flat cell `i` of `map`.
fn cell_color(map: &O2m, i: usize) -> [u8; 3] {
    let n = map.grid().len();
    if let Some(class) = most_likely_class_at(map.log_odds(), n, i) {
        return class.color();
    }
    let l = map.plane(Channel::Occupancy)[i];
    if l > 0.0 {
        lerp(OCCUPIED_LIGHT_COLOR, OCCUPIED_COLOR, 2.0 * probability_from_log_odds(l) - 1.0)
    } else if l < 0.0 {
        FREE_COLOR
    } else {
        UNKNOWN_COLOR
    }
}

/// A point in a map's body frame, metres.
pub type MapPoint = (f64, f64);

/// Marks drawn over a map by [`o2m_image_with`], positions in the map's body-frame metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// Draw the reference-pose marker at the map's origin (and list it in the legend).
    pub origin_marker: bool,
    /// Segments `(from, to, colour)`, one pixel wide.
    pub lines: Vec<(MapPoint, MapPoint, [u8; 3])>,
    /// Filled discs `(centre, radius in metres, colour)`.
    pub dots: Vec<(MapPoint, f64, [u8; 3])>,
    /// Extra legend entries after the map's own.
    pub legend: Vec<(String, [u8; 3])>,
}

/// The most pixels per cell a map image takes (a 256² map is then 8,192 pixels wide).
pub const MAX_PX_PER_CELL: usize = 32;

/// Draws `map` with `px_per_cell × px_per_cell` pixels per cell (1 to [`MAX_PX_PER_CELL`]:
/// clamped) and a legend to its
/// right listing occupied, free, unknown, the reference pose and every class that is the most
/// likely class of some cell, each with its swatch and name.
pub fn o2m_image(map: &O2m, px_per_cell: usize) -> MapImage {
    o2m_image_with(map, px_per_cell, &Overlay { origin_marker: true, ..Overlay::default() })
}

/// [`o2m_image`] with an overlay (e.g. the nodes and edges of a TLO2M over the fused map of its
/// path, the paper's Fig. 1 left).
pub fn o2m_image_with(map: &O2m, px_per_cell: usize, overlay: &Overlay) -> MapImage {
    let s = px_per_cell.clamp(1, MAX_PX_PER_CELL);
    let g = *map.grid();
    let (mw, mh) = (g.width * s, g.height * s);
    let n = g.len();
    let mut present = [false; tlo2m_core::NUM_CLASSES];
    for i in 0..n {
        if let Some(c) = most_likely_class_at(map.log_odds(), n, i) {
            present[c.index()] = true;
        }
    }
    let mut entries: Vec<(&str, [u8; 3])> =
        vec![("occupied", OCCUPIED_COLOR), ("free", FREE_COLOR), ("unknown", UNKNOWN_COLOR)];
    if overlay.origin_marker {
        entries.push(("agent", AGENT_COLOR));
    }
    entries.extend(overlay.legend.iter().map(|(t, c)| (t.as_str(), *c)));
    entries
        .extend(ObjectClass::ALL.into_iter().filter(|c| present[c.index()]).map(|c| (c.name(), c.color())));

    let ts = if mh >= 320 { 2 } else { 1 };
    let (pad, swatch, line) = (4 * ts, GLYPH_HEIGHT * ts + 2, (GLYPH_HEIGHT + 4) * ts + 2);
    let text_w = entries.iter().map(|(t, _)| text_width(t, ts)).max().unwrap_or(0);
    let legend_w = pad + swatch + pad + text_w + pad;
    let legend_h = pad + entries.len() * line + pad;
    let mut img = MapImage::filled(mw + legend_w, mh.max(legend_h), PAPER);

    for r in 0..g.height {
        for c in 0..g.width {
            img.fill_rect(c * s, r * s, s, s, cell_color(map, r * g.width + c));
        }
    }
    if overlay.origin_marker {
        draw_agent(
            &mut img,
            mw / 2,
            mh / 2,
            ((AGENT_MARKER_M / g.cell_m()) * s as f64).round().max(3.0) as usize,
        );
    }
    // Body-frame metres to pixels (cell coordinates scaled; the map's extent only).
    let px = |p: (f64, f64)| {
        let (u, v) = g.cell_coords(p.0, p.1);
        (u * s as f64, v * s as f64)
    };
    let inside = |x: f64, y: f64| x >= 0.0 && y >= 0.0 && x < mw as f64 && y < mh as f64;
    for &(a, b, color) in &overlay.lines {
        // Clipped to the canvas first, so that a far (or wrong) point costs no more steps than
        // the canvas has pixels.
        let Some((pa, pb)) = clip_segment(px(a), px(b), mw as f64, mh as f64) else { continue };
        let steps = ((pb.0 - pa.0).abs().max((pb.1 - pa.1).abs()).ceil() as usize).max(1);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let (x, y) = (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1));
            if inside(x, y) {
                img.set(x as usize, y as usize, color);
            }
        }
    }
    for &(c, radius_m, color) in &overlay.dots {
        let (cx, cy) = px(c);
        let r = (radius_m / g.cell_m() * s as f64).max(1.5);
        let (x0, x1) = ((cx - r).floor().max(0.0) as usize, (cx + r).ceil().max(0.0) as usize);
        let (y0, y1) = ((cy - r).floor().max(0.0) as usize, (cy + r).ceil().max(0.0) as usize);
        for y in y0..=y1.min(mh.saturating_sub(1)) {
            for x in x0..=x1.min(mw.saturating_sub(1)) {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    img.set(x, y, color);
                }
            }
        }
    }

    for (k, (name, color)) in entries.iter().enumerate() {
        let (x, y) = (mw + pad, pad + k * line);
        img.fill_rect(x, y, swatch, swatch, INK);
        img.fill_rect(x + 1, y + 1, swatch - 2, swatch - 2, *color);
        draw_text(name, x + swatch + pad, y + 1, ts, |px, py| img.set(px, py, INK));
    }
    img
}

/// The part of the segment `a`–`b` inside `[0, w] × [0, h]` (Liang–Barsky); `None` when none
/// of it is, or a point is not finite.
fn clip_segment(a: (f64, f64), b: (f64, f64), w: f64, h: f64) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0), (dx, w - a.0), (-dy, a.1), (dy, h - a.1)] {
        if !(p.is_finite() && q.is_finite()) {
            return None;
        }
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// A filled triangle pointing up (ahead, −Z) centred on (cx, cy), `radius` pixels tall each way.
fn draw_agent(img: &mut MapImage, cx: usize, cy: usize, radius: usize) {
    for dy in 0..=2 * radius {
        let y = (cy + dy).checked_sub(radius);
        let half = dy / 2;
        for x in cx.saturating_sub(half)..=cx + half {
            if let Some(y) = y {
                img.set(x, y, AGENT_COLOR);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::O2mConfig;
    use tlo2m_core::LocalGrid;

    #[test]
    fn colours_legend_and_marker() {
        let cfg = O2mConfig { grid: LocalGrid::new(20, 10, 0.05), ..O2mConfig::default() };
        let n = cfg.grid.len();
        let mut l = vec![0f32; crate::o2m::NUM_CHANNELS * n];
        l[0] = 2.0; // (0, 0) occupied
        l[1] = -1.0; // (1, 0) free
        l[2] = 1.0; // (2, 0) occupied and a chair
        l[(1 + ObjectClass::Chair.index()) * n + 2] = 1.0;
        let map = O2m::from_log_odds(cfg, l).unwrap();
        let img = o2m_image(&map, 3);
        assert_eq!(img.rgb.len(), 3 * img.width * img.height);
        assert!(img.width > 60 && img.height >= 30);
        assert_eq!(
            img.pixel(1, 1),
            Some(lerp(OCCUPIED_LIGHT_COLOR, OCCUPIED_COLOR, 2.0 * probability_from_log_odds(2.0) - 1.0))
        );
        assert_eq!(img.pixel(4, 1), Some(FREE_COLOR));
        assert_eq!(img.pixel(7, 1), Some(ObjectClass::Chair.color()));
        assert_eq!(img.pixel(10, 25), Some(UNKNOWN_COLOR));
        assert_eq!(img.pixel(30, 15), Some(AGENT_COLOR));
        // The legend lists the chair: its swatch colour appears right of the map.
        let legend_has =
            |c: [u8; 3]| (60..img.width).any(|x| (0..img.height).any(|y| img.pixel(x, y) == Some(c)));
        assert!(legend_has(ObjectClass::Chair.color()));
        assert!(!legend_has(ObjectClass::Vase.color()));
        assert!(legend_has(INK));
    }

    #[test]
    fn segments_are_clipped_to_the_canvas() {
        assert_eq!(clip_segment((1.0, 1.0), (3.0, 2.0), 10.0, 10.0), Some(((1.0, 1.0), (3.0, 2.0))));
        assert_eq!(clip_segment((-10.0, 5.0), (20.0, 5.0), 10.0, 10.0), Some(((0.0, 5.0), (10.0, 5.0))));
        assert_eq!(clip_segment((-5.0, -5.0), (-1.0, 20.0), 10.0, 10.0), None);
        assert_eq!(clip_segment((0.0, 0.0), (f64::NAN, 1.0), 10.0, 10.0), None);
        let ((x0, y0), (x1, y1)) = clip_segment((5.0, 5.0), (5.0e12, 5.0), 10.0, 10.0).unwrap();
        assert_eq!((x0, y0, x1, y1), (5.0, 5.0, 10.0, 5.0));
    }

    #[test]
    fn overlay_draws_dots_lines_and_legend_without_the_origin_marker() {
        let cfg = O2mConfig { grid: LocalGrid::new(40, 40, 0.05), ..O2mConfig::default() };
        let map = O2m::new(cfg).unwrap();
        let cyan = [0, 200, 220];
        let ov = Overlay {
            origin_marker: false,
            lines: vec![((-0.5, 0.5), (0.5, 0.5), [0, 0, 255])],
            dots: vec![((0.5, -0.5), 0.1, cyan)],
            legend: vec![("node".into(), cyan)],
        };
        let img = o2m_image_with(&map, 2, &ov);
        // (0.5, -0.5) m is cell (30, 10): pixel (61, 21) at 2 px per cell.
        assert_eq!(img.pixel(61, 21), Some(cyan));
        // The line at z = 0.5 m runs along pixel row 60 from x 20 to 60.
        assert_eq!(img.pixel(40, 60), Some([0, 0, 255]));
        assert_eq!(img.pixel(40, 40), Some(UNKNOWN_COLOR), "no agent marker at the origin");
        let legend_has =
            |c: [u8; 3]| (80..img.width).any(|x| (0..img.height).any(|y| img.pixel(x, y) == Some(c)));
        assert!(legend_has(cyan) && !legend_has(AGENT_COLOR));
    }
}
