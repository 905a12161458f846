//! `halfmesh check IN`: build the half-edge mesh and verify every invariant.

use super::{print_json, read_input};
use crate::args::Report;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, AnyMesh};
use serde::Serialize;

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
}

/// Runs `check`: prints `OK` and exits 0, or the build / invariant error and exits 1.
pub fn run(a: &Report, json: bool) -> CliResult {
    let file = a.input.display().to_string();
    let outcome = read_input(&a.input, a.format).and_then(|data| {
        let built = build(&data, &a.input)?;
        let (kind, checked) = match &built.mesh {
            AnyMesh::Planar(m) => ("planar", m.check()),
            AnyMesh::Surface(m) => ("surface", m.check()),
        };
        let counts = match &built.mesh {
            AnyMesh::Planar(m) => (m.n_vertices(), m.n_edges(), m.n_faces()),
            AnyMesh::Surface(m) => (m.n_vertices(), m.n_edges(), m.n_faces()),
        };
        checked
            .map(|()| (kind, counts))
            .map_err(|e| CliError::input(&a.input, format!("invariant violated: {e}")))
    });
    match outcome {
        Ok((kind, (v, e, f))) => {
            if json {
                print_json(&CheckReport {
                    file,
                    ok: true,
                    kind: Some(kind),
                    error: None,
                });
            } else {
                outln!("OK: {file}: {kind} mesh, {v} vertices, {e} edges, {f} triangles");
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
                });
            }
            Err(err)
        }
    }
}
