//! Integration tests of tlo2m-matching: the FFT matcher against the direct reference, pose
//! recovery on synthetic maps, weights, empty channels, confidence and input errors.

// Helpers outside `#[test]` functions unwrap too; clippy's `allow-unwrap-in-tests` covers only
// the test functions themselves.
#![allow(clippy::unwrap_used)]

mod batch;
mod common;
mod confidence;
mod errors;
mod oracle;
mod recovery;
mod transforms;
mod weights;
