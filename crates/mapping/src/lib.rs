//! Object occupancy maps (being written).
