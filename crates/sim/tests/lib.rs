//! Integration tests of the simulator on the built-in houses.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests fail loudly

mod change;
mod episodes;
mod houses;
mod import_render;
mod pinhole;
mod sh3d_examples;
mod traversal;
