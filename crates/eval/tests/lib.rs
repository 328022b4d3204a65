//! Integration tests of the evaluations: homing episodes in a small simulated scene.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod faults;
mod homing;
mod rig;
