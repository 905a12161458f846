//! Between the format-neutral [`MeshData`] of the readers and the half-edge [`Mesh`].
//!
//! Building goes through [`halfmesh::io::convert::to_mesh`] (a planar
//! [`Mesh2`](halfmesh::Mesh2) when every `z` is 0, else a surface; line elements tag
//! their edges and vertices); this module adds the file name to its errors and
//! remembers the handle of every input vertex, so that [`to_data`] can give the line
//! elements back in their input order.

use crate::error::{CliError, CliResult};
pub use halfmesh::io::convert::AnyMesh;
use halfmesh::io::convert::{to_mesh, ConvertError};
use halfmesh::io::MeshData;
use halfmesh::{BuildError, Mesh, Point, VertexId};
use std::path::Path;

/// A mesh built from [`MeshData`], with the handle of every input vertex.
#[derive(Debug, Clone)]
pub struct Built {
    /// The half-edge mesh.
    pub mesh: AnyMesh,
    /// `vertex_ids[i]` is the handle of input vertex `i`.
    pub vertex_ids: Vec<VertexId>,
}

/// True for the errors that `halfmesh repair` removes.
fn repairable(e: &ConvertError) -> bool {
    matches!(
        e,
        ConvertError::LineNotAnEdge { .. }
            | ConvertError::Build(
                BuildError::RepeatedVertex { .. }
                    | BuildError::DuplicateFace { .. }
                    | BuildError::NonManifoldEdge { .. }
                    | BuildError::InconsistentOrientation { .. }
                    | BuildError::NonManifoldVertex { .. }
            )
    )
}

/// Builds the half-edge mesh of `data` (read from `path`, named in errors).
pub fn build(data: &MeshData, path: &Path) -> CliResult<Built> {
    // The reader's own check names the file, line or element for index and NaN errors.
    data.validate(path)?;
    let mesh = to_mesh(data).map_err(|e| {
        let hint = if repairable(&e) {
            " (`halfmesh repair` can fix this)"
        } else {
            ""
        };
        // "line N" could be read as a line of the file: say "line element".
        let what = match &e {
            ConvertError::LineNotAnEdge { line, a, b } => {
                format!("line element {line} (vertices {a}, {b}) is not an edge of any triangle")
            }
            e => e.to_string(),
        };
        CliError::input(path, format!("not a valid mesh: {what}{hint}"))
    })?;
    // A fresh mesh lists its vertices in input order.
    let vertex_ids: Vec<VertexId> = match &mesh {
        AnyMesh::Planar(m) => m.vertices().collect(),
        AnyMesh::Surface(m) => m.vertices().collect(),
    };
    if vertex_ids.len() != data.positions.len() {
        return Err(CliError::input(
            path,
            "internal: the mesh build lost vertices",
        ));
    }
    Ok(Built { mesh, vertex_ids })
}

/// The mesh back as [`MeshData`], after edits that kept every vertex (such as flips).
///
/// Triangles and their tags come from `mesh`; the line elements and group names of
/// `original` are carried over, renumbered through `vertex_ids` (the handles of the
/// original vertices). Unlike `io::convert::from_mesh2`, which rebuilds lines from the
/// tagged edges in slot order, this keeps every line (untagged ones too) in the input
/// order, so an unchanged boundary is written unchanged. Fails if a vertex or a line's
/// edge no longer exists.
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
