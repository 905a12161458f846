//! `halfmesh.quality` and `halfmesh.delaunay` on planar arrays.

use halfmesh::geom::{imr_signed, QualityStats};
use halfmesh::improve::delaunay::{make_delaunay_with, DelaunayOptions};
use halfmesh::Mesh2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::build_error;
use crate::{arrays, guard, json};

fn check_range(triangles: &[[u32; 3]], n: usize) -> PyResult<()> {
    match triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&v| v as usize >= n))
    {
        Some((i, t)) => Err(PyValueError::new_err(format!(
            "triangles[{i}] = {t:?} refers to a vertex past the {n} points"
        ))),
        None => Ok(()),
    }
}

/// Inverse-mean-ratio quality of a planar triangle mesh (1 = equilateral,
/// larger is worse; inverted triangles are counted, not averaged).
///
/// Returns a dict with ``min``, ``avg``, ``rms``, ``max``, ``std`` and
/// ``inverted``; with ``per_triangle=True`` also ``imr``, a float64 array
/// of the signed IMR of every triangle (negative = inverted).
#[pyfunction]
#[pyo3(signature = (points, triangles, *, per_triangle=false))]
pub(crate) fn quality<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    per_triangle: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = arrays::planar_points(points, "points")?;
    let t = arrays::index_rows::<3>(triangles, "triangles")?;
    check_range(&t, p.len())?;
    let (stats, each) = guard::run(py, || {
        let each: Option<Vec<f64>> = per_triangle.then(|| {
            t.iter()
                .map(|&[a, b, c]| imr_signed(p[a as usize], p[b as usize], p[c as usize]))
                .collect()
        });
        (QualityStats::of(&p, &t), each)
    })?;
    let text = serde_json::to_string(&stats)
        .map_err(|e| PyValueError::new_err(format!("quality report: {e}")))?;
    let d = json::loads(py, &text)?;
    if let Some(each) = each {
        d.set_item("imr", arrays::vector(py, each))?;
    }
    Ok(d)
}

/// Flips a planar mesh to its constrained Delaunay triangulation with exact
/// in-circle tests; boundary edges (and ``keep`` edges, ``(k, 2)`` vertex
/// pairs) are never flipped. At most ``max_flips_per_edge`` flips of one edge.
///
/// Returns ``(triangles, report)``: int64 triangles over the same points and
/// ``{"flips": ..., "remaining": ...}``. Raises ``BuildError`` when the
/// arrays are not a valid mesh.
#[pyfunction]
#[pyo3(signature = (points, triangles, *, keep=None, max_flips_per_edge=100))]
pub(crate) fn delaunay<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    keep: Option<&Bound<'py, PyAny>>,
    max_flips_per_edge: u32,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let p = arrays::planar_points(points, "points")?;
    let t = arrays::index_rows::<3>(triangles, "triangles")?;
    let keep = match keep {
        Some(k) => arrays::index_rows::<2>(k, "keep")?,
        None => Vec::new(),
    };
    let r = guard::run(py, || {
        let mut mesh = Mesh2::from_indexed(&p, &t)?;
        let verts: Vec<_> = mesh.vertices().collect();
        let mut missing = None;
        for (i, &[a, b]) in keep.iter().enumerate() {
            let e = verts
                .get(a as usize)
                .zip(verts.get(b as usize))
                .and_then(|(&a, &b)| mesh.find_edge(a, b));
            match e {
                Some(e) => {
                    mesh.set_edge_tag(e, 1);
                }
                None => missing = missing.or(Some(i)),
            }
        }
        let opt = DelaunayOptions {
            max_flips_per_edge,
            keep_tagged_edges: true,
        };
        let report = make_delaunay_with(&mut mesh, &opt);
        Ok::<_, halfmesh::BuildError>((mesh.to_indexed().faces, report, missing))
    })?;
    let (faces, report, missing) = r.map_err(|e| build_error(py, &e))?;
    if let Some(i) = missing {
        return Err(PyValueError::new_err(format!(
            "keep[{i}] is not an edge of the mesh"
        )));
    }
    let d = PyDict::new(py);
    d.set_item("flips", report.flips)?;
    d.set_item("remaining", report.remaining)?;
    Ok((arrays::int_rows(py, &faces).into_any(), d))
}
