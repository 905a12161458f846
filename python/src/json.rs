//! Reports cross as plain Python dicts: the Rust side's own JSON form
//! (the same keys as the CLIs' `--json` and `report.json`), read by `json.loads`.

use pyo3::prelude::*;

/// `json.loads(text)`.
pub(crate) fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
