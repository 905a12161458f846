//! `halfmesh.deform`: the four-step deformation of `halfmesh-deform`.
//!
//! Every call into `halfmesh_deform` is in this file (options, motions,
//! the run), so that following the plugin's API is a local change.

use halfmesh::Mesh2;
use halfmesh_deform::femwarp::Coefficients;
use halfmesh_deform::motion::{boundary_groups, Motion};
use halfmesh_deform::pipeline::{deform_with_progress, CoefficientChoice};
use halfmesh_deform::report::StepReport;
use halfmesh_deform::{DeformError, Options};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays;
use crate::errors::{build_error, invariant_error, raise};
use crate::io::PyMeshData;
use crate::{guard, json};

/// The outcome of ``deform``.
///
/// Attributes:
///     points: float64 ``(n, 2)``, the deformed positions (same vertex order).
///     triangles: int64 ``(m, 3)`` (edge swaps change them; same count).
///     report: dict, the quality after every step (the CLI's ``report.json``).
///     success: True when no triangle is inverted.
#[pyclass(name = "Deformed", module = "halfmesh", get_all, frozen)]
pub(crate) struct PyDeformed {
    points: Py<PyAny>,
    triangles: Py<PyAny>,
    report: Py<PyAny>,
    success: bool,
}

#[pymethods]
impl PyDeformed {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let r = self.report.bind(py);
        Ok(format!(
            "halfmesh.Deformed(success={}, message={})",
            if self.success { "True" } else { "False" },
            r.get_item("message")?.repr()?
        ))
    }
}

/// The CLI's options (`--optimizer`, `--steps`, `--isotropic`, `--alpha`/`--beta`).
fn options(
    optimizer: &str,
    steps: &[u8],
    isotropic: bool,
    alpha: Option<f64>,
    beta: Option<f64>,
) -> PyResult<Options> {
    let mut opt = match optimizer {
        "fast" | "default" => Options::default(),
        "paper" => Options::paper(),
        other => {
            return Err(PyValueError::new_err(format!(
                "optimizer must be \"fast\" or \"paper\", got {other:?}"
            )))
        }
    };
    opt.steps = [false; 4];
    for &s in steps {
        if !(1..=4).contains(&s) {
            return Err(PyValueError::new_err(format!(
                "steps: {s} is not a step (1 to 4)"
            )));
        }
        opt.steps[s as usize - 1] = true;
    }
    opt.coefficients = match (isotropic, alpha, beta) {
        (true, None, None) => CoefficientChoice::Isotropic,
        (false, None, None) => opt.coefficients,
        (false, Some(alpha), Some(beta)) => {
            let ok = alpha >= 0.0 && beta >= 0.0 && alpha + beta > 0.0;
            if !(ok && alpha.is_finite() && beta.is_finite()) {
                return Err(PyValueError::new_err(
                    "alpha and beta must be finite, non-negative and not both zero",
                ));
            }
            CoefficientChoice::Fixed(Coefficients { alpha, beta })
        }
        (true, _, _) => return Err(PyValueError::new_err("isotropic excludes alpha and beta")),
        _ => return Err(PyValueError::new_err("give alpha and beta together")),
    };
    Ok(opt)
}

/// Named boundary groups: from a `MeshData` (its 1D physical groups) or a
/// mapping of names to vertex arrays.
fn groups_of(py: Python<'_>, groups: &Bound<'_, PyAny>) -> PyResult<Vec<(String, Vec<u32>)>> {
    if let Ok(d) = groups.cast::<PyMeshData>() {
        return Ok(boundary_groups(&d.get().to_data(py)?));
    }
    let map = groups.cast::<PyDict>().map_err(|_| {
        PyValueError::new_err("groups must be a MeshData or a dict of name -> vertex indices")
    })?;
    let mut out = Vec::with_capacity(map.len());
    for (k, v) in map.iter() {
        let name: String = k.extract()?;
        let mut verts = arrays::indices(&v, &format!("groups[{name:?}]"))?;
        verts.sort_unstable();
        verts.dedup();
        out.push((name, verts));
    }
    Ok(out)
}

/// The motion of `moves` (a list of moves, or a whole motion.json dict)
/// resolved on the groups.
fn targets_of_moves(
    py: Python<'_>,
    moves: &Bound<'_, PyAny>,
    positions: &[[f64; 2]],
    groups: &[(String, Vec<u32>)],
) -> PyResult<Vec<(u32, [f64; 2])>> {
    let wrapped = if moves.cast::<PyList>().is_ok() {
        let d = PyDict::new(py);
        d.set_item("moves", moves)?;
        d.into_any()
    } else {
        moves.clone()
    };
    let text: String = py
        .import("json")?
        .call_method1("dumps", (wrapped,))?
        .extract()?;
    let motion = Motion::from_json(&text).map_err(|e| raise(py, "DeformError", &e, None))?;
    motion
        .resolve(positions, groups)
        .map_err(|e| raise(py, "DeformError", &e, None))
}

