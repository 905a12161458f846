//! Between the file-level [`MeshData`] and the half-edge [`Mesh2`] / [`Mesh3`].
//!
//! To a mesh: triangle tags become face tags; each line element must be an edge of the
//! triangles, and its tag becomes the edge tag and the tag of both its vertices (a vertex
//! on lines of two different tags keeps the first). Back: vertices, faces and face tags
//! in the mesh's row order, and every tagged edge as a line with its tag.

use super::{Group, MeshData};
use crate::mesh::{BuildError, Mesh, Mesh2, Mesh3, Point};

/// Why a [`MeshData`] cannot become a half-edge mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConvertError {
    /// A planar mesh was asked for, but some vertex has `z != 0`.
    #[error("vertex {vertex} has z = {z}: not a planar mesh")]
    NotPlanar {
        /// The first vertex off the plane.
        vertex: usize,
        /// Its z.
        z: f64,
    },
    /// The triangles do not form a valid half-edge mesh.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// A tag array does not match its elements.
    #[error("{what}: {got} tags for {want} elements")]
    TagCount {
        /// Which array.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of elements.
        want: usize,
    },
    /// A line element refers to a vertex that does not exist.
    #[error("line {line} refers to vertex {index}, but there are only {n_vertices} vertices")]
    LineIndexOutOfRange {
        /// Index of the line.
        line: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of vertices.
        n_vertices: usize,
    },
    /// A line element joins two vertices that no triangle edge joins.
    #[error("line {line} ({a}, {b}) is not an edge of the triangle mesh")]
    LineNotAnEdge {
        /// Index of the line.
        line: usize,
        /// One endpoint.
        a: u32,
        /// The other endpoint.
        b: u32,
    },
}

/// A half-edge mesh of either kind, as [`to_mesh`] chooses.
#[derive(Debug, Clone)]
pub enum AnyMesh {
    /// Every z was 0.
    Planar(Mesh2),
    /// A surface in 3D.
    Surface(Mesh3),
}

/// A planar mesh when every z is exactly 0, a surface mesh otherwise.
pub fn to_mesh(data: &MeshData) -> Result<AnyMesh, ConvertError> {
    if data.is_planar() {
        to_mesh2(data).map(AnyMesh::Planar)
    } else {
        to_mesh3(data).map(AnyMesh::Surface)
    }
}

/// The planar half-edge mesh of `data` (which must have every z = 0), with tags.
pub fn to_mesh2(data: &MeshData) -> Result<Mesh2, ConvertError> {
    if let Some((vertex, p)) = data.positions.iter().enumerate().find(|(_, p)| p[2] != 0.0) {
        return Err(ConvertError::NotPlanar { vertex, z: p[2] });
    }
    build(&data.positions_2d(), data)
}

/// The surface half-edge mesh of `data`, with tags.
pub fn to_mesh3(data: &MeshData) -> Result<Mesh3, ConvertError> {
    build(&data.positions, data)
}

fn build<P: Point>(positions: &[P], data: &MeshData) -> Result<Mesh<P>, ConvertError> {
    let count = |what, got: usize, want: usize| {
        if got == want {
            Ok(())
        } else {
            Err(ConvertError::TagCount { what, got, want })
        }
    };
    count(
        "triangle_tags",
        data.triangle_tags.len(),
        data.triangles.len(),
    )?;
    count("line_tags", data.line_tags.len(), data.lines.len())?;
    let mut mesh = Mesh::from_indexed(positions, &data.triangles)?;
    // Right after building, the exported rows are the input rows.
    let ix = mesh.to_indexed();
    for (&f, &t) in ix.face_ids.iter().zip(&data.triangle_tags) {
        mesh.set_face_tag(f, t);
    }
    let n = ix.vertex_ids.len();
    for (line, (l, &tag)) in data.lines.iter().zip(&data.line_tags).enumerate() {
        let vid = |index: u32| {
            ix.vertex_ids
                .get(index as usize)
                .copied()
                .ok_or(ConvertError::LineIndexOutOfRange {
                    line,
                    index,
                    n_vertices: n,
                })
        };
        let (a, b) = (vid(l[0])?, vid(l[1])?);
        let e = mesh.find_edge(a, b).ok_or(ConvertError::LineNotAnEdge {
            line,
            a: l[0],
            b: l[1],
        })?;
        if tag != 0 {
            mesh.set_edge_tag(e, tag);
            for v in [a, b] {
                if mesh.vertex_tag(v) == Some(0) {
                    mesh.set_vertex_tag(v, tag);
                }
            }
        }
    }
    Ok(mesh)
}

/// The [`MeshData`] of a planar mesh (z = 0), carrying `groups` over.
pub fn from_mesh2(mesh: &Mesh2, groups: &[Group]) -> MeshData {
    from_mesh(mesh, groups)
}

/// The [`MeshData`] of a surface mesh, carrying `groups` over.
pub fn from_mesh3(mesh: &Mesh3, groups: &[Group]) -> MeshData {
    from_mesh(mesh, groups)
}

fn from_mesh<P: Point>(mesh: &Mesh<P>, groups: &[Group]) -> MeshData {
    let ix = mesh.to_indexed();
    let (lines, line_tags) = ix.tagged_edges.iter().copied().unzip();
    MeshData {
        positions: ix.positions.iter().map(Point::to_3d).collect(),
        triangles: ix.faces,
        triangle_tags: ix.face_tags,
        lines,
        line_tags,
        groups: groups.to_vec(),
    }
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
            triangle_tags: vec![5, 6],
            lines: vec![[0, 1], [2, 3]],
            line_tags: vec![1, 2],
            groups: vec![Group {
                dim: 1,
                tag: 1,
                name: "bottom".into(),
            }],
        }
    }

    #[test]
    fn tags_go_to_faces_edges_and_vertices_and_back() {
        let d = square();
        let m = to_mesh2(&d).unwrap();
        let ix = m.to_indexed();
        assert_eq!(ix.face_tags, vec![5, 6]);
        assert_eq!(ix.vertex_tags, vec![1, 1, 2, 2]);
        let back = from_mesh2(&m, &d.groups);
        assert_eq!(back.positions, d.positions);
        assert_eq!(back.triangles, d.triangles);
        assert_eq!(back.triangle_tags, d.triangle_tags);
        let mut lines: Vec<_> = back
            .lines
            .iter()
            .zip(&back.line_tags)
            .map(|(l, &t)| ([l[0].min(l[1]), l[0].max(l[1])], t))
            .collect();
        lines.sort_unstable();
        assert_eq!(lines, vec![([0, 1], 1), ([2, 3], 2)]);
        assert_eq!(back.groups, d.groups);
    }

    #[test]
    fn bad_lines_and_non_planar_input() {
        let mut d = square();
        d.lines.push([1, 3]);
        d.line_tags.push(1);
        assert_eq!(
            to_mesh2(&d).unwrap_err(),
            ConvertError::LineNotAnEdge {
                line: 2,
                a: 1,
                b: 3
            }
        );
        d.lines[2] = [1, 9];
        assert!(matches!(
            to_mesh2(&d),
            Err(ConvertError::LineIndexOutOfRange { index: 9, .. })
        ));
        let mut d = square();
        d.positions[2][2] = 0.5;
        assert!(matches!(
            to_mesh2(&d),
            Err(ConvertError::NotPlanar { vertex: 2, .. })
        ));
        assert!(matches!(to_mesh(&d), Ok(AnyMesh::Surface(_))));
        let m3 = to_mesh3(&d).unwrap();
        assert_eq!(from_mesh3(&m3, &[]).positions, d.positions);
    }
}
