//! Scene importers (being written).
