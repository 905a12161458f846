//! `halfmesh delaunay IN OUT`: constrained Delaunay flips of a planar mesh.

use super::info::planar_quality;
use super::{print_json, read_input, refuse_clobber, write_output};
use crate::args::Transform;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, to_data, AnyMesh};
use crate::progress::with_spinner;
use halfmesh::geom::QualityStats;
use halfmesh::improve::delaunay::{make_delaunay_with, DelaunayOptions};
use serde::Serialize;

/// The `delaunay` report.
#[derive(Debug, Serialize)]
struct DelaunayOut {
    /// The input path as given.
    input: String,
    /// The file written.
    output: String,
    /// Edge flips made.
    flips: usize,
    /// Unconstrained edges still failing the in-circle test (flip refused or limit hit).
    remaining: usize,
    /// IMR statistics of the input.
    quality_before: QualityStats,
    /// IMR statistics of the output.
    quality_after: QualityStats,
    /// What the output format could not keep (also printed on stderr).
    warnings: Vec<String>,
}

/// Runs `delaunay`. Boundary edges and edges of line groups are constraints, so the
/// boundary groups come out unchanged.
pub fn run(a: &Transform, json: bool) -> CliResult {
    let o = &a.io;
    let target = o.target();
    refuse_clobber(&o.input, &target, o.in_place)?;
    let data = read_input(&o.input, o.input_format)?;
    let built = build(&data, &o.input)?;
    let AnyMesh::Planar(mut mesh) = built.mesh else {
        return Err(CliError::input(
            &o.input,
            "delaunay needs a planar mesh (every z = 0)",
        ));
    };
    // Flips are validated against the exact orientation of the current triangles,
    // which is meaningful only for a valid (counter-clockwise) mesh.
    mesh.check()
        .map_err(|e| CliError::input(&o.input, format!("invariant violated: {e}")))?;
    let before = planar_quality(&mesh);
    let opt = DelaunayOptions {
        keep_tagged_edges: true,
        ..DelaunayOptions::default()
    };
    let rep = with_spinner("Delaunay flips", || make_delaunay_with(&mut mesh, &opt));
    let out = to_data(&mesh, &data, &built.vertex_ids, &o.input)?;
    let warnings = write_output(o, &out)?;
    let r = DelaunayOut {
        input: o.input.display().to_string(),
        output: target.display().to_string(),
        flips: rep.flips,
        remaining: rep.remaining,
        quality_before: before,
        quality_after: planar_quality(&mesh),
        warnings,
    };
    if json {
        print_json(&r);
    } else {
        outln!(
            "{} flips, {} non-Delaunay edges left; wrote {}",
            r.flips,
            r.remaining,
            r.output
        );
        for (what, q) in [("before", &r.quality_before), ("after", &r.quality_after)] {
            outln!(
                "  IMR {what:<6}: min {:.4}  avg {:.4}  RMS {:.4}  max {:.4}  std {:.4}  inverted {}",
                q.min, q.avg, q.rms, q.max, q.std, q.inverted
            );
        }
    }
    Ok(())
}
