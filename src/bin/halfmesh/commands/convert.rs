//! `halfmesh convert IN OUT`: rewrite a valid mesh in another format.

use super::{format_name, print_json, read_input, refuse_clobber, write_output, DataCounts};
use crate::args::Transform;
use crate::error::CliResult;
use crate::meshconv::build;
use serde::Serialize;

/// The `convert` report.
#[derive(Debug, Serialize)]
struct ConvertReport {
    /// The input path as given.
    input: String,
    /// The file written.
    output: String,
    /// Its format.
    format: Option<String>,
    /// vertices, triangles, lines written (flattened).
    #[serde(flatten)]
    counts: DataCounts,
    /// What the output format could not keep (also printed on stderr).
    warnings: Vec<String>,
}

/// Runs `convert`. The mesh is built first, so only valid meshes are converted (a
/// soup with defects goes through `halfmesh repair` instead, which reports them).
pub fn run(a: &Transform, json: bool) -> CliResult {
    let o = &a.io;
    let target = o.target();
    refuse_clobber(&o.input, &target, o.in_place)?;
    let data = read_input(&o.input, o.input_format)?;
    build(&data, &o.input)?;
    let warnings = write_output(o, &data)?;
    let r = ConvertReport {
        input: o.input.display().to_string(),
        output: target.display().to_string(),
        format: format_name(&target, o.format),
        counts: DataCounts::of(&data),
        warnings,
    };
    if json {
        print_json(&r);
    } else {
        outln!(
            "wrote {} ({}): {} vertices, {} triangles, {} line elements",
            r.output,
            r.format.as_deref().unwrap_or("?"),
            r.counts.vertices,
            r.counts.triangles,
            r.counts.lines
        );
    }
    Ok(())
}
