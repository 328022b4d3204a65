//! `tlo2m._native`: the Python bindings of tlo2m, built by maturin into the `tlo2m` package
//! (`python/`, whose `__init__.py` re-exports them beside the pure-Python parts: the Gymnasium
//! environment and the Rerun logging). Each module wraps one concept of the libraries and adds
//! no logic of its own: the scenes and the simulator (`scene`), the memory (`memory`), the
//! homing agent (`homer`), the homing episode stepped from Python (`env`) and the benchmark
//! (`bench`).
//!
//! Conventions across the boundary (`convert`): images are NumPy arrays `(H, W)` or
//! `(H, W, 3)`, moved out of Rust without a copy; poses are `(x, z, yaw)` tuples in the world
//! frame of `tlo2m-core` (Y up, metres, yaw 0 faces −Z, positive turns left); actions are their
//! names. Errors become Python exceptions carrying the Rust message (`error`); the interpreter
//! is released while scenes load and render, the agent matches and plans, and the benchmark runs.

mod bench;
mod convert;
mod env;
mod error;
mod homer;
mod memory;
mod scene;
mod settings;

use pyo3::prelude::*;

/// `a ∘ b`: pose `b`, given in the frame of pose `a`, in the frame `a` is given in.
#[pyfunction]
fn compose(a: convert::Pose, b: convert::Pose) -> PyResult<convert::Pose> {
    Ok(convert::pose(convert::se2(a)?.compose(&convert::se2(b)?)))
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::Scene>()?;
    m.add_class::<scene::Robot>()?;
    m.add_class::<scene::Episode>()?;
    m.add_class::<memory::MemoryBuilder>()?;
    m.add_class::<memory::Memory>()?;
    m.add_class::<homer::Homer>()?;
    m.add_class::<env::HomingEnv>()?;
    m.add_function(wrap_pyfunction!(bench::bench, m)?)?;
    m.add_function(wrap_pyfunction!(bench::episode_seed, m)?)?;
    let methods: Vec<&str> = tlo2m_nav::Method::ALL.iter().map(|m| m.name()).collect();
    m.add("METHODS", methods)?;
    let classes: Vec<&str> = tlo2m_core::ObjectClass::ALL.iter().map(|c| c.name()).collect();
    m.add("CLASSES", classes)?;
    let colors: Vec<[u8; 3]> = tlo2m_core::ObjectClass::ALL.iter().map(|c| c.color()).collect();
    m.add("CLASS_COLORS", colors)?;
    m.add("MAP_FORMAT_VERSION", tlo2m_nav::MAP_FORMAT_VERSION)?;
    m.add_function(wrap_pyfunction!(compose, m)?)?;
    Ok(())
}
