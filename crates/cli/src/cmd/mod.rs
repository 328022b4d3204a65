//! One module per subcommand.

pub mod bench;
pub mod dataset;
pub mod eval;
pub mod export_tum;
pub mod home;
pub mod map;
pub mod o2m;
pub mod perf;
pub mod record;
pub mod render;
pub mod scene;
pub mod train;
