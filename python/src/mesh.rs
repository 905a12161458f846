//! `halfmesh.Mesh`: a planar or surface half-edge mesh with validated edits.
//!
//! Bulk queries answer in *rows* (the rows of `to_arrays()`, vertex slot
//! order), so their results index numpy arrays directly; edits and
//! per-element queries take and return *handles* (integers, see
//! `handles`), which stay valid across edits of other elements.

use halfmesh::{Mesh, Mesh2, Mesh3, Point, VertexId};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use crate::arrays::{self, Points};
use crate::errors::{build_error, invariant_error, raise};
use crate::guard;
use crate::handles::{edge, edge_word, face_word, halfedge, halfedge_word, vertex, vertex_word};

/// The two position types behind one Python class.
pub(crate) enum AnyMesh {
    Planar(Mesh2),
    Surface(Mesh3),
}

/// Runs `$body` with `$m` bound to the inner mesh, whatever its dimension.
macro_rules! with_mesh {
    ($self:expr, $m:ident => $body:expr) => {
        match &$self.inner {
            AnyMesh::Planar($m) => $body,
            AnyMesh::Surface($m) => $body,
        }
    };
}

/// A point argument of the mesh's dimension.
trait FromCoords: Point {
    fn from_coords(c: &[f64]) -> PyResult<Self>;
}

impl FromCoords for [f64; 2] {
    fn from_coords(c: &[f64]) -> PyResult<Self> {
        <[f64; 2]>::try_from(c).map_err(|_| {
            PyValueError::new_err(format!("at must have 2 coordinates, got {}", c.len()))
        })
    }
}

impl FromCoords for [f64; 3] {
    fn from_coords(c: &[f64]) -> PyResult<Self> {
        <[f64; 3]>::try_from(c).map_err(|_| {
            PyValueError::new_err(format!("at must have 3 coordinates, got {}", c.len()))
        })
    }
}

fn at_point<P: FromCoords>(at: Option<Vec<f64>>) -> PyResult<Option<P>> {
    at.as_deref().map(P::from_coords).transpose()
}

/// Row of every vertex slot (slot = low word of the handle).
fn rows_by_slot<P: Point>(m: &Mesh<P>) -> Vec<u32> {
    let slots = m
        .vertices()
        .map(|v| vertex_word(v) as u32)
        .max()
        .unwrap_or(0);
    let mut row = vec![u32::MAX; slots as usize + 1];
    for (i, v) in m.vertices().enumerate() {
        row[vertex_word(v) as u32 as usize] = i as u32;
    }
    row
}

fn row_of(rows: &[u32], v: VertexId) -> i64 {
    i64::from(rows[vertex_word(v) as u32 as usize])
}

fn no_vertex(v: u64) -> PyErr {
    PyValueError::new_err(format!("{v} is not a live vertex handle of this mesh"))
}

fn no_edge(e: u64) -> PyErr {
    PyValueError::new_err(format!("{e} is not a live edge handle of this mesh"))
}

fn no_halfedge(h: u64) -> PyErr {
    PyValueError::new_err(format!("{h} is not a live half-edge handle of this mesh"))
}

/// A half-edge triangle mesh, planar (points of width 2) or a surface in 3D
/// (width 3).
///
/// Built from float64 points ``(n, 2)`` or ``(n, 3)`` and integer
/// counter-clockwise triangles ``(m, 3)``; bad input raises ``BuildError``
/// naming the face or vertex. Bulk queries (``to_arrays``,
/// ``edge_vertices``, ``boundary_loops``, ``adjacency``) answer in rows of
/// ``to_arrays()``; edits and per-element queries use integer handles
/// (``vertices()``, ``edges()``, ``faces()`` give them by row), which stay
/// valid while their element lives. Every edit is checked first and leaves
/// the mesh unchanged when refused.
#[pyclass(name = "Mesh", module = "halfmesh")]
pub(crate) struct PyMesh {
    pub(crate) inner: AnyMesh,
}

impl PyMesh {
    fn planar_only(&self, what: &str) -> PyResult<&Mesh2> {
        match &self.inner {
            AnyMesh::Planar(m) => Ok(m),
            AnyMesh::Surface(_) => Err(PyValueError::new_err(format!(
                "{what} needs a planar mesh (points of width 2)"
            ))),
        }
    }
}

