//! The `halfmesh` Python module: numpy arrays in, numpy arrays out.
//!
//! One file per part of the API: `mesh` (the `Mesh` class), `io`
//! (`read`, `write`, `MeshData`), `repair`, `quality` (`quality`,
//! `delaunay`), `deform` (the only caller of `halfmesh_deform`) and the
//! meshio bridge (`py/meshio_bridge.py`). Shared plumbing: `arrays`
//! (checks and zero-copy results), `handles`, `errors` and `guard`
//! (GIL release and the panic barrier).

use std::ffi::CString;

use pyo3::prelude::*;

mod arrays;
mod deform;
mod errors;
mod guard;
mod handles;
mod io;
mod json;
mod mesh;
mod quality;
mod repair;

/// Raises a Rust panic inside the panic barrier, so that tests can see it
/// arrive as ``InternalError`` and not abort the interpreter.
#[pyfunction]
#[pyo3(name = "_panic")]
fn panic_inside_barrier(py: Python<'_>, message: String) -> PyResult<()> {
    guard::run::<()>(py, move || panic!("{message}"))
}

/// Half-edge triangle meshes with validated edits, exact predicates, repair,
/// I/O and topology-adaptive deformation, on numpy arrays.
#[pymodule]
#[pyo3(name = "halfmesh")]
fn halfmesh_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<io::PyMeshData>()?;
    m.add_class::<deform::PyDeformed>()?;
    m.add_function(wrap_pyfunction!(io::read, m)?)?;
    m.add_function(wrap_pyfunction!(io::write, m)?)?;
    m.add_function(wrap_pyfunction!(repair::repair, m)?)?;
    m.add_function(wrap_pyfunction!(quality::quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality::delaunay, m)?)?;
    m.add_function(wrap_pyfunction!(deform::deform, m)?)?;
    m.add_function(wrap_pyfunction!(panic_inside_barrier, m)?)?;
    let classes = errors::classes(py)?;
    for name in errors::CLASS_NAMES {
        let class = classes.getattr(name)?;
        class.setattr("__module__", "halfmesh")?;
        m.add(name, class)?;
    }
    // The meshio bridge is Python (meshio is optional): compiled in, run in
    // the module's namespace so that it sees `MeshData`.
    let code = CString::new(include_str!("py/meshio_bridge.py"))?;
    let bridge = PyModule::from_code(
        py,
        &code,
        c"halfmesh/meshio_bridge.py",
        c"halfmesh.meshio_bridge",
    )?;
    bridge.setattr("MeshData", m.getattr("MeshData")?)?;
    for name in ["from_meshio", "to_meshio"] {
        let f = bridge.getattr(name)?;
        f.setattr("__module__", "halfmesh")?;
        m.add(name, f)?;
    }
    Ok(())
}
