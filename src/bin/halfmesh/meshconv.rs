//! Between the format-neutral [`MeshData`] of the readers and the half-edge [`Mesh`].
//!
//! A mesh whose every `z` is 0 becomes a planar [`Mesh2`] (exact orientation rules),
//! anything else a surface [`Mesh3`]. Triangle tags become face tags; each line element
//! must be an edge of the triangles and tags that edge and its two vertices, so boundary
//! groups survive edits that keep those edges.

use crate::error::{CliError, CliResult};
use halfmesh::io::MeshData;
use halfmesh::{BuildError, Mesh, Mesh2, Mesh3, Point, VertexId};
use std::path::Path;

/// A half-edge mesh of either kind.
#[derive(Debug, Clone)]
pub enum AnyMesh {
    /// All `z = 0`.
    Planar(Mesh2),
    /// A surface in 3D.
    Surface(Mesh3),
}

/// A mesh built from [`MeshData`], with the handle of every input vertex.
#[derive(Debug, Clone)]
pub struct Built {
    /// The half-edge mesh.
    pub mesh: AnyMesh,
    /// `vertex_ids[i]` is the handle of input vertex `i`.
    pub vertex_ids: Vec<VertexId>,
}

/// True for the build errors that `halfmesh repair` removes.
fn repairable(e: &BuildError) -> bool {
    matches!(
        e,
        BuildError::RepeatedVertex { .. }
            | BuildError::DuplicateFace { .. }
            | BuildError::NonManifoldEdge { .. }
            | BuildError::InconsistentOrientation { .. }
            | BuildError::NonManifoldVertex { .. }
    )
}

/// Builds the half-edge mesh of `data` (read from `path`, named in errors).
pub fn build(data: &MeshData, path: &Path) -> CliResult<Built> {
    data.validate(path)?;
    if data.is_planar() {
        let (mesh, ids) = build_tagged(&data.positions_2d(), data, path)?;
        Ok(Built {
            mesh: AnyMesh::Planar(mesh),
            vertex_ids: ids,
        })
    } else {
        let (mesh, ids) = build_tagged(&data.positions, data, path)?;
        Ok(Built {
            mesh: AnyMesh::Surface(mesh),
            vertex_ids: ids,
        })
    }
}

fn build_tagged<P: Point>(
    positions: &[P],
    data: &MeshData,
    path: &Path,
) -> CliResult<(Mesh<P>, Vec<VertexId>)> {
    let mut mesh = Mesh::from_indexed(positions, &data.triangles).map_err(|e| {
        let hint = if repairable(&e) {
            " (`halfmesh repair` can fix this)"
        } else {
            ""
        };
        CliError::input(path, format!("not a valid mesh: {e}{hint}"))
    })?;
    // A fresh mesh lists vertices and faces in input order.
    let ids: Vec<VertexId> = mesh.vertices().collect();
    let faces: Vec<_> = mesh.faces().collect();
    if ids.len() != positions.len() || faces.len() != data.triangles.len() {
        return Err(CliError::input(path, "mesh build lost elements"));
    }
    for (&f, &t) in faces.iter().zip(&data.triangle_tags) {
        mesh.set_face_tag(f, t);
    }
    for (i, (l, &t)) in data.lines.iter().zip(&data.line_tags).enumerate() {
        let (Some(&a), Some(&b)) = (ids.get(l[0] as usize), ids.get(l[1] as usize)) else {
            return Err(CliError::input(
                path,
                format!("line element {i}: vertex index out of range"),
            ));
        };
        let Some(e) = mesh.find_edge(a, b) else {
            return Err(CliError::input(
                path,
                format!(
                    "line element {i} (vertices {}, {}) is not an edge of any triangle",
                    l[0], l[1]
                ),
            ));
        };
        if t != 0 {
            mesh.set_edge_tag(e, t);
            mesh.set_vertex_tag(a, t);
            mesh.set_vertex_tag(b, t);
        }
    }
    Ok((mesh, ids))
}

/// The mesh back as [`MeshData`], after edits that kept every vertex (such as flips).
///
/// Triangles and their tags come from `mesh`; the line elements and group names of
/// `original` are carried over, renumbered through `vertex_ids` (the handles of the
/// original vertices). Fails if a vertex or a line's edge no longer exists.
pub fn to_data<P: Point>(
    mesh: &Mesh<P>,
    original: &MeshData,
    vertex_ids: &[VertexId],
    path: &Path,
) -> CliResult<MeshData> {
    let ix = mesh.to_indexed();
    let mut row = std::collections::HashMap::with_capacity(ix.vertex_ids.len());
    for (r, &v) in ix.vertex_ids.iter().enumerate() {
        row.insert(v, r as u32);
    }
    let lost = |what: String| CliError::input(path, format!("internal: {what}"));
    let remap = |i: u32| -> CliResult<u32> {
        vertex_ids
            .get(i as usize)
            .and_then(|v| row.get(v))
            .copied()
            .ok_or_else(|| lost(format!("vertex {i} no longer exists")))
    };
    let mut lines = Vec::with_capacity(original.lines.len());
    for (i, l) in original.lines.iter().enumerate() {
        let (a, b) = (remap(l[0])?, remap(l[1])?);
        if mesh
            .find_edge(ix.vertex_ids[a as usize], ix.vertex_ids[b as usize])
            .is_none()
        {
            return Err(lost(format!("the edge of line element {i} was removed")));
        }
        lines.push([a, b]);
    }
    Ok(MeshData {
        positions: ix.positions.iter().map(Point::to_3d).collect(),
        triangles: ix.faces,
        triangle_tags: ix.face_tags,
        lines,
        line_tags: original.line_tags.clone(),
        groups: original.groups.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> MeshData {
        MeshData {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_tags: vec![7, 7],
            lines: vec![[0, 1], [1, 2]],
            line_tags: vec![1, 2],
            groups: vec![],
        }
    }

    #[test]
    fn tags_follow_lines_and_round_trip() {
        let d = square();
        let b = build(&d, Path::new("sq.obj")).unwrap();
        let AnyMesh::Planar(m) = &b.mesh else {
            panic!("a z = 0 mesh must be planar");
        };
        let e = m.find_edge(b.vertex_ids[1], b.vertex_ids[2]).unwrap();
        assert_eq!(m.edge_tag(e), Some(2));
        assert_eq!(m.vertex_tag(b.vertex_ids[0]), Some(1));
        assert!(m.faces().all(|f| m.face_tag(f) == Some(7)));
        let back = to_data(m, &d, &b.vertex_ids, Path::new("sq.obj")).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn line_off_the_triangles_is_an_error() {
        let mut d = square();
        d.lines.push([1, 3]); // the diagonal not used by the triangles
        d.line_tags.push(1);
        let e = build(&d, Path::new("sq.msh")).unwrap_err().to_string();
        assert!(e.contains("sq.msh") && e.contains("line element 2"), "{e}");
    }

    #[test]
    fn non_manifold_names_the_edge_and_suggests_repair() {
        let mut d = square();
        d.positions.push([0.5, -1.0, 1.0]);
        d.triangles.push([1, 0, 4]);
        d.triangle_tags.push(0);
        d.triangles.push([0, 1, 4]);
        d.triangle_tags.push(0);
        let e = build(&d, Path::new("nm.obj")).unwrap_err().to_string();
        assert!(e.starts_with("nm.obj: not a valid mesh"), "{e}");
        assert!(e.contains("halfmesh repair"), "{e}");
    }
}
