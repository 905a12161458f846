//! `halfmesh.deform`: the four-step deformation of `halfmesh-deform`.
//!
//! Every call into `halfmesh_deform` is in this file (options, motions,
//! the run), so that following the plugin's API is a local change.

use halfmesh::geom::QualityStats;
use halfmesh::io::{Group, MeshData};
use halfmesh::Mesh2;
use halfmesh_deform::femwarp::Coefficients;
use halfmesh_deform::frames::{follow_path, FrameReport, FrameView, PathOptions};
use halfmesh_deform::motion::{boundary_groups, Motion};
use halfmesh_deform::path::Source;
use halfmesh_deform::pipeline::{deform_with_progress, CoefficientChoice, HeadStart};
use halfmesh_deform::report::{MeshSize, Report, StepReport};
use halfmesh_deform::topology::boundary_edges;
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
///     points: float64 ``(n, 2)``, the deformed positions (in one step: the
///         input's vertex order; along a path, the adapted mesh's vertices).
///     triangles: int64 ``(m, 3)`` (edge swaps change them; along a path,
///         splits and collapses change their count too).
///     report: dict, the quality after every step, and ``"frames"`` (one
///         entry per frame) along a path: the CLI's ``report.json``.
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

/// The motion of `moves` (a list of moves, or a whole motion.json dict).
fn motion_of(py: Python<'_>, moves: &Bound<'_, PyAny>) -> PyResult<Motion> {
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
    Motion::from_json(&text).map_err(|e| raise(py, "DeformError", &e, None))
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
/// ``moves``, the ``"moves"`` list of a motion.json (or the whole dict,
/// with ``"frames"`` and keyframes: ``{"boundary": name, "translate":
/// [dx, dy]}``, ``"rotate"``, ``"scale"``, ``"keyframes"``) applied to
/// named boundary ``groups`` (a ``MeshData`` or a dict of name -> vertex
/// indices). Boundary vertices not moved stay fixed.
///
/// ``frames`` (default: the motion's own, else 1) follows the motion along
/// its path in that many steps, each with all four steps and, when
/// ``adapt``, splits and collapses that hold the mesh density; the result
/// then has its own vertices and triangles. A single step that leaves
/// triangles inverted, or ends short of the quality targets (IMR average
/// 1.05x, maximum 1.5x the initial), falls back to the path, as the command
/// line does; a valid single step is kept when the path fails.
///
/// The command line's options: ``optimizer`` (``"fast"`` or ``"paper"``),
/// ``steps`` (of 1 FEMWARP, 2 untangle, 3 swaps, 4 smoothing),
/// ``isotropic``, ``alpha`` and ``beta``. ``progress`` is called with each
/// step's report (a dict) as the step ends, and with each frame's report
/// along a path. The GIL is released while the steps run. Raises
/// ``DeformError`` for a bad motion (one that leaves the domain at some
/// frame included) or a failed solve; a mesh left tangled is not an error
/// (``success`` is False).
#[pyfunction]
#[pyo3(signature = (points, triangles=None, targets=None, *, moves=None, groups=None, frames=None, adapt=true, optimizer="fast", steps=vec![1, 2, 3, 4], isotropic=false, alpha=None, beta=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn deform(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    triangles: Option<&Bound<'_, PyAny>>,
    targets: Option<&Bound<'_, PyAny>>,
    moves: Option<&Bound<'_, PyAny>>,
    groups: Option<&Bound<'_, PyAny>>,
    frames: Option<usize>,
    adapt: bool,
    optimizer: &str,
    steps: Vec<u8>,
    isotropic: bool,
    alpha: Option<f64>,
    beta: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyDeformed> {
    let opt = options(optimizer, &steps, isotropic, alpha, beta)?;
    if frames == Some(0) {
        return Err(PyValueError::new_err("frames must be at least 1"));
    }
    let data = points.cast::<PyMeshData>().ok();
    let mut input = match (data, triangles) {
        (Some(d), None) => {
            let d = d.get().to_data(py)?;
            if !d.is_planar() {
                return Err(PyValueError::new_err(
                    "the mesh is not planar (some z is not 0)",
                ));
            }
            d
        }
        (None, Some(t)) => {
            let p = arrays::planar_points(points, "points")?;
            MeshData {
                positions: p.iter().map(|q| [q[0], q[1], 0.0]).collect(),
                triangles: arrays::index_rows::<3>(t, "triangles")?,
                ..MeshData::default()
            }
        }
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "give either a MeshData or points and triangles, not both",
            ))
        }
        (None, None) => return Err(PyValueError::new_err("deform needs triangles with points")),
    };
    counter_clockwise(py, &mut input)?;
    // As the command line: lines inside the domain are named and left out.
    for (name, n) in halfmesh_deform::path::drop_interior_lines(&mut input) {
        py.import("warnings")?.call_method1(
            "warn",
            (format!(
                "{n} line element(s) of group {name:?} lie inside the domain, not on its boundary; only boundary groups are kept and moved, so they are left out"
            ),),
        )?;
    }
    let positions = input.positions_2d();
    let named = match groups {
        Some(g) => groups_of(py, g)?,
        None => boundary_groups(&input),
    };
    let (source, targets) = match (targets, moves) {
        (Some(t), None) => {
            let t = explicit_targets(t, positions.len())?;
            (Source::Targets(t.clone()), t)
        }
        (None, Some(m)) => {
            if named.is_empty() {
                return Err(PyValueError::new_err(
                    "moves need groups (a MeshData or a dict of vertex arrays)",
                ));
            }
            let motion = motion_of(py, m)?;
            let slides = motion.slides(&positions, &boundary_edges(&input.triangles), &named);
            let t = motion
                .resolve_sliding(&positions, &named, motion.time_span().1, &slides)
                .map_err(|e| raise(py, "DeformError", &e, None))?;
            (Source::Motion(Box::new(motion), slides), t)
        }
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of targets and moves",
            ))
        }
    };
    let n_frames = frames.unwrap_or_else(|| source.frame_count());

    let callback = |py: Python<'_>, json_text: Result<String, serde_json::Error>| -> PyResult<()> {
        let Some(cb) = &progress else { return Ok(()) };
        let text = json_text.map_err(|e| PyValueError::new_err(e.to_string()))?;
        cb.call1(py, (json::loads(py, &text)?,)).map(drop)
    };
    let mut callback_error: Option<PyErr> = None;
    let run = guard::run(py, || {
        // The input must be a valid, positively oriented planar mesh, as the CLI asks.
        let mesh = Mesh2::from_indexed(&positions, &input.triangles).map_err(Invalid::Build)?;
        mesh.check().map_err(Invalid::Invariant)?;
        drop(mesh);
        let mut report_to_python = |text: Result<String, serde_json::Error>| {
            if progress.is_none() || callback_error.is_some() {
                return;
            }
            Python::attach(|py| {
                if let Err(e) = callback(py, text) {
                    callback_error = Some(e);
                }
            });
        };
        if let Source::Motion(m, _) = &source {
            // The whole path is checked before any work, as the CLI does.
            m.check_path(
                &positions,
                &boundary_edges(&input.triangles),
                &named,
                n_frames,
            )
            .map_err(|e| Invalid::Deform(DeformError::Motion(e)))?;
        }
        let (mut prior, mut head) = (None, None);
        // A valid one-step result short of the quality targets, kept in case
        // the increments fail (the command line's rule).
        let mut one_step = None;
        if n_frames == 1 {
            let mut on_step = |s: &StepReport| report_to_python(serde_json::to_string(s));
            // The increments below follow a failed attempt.
            let one = Options {
                increments_follow: true,
                ..opt.clone()
            };
            let done =
                deform_with_progress(&positions, &input.triangles, &targets, &one, &mut on_step)
                    .map_err(Invalid::Deform)?;
            if done.report.success {
                if done.report.quality_shortfall().is_none() {
                    return Ok((done.positions, done.triangles, done.report));
                }
                one_step = Some((done.positions, done.triangles, done.report.clone()));
            }
            prior = Some(done.report);
            head = done.head_start;
        }
        let mut on_frame = |f: &FrameView| -> Result<(), DeformError> {
            report_to_python(serde_json::to_string(f.report));
            Ok(())
        };
        let path = along_path(
            &input,
            &named,
            &source,
            n_frames,
            &opt,
            adapt,
            prior,
            head,
            &mut on_frame,
        )
        .map_err(Invalid::Deform)?;
        Ok(match one_step {
            Some(kept) if !path.2.success => kept,
            _ => path,
        })
    })?;
    if let Some(e) = callback_error {
        return Err(e);
    }
    let (points, triangles, report) = run.map_err(|e| match e {
        Invalid::Build(e) => build_error(py, &e),
        Invalid::Invariant(e) => invariant_error(py, &e),
        Invalid::Deform(e) => deform_error(py, &e),
    })?;
    Ok(PyDeformed {
        points: arrays::float_rows(py, points).into_any().unbind(),
        triangles: arrays::int_rows(py, &triangles).into_any().unbind(),
        report: json::loads(py, &report.to_json())?.unbind(),
        success: report.success,
    })
}

