//! Library results (serde) as Python objects: through JSON text and Python's `json`
//! module, so dicts, lists, floats and None come out exactly as `summary.json` holds them.

use pyo3::prelude::*;

/// `value` as the Python object `json.loads` makes of it.
pub fn to_python<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(crate::errors::run)?;
    py.import("json")?.call_method1("loads", (text,))
}
