//! numpy in and out: arguments are taken as anything `numpy.asarray(x, float)` accepts
//! (float64 arrays without a copy), checked for shape and finiteness with a message that
//! names the argument; results are new float64 arrays.

use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors;

/// A 1-D array argument as a float64 array (no copy when it is one), or a ValueError
/// that names the argument and says what was given.
pub fn arg1<'py>(name: &str, x: &Bound<'py, PyAny>) -> PyResult<PyArrayLike1<'py, f64, AllowTypeChange>> {
    x.extract().map_err(|_| {
        errors::value(format!(
            "{name}: expected a 1-D array of numbers, got {}",
            describe(x)
        ))
    })
}

/// A 2-D array argument as a float64 array, or a ValueError naming it.
pub fn arg2<'py>(name: &str, x: &Bound<'py, PyAny>) -> PyResult<PyArrayLike2<'py, f64, AllowTypeChange>> {
    x.extract().map_err(|_| {
        errors::value(format!(
            "{name}: expected a 2-D array of numbers, got {}",
            describe(x)
        ))
    })
}

/// What an argument is, for a message: its shape and dtype if numpy makes an array of
/// it, else its type.
fn describe(x: &Bound<'_, PyAny>) -> String {
    let shape = x
        .getattr("shape")
        .ok()
        .and_then(|s| s.str().ok().map(|s| s.to_string()));
    let dtype = x
        .getattr("dtype")
        .ok()
        .and_then(|s| s.str().ok().map(|s| s.to_string()));
    match (shape, dtype) {
        (Some(s), Some(d)) => format!("an array of shape {s} and dtype {d}"),
        _ => format!(
            "a {}",
            x.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "value".into())
        ),
    }
}

/// Copies a 1-D array argument of length `n` into `out` (any strides), refusing NaN and
/// infinities.
pub fn read_vector(
    name: &str,
    x: &PyArrayLike1<'_, f64, AllowTypeChange>,
    n: usize,
    out: &mut [f64],
) -> PyResult<()> {
    let view = x.as_array();
    if view.len() != n {
        return Err(errors::value(format!(
            "{name} has {} entries, expected {n}",
            view.len()
        )));
    }
    for (i, (o, v)) in out.iter_mut().zip(view.iter()).enumerate() {
        if !v.is_finite() {
            return Err(errors::value(format!("{name}[{i}] = {v} is not finite")));
        }
        *o = *v;
    }
    Ok(())
}

/// A 1-D array argument of length `n` as a Vec (finite).
pub fn vector(name: &str, x: &PyArrayLike1<'_, f64, AllowTypeChange>, n: usize) -> PyResult<Vec<f64>> {
    let mut out = vec![0.0; n];
    read_vector(name, x, n, &mut out)?;
    Ok(out)
}

/// A 1-D array argument of any length as a Vec (finite).
pub fn any_vector(name: &str, x: &PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Vec<f64>> {
    let n = x.as_array().len();
    vector(name, x, n)
}

/// A 2-D array argument with `cols` columns (None: any) as rows (finite); a 1-D array of
/// length `cols` is one row.
pub fn rows(
    name: &str,
    x: &PyArrayLike2<'_, f64, AllowTypeChange>,
    cols: Option<usize>,
) -> PyResult<Vec<Vec<f64>>> {
    let view = x.as_array();
    let (r, c) = view.dim();
    if let Some(cols) = cols
        && c != cols
    {
        return Err(errors::value(format!(
            "{name} has shape ({r}, {c}), expected (n, {cols})"
        )));
    }
    let mut out = Vec::with_capacity(r);
    for (i, row) in view.rows().into_iter().enumerate() {
        let mut v = Vec::with_capacity(c);
        for (j, x) in row.iter().enumerate() {
            if !x.is_finite() {
                return Err(errors::value(format!("{name}[{i}, {j}] = {x} is not finite")));
            }
            v.push(*x);
        }
        out.push(v);
    }
    Ok(out)
}

/// A new 1-D array.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new (rows × cols) array from row-major data.
pub fn array2<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, data)
        .reshape([rows, cols])
        .map_err(|e| errors::value(format!("reshaping to ({rows}, {cols}): {e}")))
}

/// A writable output array of length `n` (C-contiguous float64), for `out=` arguments.
pub fn check_out(out: &Bound<'_, PyArray1<f64>>, n: usize) -> PyResult<()> {
    if out.len() != n {
        return Err(errors::value(format!(
            "out has {} entries, expected {n}",
            out.len()
        )));
    }
    if !out.is_contiguous() {
        return Err(errors::value("out must be a contiguous float64 array"));
    }
    Ok(())
}

/// A column-major nalgebra matrix as a (rows × cols) array.
pub fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (r, c) = m.shape();
    let data: Vec<f64> = (0..r).flat_map(|i| (0..c).map(move |j| m[(i, j)])).collect();
    array2(py, data, r, c)
}