/// Final positions, triangles and the report of a run.
type Deformation = (Vec<[f64; 2]>, Vec<[u32; 3]>, Report);

/// `input` with the boundary edges of each named group as tagged line
/// elements (tag = position in `named` + 1), which the frame loop follows
/// through its splits and collapses. A `MeshData` input keeps its own.
fn tagged(input: &MeshData, named: &[(String, Vec<u32>)]) -> MeshData {
    if !input.lines.is_empty() {
        return input.clone();
    }
    let mut group_of = vec![0u32; input.positions.len()];
    for (k, (_, verts)) in named.iter().enumerate() {
        for &v in verts {
            if let Some(g) = group_of.get_mut(v as usize) {
                *g = k as u32 + 1;
            }
        }
    }
    let mut out = input.clone();
    for e in boundary_edges(&input.triangles) {
        let (a, b) = (group_of[e[0] as usize], group_of[e[1] as usize]);
        if a != 0 && a == b {
            out.lines.push(e);
            out.line_tags.push(a);
        }
    }
    out.groups = named
        .iter()
        .enumerate()
        .map(|(k, (name, _))| Group {
            dim: 1,
            tag: k as u32 + 1,
            name: name.clone(),
        })
        .collect();
    out
}

/// Follows the motion in `n` frames from `input` (the frame loop of the
/// CLI, without its files). `prior` is a failed one-step attempt, kept in
/// the report's steps; `head` is where its sub-steps got to, from where
/// the increments go on.
#[allow(clippy::too_many_arguments)]
fn along_path(
    input: &MeshData,
    named: &[(String, Vec<u32>)],
    source: &Source,
    n: usize,
    opt: &Options,
    adapt: bool,
    prior: Option<Report>,
    head: Option<HeadStart>,
    on_frame: &mut dyn FnMut(&FrameView) -> Result<(), DeformError>,
) -> Result<Deformation, DeformError> {
    let mesh = tagged(input, named);
    let start = halfmesh_deform::path::start(&mesh, &[]).map_err(DeformError::Input)?;
    let positions = mesh.positions_2d();
    let (times, along) = source.schedule(&positions, &boundary_edges(&input.triangles), n);
    let popt = PathOptions::following(opt, adapt, source.boundary_edits(), prior.as_ref(), head);
    let initial = QualityStats::of(&start.state.positions, &start.state.triangles);
    let outcome = follow_path(
        start.state,
        &start.names,
        &times,
        along.as_ref(),
        &popt,
        on_frame,
    )?;
    let frames: Vec<FrameReport> = outcome.frames;
    let report = Report {
        mesh: MeshSize {
            triangles: outcome.mesh.triangles.len(),
            vertices: outcome.mesh.positions.len(),
        },
        initial,
        steps: prior.map(|r| r.steps).unwrap_or_default(),
        frames,
        success: outcome.success,
        message: outcome.message,
    };
    Ok((outcome.mesh.positions, outcome.mesh.triangles, report))
}

/// Reverses a mesh whose triangles all turn clockwise (a surface facing
/// down, as Gmsh meshes a curve loop drawn clockwise), with a warning, as
/// the command line does. A mesh whose triangles disagree, or that has a
/// flat one, and out-of-range indices are left to the checks after.
fn counter_clockwise(py: Python<'_>, input: &mut MeshData) -> PyResult<()> {
    use halfmesh_deform::topology::{make_counter_clockwise, Orientation};
    let n = input.positions.len();
    if input.triangles.iter().flatten().any(|&v| v as usize >= n) {
        return Ok(());
    }
    match make_counter_clockwise(&input.positions_2d(), &mut input.triangles) {
        Orientation::CounterClockwise => Ok(()),
        Orientation::Clockwise => {
            py.import("warnings")?.call_method1(
                "warn",
                ("every triangle turns clockwise (the surface faces -z); they are reversed, and the result turns counter-clockwise",),
            )?;
            Ok(())
        }
        // The invariant check names the triangle (an InvariantError).
        Orientation::Mixed { .. } => Ok(()),
    }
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
