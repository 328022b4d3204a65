//! Detector model (being written).
