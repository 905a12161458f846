//! `halfmesh check IN`: build the half-edge mesh and verify every invariant.

use super::{print_json, read_input};
use crate::args::CheckArgs;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, AnyMesh};
use halfmesh::repair::{intersect::self_intersections, FIRST_IDS};
use serde::Serialize;

/// The self-intersection search's findings.
#[derive(Debug, Serialize)]
struct IntersectionReport {
    /// Pairs of faces that intersect beyond their shared vertices and edges.
    count: usize,
    /// The first pairs, as face indices in file order.
    first: Vec<[u32; 2]>,
}

/// The `check` report.
#[derive(Debug, Serialize)]
struct CheckReport {
    /// The input path as given.
    file: String,
    /// True when the mesh builds and passes every invariant.
    ok: bool,
    /// `planar` or `surface`, when the file could be read.
    kind: Option<&'static str>,
    /// The first problem found (`None` when ok).
    error: Option<String>,
    /// With `--self-intersections`, once the invariants hold (absent otherwise,
    /// so the plain report keeps its fields).
    #[serde(skip_serializing_if = "Option::is_none")]
    self_intersections: Option<IntersectionReport>,
    /// Vertices that no face uses, as `info` counts them (valid, but most tools drop or refuse
    /// them; `halfmesh repair` removes them), when the file could be read.
    #[serde(skip_serializing_if = "Option::is_none")]
    isolated_vertices: Option<usize>,
}

/// Runs `check`: prints `OK` and exits 0, or the build / invariant error and exits 1.
pub fn run(args: &CheckArgs, json: bool) -> CliResult {
    let a = &args.report;
    let file = a.input.display().to_string();
    let mut found = None;
    let mut unused: Option<(usize, Option<usize>)> = None;
    let outcome = read_input(&a.input, a.format).and_then(|data| {
        let used = halfmesh::repair::compact::used_vertices(data.positions.len(), &data.triangles);
        unused = Some((
            used.iter().filter(|u| !**u).count(),
            used.iter().position(|u| !u),
        ));
        let built = build(&data, &a.input)?;
        let (kind, checked) = match &built.mesh {
            AnyMesh::Planar(m) => ("planar", m.check()),
            AnyMesh::Surface(m) => ("surface", m.check()),
        };
        let counts = match &built.mesh {
            AnyMesh::Planar(m) => (m.n_vertices(), m.n_edges(), m.n_faces()),
            AnyMesh::Surface(m) => (m.n_vertices(), m.n_edges(), m.n_faces()),
        };
        checked.map_err(|e| {
            // A planar mesh drawn the other way round (a surface facing -z).
            let turns = |m: &halfmesh::Mesh2, f| {
                let [a, b, c] = m.face_vertices(f)?.map(|v| m.position(v));
                Some(halfmesh::geom::orient2d(a?, b?, c?))
            };
            let clockwise = matches!(&built.mesh, AnyMesh::Planar(m) if m.n_faces() > 0
                && m.faces().all(|f| turns(m, f).is_some_and(|o| o < 0.0)));
            let hint = if clockwise {
                " (every face turns clockwise: the surface faces -z; `halfmesh repair` reverses it)"
            } else {
                ""
            };
            CliError::input(&a.input, format!("invariant violated: {e}{hint}"))
        })?;
        if args.self_intersections {
            let pairs = self_intersections(&data.positions, &data.triangles);
            let r = IntersectionReport {
                count: pairs.len(),
                first: pairs.iter().take(FIRST_IDS).copied().collect(),
            };
            let first = pairs.first().copied();
            found = Some(r);
            if let Some([f, g]) = first {
                let list: Vec<String> = pairs
                    .iter()
                    .take(FIRST_IDS)
                    .map(|p| format!("{}-{}", p[0], p[1]))
                    .collect();
                return Err(CliError::input(
                    &a.input,
                    format!(
                        "{} pairs of faces intersect: faces {f} and {g} first (pairs: {}{})",
                        pairs.len(),
                        list.join(", "),
                        if pairs.len() > FIRST_IDS { ", …" } else { "" }
                    ),
                ));
            }
        }
        Ok((kind, counts))
    });
    match outcome {
        Ok((kind, (v, e, f))) => {
            if json {
                print_json(&CheckReport {
                    file,
                    ok: true,
                    kind: Some(kind),
                    error: None,
                    self_intersections: found,
                    isolated_vertices: unused.map(|u| u.0),
                });
            } else {
                let extra = if found.is_some() {
                    ", no self-intersection"
                } else {
                    ""
                };
                let isolated = match unused {
                    Some((k, Some(first))) if k > 0 => format!(
                        " ({k} isolated: used by no face, vertex {first} first; `halfmesh repair` removes them)"
                    ),
                    _ => String::new(),
                };
                outln!("OK: {file}: {kind} mesh, {v} vertices{isolated}, {e} edges, {f} triangles{extra}");
            }
            Ok(())
        }
        Err(err) => {
            if json {
                print_json(&CheckReport {
                    file,
                    ok: false,
                    kind: None,
                    error: Some(err.to_string()),
                    self_intersections: found,
                    isolated_vertices: unused.map(|u| u.0),
                });
            }
            Err(err)
        }
    }
}
