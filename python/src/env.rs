//! Gymnasium environment bindings (owned by the environment work; this is the placeholder).

use pyo3::prelude::*;

/// Adds the environment classes to the module.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
