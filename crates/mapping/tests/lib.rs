//! Integration tests of the O2M on synthetic scenes and rendered houses.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests fail loudly

mod common;
mod fusion;
mod house;
mod pinhole;
mod synthetic;
mod tum;
