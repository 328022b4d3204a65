//! Integration tests of the simulator on the built-in houses.

mod episodes;
mod houses;
mod import_render;
