//! The crate's one error type.

use std::path::PathBuf;

/// Errors of segmentation: a model whose outputs do not have the YOLOv8-seg layout, an image
/// that does not fit, a bad setting. Each names the model file and, where there is one, the
/// output involved.
#[derive(Debug, thiserror::Error)]
pub enum SegmentError {
    /// An output of the model does not have the shape or values the YOLOv8-seg layout needs.
    #[error("{}: output {output}: {message}", model.display())]
    Output {
        /// The model file.
        model: PathBuf,
        /// The output's name (`output0`, `output1` in an Ultralytics export).
        output: String,
        /// What is wrong, with the shape found and the shape expected.
        message: String,
    },
    /// The model as a whole does not fit: wrong number of inputs or outputs, or an input that is
    /// not an image.
    #[error("{}: {message}", model.display())]
    Model {
        /// The model file.
        model: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The ONNX runtime could not read, prepare or run the model.
    #[error("{}: {stage}: {message}", model.display())]
    Runtime {
        /// The model file.
        model: PathBuf,
        /// What was being done (`reading the model`, `running`, …).
        stage: &'static str,
        /// The runtime's message, with its causes.
        message: String,
    },
    /// This build cannot run ONNX models: `tlo2m-segment` was built without its `onnx` feature.
    #[error(
        "{}: this build cannot run ONNX models (tlo2m-segment without its `onnx` feature); rebuild with it \
         (`cargo build --release -p tlo2m-cli --features onnx`), or run the model elsewhere and pass its masks as PNGs",
        model.display()
    )]
    NoRuntime {
        /// The model file.
        model: PathBuf,
    },
    /// An image handed to the segmenter does not match its stated size, or is empty.
    #[error("image of {width} × {height}: {message}")]
    Image {
        /// Stated width, pixels.
        width: usize,
        /// Stated height, pixels.
        height: usize,
        /// What is wrong.
        message: String,
    },
    /// A setting is out of its range.
    #[error("segmentation setting {name} = {value}: {message}")]
    Config {
        /// The setting.
        name: &'static str,
        /// Its value, as written.
        value: String,
        /// The range it must be in.
        message: String,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, SegmentError>;
