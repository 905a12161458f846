//! `halfmesh info IN`: counts, components, boundary loops, groups, genus, quality.

use super::{format_name, print_json, read_input};
use crate::args::Report;
use crate::error::CliResult;
use crate::meshconv::{build, AnyMesh};
use crate::topology::{topology, Topology};
use halfmesh::geom::QualityStats;
use halfmesh::io::MeshData;
use halfmesh::Mesh2;
use serde::Serialize;
use std::collections::BTreeMap;

/// One group of elements: a named tag, or a tag in use without a name.
#[derive(Debug, Serialize)]
struct GroupInfo {
    /// 2 for triangles, 1 for lines.
    dim: u8,
    /// The tag.
    tag: u32,
    /// Its name, when the file gives one.
    name: Option<String>,
    /// Number of triangles (dim 2) or line elements (dim 1) with this tag.
    elements: usize,
    /// Number of distinct vertices of those elements.
    vertices: usize,
}

/// The `info` report.
#[derive(Debug, Serialize)]
struct Info {
    /// The input path as given.
    file: String,
    /// The format it was read as.
    format: Option<String>,
    /// `planar` (every z = 0) or `surface`.
    kind: &'static str,
    /// Counts, components and boundary loops (flattened into the report).
    #[serde(flatten)]
    topology: Topology,
    /// Every named group and every tag in use.
    groups: Vec<GroupInfo>,
    /// IMR statistics, planar meshes with at least one triangle only.
    quality: Option<QualityStats>,
}

/// Quality statistics of the faces of a planar mesh.
pub(crate) fn planar_quality(m: &Mesh2) -> QualityStats {
    QualityStats::from_triangles(m.faces().filter_map(|f| m.face_positions(f)))
}

fn groups(d: &MeshData) -> Vec<GroupInfo> {
    // (dim, tag) -> (elements, vertices); BTreeMap for a stable order.
    let mut seen: BTreeMap<(u8, u32), (usize, Vec<u32>)> = BTreeMap::new();
    for (t, &tag) in d.triangles.iter().zip(&d.triangle_tags) {
        let e = seen.entry((2, tag)).or_default();
        e.0 += 1;
        e.1.extend_from_slice(t);
    }
    for (l, &tag) in d.lines.iter().zip(&d.line_tags) {
        let e = seen.entry((1, tag)).or_default();
        e.0 += 1;
        e.1.extend_from_slice(l);
    }
    for g in &d.groups {
        seen.entry((g.dim, g.tag)).or_default();
    }
    seen.into_iter()
        // Untagged triangles of a file without any groups say nothing.
        .filter(|&((dim, tag), _)| !(tag == 0 && dim == 2 && d.groups.is_empty()))
        .map(|((dim, tag), (elements, mut v))| {
            v.sort_unstable();
            v.dedup();
            GroupInfo {
                dim,
                tag,
                name: d.group_name(dim, tag).map(str::to_string),
                elements,
                vertices: v.len(),
            }
        })
        .collect()
}

/// Runs `info`.
pub fn run(a: &Report, json: bool) -> CliResult {
    let data = read_input(&a.input, a.format)?;
    let built = build(&data, &a.input)?;
    let (kind, topology, quality) = match &built.mesh {
        AnyMesh::Planar(m) => {
            // No triangles, no statistics (rather than a row of zeros).
            let q = (m.n_faces() > 0).then(|| planar_quality(m));
            ("planar", topology(m, &data), q)
        }
        AnyMesh::Surface(m) => ("surface", topology(m, &data), None),
    };
    let info = Info {
        file: a.input.display().to_string(),
        format: format_name(&a.input, a.format),
        kind,
        topology,
        groups: groups(&data),
        quality,
    };
    if json {
        print_json(&info);
    } else {
        print_text(&info);
    }
    Ok(())
}

fn print_text(i: &Info) {
    let t = &i.topology;
    outln!(
        "{} ({}): {} mesh",
        i.file,
        i.format.as_deref().unwrap_or("?"),
        i.kind
    );
    outln!(
        "  {} vertices, {} edges, {} triangles; Euler characteristic {}",
        t.vertices,
        t.edges,
        t.faces,
        t.euler_characteristic
    );
    if t.isolated_vertices > 0 {
        outln!("  {} isolated vertices", t.isolated_vertices);
    }
    outln!("components: {}", t.components.len());
    for (k, c) in t.components.iter().enumerate() {
        let genus = c
            .genus
            .map(|g| format!("genus {g}"))
            .unwrap_or_else(|| "genus undefined".into());
        let shape = if c.closed {
            "closed".to_string()
        } else {
            format!("{} boundary loops", c.boundary_loops)
        };
        outln!(
            "  #{k}: {} vertices, {} edges, {} triangles, {shape}, Euler characteristic {}, {genus}",
            c.vertices, c.edges, c.faces, c.euler_characteristic
        );
    }
    if t.boundary_loops.is_empty() {
        outln!("boundary: none");
    } else {
        outln!("boundary loops: {}", t.boundary_loops.len());
        for (k, l) in t.boundary_loops.iter().enumerate() {
            let mut g = l.groups.join(", ");
            if l.untagged_edges > 0 {
                if !g.is_empty() {
                    g.push_str(", ");
                }
                g.push_str(&format!("{} edges in no group", l.untagged_edges));
            }
            outln!("  #{k}: {} edges, component {}: {g}", l.edges, l.component);
        }
    }
    if !i.groups.is_empty() {
        outln!("groups:");
        for g in &i.groups {
            let what = if g.dim == 2 { "triangles" } else { "lines" };
            outln!(
                "  {}D tag {:>3}  {:<16} {:>8} {what}, {} vertices",
                g.dim,
                g.tag,
                g.name.as_deref().unwrap_or("(no name)"),
                g.elements,
                g.vertices
            );
        }
    }
    if let Some(q) = &i.quality {
        outln!(
            "quality (IMR): min {:.4}  avg {:.4}  RMS {:.4}  max {:.4}  std {:.4}  inverted {}",
            q.min,
            q.avg,
            q.rms,
            q.max,
            q.std,
            q.inverted
        );
    }
}
