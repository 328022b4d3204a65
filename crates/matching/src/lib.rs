//! Map matching (being written).
