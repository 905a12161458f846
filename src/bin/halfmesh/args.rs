//! The command-line grammar (clap derive).

use clap::{Args, Parser, Subcommand};
use halfmesh::io::Format;
use halfmesh::repair::WeldTolerance;
use std::path::PathBuf;

/// Half-edge triangle meshes: inspect, check, repair, convert, improve and draw mesh files.
///
/// Formats are chosen from the file extension (.obj .gltf .glb .msh .vtk .ply .stl .svg .png)
/// unless `--format` / `--input-format` say otherwise. Exit status: 0 on success, 1 when
/// an input is invalid (the message names the file, line or element), 2 on a usage error.
#[derive(Debug, Parser)]
#[command(name = "halfmesh", version, about, max_term_width = 100)]
pub struct Cli {
    /// Print the report as JSON on stdout (stable field names).
    #[arg(long, global = true)]
    pub json: bool,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Counts, boundary loops with their groups, components, Euler characteristic and
    /// genus, and quality statistics for planar meshes.
    Info(Report),
    /// Build the half-edge mesh and check every invariant; prints OK or the error.
    Check(CheckArgs),
    /// Turn a triangle soup or damaged mesh into a valid oriented manifold.
    Repair(RepairArgs),
    /// Convert between mesh formats (the mesh must be valid; see `repair`).
    Convert(Transform),
    /// Constrained Delaunay edge flips on a planar mesh; boundary and tagged
    /// (grouped) edges are kept.
    Delaunay(Transform),
    /// Inverse mean ratio quality table of a planar mesh (min, avg, RMS, max, std, inverted).
    Quality(Report),
    /// Draw a planar mesh coloured by quality as SVG or PNG.
    Render(RenderArgs),
}

/// Arguments of the reporting commands (`info`, `check`, `quality`).
#[derive(Debug, Args)]
pub struct Report {
    /// The mesh file.
    pub input: PathBuf,
    /// Format of the input, overriding its extension.
    #[arg(long, short = 'f', value_name = "F")]
    pub format: Option<Format>,
}

/// Arguments of `check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The mesh file and its format.
    #[command(flatten)]
    pub report: Report,
    /// Also look for pairs of triangles that intersect (other than in the vertices
    /// and edges they share), decided with exact predicates; any pair fails the check.
    #[arg(long)]
    pub self_intersections: bool,
}

/// Where the result goes, for commands that write a mesh.
#[derive(Debug, Args)]
pub struct Output {
    /// The input mesh file.
    pub input: PathBuf,
    /// The output file (may be omitted with `--in-place`).
    #[arg(required_unless_present = "in_place")]
    pub output: Option<PathBuf>,
    /// Format of the output, overriding its extension.
    #[arg(long, short = 'f', value_name = "F")]
    pub format: Option<Format>,
    /// Format of the input, overriding its extension.
    #[arg(long, value_name = "F")]
    pub input_format: Option<Format>,
    /// Allow the output to be the input file (rewritten atomically).
    #[arg(long)]
    pub in_place: bool,
    /// Write PLY or STL as text instead of binary.
    #[arg(long)]
    pub ascii: bool,
}

impl Output {
    /// The output path: OUT, or IN itself with `--in-place` and no OUT.
    pub fn target(&self) -> PathBuf {
        self.output.clone().unwrap_or_else(|| self.input.clone())
    }
}

/// Arguments of `convert` and `delaunay`.
#[derive(Debug, Args)]
pub struct Transform {
    /// Input, output and formats.
    #[command(flatten)]
    pub io: Output,
}

