//! One module per subcommand.

pub mod eval;
pub mod o2m;
pub mod perf;
pub mod record;
pub mod render;
pub mod scene;
