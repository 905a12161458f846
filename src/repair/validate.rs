//! The conditions the half-edge builder puts on indexed input, checked on
//! the arrays alone: what [`repair`](super::repair) guarantees for its output,
//! and a quick check for any indexed mesh.

use super::hash::FastMap;
use super::mesh_tables::{across, for_each_vertex_fans, neighbours, Across, Incidence};
use thiserror::Error;

/// The first reason an indexed triangle mesh is not a valid oriented
/// manifold (with boundary).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum Defect {
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// Vertex index.
        vertex: usize,
    },
    /// A face refers to a missing vertex.
    #[error("face {face} refers to vertex {index}, which does not exist")]
    IndexOutOfRange {
        /// Face index.
        face: usize,
        /// The vertex index.
        index: u32,
    },
    /// A face uses one vertex twice.
    #[error("face {face} uses a vertex twice")]
    RepeatedVertex {
        /// Face index.
        face: usize,
    },
    /// Two faces have the same vertex set.
    #[error("face {face} has the same vertices as face {of}")]
    Duplicate {
        /// The later face.
        face: usize,
        /// The earlier face.
        of: usize,
    },
    /// An edge has three or more faces.
    #[error("edge {}-{} is shared by more than two faces", edge[0], edge[1])]
    NonManifoldEdge {
        /// The edge's vertices.
        edge: [u32; 2],
    },
    /// Two neighbours traverse their shared edge in the same direction.
    #[error("faces {face} and {neighbour} are oriented inconsistently")]
    InconsistentOrientation {
        /// A face.
        face: usize,
        /// Its neighbour.
        neighbour: usize,
    },
    /// Several separate fans of faces meet at a vertex.
    #[error("vertex {vertex} is non-manifold (a bowtie of separate fans)")]
    Bowtie {
        /// Vertex index.
        vertex: u32,
    },
}

/// Checks every condition the mesh builder requires: finite coordinates,
/// indices in range, no repeated vertex in a face, no duplicate faces, at
/// most two faces per edge, consistent orientation, no bowtie vertex.
pub fn validate(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<(), Defect> {
    if let Some(vertex) = positions
        .iter()
        .position(|p| p.iter().any(|x| !x.is_finite()))
    {
        return Err(Defect::NonFinite { vertex });
    }
    let mut first: FastMap<[u32; 3], usize> = FastMap::default();
    for (face, t) in triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(Defect::IndexOutOfRange { face, index });
        }
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            return Err(Defect::RepeatedVertex { face });
        }
        let mut s = *t;
        s.sort_unstable();
        let of = *first.entry(s).or_insert(face);
        if of != face {
            return Err(Defect::Duplicate { face, of });
        }
    }
    let inc = Incidence::new(positions.len(), triangles);
    let adj = neighbours(&inc, triangles.len());
    for (i, &x) in adj.iter().enumerate() {
        let t = triangles[i / 3];
        let (a, b) = (t[i % 3], t[(i % 3 + 1) % 3]);
        match across(x) {
            Across::Multiple => {
                return Err(Defect::NonManifoldEdge {
                    edge: [a.min(b), a.max(b)],
                })
            }
            Across::Face { face, same: true } => {
                return Err(Defect::InconsistentOrientation {
                    face: i / 3,
                    neighbour: face as usize,
                })
            }
            _ => {}
        }
    }
    let mut bowtie = None;
    for_each_vertex_fans(&inc, |v, _, _, n_fans| {
        if n_fans > 1 && bowtie.is_none() {
            bowtie = Some(v);
        }
    });
    match bowtie {
        Some(vertex) => Err(Defect::Bowtie { vertex }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_defect_is_found() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [2.0, 2.0, 0.0],
            [3.0, 2.0, 0.0],
        ];
        assert_eq!(validate(&p, &[[0, 1, 2], [1, 3, 2]]), Ok(()));
        assert_eq!(
            validate(&[[f64::NAN; 3]], &[]),
            Err(Defect::NonFinite { vertex: 0 })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 9]]),
            Err(Defect::IndexOutOfRange { face: 0, index: 9 })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 1]]),
            Err(Defect::RepeatedVertex { face: 0 })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 2], [2, 1, 0]]),
            Err(Defect::Duplicate { face: 1, of: 0 })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
            Err(Defect::NonManifoldEdge { edge: [0, 1] })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 2], [2, 3, 1]]),
            Err(Defect::InconsistentOrientation {
                face: 0,
                neighbour: 1
            })
        );
        assert_eq!(
            validate(&p, &[[0, 1, 2], [2, 4, 5]]),
            Err(Defect::Bowtie { vertex: 2 })
        );
    }
}