/// Arguments of `repair`.
#[derive(Debug, Args)]
pub struct RepairArgs {
    /// Input, output and formats.
    #[command(flatten)]
    pub io: Output,
    /// Weld vertices closer than this: an absolute distance (`1e-6`), a fraction of
    /// the bounding-box diagonal (`rel:1e-9`), or `exact` (the default: only identical
    /// positions).
    #[arg(long, value_name = "T", value_parser = parse_tolerance, default_value = "exact")]
    pub weld_tolerance: WeldTolerance,
    /// Also write the faces repair removed to this mesh file (in input coordinates).
    #[arg(long, value_name = "FILE")]
    pub keep_removed: Option<PathBuf>,
    /// Collapse zero-area faces with the validated edge collapse instead of deleting
    /// them (keeps closed surfaces closed).
    #[arg(long)]
    pub collapse_slivers: bool,
    /// Fail on a non-orientable component (like a Möbius strip) instead of removing
    /// faces to cut it open.
    #[arg(long)]
    pub fail_on_non_orientable: bool,
    /// Fill the holes (boundary loops up to --max-hole-edges; never the outer boundary
    /// of a planar mesh) with Liepa's minimum-weight triangulation, refined to the
    /// surrounding edge length. Smaller fans at bowtie vertices are removed so that the
    /// holes meeting there are filled as one.
    #[arg(long)]
    pub fill_holes: bool,
    /// Fill only loops of at most N edges (implies --fill-holes).
    #[arg(long, value_name = "N")]
    pub max_hole_edges: Option<usize>,
    /// Smooth the filled patches (umbrella smoothing of their new vertices; implies
    /// --fill-holes).
    #[arg(long)]
    pub fair: bool,
    /// Delete the faces around self-intersections and fill the holes again, for at
    /// most --rounds rounds (implies --fill-holes).
    #[arg(long)]
    pub remove_self_intersections: bool,
    /// Rounds of --remove-self-intersections.
    #[arg(long, value_name = "N", default_value_t = halfmesh::repair::untangle::DEFAULT_ROUNDS)]
    pub rounds: usize,
}

/// Arguments of `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The planar mesh file.
    pub input: PathBuf,
    /// The picture, `.svg` or `.png`.
    pub output: PathBuf,
    /// Show only this region of the plane.
    #[arg(long, value_name = "x0,y0,x1,y1", value_parser = parse_window)]
    pub window: Option<Window>,
    /// Picture width in pixels.
    #[arg(long, value_name = "W", default_value_t = 1200,
          value_parser = clap::value_parser!(u32).range(16..=16384))]
    pub width: u32,
    /// Format of the picture (svg or png), overriding its extension.
    #[arg(long, short = 'f', value_name = "F")]
    pub format: Option<Format>,
    /// Format of the input, overriding its extension.
    #[arg(long, value_name = "F")]
    pub input_format: Option<Format>,
}

/// A zoom window `[x0, y0, x1, y1]` with `x0 < x1` and `y0 < y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window(pub [f64; 4]);

fn parse_window(s: &str) -> Result<Window, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [a, b, c, d] = parts.as_slice() else {
        return Err(format!(
            "expected four numbers x0,y0,x1,y1, got {} values",
            parts.len()
        ));
    };
    let num = |t: &str| -> Result<f64, String> {
        match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(format!("`{t}` is not a finite number")),
        }
    };
    let w = [num(a)?, num(b)?, num(c)?, num(d)?];
    if !(w[0] < w[2] && w[1] < w[3]) {
        return Err("the window needs x0 < x1 and y0 < y1".into());
    }
    Ok(Window(w))
}

fn parse_tolerance(s: &str) -> Result<WeldTolerance, String> {
    let num = |t: &str| -> Result<f64, String> {
        match t.trim().parse::<f64>() {
            Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
            _ => Err(format!("`{t}` is not a finite non-negative number")),
        }
    };
    if s.eq_ignore_ascii_case("exact") {
        Ok(WeldTolerance::Exact)
    } else if let Some(r) = s.strip_prefix("rel:") {
        Ok(WeldTolerance::Relative(num(r)?))
    } else {
        Ok(WeldTolerance::Absolute(num(s)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn grammar_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn windows_and_tolerances() {
        assert_eq!(parse_window("0,1, 2,3"), Ok(Window([0.0, 1.0, 2.0, 3.0])));
        assert!(parse_window("0,1,2").is_err());
        assert!(parse_window("2,0,1,1").is_err());
        assert!(parse_window("0,0,nan,1").is_err());
        assert_eq!(parse_tolerance("exact"), Ok(WeldTolerance::Exact));
        assert_eq!(parse_tolerance("1e-6"), Ok(WeldTolerance::Absolute(1e-6)));
        assert_eq!(parse_tolerance("rel:0.5"), Ok(WeldTolerance::Relative(0.5)));
        assert!(parse_tolerance("-1").is_err());
        assert!(parse_tolerance("rel:inf").is_err());
    }
}
