//! The panic barrier: work that may run long releases the GIL, and a panic
//! inside halfmesh becomes `halfmesh.InternalError` instead of PyO3's
//! `PanicException` (a `BaseException` that `except Exception` misses).

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

use crate::errors::classes;

fn message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

fn internal(py: Python<'_>, payload: &(dyn Any + Send)) -> PyErr {
    let text = format!(
        "internal error in halfmesh (please report it): {}",
        message(payload)
    );
    match classes(py).and_then(|m| m.getattr("InternalError")?.call1((text,))) {
        Ok(value) => {
            let _ = value.setattr("reason", "panic");
            PyErr::from_value(value)
        }
        Err(e) => e,
    }
}

/// Runs `f` with the GIL released, turning a panic into `InternalError`.
pub(crate) fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|p| internal(py, p.as_ref()))
}

/// Runs a short `f` holding the GIL, turning a panic into `InternalError`.
pub(crate) fn catch<T>(py: Python<'_>, f: impl FnOnce() -> T) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| internal(py, p.as_ref()))
}
