//! `halfmesh.repair`: a triangle soup or damaged mesh in, arrays that build
//! a valid mesh out, with the report of every change.

use halfmesh::repair::{HoleOptions, NonOrientablePolicy, RepairOptions, WeldTolerance};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{self, Points};
use crate::errors::raise;
use crate::{guard, json};

/// Repairs ``points`` (``(n, 2)`` or ``(n, 3)``) and ``faces`` into arrays
/// that ``Mesh`` accepts: welds coincident vertices (exactly, or within
/// ``weld``; a fraction of the bounding-box diagonal when ``relative``),
/// drops degenerate and duplicate faces, resolves non-manifold edges,
/// orients consistently (outward / counter-clockwise when
/// ``orient_outward``), splits bowtie vertices and drops unreferenced ones.
///
/// ``non_orientable`` is ``"remove"`` (cut the component open) or
/// ``"error"`` (raise). ``collapse_slivers`` collapses zero-area faces with
/// the validated edge collapse instead of deleting them.
///
/// ``fill_holes`` fills boundary loops of at most ``max_hole_edges`` edges
/// (minimum-weight triangulation, refined to the surrounding edge length;
/// ``fair`` also smooths the patch); giving ``max_hole_edges`` or ``fair``
/// implies it. ``remove_self_intersections`` deletes the faces that cross
/// and refills, for at most that many rounds.
///
/// Returns ``(points, faces, report)``: points of the input's width, int64
/// faces, and the report as a dict. Raises ``RepairError``.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (points, faces, *, weld=None, relative=false, non_orientable="remove", orient_outward=true, collapse_slivers=false, fill_holes=false, max_hole_edges=None, fair=false, remove_self_intersections=None))]
pub(crate) fn repair<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    weld: Option<f64>,
    relative: bool,
    non_orientable: &str,
    orient_outward: bool,
    collapse_slivers: bool,
    fill_holes: bool,
    max_hole_edges: Option<usize>,
    fair: bool,
    remove_self_intersections: Option<usize>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let p = arrays::points(points, "points")?;
    let planar = matches!(p, Points::Planar(_));
    let positions = p.into_3d();
    let triangles = arrays::index_rows::<3>(faces, "faces")?;
    let options = RepairOptions {
        weld: match (weld, relative) {
            (None, _) => WeldTolerance::Exact,
            (Some(t), false) => WeldTolerance::Absolute(t),
            (Some(t), true) => WeldTolerance::Relative(t),
        },
        non_orientable: match non_orientable {
            "remove" => NonOrientablePolicy::RemoveFaces,
            "error" => NonOrientablePolicy::Error,
            other => {
                return Err(PyValueError::new_err(format!(
                    "non_orientable must be \"remove\" or \"error\", got {other:?}"
                )))
            }
        },
        orient_outward,
        collapse_slivers,
        // Asking for a hole option implies filling; the CLI's flags read the same way.
        fill_holes: (fill_holes || max_hole_edges.is_some() || fair).then(|| HoleOptions {
            max_edges: max_hole_edges.unwrap_or(HoleOptions::default().max_edges),
            fair,
            ..HoleOptions::default()
        }),
        remove_self_intersections,
    };
    let r = guard::run(py, || {
        halfmesh::repair::repair(&positions, &triangles, &options)
    })?;
    let fixed = r.map_err(|e| raise(py, "RepairError", &e, None))?;
    let report = json::loads(py, &fixed.report.to_json())?;
    let points = if planar {
        let p2: Vec<[f64; 2]> = fixed.positions.iter().map(|p| [p[0], p[1]]).collect();
        arrays::float_rows(py, p2).into_any()
    } else {
        arrays::float_rows(py, fixed.positions).into_any()
    };
    Ok((
        points,
        arrays::int_rows(py, &fixed.triangles).into_any(),
        report,
    ))
}