#[pymethods]
impl PyMesh {
    #[new]
    fn new(py: Python<'_>, points: &Bound<'_, PyAny>, faces: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p = arrays::points(points, "points")?;
        let f = arrays::index_rows::<3>(faces, "faces")?;
        let built = guard::run(py, move || match p {
            Points::Planar(p) => Mesh2::from_indexed(&p, &f).map(AnyMesh::Planar),
            Points::Spatial(p) => Mesh3::from_indexed(&p, &f).map(AnyMesh::Surface),
        })?;
        built
            .map(|inner| PyMesh { inner })
            .map_err(|e| build_error(py, &e))
    }

    /// 2 for a planar mesh, 3 for a surface.
    #[getter]
    fn dim(&self) -> usize {
        match self.inner {
            AnyMesh::Planar(_) => 2,
            AnyMesh::Surface(_) => 3,
        }
    }

    /// Number of live vertices.
    #[getter]
    fn n_vertices(&self) -> usize {
        with_mesh!(self, m => m.n_vertices())
    }

    /// Number of live edges.
    #[getter]
    fn n_edges(&self) -> usize {
        with_mesh!(self, m => m.n_edges())
    }

    /// Number of live faces.
    #[getter]
    fn n_faces(&self) -> usize {
        with_mesh!(self, m => m.n_faces())
    }

    fn __repr__(&self) -> String {
        format!(
            "halfmesh.Mesh(dim={}, vertices={}, edges={}, faces={})",
            self.dim(),
            self.n_vertices(),
            self.n_edges(),
            self.n_faces()
        )
    }

    /// Checks every invariant (and, on planar meshes, that every face is
    /// strictly counter-clockwise, exactly); raises ``InvariantError``.
    fn check(&self, py: Python<'_>) -> PyResult<()> {
        let r = guard::run(py, || with_mesh!(self, m => m.check()))?;
        r.map_err(|e| invariant_error(py, &e))
    }

