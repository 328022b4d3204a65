//! Object masks for tlo2m from a real instance-segmentation model.
//!
//! The paper ran Mask R-CNN on the RGB to get the object classes of its O2M; a user with a real
//! camera brings a model instead. This crate reads the common export of one, YOLOv8-seg
//! (Ultralytics, `yolo export model=yolov8n-seg.pt format=onnx`), and turns its outputs into the
//! per-pixel class ids (0 none, 1..=14, docs/protocol.md, "Sensor") that the mapping crate's pinhole and
//! panorama paths take.
//!
//! - [`segment_from_outputs`] decodes the two output tensors (boxes, class scores and mask
//!   coefficients; mask prototypes) into a [`Segmentation`]: pure Rust, always built, so that the
//!   decoding is tested without a runtime. [`SegmentConfig`] holds the thresholds (Ultralytics'
//!   defaults), [`ClassMap`] the model's classes as ours (COCO by default).
//! - [`Letterbox`] fits an image into the model's input and maps points back.
//! - [`Segmenter`] runs a model file with tract, pure Rust, in a build with the `onnx` feature;
//!   without it the type is still there and its `open` says which feature would run the model.
//!
//! ```
//! use std::path::Path;
//! use tlo2m_segment::{Letterbox, OutputTensor, SegmentConfig, YoloSegOutputs, segment_from_outputs};
//!
//! // One anchor of a model with 80 COCO classes and one 2 × 2 mask prototype: a chair (COCO 56)
//! // on the whole 8 × 8 input, whose mask is the prototype's left column.
//! let mut det = vec![0.0f32; 4 + 80 + 1];
//! det[..4].copy_from_slice(&[4.0, 4.0, 8.0, 8.0]);
//! det[4 + 56] = 0.9;
//! det[4 + 80] = 10.0;
//! let protos = [1.0f32, -1.0, 1.0, -1.0];
//! let outputs = YoloSegOutputs {
//!     model: Path::new("model.onnx"),
//!     detections: OutputTensor { name: "output0", shape: &[1, 85, 1], data: &det },
//!     protos: OutputTensor { name: "output1", shape: &[1, 1, 2, 2], data: &protos },
//! };
//! let seg = segment_from_outputs(&outputs, &Letterbox::new(8, 8, 8, 8)?, &SegmentConfig::default())?;
//! assert_eq!(seg.instances.len(), 1);
//! assert_eq!(&seg.class_ids[..8], &[1, 1, 1, 1, 0, 0, 0, 0]); // chair is class 1
//! # Ok::<(), tlo2m_segment::SegmentError>(())
//! ```

#![deny(missing_docs)]

mod classes;
mod decode;
mod error;
mod letterbox;
#[cfg(not(feature = "onnx"))]
mod no_runtime;
#[cfg(feature = "onnx")]
mod onnx;

pub use classes::{COCO_CLASSES, ClassMap};
pub use decode::{
    BOX_VALUES, DEFAULT_CONFIDENCE, DEFAULT_IOU, DEFAULT_MASK_THRESHOLD, DEFAULT_MAX_DETECTIONS, Instance,
    OutputTensor, PixelBox, SegmentConfig, Segmentation, YoloSegOutputs, segment_from_outputs,
};
pub use error::{Result, SegmentError};
pub use letterbox::{Letterbox, PAD_GREY};
#[cfg(not(feature = "onnx"))]
pub use no_runtime::Segmenter;
#[cfg(feature = "onnx")]
pub use onnx::{DEFAULT_INPUT_SIZE, Segmenter};
