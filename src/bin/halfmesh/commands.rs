//! The subcommands, one module each, and what they share: reading with a spinner,
//! refusing to overwrite inputs, atomic writing and JSON printing.

mod check;
mod convert;
mod delaunay;
mod info;
mod quality;
mod render;
mod repair;

use crate::args::{Cli, Command, Output};
use crate::error::{CliError, CliResult};
use crate::progress::with_spinner;
use halfmesh::io::{self, Format, MeshData};
use serde::Serialize;
use std::path::Path;

/// Runs the command `cli` asks for.
pub fn run(cli: &Cli) -> CliResult {
    let json = cli.json;
    match &cli.command {
        Command::Info(a) => info::run(a, json),
        Command::Check(a) => check::run(a, json),
        Command::Repair(a) => repair::run(a, json),
        Command::Convert(a) => convert::run(a, json),
        Command::Delaunay(a) => delaunay::run(a, json),
        Command::Quality(a) => quality::run(a, json),
        Command::Render(a) => render::run(a, json),
    }
}

/// Reads a mesh file, under a spinner (big files take a while).
pub(crate) fn read_input(path: &Path, format: Option<Format>) -> CliResult<MeshData> {
    let msg = format!("reading {}", path.display());
    Ok(with_spinner(msg, || io::read(path, format))?)
}

/// The format a file is read or written in, for reports.
pub(crate) fn format_name(path: &Path, given: Option<Format>) -> Option<String> {
    given
        .or_else(|| Format::from_path(path))
        .map(|f| f.to_string())
}

/// True when `a` and `b` are the same existing file (through links, or hard links
/// on Unix).
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses (as a usage error, before any work) to write `output` over `input`.
pub(crate) fn refuse_clobber(input: &Path, output: &Path, in_place: bool) -> CliResult {
    if !in_place && same_file(input, output) {
        return Err(CliError::Usage {
            path: output.to_path_buf(),
            msg: "refusing to overwrite the input file (give --in-place to rewrite it)".into(),
        });
    }
    Ok(())
}

/// Writes `data` to the output of `o` atomically; the input is protected unless
/// `--in-place` was given. Returns warnings about what the output format could not keep.
pub(crate) fn write_output(o: &Output, data: &MeshData) -> CliResult<Vec<String>> {
    let target = o.target();
    let inputs: &[&Path] = if o.in_place { &[] } else { &[&o.input] };
    let msg = format!("writing {}", target.display());
    let options = io::WriteOptions { ascii: o.ascii };
    with_spinner(msg, || {
        io::write_with(&target, data, o.format, inputs, options)
    })?;
    let warnings = lost_in_writing(&target, o.format, data);
    for w in &warnings {
        eprintln!("halfmesh: warning: {}: {w}", target.display());
    }
    Ok(warnings)
}

/// What the file just written at `path` no longer holds of `data`, found by reading it
/// back (so the answer follows what each format really stores).
fn lost_in_writing(path: &Path, format: Option<Format>, data: &MeshData) -> Vec<String> {
    let msg = format!("verifying {}", path.display());
    let back = match with_spinner(msg, || io::read(path, format)) {
        Ok(b) => b,
        Err(e) => return vec![format!("could not read the output back to verify it: {e}")],
    };
    let fmt = format_name(path, format).unwrap_or_else(|| "output".into());
    let mut w = Vec::new();
    let (n, m) = (data.triangles.len(), back.triangles.len());
    if m != n {
        w.push(format!("{n} triangles written, {m} read back"));
    }
    if back.positions.len() != data.positions.len() {
        w.push(format!(
            "{} vertices written, {} read back (the {fmt} format stores corners, so unused \
             vertices are lost and equal ones merged)",
            data.positions.len(),
            back.positions.len()
        ));
    } else if back.positions != data.positions {
        w.push(format!("the {fmt} format rounds coordinates (to f32)"));
    }
    if back.lines.len() < data.lines.len() {
        w.push(format!(
            "the {fmt} format keeps {} of the {} line elements (boundary groups)",
            back.lines.len(),
            data.lines.len()
        ));
    } else {
        let tagged = |d: &MeshData| d.line_tags.iter().filter(|&&t| t != 0).count();
        if tagged(&back) < tagged(data) {
            w.push(format!(
                "the {fmt} format does not keep the group tags of line elements"
            ));
        }
    }
    let missing: Vec<&str> = data
        .groups
        .iter()
        .filter(|g| back.group_tag(g.dim, &g.name).is_none())
        .map(|g| g.name.as_str())
        .collect();
    if !missing.is_empty() {
        w.push(format!(
            "the {fmt} format does not keep the group names {}",
            missing.join(", ")
        ));
    }
    w
}

/// Prints `value` as pretty JSON on stdout.
pub(crate) fn print_json<T: Serialize>(value: &T) {
    // Reports hold only numbers, strings, options and vectors: serialising cannot fail.
    match serde_json::to_string_pretty(value) {
        Ok(s) => outln!("{s}"),
        Err(e) => eprintln!("halfmesh: error: cannot serialise the report: {e}"),
    }
}

/// Counts of a [`MeshData`] for the reports of writing commands.
#[derive(Debug, Serialize)]
pub(crate) struct DataCounts {
    /// Vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Line elements (boundary groups).
    pub lines: usize,
}

impl DataCounts {
    /// The counts of `d`.
    pub fn of(d: &MeshData) -> Self {
        DataCounts {
            vertices: d.positions.len(),
            triangles: d.triangles.len(),
            lines: d.lines.len(),
        }
    }
}
