//! Rust errors as Python exceptions that say why.
//!
//! The classes live in `py/errors.py` (compiled in), so they can inherit
//! from two bases (`BuildError` is also a `ValueError`, `IoError` an
//! `OSError`). Every raised instance carries `reason`, the Rust variant in
//! snake_case, and `element`, the face, vertex or edge it is about.

use std::ffi::CString;
use std::fmt::{Debug, Display};

use halfmesh::io::IoError;
use halfmesh::{BuildError, InvariantError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyModule;

/// The element an error names: its kind and its index or handle.
pub(crate) type Element = Option<(&'static str, u64)>;

static CLASSES: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// Names of the exception classes, exported from the `halfmesh` module.
pub(crate) const CLASS_NAMES: [&str; 10] = [
    "HalfmeshError",
    "BuildError",
    "InvariantError",
    "FlipError",
    "SplitError",
    "CollapseError",
    "IoError",
    "RepairError",
    "DeformError",
    "InternalError",
];

/// The module holding the classes, compiled once.
pub(crate) fn classes(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    let m = CLASSES.get_or_try_init(py, || -> PyResult<Py<PyModule>> {
        let code = CString::new(include_str!("py/errors.py"))?;
        Ok(PyModule::from_code(py, &code, c"halfmesh/errors.py", c"halfmesh.errors")?.unbind())
    })?;
    Ok(m.bind(py))
}

/// The variant name of an error's `Debug` form, in snake_case
/// (`NonManifoldEdge { .. }` → `non_manifold_edge`).
pub(crate) fn reason_of(e: &impl Debug) -> String {
    let debug = format!("{e:?}");
    let name = debug
        .split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or_default();
    let mut out = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// An exception of class `class` with the error's message, `reason` and `element`.
pub(crate) fn raise<E: Display + Debug>(
    py: Python<'_>,
    class: &str,
    e: &E,
    element: Element,
) -> PyErr {
    match build(py, class, &e.to_string(), &reason_of(e), element) {
        Ok(err) => err,
        Err(err) => err,
    }
}

fn build(
    py: Python<'_>,
    class: &str,
    message: &str,
    reason: &str,
    element: Element,
) -> PyResult<PyErr> {
    let value = classes(py)?.getattr(class)?.call1((message,))?;
    value.setattr("reason", reason)?;
    value.setattr("element", element)?;
    Ok(PyErr::from_value(value))
}

/// A [`BuildError`], naming the input face or vertex (rows of the arrays).
pub(crate) fn build_error(py: Python<'_>, e: &BuildError) -> PyErr {
    let element = match *e {
        BuildError::NonFiniteCoordinate { vertex } => Some(("vertex", vertex as u64)),
        BuildError::NonManifoldVertex { vertex } => Some(("vertex", u64::from(vertex))),
        BuildError::IndexOutOfRange { face, .. }
        | BuildError::RepeatedVertex { face, .. }
        | BuildError::DuplicateFace { face, .. }
        | BuildError::InconsistentOrientation { face, .. } => Some(("face", face as u64)),
        // The edge is named by its two vertices in the message.
        BuildError::NonManifoldEdge { a, .. } => Some(("vertex", u64::from(a))),
        _ => None,
    };
    raise(py, "BuildError", e, element)
}

/// An [`InvariantError`], naming the element by its handle.
pub(crate) fn invariant_error(py: Python<'_>, e: &InvariantError) -> PyErr {
    use crate::handles::{face_word, halfedge_word, vertex_word};
    use InvariantError as I;
    let element = match *e {
        I::DanglingHalfedge { halfedge, .. }
        | I::DanglingVertex { halfedge }
        | I::DanglingFace { halfedge }
        | I::NextPrevMismatch { halfedge }
        | I::TipMismatch { halfedge }
        | I::FaceMismatch { halfedge }
        | I::BoundaryLoopTooShort { halfedge, .. } => Some(("halfedge", halfedge_word(halfedge))),
        I::FaceHalfedge { face }
        | I::FaceNotTriangle { face, .. }
        | I::DegenerateFace { face }
        | I::InvertedFace { face, .. } => Some(("face", face_word(face))),
        I::VertexHalfedge { vertex }
        | I::NonManifoldVertex { vertex }
        | I::BoundaryVertexHalfedge { vertex }
        | I::NonFinitePosition { vertex } => Some(("vertex", vertex_word(vertex))),
        I::DuplicateEdge { a, .. } => Some(("vertex", vertex_word(a))),
        _ => None,
    };
    raise(py, "InvariantError", e, element)
}

/// An [`IoError`], with `path` and `line` (when the variant has one).
pub(crate) fn io_error(py: Python<'_>, e: &IoError) -> PyErr {
    let err = raise(py, "IoError", e, None);
    let (path, line) = match e {
        IoError::Io { path, .. }
        | IoError::Empty { path }
        | IoError::Format { path, .. }
        | IoError::Truncated { path, .. }
        | IoError::CountTooLarge { path, .. }
        | IoError::SizeMismatch { path, .. }
        | IoError::Missing { path, .. }
        | IoError::IndexOutOfRange { path, .. }
        | IoError::NotTriangles { path, .. }
        | IoError::Unsupported { path, .. }
        | IoError::UnknownFormat { path }
        | IoError::WouldClobber { path }
        | IoError::Invalid { path, .. } => (path, None),
        IoError::Parse { path, line, .. } => (path, Some(*line)),
        IoError::NonFinite { path, line, .. } | IoError::UnsupportedElement { path, line, .. } => {
            (path, *line)
        }
    };
    let value = err.value(py);
    // Setting plain attributes on a fresh exception cannot fail.
    let _ = value.setattr("path", path.display().to_string());
    let _ = value.setattr("line", line);
    err
}
