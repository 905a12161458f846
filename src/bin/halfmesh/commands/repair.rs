//! `halfmesh repair IN OUT`: from a triangle soup or damaged mesh to a valid one.

use super::{print_json, read_input, refuse_clobber, same_file, write_output};
use crate::args::RepairArgs;
use crate::error::{CliError, CliResult};
use crate::meshconv::{build, AnyMesh};
use crate::progress::with_spinner;
use crate::topology::topology;
use halfmesh::io::{self, MeshData};
use halfmesh::repair::{
    repair, HoleOptions, NonOrientablePolicy, RepairOptions, RepairReport, Repaired,
};
use serde::Serialize;
use std::collections::HashSet;
use std::path::Path;

/// What happened to the line elements (boundary groups).
#[derive(Debug, Default, Serialize)]
struct LineReport {
    /// Lines carried over to the output.
    kept: usize,
    /// Lines dropped because a vertex was removed, both ends were welded together,
    /// or their edge is no longer an edge of the repaired triangles.
    dropped: usize,
}

/// The repaired mesh, as the half-edge structure sees it.
#[derive(Debug, Serialize)]
struct ResultSummary {
    /// Vertices.
    vertices: usize,
    /// Edges.
    edges: usize,
    /// Triangles.
    faces: usize,
    /// `V − E + F`.
    euler_characteristic: i64,
    /// Connected components.
    components: usize,
    /// Components without boundary.
    closed_components: usize,
    /// Boundary loops.
    boundary_loops: usize,
}

/// The `repair` report.
#[derive(Debug, Serialize)]
struct RepairOut {
    /// The input path as given.
    input: String,
    /// The file written.
    output: String,
    /// What each repair step changed.
    repair: RepairReport,
    /// What happened to the line elements.
    lines: LineReport,
    /// Where the removed faces were written (`--keep-removed`).
    removed_file: Option<String>,
    /// The repaired mesh.
    result: ResultSummary,
    /// What the output format could not keep (also printed on stderr).
    warnings: Vec<String>,
}

/// Carries the line elements over to the repaired vertices, keeping those that are
/// still edges of the output triangles.
fn carry_lines(data: &MeshData, rep: &Repaired) -> (Vec<[u32; 2]>, Vec<u32>, LineReport) {
    let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    let edges: HashSet<(u32, u32)> = rep
        .triangles
        .iter()
        .flat_map(|t| [key(t[0], t[1]), key(t[1], t[2]), key(t[2], t[0])])
        .collect();
    let map = |v: u32| rep.vertex_map.get(v as usize).copied().flatten();
    let (mut lines, mut tags, mut r) = (Vec::new(), Vec::new(), LineReport::default());
    for (l, &t) in data.lines.iter().zip(&data.line_tags) {
        match (map(l[0]), map(l[1])) {
            (Some(a), Some(b)) if a != b && edges.contains(&key(a, b)) => {
                lines.push([a, b]);
                tags.push(t);
                r.kept += 1;
            }
            _ => r.dropped += 1,
        }
    }
    (lines, tags, r)
}

/// The faces repair removed, as a mesh in input coordinates with their input tags.
fn removed_data(data: &MeshData, rep: &Repaired) -> MeshData {
    let (positions, triangles) = rep.removed_mesh(&data.positions, &data.triangles);
    let triangle_tags = rep
        .removed
        .iter()
        .filter(|r| (r.face as usize) < data.triangles.len())
        .map(|r| {
            data.triangle_tags
                .get(r.face as usize)
                .copied()
                .unwrap_or(0)
        })
        .collect();
    MeshData {
        positions,
        triangles,
        triangle_tags,
        lines: Vec::new(),
        line_tags: Vec::new(),
        groups: data.groups.iter().filter(|g| g.dim == 2).cloned().collect(),
    }
}

/// Refuses a `--keep-removed` file that is the input or the output.
fn check_keep_removed(keep: &Path, input: &Path, output: &Path) -> CliResult {
    if same_file(keep, input) || keep == output || same_file(keep, output) {
        return Err(CliError::Usage {
            path: keep.to_path_buf(),
            msg: "--keep-removed must name a file other than the input and the output".into(),
        });
    }
    Ok(())
}

