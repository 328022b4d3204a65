//! One panoramic observation.

/// One observation: row-major `height × width` images of one panorama.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// sRGB, 3 bytes per pixel.
    pub rgb: Vec<u8>,
    /// Range along each pixel's ray, metres; 0 = no return.
    pub depth_m: Vec<f32>,
    /// Class id per pixel: 0 none, 1..14.
    pub semantic: Vec<u8>,
}

impl Observation {
    /// A black observation with no returns and no classes.
    pub fn blank(width: usize, height: usize) -> Self {
        let n = width * height;
        Self { width, height, rgb: vec![0; 3 * n], depth_m: vec![0.0; n], semantic: vec![0; n] }
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for an observation without pixels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Metres to the millimetres stored in 16-bit depth PNGs (rounded, saturating; non-finite and
/// non-positive ranges become 0, "no return").
pub fn depth_mm_from_m(d: f32) -> u16 {
    if d.is_finite() && d > 0.0 { (d * 1000.0).round().min(u16::MAX as f32) as u16 } else { 0 }
}

/// Millimetres of a 16-bit depth PNG to metres.
pub fn depth_m_from_mm(mm: u16) -> f32 {
    mm as f32 / 1000.0
}
