//! An observation as pictures a person can look at: the class masks over a dimmed grey copy of
//! the RGB image, and the depth as brightness (near bright, far dark, no return black).

use crate::error::Result;
use crate::io::{write_png_gray8, write_png_rgb8, write_png_u16};
use crate::observation::{Observation, depth_mm_from_m};
use std::path::Path;
use tlo2m_core::ObjectClass;

impl Observation {
    /// Class colours over a dimmed grey version of the RGB image, 3 bytes per pixel.
    pub fn class_overlay(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.rgb.len());
        for (&c, px) in self.semantic.iter().zip(self.rgb.chunks_exact(3)) {
            match ObjectClass::from_id(c) {
                Some(class) => out.extend_from_slice(&class.color()),
                None => {
                    let g = (px[0] as u32 + px[1] as u32 + px[2] as u32) / 3;
                    let v = (60 + g / 3) as u8;
                    out.extend_from_slice(&[v, v, v]);
                }
            }
        }
        out
    }

    /// Depth as an 8-bit picture: near bright, `max_depth_m` and beyond dark, no return black.
    pub fn depth_preview(&self, max_depth_m: f32) -> Vec<u8> {
        self.depth_m
            .iter()
            .map(|&d| {
                if d > 0.0 {
                    (255.0 * (1.0 - (d / max_depth_m).clamp(0.0, 1.0)).powf(1.5)).max(16.0) as u8
                } else {
                    0
                }
            })
            .collect()
    }

    /// Writes the observation into `dir` as `rgb.png`, `depth.png` (16-bit millimetres, 0 = no
    /// return), `semantic.png` (class ids), `semantic_color.png` ([`Self::class_overlay`]) and
    /// `depth_preview.png` ([`Self::depth_preview`]). Each file is written atomically.
    pub fn write_pngs(&self, dir: &Path, max_depth_m: f32) -> Result<()> {
        let (w, h) = (self.width, self.height);
        write_png_rgb8(&dir.join("rgb.png"), w, h, &self.rgb)?;
        let mm: Vec<u16> = self.depth_m.iter().map(|&d| depth_mm_from_m(d)).collect();
        write_png_u16(&dir.join("depth.png"), w, h, &mm)?;
        write_png_gray8(&dir.join("semantic.png"), w, h, &self.semantic)?;
        write_png_rgb8(&dir.join("semantic_color.png"), w, h, &self.class_overlay())?;
        write_png_gray8(&dir.join("depth_preview.png"), w, h, &self.depth_preview(max_depth_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_take_their_colour_and_depth_fades_with_distance() {
        let mut obs = Observation::blank(3, 1);
        obs.rgb = vec![90, 90, 90, 0, 0, 0, 255, 255, 255];
        obs.semantic = vec![0, 1, 0];
        obs.depth_m = vec![0.0, 1.0, 20.0];
        let overlay = obs.class_overlay();
        assert_eq!(&overlay[..3], &[90, 90, 90]);
        assert_eq!(&overlay[3..6], &ObjectClass::Chair.color());
        assert_eq!(&overlay[6..], &[145, 145, 145]);
        let depth = obs.depth_preview(10.0);
        assert_eq!(depth[0], 0);
        assert!(depth[1] > 200 && depth[2] == 16, "{depth:?}");
    }
}
