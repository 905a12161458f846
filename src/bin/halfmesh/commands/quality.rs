//! `halfmesh quality IN`: the IMR quality table of a planar mesh.

use super::info::planar_quality;
use super::{print_json, read_input};
use crate::args::Report;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, AnyMesh};
use halfmesh::geom::{QualityStats, IMR_CAP};
use serde::Serialize;

/// The `quality` report.
#[derive(Debug, Serialize)]
struct QualityReport {
    /// The input path as given.
    file: String,
    /// Number of triangles.
    triangles: usize,
    /// |IMR| values above this are capped before the statistics are taken.
    imr_cap: f64,
    /// min, avg, rms, max, std (capped |IMR|) and inverted (flattened).
    #[serde(flatten)]
    stats: QualityStats,
}

/// Runs `quality`.
pub fn run(a: &Report, json: bool) -> CliResult {
    let data = read_input(&a.input, a.format)?;
    let built = build(&data, &a.input)?;
    let AnyMesh::Planar(m) = &built.mesh else {
        return Err(CliError::input(
            &a.input,
            "quality (inverse mean ratio) needs a planar mesh (every z = 0)",
        ));
    };
    let r = QualityReport {
        file: a.input.display().to_string(),
        triangles: m.n_faces(),
        imr_cap: IMR_CAP,
        stats: planar_quality(m),
    };
    if json {
        print_json(&r);
    } else {
        let s = &r.stats;
        outln!(
            "IMR quality of {} ({} triangles; 1 = equilateral)",
            r.file,
            r.triangles
        );
        outln!(
            "{:>10} {:>10} {:>10} {:>10} {:>10} {:>9}",
            "min",
            "avg",
            "RMS",
            "max",
            "std",
            "inverted"
        );
        outln!(
            "{:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>9}",
            s.min,
            s.avg,
            s.rms,
            s.max,
            s.std,
            s.inverted
        );
    }
    Ok(())
}
