//! Integration tests of tlo2m-learn: eq. 1, the metrics, the dataset shards, the networks'
//! shapes, seeding, the weights files and their errors, and tiny training runs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod data;
mod models;
mod training;
