//! Optional step: collapse zero-area slivers with the mesh's validated edge
//! collapse instead of deleting them.
//!
//! Deleting a flat triangle from a closed surface leaves a hole; collapsing
//! one of its edges removes it together with the neighbour across that edge
//! and keeps the surface closed. For three collinear corners the vertex
//! opposite the longest edge lies between the other two; it is collapsed
//! onto the nearer of them (the other one, or the other edges, are tried when
//! the collapse is refused). Only the half-edge core's [`Mesh::collapse`]
//! changes connectivity, so its validity rules (link condition, boundary
//! rules, and on planar meshes no inverted triangle) hold throughout.
//! Slivers whose collapses are all refused are kept, and reported.

use super::degenerate::is_collinear;
use super::{RemovalReason, RemovedFace, RepairError, StepReport, Work, REMOVED};
use crate::mesh::{Mesh, Point};

/// What [`collapse_slivers`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct SliverReport {
    /// Zero-area faces removed by a collapse (ids: input faces).
    pub collapsed: StepReport,
    /// Their neighbours across the collapsed edge, removed with them (ids: input faces).
    pub neighbours_removed: StepReport,
    /// Vertices merged away by the collapses (ids: input vertices).
    pub vertices_merged: StepReport,
    /// Zero-area faces left in place because every collapse was refused (ids: input faces).
    pub kept: StepReport,
}

/// Collapses the zero-area faces of `work`, which must already be a valid
/// oriented manifold (the output of steps 1 to 6). Planar input (all z = 0)
/// is collapsed as a planar mesh, so no triangle gets inverted.
pub fn collapse_slivers(work: &mut Work) -> Result<SliverReport, RepairError> {
    let flat: Vec<usize> = (0..work.triangles.len())
        .filter(|&f| flat_face(&work.positions, work.triangles[f]))
        .collect();
    if flat.is_empty() {
        return Ok(SliverReport::default());
    }
    if work.positions.iter().all(|p| p[2] == 0.0) {
        let p2: Vec<[f64; 2]> = work.positions.iter().map(|p| [p[0], p[1]]).collect();
        run::<[f64; 2]>(work, &p2)
    } else {
        let p3 = work.positions.clone();
        run::<[f64; 3]>(work, &p3)
    }
}

fn flat_face(p: &[[f64; 3]], t: [u32; 3]) -> bool {
    is_collinear(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize])
}

