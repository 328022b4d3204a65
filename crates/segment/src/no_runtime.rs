//! `Segmenter` in a build without the `onnx` feature: the same API, but no model can be opened,
//! so a front end calls it the same way in both builds and reports one clear error.

use crate::decode::{SegmentConfig, Segmentation};
use crate::error::{Result, SegmentError};
use std::path::Path;

/// A YOLOv8-seg ONNX model ready to run on images. This build has no ONNX runtime:
/// [`Segmenter::open`] always fails, naming the model and the feature that would run it, so the
/// type has no values.
#[derive(Debug)]
pub struct Segmenter {
    never: Never,
}

#[derive(Debug)]
enum Never {}

impl Segmenter {
    /// Refuses `model`: this build of `tlo2m-segment` was made without its `onnx` feature.
    pub fn open(model: &Path, config: SegmentConfig) -> Result<Self> {
        config.validate()?;
        Err(SegmentError::NoRuntime { model: model.to_path_buf() })
    }

    /// The model file.
    pub fn model(&self) -> &Path {
        match self.never {}
    }

    /// Segments an sRGB image; never reached, since no segmenter can be opened.
    pub fn segment(&self, _width: usize, _height: usize, _rgb: &[u8]) -> Result<Segmentation> {
        match self.never {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_names_the_model_and_the_feature() {
        let e = Segmenter::open(Path::new("yolov8n-seg.onnx"), SegmentConfig::default()).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("yolov8n-seg.onnx") && text.contains("--features onnx"), "{text}");
    }
}
