//! `halfmesh.read` / `halfmesh.write` and the `MeshData` they exchange:
//! every format of `halfmesh::io`, tags and named groups included.

use std::path::PathBuf;

use halfmesh::io::{self, Format, Group, MeshData};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::io_error;
use crate::guard;

/// A mesh file's content: points, triangles, lines, their tags and the
/// names of the tags.
///
/// Attributes:
///     points: float64 ``(n, 3)`` (``z = 0`` for planar files).
///     triangles: int64 ``(m, 3)``, 0-based.
///     triangle_tags: uint32 ``(m,)`` (0 = untagged): the OBJ group, the
///         MSH physical surface, or the glTF primitive number + 1.
///     lines: int64 ``(k, 2)``: 1D elements (MSH boundary lines).
///     line_tags: uint32 ``(k,)``: the physical curve of each line.
///     groups: list of ``(dim, tag, name)``: the named tags (dim 2 =
///         triangles, 1 = lines).
#[pyclass(name = "MeshData", module = "halfmesh", get_all, frozen)]
pub(crate) struct PyMeshData {
    points: Py<PyArray2<f64>>,
    triangles: Py<PyArray2<i64>>,
    triangle_tags: Py<PyArray1<u32>>,
    lines: Py<PyArray2<i64>>,
    line_tags: Py<PyArray1<u32>>,
    groups: Vec<(u8, u32, String)>,
}

impl PyMeshData {
    /// Moves a Rust [`MeshData`] into numpy arrays.
    pub(crate) fn from_data(py: Python<'_>, d: MeshData) -> Self {
        PyMeshData {
            points: arrays::float_rows(py, d.positions).unbind(),
            triangles: arrays::int_rows(py, &d.triangles).unbind(),
            triangle_tags: arrays::vector(py, d.triangle_tags).unbind(),
            lines: arrays::int_rows(py, &d.lines).unbind(),
            line_tags: arrays::vector(py, d.line_tags).unbind(),
            groups: d
                .groups
                .into_iter()
                .map(|g| (g.dim, g.tag, g.name))
                .collect(),
        }
    }

    /// The Rust [`MeshData`] again (arrays checked like any input).
    pub(crate) fn to_data(&self, py: Python<'_>) -> PyResult<MeshData> {
        assemble(
            py,
            self.points.bind(py).as_any(),
            self.triangles.bind(py).as_any(),
            Some(self.triangle_tags.bind(py).as_any()),
            Some(self.lines.bind(py).as_any()),
            Some(self.line_tags.bind(py).as_any()),
            Some(self.groups.clone()),
        )
    }
}

#[pymethods]
impl PyMeshData {
    #[new]
    #[pyo3(signature = (points, triangles, *, triangle_tags=None, lines=None, line_tags=None, groups=None))]
    fn new(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        triangles: &Bound<'_, PyAny>,
        triangle_tags: Option<&Bound<'_, PyAny>>,
        lines: Option<&Bound<'_, PyAny>>,
        line_tags: Option<&Bound<'_, PyAny>>,
        groups: Option<Vec<(u8, u32, String)>>,
    ) -> PyResult<Self> {
        let d = assemble(
            py,
            points,
            triangles,
            triangle_tags,
            lines,
            line_tags,
            groups,
        )?;
        Ok(PyMeshData::from_data(py, d))
    }

    /// True when every ``z`` is exactly 0.
    #[getter]
    fn is_planar(&self, py: Python<'_>) -> PyResult<bool> {
        let p = self.points.bind(py).try_readonly()?;
        Ok(p.as_array().column(2).iter().all(|&z| z == 0.0))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        use numpy::PyUntypedArrayMethods;
        format!(
            "halfmesh.MeshData(points={}, triangles={}, lines={}, groups={:?})",
            self.points.bind(py).shape()[0],
            self.triangles.bind(py).shape()[0],
            self.lines.bind(py).shape()[0],
            self.groups
        )
    }
}

/// Checks and assembles the parts of a [`MeshData`]; missing tags are 0.
fn assemble(
    _py: Python<'_>,
    points: &Bound<'_, PyAny>,
    triangles: &Bound<'_, PyAny>,
    triangle_tags: Option<&Bound<'_, PyAny>>,
    lines: Option<&Bound<'_, PyAny>>,
    line_tags: Option<&Bound<'_, PyAny>>,
    groups: Option<Vec<(u8, u32, String)>>,
) -> PyResult<MeshData> {
    let positions = arrays::points(points, "points")?.into_3d();
    let triangles = arrays::index_rows::<3>(triangles, "triangles")?;
    let lines = match lines {
        Some(l) => arrays::index_rows::<2>(l, "lines")?,
        None => Vec::new(),
    };
    let tags = |t: Option<&Bound<'_, PyAny>>, name: &str, n: usize| -> PyResult<Vec<u32>> {
        let v = match t {
            Some(t) => arrays::indices(t, name)?,
            None => vec![0; n],
        };
        if v.len() != n {
            return Err(PyValueError::new_err(format!(
                "{name} has {} entries for {n} elements",
                v.len()
            )));
        }
        Ok(v)
    };
    let triangle_tags = tags(triangle_tags, "triangle_tags", triangles.len())?;
    let line_tags = tags(line_tags, "line_tags", lines.len())?;
    let groups = groups
        .unwrap_or_default()
        .into_iter()
        .map(|(dim, tag, name)| Group { dim, tag, name })
        .collect();
    Ok(MeshData {
        positions,
        triangles,
        triangle_tags,
        lines,
        line_tags,
        groups,
    })
}

fn format_of(format: Option<&str>) -> PyResult<Option<Format>> {
    format
        .map(|f| f.parse::<Format>())
        .transpose()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Reads a mesh file (.obj .gltf .glb .msh .vtk .ply .stl, or ``format``) into a
/// ``MeshData``; raises ``IoError`` naming the file, line or element.
#[pyfunction]
#[pyo3(signature = (path, format=None))]
pub(crate) fn read(py: Python<'_>, path: PathBuf, format: Option<&str>) -> PyResult<PyMeshData> {
    let format = format_of(format)?;
    let d = guard::run(py, || io::read(&path, format))?;
    Ok(PyMeshData::from_data(py, d.map_err(|e| io_error(py, &e))?))
}

/// Writes a mesh atomically (.obj .gltf .glb .msh .vtk .ply .stl .svg .png, or
/// ``format``): either a ``MeshData`` or points and triangles with optional
/// tags, lines and groups. Raises ``IoError``.
#[pyfunction]
#[pyo3(signature = (path, mesh, triangles=None, *, triangle_tags=None, lines=None, line_tags=None, groups=None, format=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn write(
    py: Python<'_>,
    path: PathBuf,
    mesh: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    triangle_tags: Option<&Bound<'_, PyAny>>,
    lines: Option<&Bound<'_, PyAny>>,
    line_tags: Option<&Bound<'_, PyAny>>,
    groups: Option<Vec<(u8, u32, String)>>,
    format: Option<&str>,
) -> PyResult<()> {
    let format = format_of(format)?;
    let data = if let Ok(d) = mesh.cast::<PyMeshData>() {
        if triangles.is_some() {
            return Err(PyValueError::new_err(
                "give either a MeshData or points and triangles, not both",
            ));
        }
        d.get().to_data(py)?
    } else {
        let t = triangles.ok_or_else(|| {
            PyValueError::new_err("write needs triangles with points (or a MeshData)")
        })?;
        assemble(py, mesh, t, triangle_tags, lines, line_tags, groups)?
    };
    let r = guard::run(py, || io::write(&path, &data, format))?;
    r.map_err(|e| io_error(py, &e))
}
