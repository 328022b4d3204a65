//! One module per subcommand.

pub mod perf;
pub mod record;
pub mod render;
pub mod scene;