    /// ``(points, faces)``: float64 ``(n, dim)`` and int64 ``(m, 3)``, rows in
    /// handle slot order (a fresh mesh returns its input exactly).
    fn to_arrays<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyArray2<i64>>)> {
        match &self.inner {
            AnyMesh::Planar(m) => {
                let ix = guard::run(py, || m.to_indexed())?;
                let p = arrays::float_rows(py, ix.positions).into_any();
                Ok((p, arrays::int_rows(py, &ix.faces)))
            }
            AnyMesh::Surface(m) => {
                let ix = guard::run(py, || m.to_indexed())?;
                let p = arrays::float_rows(py, ix.positions).into_any();
                Ok((p, arrays::int_rows(py, &ix.faces)))
            }
        }
    }

    /// Vertex handles (uint64), by row.
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        arrays::vector(
            py,
            with_mesh!(self, m => m.vertices().map(vertex_word).collect()),
        )
    }

    /// Edge handles (uint64), in slot order.
    fn edges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        arrays::vector(
            py,
            with_mesh!(self, m => m.edges().map(edge_word).collect()),
        )
    }

    /// Face handles (uint64), by row of ``to_arrays()[1]``.
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        arrays::vector(
            py,
            with_mesh!(self, m => m.faces().map(face_word).collect()),
        )
    }

    /// The two vertex rows of every edge, int64 ``(k, 2)``, in the order of ``edges()``.
    fn edge_vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let pairs = guard::run(py, || {
            with_mesh!(self, m => {
                let rows = rows_by_slot(m);
                m.edges()
                    .filter_map(|e| m.edge_vertices(e))
                    .map(|[a, b]| [rows[vertex_word(a) as u32 as usize], rows[vertex_word(b) as u32 as usize]])
                    .collect::<Vec<[u32; 2]>>()
            })
        })?;
        Ok(arrays::int_rows(py, &pairs))
    }

    /// The boundary loops: a list of int64 arrays of vertex rows, each loop
    /// in walking order (the interior on the right of each boundary edge).
    fn boundary_loops<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let loops: Vec<Vec<i64>> = guard::run(py, || {
            with_mesh!(self, m => {
                let rows = rows_by_slot(m);
                m.boundary_loops()
                    .into_iter()
                    .map(|lp| lp.into_iter().filter_map(|h| m.origin(h)).map(|v| row_of(&rows, v)).collect())
                    .collect()
            })
        })?;
        PyList::new(py, loops.into_iter().map(|l| arrays::vector(py, l)))
    }

    /// The vertex adjacency in compressed rows: ``(offsets, neighbours)``,
    /// int64, where the neighbours of row ``i`` are
    /// ``neighbours[offsets[i]:offsets[i + 1]]`` (counter-clockwise).
    fn adjacency<'py>(&self, py: Python<'py>) -> PyResult<CsrArrays<'py>> {
        let (offsets, list) = guard::run(py, || {
            with_mesh!(self, m => {
                let rows = rows_by_slot(m);
                let mut offsets = Vec::with_capacity(m.n_vertices() + 1);
                let mut list = Vec::with_capacity(2 * m.n_edges());
                offsets.push(0i64);
                for v in m.vertices() {
                    list.extend(m.neighbors(v).map(|w| row_of(&rows, w)));
                    offsets.push(list.len() as i64);
                }
                (offsets, list)
            })
        })?;
        Ok((arrays::vector(py, offsets), arrays::vector(py, list)))
    }

    /// The neighbour handles of vertex ``v`` (uint64), counter-clockwise.
    fn neighbors<'py>(&self, py: Python<'py>, v: u64) -> PyResult<Bound<'py, PyArray1<u64>>> {
        let list: Option<Vec<u64>> = with_mesh!(self, m => {
            m.contains_vertex(vertex(v)).then(|| m.neighbors(vertex(v)).map(vertex_word).collect())
        });
        Ok(arrays::vector(py, list.ok_or_else(|| no_vertex(v))?))
    }

    /// The position of vertex ``v`` (float64, length ``dim``).
    fn position<'py>(&self, py: Python<'py>, v: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p: Option<Vec<f64>> = match &self.inner {
            AnyMesh::Planar(m) => m.position(vertex(v)).map(|p| p.to_vec()),
            AnyMesh::Surface(m) => m.position(vertex(v)).map(|p| p.to_vec()),
        };
        Ok(arrays::vector(py, p.ok_or_else(|| no_vertex(v))?))
    }

    /// The two vertex handles of edge ``e``.
    fn edge_endpoints(&self, e: u64) -> PyResult<(u64, u64)> {
        let ends = with_mesh!(self, m => m.edge_vertices(edge(e)));
        let [a, b] = ends.ok_or_else(|| no_edge(e))?;
        Ok((vertex_word(a), vertex_word(b)))
    }

    /// The edge joining vertices ``a`` and ``b``, or ``None``.
    fn find_edge(&self, a: u64, b: u64) -> Option<u64> {
        with_mesh!(self, m => m.find_edge(vertex(a), vertex(b)).map(edge_word))
    }

    /// The half-edge from vertex ``a`` to vertex ``b``, or ``None``.
    fn find_halfedge(&self, a: u64, b: u64) -> Option<u64> {
        with_mesh!(self, m => m.find_halfedge(vertex(a), vertex(b)).map(halfedge_word))
    }

    /// The two half-edges of edge ``e`` (side 0, side 1).
    fn edge_halfedges(&self, e: u64) -> PyResult<(u64, u64)> {
        if !with_mesh!(self, m => m.contains_edge(edge(e))) {
            return Err(no_edge(e));
        }
        let [h0, h1] = edge(e).halfedges();
        Ok((halfedge_word(h0), halfedge_word(h1)))
    }

    /// ``(origin, tip)`` vertex handles of half-edge ``h``.
    fn halfedge_vertices(&self, h: u64) -> PyResult<(u64, u64)> {
        let ends = with_mesh!(self, m => m.origin(halfedge(h)).zip(m.tip(halfedge(h))));
        let (a, b) = ends.ok_or_else(|| no_halfedge(h))?;
        Ok((vertex_word(a), vertex_word(b)))
    }

    /// True when edge ``e`` lies on the boundary.
    fn is_boundary_edge(&self, e: u64) -> PyResult<bool> {
        with_mesh!(self, m => {
            if !m.contains_edge(edge(e)) { return Err(no_edge(e)); }
            Ok(m.is_boundary_edge(edge(e)))
        })
    }

    /// True when vertex ``v`` lies on the boundary.
    fn is_boundary_vertex(&self, v: u64) -> PyResult<bool> {
        with_mesh!(self, m => {
            if !m.contains_vertex(vertex(v)) { return Err(no_vertex(v)); }
            Ok(m.is_boundary_vertex(vertex(v)))
        })
    }

    /// True when ``flip(e)`` would succeed.
    fn can_flip(&self, e: u64) -> bool {
        with_mesh!(self, m => m.can_flip(edge(e)).is_ok())
    }

    /// Flips interior edge ``e``; raises ``FlipError`` (mesh unchanged) when
    /// the edge is on the boundary, the new edge exists, or (planar) the
    /// quad is not strictly convex.
    fn flip(&mut self, py: Python<'_>, e: u64) -> PyResult<()> {
        let r = guard::catch(py, || match &mut self.inner {
            AnyMesh::Planar(m) => m.flip(edge(e)),
            AnyMesh::Surface(m) => m.flip(edge(e)),
        })?;
        r.map_err(|err| raise(py, "FlipError", &err, Some(("edge", e))))
    }

    /// True when ``split(e, at)`` would succeed.
    #[pyo3(signature = (e, at=None))]
    fn can_split(&self, e: u64, at: Option<Vec<f64>>) -> PyResult<bool> {
        Ok(match &self.inner {
            AnyMesh::Planar(m) => m.can_split(edge(e), at_point(at)?).is_ok(),
            AnyMesh::Surface(m) => m.can_split(edge(e), at_point(at)?).is_ok(),
        })
    }

    /// Splits edge ``e`` at ``at`` (its midpoint when ``None``) and returns
    /// the new vertex handle; raises ``SplitError`` (mesh unchanged).
    #[pyo3(signature = (e, at=None))]
    fn split(&mut self, py: Python<'_>, e: u64, at: Option<Vec<f64>>) -> PyResult<u64> {
        let r = match &mut self.inner {
            AnyMesh::Planar(m) => {
                let at = at_point(at)?;
                guard::catch(py, || m.split(edge(e), at))?
            }
            AnyMesh::Surface(m) => {
                let at = at_point(at)?;
                guard::catch(py, || m.split(edge(e), at))?
            }
        };
        r.map(vertex_word)
            .map_err(|err| raise(py, "SplitError", &err, Some(("edge", e))))
    }

    /// True when ``collapse(h, at)`` would succeed.
    #[pyo3(signature = (h, at=None))]
    fn can_collapse(&self, h: u64, at: Option<Vec<f64>>) -> PyResult<bool> {
        Ok(match &self.inner {
            AnyMesh::Planar(m) => m.can_collapse(halfedge(h), at_point(at)?).is_ok(),
            AnyMesh::Surface(m) => m.can_collapse(halfedge(h), at_point(at)?).is_ok(),
        })
    }

    /// Collapses half-edge ``h`` (origin into tip, the tip moved to ``at``
    /// when given) and returns the surviving vertex handle; raises
    /// ``CollapseError`` (mesh unchanged).
    #[pyo3(signature = (h, at=None))]
    fn collapse(&mut self, py: Python<'_>, h: u64, at: Option<Vec<f64>>) -> PyResult<u64> {
        let r = match &mut self.inner {
            AnyMesh::Planar(m) => {
                let at = at_point(at)?;
                guard::catch(py, || m.collapse(halfedge(h), at))?
            }
            AnyMesh::Surface(m) => {
                let at = at_point(at)?;
                guard::catch(py, || m.collapse(halfedge(h), at))?
            }
        };
        r.map(vertex_word)
            .map_err(|err| raise(py, "CollapseError", &err, Some(("halfedge", h))))
    }

    /// Number of inverted or flat faces (planar meshes only).
    fn inverted_count(&self) -> PyResult<usize> {
        Ok(self.planar_only("inverted_count")?.inverted_count())
    }
}

/// Offsets and values of a compressed-row adjacency, as numpy arrays.
type CsrArrays<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>);
