//! numpy arrays in and out, with the checks that give clear errors.
//!
//! In: any array-like; an `ndarray` of the wrong dtype is a `TypeError`
//! (no silent conversion of a float32 or integer array), a wrong shape a
//! `ValueError`, both naming the argument. Rows are copied once, into the
//! `Vec` the Rust side owns. Out: the `Vec` a Rust call returned becomes
//! the array's buffer (`from_owned_array`), so results are not copied again.

use numpy::ndarray::Array2;
use numpy::{
    Element, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Vertex positions of either width.
pub(crate) enum Points {
    /// `(n, 2)`: a planar mesh.
    Planar(Vec<[f64; 2]>),
    /// `(n, 3)`: a surface in 3D.
    Spatial(Vec<[f64; 3]>),
}

impl Points {
    /// The positions with `z = 0` added to planar ones.
    pub(crate) fn into_3d(self) -> Vec<[f64; 3]> {
        match self {
            Points::Planar(p) => p.into_iter().map(|[x, y]| [x, y, 0.0]).collect(),
            Points::Spatial(p) => p,
        }
    }
}

/// `obj` as an ndarray: arrays as they are, anything else through `numpy.asarray`
/// (with `dtype` when given, so that lists of ints make float positions).
fn as_ndarray<'py>(
    obj: &Bound<'py, PyAny>,
    dtype: Option<&str>,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let a = match dtype {
        Some(d) => np.call_method1("asarray", (obj, d))?,
        None => np.call_method1("asarray", (obj,))?,
    };
    Ok(a.cast_into::<PyUntypedArray>()?)
}

fn shape_error(name: &str, want: &str, a: &Bound<'_, PyUntypedArray>) -> PyErr {
    PyValueError::new_err(format!(
        "{name} must have shape {want}, got {:?}",
        a.shape()
    ))
}

/// Rows of a 2D array with `N` columns, read in one pass.
fn rows<T: Element + Copy, const N: usize>(a: &Bound<'_, PyArray2<T>>) -> PyResult<Vec<[T; N]>> {
    let ro = a.try_readonly()?;
    let view = ro.as_array();
    // ndarray's slice exists for C order only (numpy's would also take
    // Fortran order, in column-major memory order).
    if let Some(flat) = view.as_slice() {
        return Ok(flat
            .chunks_exact(N)
            .map(|c| std::array::from_fn(|k| c[k]))
            .collect());
    }
    // Strided or Fortran-ordered input.
    Ok(view
        .rows()
        .into_iter()
        .map(|r| std::array::from_fn(|k| r[k]))
        .collect())
}

/// Float64 positions `(n, 2)` or `(n, 3)`.
pub(crate) fn points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Points> {
    let a = as_ndarray(obj, Some("float64"))?;
    let Ok(f) = a.cast::<PyArray2<f64>>() else {
        if a.ndim() != 2 {
            return Err(shape_error(name, "(n, 2) or (n, 3)", &a));
        }
        return Err(PyTypeError::new_err(format!(
            "{name} must be a float64 array, got dtype {}; convert with np.asarray({name}, dtype=np.float64)",
            a.dtype()
        )));
    };
    match a.shape()[1] {
        2 => Ok(Points::Planar(rows(f)?)),
        3 => Ok(Points::Spatial(rows(f)?)),
        _ => Err(shape_error(name, "(n, 2) or (n, 3)", &a)),
    }
}

/// Planar float64 positions: `(n, 2)`, or `(n, 3)` with every `z` exactly 0.
pub(crate) fn planar_points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 2]>> {
    match points(obj, name)? {
        Points::Planar(p) => Ok(p),
        Points::Spatial(p) => {
            if let Some(i) = p.iter().position(|q| q[2] != 0.0) {
                return Err(PyValueError::new_err(format!(
                    "{name} must be planar: row {i} has z = {} (give (n, 2) positions or z = 0)",
                    p[i][2]
                )));
            }
            Ok(p.into_iter().map(|[x, y, _]| [x, y]).collect())
        }
    }
}

