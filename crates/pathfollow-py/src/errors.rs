//! The library's errors as Python exceptions (`pathfollow.errors`), each carrying the
//! library's message — file:line:column and the key for a file, the segment for a path,
//! the joint for a model — so that a Python user reads what the command line prints.

use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyType;

/// An exception of class `class` (a name in `pathfollow.errors`) with `message`; a plain
/// RuntimeError if that module cannot be imported (a broken install).
pub fn raise(class: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| {
        let cls = py
            .import("pathfollow.errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
        match cls {
            Ok(cls) => PyErr::from_type(cls, message),
            Err(_) => PyRuntimeError::new_err(message),
        }
    })
}

/// A file, scenario or option problem (`pathfollow.errors.SpecError`, a ValueError).
pub fn spec(e: impl std::fmt::Display) -> PyErr {
    raise("SpecError", e.to_string())
}

/// A path that cannot be built or evaluated (`PathError`, a ValueError).
pub fn path(e: impl std::fmt::Display) -> PyErr {
    raise("PathError", e.to_string())
}

/// A URDF that cannot become a model (`UrdfError`, a ValueError).
pub fn urdf(e: impl std::fmt::Display) -> PyErr {
    raise("UrdfError", e.to_string())
}

/// A model evaluation that failed (`ModelError`, a ValueError).
pub fn model(e: impl std::fmt::Display) -> PyErr {
    raise("ModelError", e.to_string())
}

/// A run that failed (`RunError`, a RuntimeError).
pub fn run(e: impl std::fmt::Display) -> PyErr {
    raise("RunError", e.to_string())
}

/// Bad arguments: ValueError.
pub fn value(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The wrong kind of argument: TypeError.
pub fn type_error(message: impl Into<String>) -> PyErr {
    PyTypeError::new_err(message.into())
}

/// A file that is not there: FileNotFoundError, before the library tries to read it.
pub fn check_exists(file: &std::path::Path) -> PyResult<()> {
    if file.exists() {
        Ok(())
    } else {
        Err(PyFileNotFoundError::new_err(format!(
            "{}: no such file",
            file.display()
        )))
    }
}
