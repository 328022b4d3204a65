//! Values across the boundary: observations as dicts of NumPy arrays (moved, not copied, on the
//! way out), poses as `(x, z, yaw)` tuples, actions by name, and serde values (episode results,
//! events, `results.json`) as plain Python objects.

use crate::error::{IntoPy, value};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tlo2m_core::{Action, Se2};
use tlo2m_sequence::Observation;

/// `(x, z, yaw)`: metres along world X and Z, radians about +Y (0 faces −Z, positive turns left).
pub type Pose = (f64, f64, f64);

/// A pose from its tuple, refusing non-finite values.
pub fn se2(p: Pose) -> PyResult<Se2> {
    let pose = Se2::new(p.0, p.1, p.2);
    if pose.is_finite() { Ok(pose) } else { Err(value(format!("pose {p:?} is not finite"))) }
}

/// A pose as its tuple.
pub fn pose(p: Se2) -> Pose {
    (p.x, p.z, p.yaw)
}

/// An action by name (`move_forward`, `turn_left`, `turn_right`, `stop`).
pub fn action(name: &str) -> PyResult<Action> {
    Action::from_name(name).ok_or_else(|| {
        value(format!("no action {name:?}: expected one of move_forward, turn_left, turn_right, stop"))
    })
}

/// An observation as `{"rgb": (H, W, 3) uint8, "depth": (H, W) float32 metres along the ray
/// (0: no return), "semantic": (H, W) uint8 class ids (0 none, 1–14)}`.
pub fn observation_dict<'py>(py: Python<'py>, obs: Observation) -> PyResult<Bound<'py, PyDict>> {
    let (h, w) = (obs.height, obs.width);
    let d = PyDict::new(py);
    d.set_item("rgb", image(py, h, w, 3, obs.rgb)?)?;
    d.set_item("depth", image(py, h, w, 1, obs.depth_m)?)?;
    d.set_item("semantic", image(py, h, w, 1, obs.semantic)?)?;
    Ok(d)
}

/// The array `key` of `obs`, of `T`'s dtype and the given shape.
fn array<T: numpy::Element + Copy>(
    obs: &Bound<'_, PyDict>,
    key: &str,
    dtype: &str,
    shape: &[usize],
) -> PyResult<Vec<T>> {
    let item = obs.get_item(key)?.ok_or_else(|| value(format!("the observation has no {key:?}")))?;
    let arr: PyReadonlyArrayDyn<'_, T> = item
        .extract()
        .map_err(|_| value(format!("observation[{key:?}]: expected a NumPy array of {dtype}")))?;
    if arr.shape() != shape {
        return Err(value(format!("observation[{key:?}] has shape {:?}, expected {shape:?}", arr.shape())));
    }
    Ok(match arr.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => arr.as_array().iter().copied().collect(),
    })
}

/// An observation from its dict (as [`observation_dict`] writes it); depth must be finite and
/// non-negative.
pub fn observation_from(obs: &Bound<'_, PyDict>) -> PyResult<Observation> {
    let depth = obs.get_item("depth")?.ok_or_else(|| value("the observation has no \"depth\""))?;
    let shape: Vec<usize> = depth.getattr("shape")?.extract()?;
    let [h, w] = shape[..] else {
        return Err(value(format!("observation[\"depth\"] has shape {shape:?}, expected (H, W)")));
    };
    let depth_m: Vec<f32> = array(obs, "depth", "float32", &[h, w])?;
    if let Some(bad) = depth_m.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
        return Err(value(format!(
            "observation[\"depth\"] holds {bad}: depths are metres, finite and non-negative (0: no return)"
        )));
    }
    Ok(Observation {
        width: w,
        height: h,
        rgb: array(obs, "rgb", "uint8", &[h, w, 3])?,
        depth_m,
        semantic: array(obs, "semantic", "uint8", &[h, w])?,
    })
}

/// A serde value as Python objects (dicts, lists, floats, ints, strings, `None`).
pub fn to_object<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_bound_py_any(py)?,
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_bound_py_any(py)?,
            (None, Some(i)) => i.into_bound_py_any(py)?,
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)?,
        },
        Value::String(s) => s.into_bound_py_any(py)?,
        Value::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(to_object(py, x)?)?;
            }
            list.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_object(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A Python dict (or any JSON-like object) as a serde value of `T`, through the `json` module;
/// `what` names it in the error.
pub fn from_object<T: serde::de::DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let json: String = obj.py().import("json")?.call_method1("dumps", (obj,))?.extract()?;
    serde_json::from_str(&json).map_err(|e| value(format!("{what}: {e}")))
}

/// An image of `h × w` pixels of `channels` values each (1: `(H, W)`, else `(H, W, C)`) as a
/// NumPy array that takes over `data`.
pub fn image<'py, T: numpy::Element>(
    py: Python<'py>,
    h: usize,
    w: usize,
    channels: usize,
    data: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    if channels == 1 {
        Ok(Array2::from_shape_vec((h, w), data).input()?.into_pyarray(py).into_any())
    } else {
        Ok(Array3::from_shape_vec((h, w, channels), data).input()?.into_pyarray(py).into_any())
    }
}

/// Any serializable value as Python objects.
pub fn serialized<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    to_object(py, &serde_json::to_value(v).run()?)
}