/// Narrows integer rows to `u32` vertex indices, naming the first bad entry.
fn narrow<T, const N: usize>(rows: Vec<[T; N]>, name: &str) -> PyResult<Vec<[u32; N]>>
where
    T: Copy + TryInto<u32> + std::fmt::Display,
{
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let mut row = [0u32; N];
        for k in 0..N {
            row[k] = r[k].try_into().map_err(|_| {
                PyValueError::new_err(format!(
                    "{name}[{i}, {k}] = {} is not a vertex index (0 to 2^32 - 2)",
                    r[k]
                ))
            })?;
        }
        out.push(row);
    }
    Ok(out)
}

/// Integer index rows `(m, N)` (any integer dtype).
pub(crate) fn index_rows<const N: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Vec<[u32; N]>> {
    let a = as_ndarray(obj, None)?;
    let want = format!("(m, {N})");
    if a.ndim() != 2 || a.shape()[1] != N {
        // An empty list has shape (0,): no rows.
        if a.ndim() == 1 && a.shape()[0] == 0 {
            return Ok(Vec::new());
        }
        return Err(shape_error(name, &want, &a));
    }
    if let Ok(x) = a.cast::<PyArray2<i64>>() {
        return narrow(rows::<i64, N>(x)?, name);
    }
    if let Ok(x) = a.cast::<PyArray2<i32>>() {
        return narrow(rows::<i32, N>(x)?, name);
    }
    if let Ok(x) = a.cast::<PyArray2<u32>>() {
        return narrow(rows::<u32, N>(x)?, name);
    }
    if let Ok(x) = a.cast::<PyArray2<u64>>() {
        return narrow(rows::<u64, N>(x)?, name);
    }
    let kind = a.dtype().kind();
    if kind == b'i' || kind == b'u' {
        // Narrow or unusual integer types: widen once in numpy.
        let wide = a.call_method1("astype", ("int64",))?;
        return narrow(rows::<i64, N>(wide.cast::<PyArray2<i64>>()?)?, name);
    }
    Err(PyTypeError::new_err(format!(
        "{name} must be an integer array, got dtype {}",
        a.dtype()
    )))
}

/// A 1D integer array of vertex or element indices.
pub(crate) fn indices(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<u32>> {
    let a = as_ndarray(obj, None)?;
    if a.ndim() != 1 {
        return Err(shape_error(name, "(k,)", &a));
    }
    let kind = a.dtype().kind();
    if kind != b'i' && kind != b'u' && a.len() > 0 {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer array, got dtype {}",
            a.dtype()
        )));
    }
    let wide = a.call_method1("reshape", ((-1, 1),))?;
    Ok(index_rows::<1>(&wide, name)?
        .into_iter()
        .map(|[i]| i)
        .collect())
}

/// Positions out as a float64 `(n, N)` array that owns the `Vec`'s buffer.
pub(crate) fn float_rows<const N: usize>(
    py: Python<'_>,
    rows: Vec<[f64; N]>,
) -> Bound<'_, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_flattened();
    // The shape matches the length by construction.
    let a = Array2::from_shape_vec((n, N), flat).unwrap_or_else(|_| Array2::zeros((0, N)));
    PyArray2::from_owned_array(py, a)
}

/// Index rows out as an int64 `(m, N)` array (numpy's default integer).
pub(crate) fn int_rows<'py, const N: usize>(
    py: Python<'py>,
    rows: &[[u32; N]],
) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = rows.iter().flatten().map(|&i| i64::from(i)).collect();
    let a = Array2::from_shape_vec((rows.len(), N), flat).unwrap_or_else(|_| Array2::zeros((0, N)));
    PyArray2::from_owned_array(py, a)
}

/// A 1D array that owns the `Vec`'s buffer.
pub(crate) fn vector<T: Element>(py: Python<'_>, v: Vec<T>) -> Bound<'_, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}
