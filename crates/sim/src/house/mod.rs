//! Procedural houses (being written).
