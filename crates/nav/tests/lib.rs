//! Integration tests of the agent's side: Algorithm 1 with node maps, map files, replay.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod frames;
mod memory;