fn explicit_targets(targets: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<(u32, [f64; 2])>> {
    let (vertices, to): (Bound<'_, PyAny>, Bound<'_, PyAny>) = targets.extract().map_err(|_| {
        PyValueError::new_err("targets must be a pair (vertices (k,), positions (k, 2))")
    })?;
    let v = arrays::indices(&vertices, "targets[0]")?;
    let p = arrays::planar_points(&to, "targets[1]")?;
    if v.len() != p.len() {
        return Err(PyValueError::new_err(format!(
            "targets: {} vertices but {} positions",
            v.len(),
            p.len()
        )));
    }
    if let Some(&bad) = v.iter().find(|&&i| i as usize >= n) {
        return Err(PyValueError::new_err(format!(
            "targets: vertex {bad} is past the {n} points"
        )));
    }
    Ok(v.into_iter().zip(p).collect())
}

/// Deforms a planar mesh after a boundary motion: anisotropic FEMWARP,
/// untangling, Delaunay edge swaps and inverse-mean-ratio smoothing (the
/// ``halfmesh-deform`` command line's run, without its files).
///
/// ``points`` (``(n, 2)``, or ``(n, 3)`` with ``z = 0``) and ``triangles``
/// must form a valid counter-clockwise mesh (``BuildError`` /
/// ``InvariantError`` otherwise); a ``MeshData`` may stand for both, and
/// then also gives the ``groups``. The motion is either ``targets``, a pair
/// ``(vertices, positions)`` of boundary vertices and where they go, or
/// ``moves``, the ``"moves"`` list of a motion.json (or the whole dict:
/// ``{"boundary": name, "translate": [dx, dy]}``, ``"rotate"``,
/// ``"scale"``) applied to named boundary ``groups`` (a ``MeshData`` or a
/// dict of name -> vertex indices). Boundary vertices not moved stay fixed.
///
/// The command line's options: ``optimizer`` (``"fast"`` or ``"paper"``),
/// ``steps`` (of 1 FEMWARP, 2 untangle, 3 swaps, 4 smoothing),
/// ``isotropic``, ``alpha`` and ``beta``. ``progress`` is called with each
/// step's report (a dict) as the step ends. The GIL is released while the
/// steps run. Raises ``DeformError`` for a bad motion or a failed solve; a
/// mesh left tangled is not an error (``success`` is False).
#[pyfunction]
#[pyo3(signature = (points, triangles=None, targets=None, *, moves=None, groups=None, optimizer="fast", steps=vec![1, 2, 3, 4], isotropic=false, alpha=None, beta=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn deform(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    targets: Option<&Bound<'_, PyAny>>,
    moves: Option<&Bound<'_, PyAny>>,
    groups: Option<&Bound<'_, PyAny>>,
    optimizer: &str,
    steps: Vec<u8>,
    isotropic: bool,
    alpha: Option<f64>,
    beta: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyDeformed> {
    let opt = options(optimizer, &steps, isotropic, alpha, beta)?;
    let data = points.cast::<PyMeshData>().ok();
    let (positions, tris) = match (data, triangles) {
        (Some(d), None) => {
            let d = d.get().to_data(py)?;
            if !d.is_planar() {
                return Err(PyValueError::new_err(
                    "the mesh is not planar (some z is not 0)",
                ));
            }
            (d.positions_2d(), d.triangles)
        }
        (None, Some(t)) => (
            arrays::planar_points(points, "points")?,
            arrays::index_rows::<3>(t, "triangles")?,
        ),
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give either a MeshData or points and triangles, not both",
            ))
        }
        (None, None) => return Err(PyValueError::new_err("deform needs triangles with points")),
    };
    let group_source = groups.or(data.map(|d| d.as_any()));
    let targets = match (targets, moves) {
        (Some(t), None) => explicit_targets(t, positions.len())?,
        (None, Some(m)) => {
            let g = group_source.ok_or_else(|| {
                PyValueError::new_err("moves need groups (a MeshData or a dict of vertex arrays)")
            })?;
            targets_of_moves(py, m, &positions, &groups_of(py, g)?)?
        }
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of targets and moves",
            ))
        }
    };

    let mut callback_error: Option<PyErr> = None;
    let run = guard::run(py, || {
        // The input must be a valid, positively oriented planar mesh, as the CLI asks.
        let mesh = Mesh2::from_indexed(&positions, &tris).map_err(Invalid::Build)?;
        mesh.check().map_err(Invalid::Invariant)?;
        drop(mesh);
        let mut on_step = |s: &StepReport| {
            let Some(cb) = &progress else { return };
            if callback_error.is_some() {
                return;
            }
            Python::attach(|py| {
                let r = serde_json::to_string(s)
                    .map_err(|e| PyValueError::new_err(e.to_string()))
                    .and_then(|t| json::loads(py, &t))
                    .and_then(|d| cb.call1(py, (d,)));
                if let Err(e) = r {
                    callback_error = Some(e);
                }
            });
        };
        deform_with_progress(&positions, &tris, &targets, &opt, &mut on_step)
            .map_err(Invalid::Deform)
    })?;
    if let Some(e) = callback_error {
        return Err(e);
    }
    let done = run.map_err(|e| match e {
        Invalid::Build(e) => build_error(py, &e),
        Invalid::Invariant(e) => invariant_error(py, &e),
        Invalid::Deform(e) => deform_error(py, &e),
    })?;
    Ok(PyDeformed {
        points: arrays::float_rows(py, done.positions).into_any().unbind(),
        triangles: arrays::int_rows(py, &done.triangles).into_any().unbind(),
        report: json::loads(py, &done.report.to_json())?.unbind(),
        success: done.report.success,
    })
}

/// Why a run did not start or stopped.
enum Invalid {
    Build(halfmesh::BuildError),
    Invariant(halfmesh::InvariantError),
    Deform(DeformError),
}

fn deform_error(py: Python<'_>, e: &DeformError) -> PyErr {
    // The reason names the inner variant (`unknown_group`, not `motion`).
    match e {
        DeformError::Motion(m) => raise(py, "DeformError", m, None),
        DeformError::Femwarp(f) => raise(py, "DeformError", f, None),
        DeformError::Swap(s) => raise(py, "DeformError", s, None),
        DeformError::Input(_) => raise(py, "DeformError", e, None),
    }
}