fn run<P: Point>(work: &mut Work, positions: &[P]) -> Result<SliverReport, RepairError> {
    let mut mesh =
        Mesh::<P>::from_indexed(positions, &work.triangles).map_err(RepairError::Build)?;
    // Tags carry the current row (+1, since 0 means untagged) through the edits.
    let vids: Vec<_> = mesh.vertices().collect();
    for (i, &v) in vids.iter().enumerate() {
        mesh.set_vertex_tag(v, i as u32 + 1);
    }
    let fids: Vec<_> = mesh.faces().collect();
    for (i, &f) in fids.iter().enumerate() {
        mesh.set_face_tag(f, i as u32 + 1);
    }
    let mut report = SliverReport::default();
    let mut merged_into: Vec<u32> = (0..vids.len() as u32).collect();
    let mut reasons: Vec<Option<RemovalReason>> = vec![None; fids.len()];
    let pos3 = |m: &Mesh<P>, v| m.position(v).map(|p| p.to_3d()).unwrap_or([0.0; 3]);
    // A collapse can flatten a neighbour; repeat while collapses succeed.
    let mut refused: Vec<u32> = Vec::new();
    loop {
        let flat: Vec<_> = mesh
            .faces()
            .filter(|&f| {
                mesh.face_vertices(f).is_some_and(|[a, b, c]| {
                    is_collinear(pos3(&mesh, a), pos3(&mesh, b), pos3(&mesh, c))
                })
            })
            .collect();
        let mut progress = false;
        refused.clear();
        for f in flat {
            let Some(vs) = mesh.face_vertices(f) else {
                continue;
            };
            let p = vs.map(|v| pos3(&mesh, v));
            if !is_collinear(p[0], p[1], p[2]) {
                continue;
            }
            let tag = mesh.face_tag(f).unwrap_or(0);
            let d2 = |i: usize, j: usize| (0..3).map(|k| (p[i][k] - p[j][k]).powi(2)).sum::<f64>();
            // m: the corner opposite the longest edge; then the nearer end first.
            let m = (0..3)
                .max_by(|&i, &j| {
                    d2((i + 1) % 3, (i + 2) % 3).total_cmp(&d2((j + 1) % 3, (j + 2) % 3))
                })
                .unwrap_or(0);
            let (x, y) = ((m + 1) % 3, (m + 2) % 3);
            let (near, far) = if d2(m, x) <= d2(m, y) { (x, y) } else { (y, x) };
            let tries = [(m, near), (m, far), (near, m), (far, m), (x, y), (y, x)];
            let mut done = false;
            for (u, v) in tries {
                let Some(h) = mesh.find_halfedge(vs[u], vs[v]) else {
                    continue;
                };
                // Tags must be read before the collapse deletes the faces.
                let beside: Vec<(bool, u32)> = [mesh.face(h), mesh.face(h.twin())]
                    .into_iter()
                    .flatten()
                    .map(|g| (g == f, mesh.face_tag(g).unwrap_or(0)))
                    .collect();
                let (ut, vt) = (
                    mesh.vertex_tag(vs[u]).unwrap_or(0),
                    mesh.vertex_tag(vs[v]).unwrap_or(0),
                );
                if mesh.collapse(h, None).is_err() {
                    continue;
                }
                for (is_sliver, gt) in beside {
                    let Some(row) = (gt as usize).checked_sub(1) else {
                        continue;
                    };
                    let src = work.face_source[row];
                    if is_sliver {
                        report.collapsed.push(src);
                        reasons[row] = Some(RemovalReason::ZeroAreaCollapsed);
                    } else {
                        report.neighbours_removed.push(src);
                        reasons[row] = Some(RemovalReason::CollapsedNeighbour);
                    }
                }
                if let (Some(ur), Some(vr)) =
                    ((ut as usize).checked_sub(1), (vt as usize).checked_sub(1))
                {
                    merged_into[ur] = vr as u32;
                    report.vertices_merged.push(work.vertex_source[ur]);
                }
                done = true;
                progress = true;
                break;
            }
            if !done && tag > 0 {
                refused.push(tag);
            }
        }
        if !progress {
            break;
        }
    }
    for tag in &refused {
        report.kept.push(work.face_source[*tag as usize - 1]);
    }

    // Back to arrays; rows are identified by their tags.
    let out = mesh.to_indexed();
    let old_face_source = std::mem::take(&mut work.face_source);
    let old_vertex_source = std::mem::take(&mut work.vertex_source);
    for (row, reason) in reasons.iter().enumerate() {
        if let Some(reason) = *reason {
            work.removed.push(RemovedFace {
                face: old_face_source[row],
                reason,
            });
        }
    }
    let mut new_row = vec![REMOVED; old_vertex_source.len()];
    for (r, &t) in out.vertex_tags.iter().enumerate() {
        new_row[t as usize - 1] = r as u32;
    }
    // A merged vertex maps to where its survivor went (chains resolved).
    let resolve = |mut v: u32| {
        while merged_into[v as usize] != v {
            v = merged_into[v as usize];
        }
        new_row[v as usize]
    };
    for m in &mut work.vertex_map {
        if *m != REMOVED {
            *m = resolve(*m);
        }
    }
    work.vertex_source = out
        .vertex_tags
        .iter()
        .map(|&t| old_vertex_source[t as usize - 1])
        .collect();
    work.face_source = out
        .face_tags
        .iter()
        .map(|&t| old_face_source[t as usize - 1])
        .collect();
    work.positions = out.positions.iter().map(|p| p.to_3d()).collect();
    work.triangles = out.faces;
    Ok(report)
}