/// Runs `repair`.
pub fn run(a: &RepairArgs, json: bool) -> CliResult {
    let o = &a.io;
    let target = o.target();
    refuse_clobber(&o.input, &target, o.in_place)?;
    if let Some(keep) = &a.keep_removed {
        check_keep_removed(keep, &o.input, &target)?;
    }
    let data = read_input(&o.input, o.input_format)?;
    data.validate(&o.input)?;
    let options = RepairOptions {
        weld: a.weld_tolerance,
        collapse_slivers: a.collapse_slivers,
        non_orientable: if a.fail_on_non_orientable {
            NonOrientablePolicy::Error
        } else {
            NonOrientablePolicy::RemoveFaces
        },
        fill_holes: (a.fill_holes
            || a.fair
            || a.max_hole_edges.is_some()
            || a.remove_self_intersections)
            .then(|| HoleOptions {
                max_edges: a.max_hole_edges.unwrap_or(HoleOptions::default().max_edges),
                fair: a.fair,
                ..HoleOptions::default()
            }),
        remove_self_intersections: a.remove_self_intersections.then_some(a.rounds),
        ..RepairOptions::default()
    };
    let rep = with_spinner("repairing", || {
        repair(&data.positions, &data.triangles, &options)
    })
    .map_err(|e| CliError::input(&o.input, format!("cannot repair: {e}")))?;
    let triangle_tags = rep
        .face_tags(&data.triangle_tags)
        .map_err(|e| CliError::input(&o.input, e))?;
    let (lines, line_tags, line_report) = carry_lines(&data, &rep);
    let out = MeshData {
        positions: rep.positions.clone(),
        triangles: rep.triangles.clone(),
        triangle_tags,
        lines,
        line_tags,
        groups: data.groups.clone(),
    };
    // Repair promises arrays the half-edge build accepts; building also gives the summary.
    let built = build(&out, &o.input)
        .map_err(|e| CliError::input(&o.input, format!("repair left an invalid mesh: {e}")))?;
    let top = match &built.mesh {
        AnyMesh::Planar(m) => topology(m, &out),
        AnyMesh::Surface(m) => topology(m, &out),
    };
    let warnings = write_output(o, &out)?;
    if let Some(keep) = &a.keep_removed {
        let removed = removed_data(&data, &rep);
        with_spinner(format!("writing {}", keep.display()), || {
            io::write_guarded(keep, &removed, None, &[&o.input, &target])
        })?;
    }
    let r = RepairOut {
        input: o.input.display().to_string(),
        output: target.display().to_string(),
        repair: rep.report,
        lines: line_report,
        removed_file: a.keep_removed.as_ref().map(|p| p.display().to_string()),
        result: ResultSummary {
            vertices: top.vertices,
            edges: top.edges,
            faces: top.faces,
            euler_characteristic: top.euler_characteristic,
            components: top.components.len(),
            closed_components: top.components.iter().filter(|c| c.closed).count(),
            boundary_loops: top.boundary_loops.len(),
        },
        warnings,
    };
    if json {
        print_json(&r);
    } else {
        outln!("{}", r.repair);
        if !data.lines.is_empty() {
            outln!(
                "  line elements: {} kept, {} dropped",
                r.lines.kept,
                r.lines.dropped
            );
        }
        let s = &r.result;
        outln!(
            "result: {} vertices, {} edges, {} triangles, Euler characteristic {}, \
             {} components ({} closed), {} boundary loops",
            s.vertices,
            s.edges,
            s.faces,
            s.euler_characteristic,
            s.components,
            s.closed_components,
            s.boundary_loops
        );
        outln!("wrote {}", r.output);
        if let Some(k) = &r.removed_file {
            outln!(
                "wrote the {} removed faces to {k}",
                r.repair.faces_removed()
            );
        }
    }
    Ok(())
}
