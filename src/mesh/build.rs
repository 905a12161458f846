//! Building a mesh from indexed triangles, and exporting it back.

use super::{FaceId, VertexId};
use super::{FaceLink, Mesh, Point, RingLink, NIL};
use crate::csr::Csr;
use thiserror::Error;

/// Why an indexed triangle list is not a valid oriented manifold mesh.
///
/// Faces and vertices are named by their position in the input arrays.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum BuildError {
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFiniteCoordinate {
        /// Input vertex index.
        vertex: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {index}, but there are only {n_vertices} vertices")]
    IndexOutOfRange {
        /// Input face index.
        face: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of vertices given.
        n_vertices: usize,
    },
    /// A face uses the same vertex twice.
    #[error("face {face} uses vertex {vertex} more than once")]
    RepeatedVertex {
        /// Input face index.
        face: usize,
        /// The repeated vertex.
        vertex: u32,
    },
    /// Two faces have the same three vertices (in either orientation).
    #[error("face {face} duplicates face {first}")]
    DuplicateFace {
        /// The later face.
        face: usize,
        /// The earlier face it repeats.
        first: usize,
    },
    /// An edge is shared by three or more faces.
    #[error("edge ({a}, {b}) is shared by {faces} faces (non-manifold edge)")]
    NonManifoldEdge {
        /// One endpoint.
        a: u32,
        /// The other endpoint.
        b: u32,
        /// How many faces use the edge.
        faces: usize,
    },
    /// Two neighbouring faces traverse their shared edge in the same direction.
    #[error("faces {first} and {face} are inconsistently oriented across edge ({a}, {b})")]
    InconsistentOrientation {
        /// The later face.
        face: usize,
        /// The earlier face.
        first: usize,
        /// Shared edge endpoint (traversed a→b by both).
        a: u32,
        /// Shared edge endpoint.
        b: u32,
    },
    /// The faces around a vertex do not form a single fan (a bowtie vertex).
    #[error("vertex {vertex} is non-manifold: its faces form more than one fan")]
    NonManifoldVertex {
        /// Input vertex index.
        vertex: u32,
    },
    /// More vertices or faces than 32-bit indices can name.
    #[error("too many elements for 32-bit indices")]
    TooLarge,
}

/// A mesh exported to dense arrays, with the handle of every row.
#[derive(Clone, Debug, PartialEq)]
pub struct Indexed<P> {
    /// Vertex positions; row `i` is vertex `vertex_ids[i]`.
    pub positions: Vec<P>,
    /// Faces as counter-clockwise vertex rows; row `j` is face `face_ids[j]`.
    pub faces: Vec<[u32; 3]>,
    /// The handle of each vertex row.
    pub vertex_ids: Vec<VertexId>,
    /// The handle of each face row.
    pub face_ids: Vec<FaceId>,
    /// Vertex tags, by row.
    pub vertex_tags: Vec<u32>,
    /// Face tags, by row.
    pub face_tags: Vec<u32>,
    /// Every edge with a non-zero tag, as (vertex rows, tag), in edge slot order.
    pub tagged_edges: Vec<([u32; 2], u32)>,
}

const NONE: u32 = u32::MAX;

impl<P: Point> Mesh<P> {
    /// Builds a mesh from positions and counter-clockwise triangles.
    ///
    /// Vertices, edges and faces are created in input order, so a fresh
    /// [`Mesh::to_indexed`] returns the input exactly. Unreferenced vertices
    /// become isolated vertices. Orientation is taken as given: a planar mesh
    /// with clockwise faces builds, and [`Mesh::check`] reports the inverted faces.
    pub fn from_indexed(positions: &[P], faces: &[[u32; 3]]) -> Result<Self, BuildError> {
        let nv = positions.len();
        let nf = faces.len();
        // Slots start at 1 and half-edge slots are twice the edge slots.
        if nv + 1 >= NONE as usize || 6 * nf + 2 >= NONE as usize {
            return Err(BuildError::TooLarge);
        }
        if let Some(v) = positions.iter().position(|p| !p.is_finite()) {
            return Err(BuildError::NonFiniteCoordinate { vertex: v });
        }
        for (f, t) in faces.iter().enumerate() {
            for &i in t {
                if i as usize >= nv {
                    return Err(BuildError::IndexOutOfRange {
                        face: f,
                        index: i,
                        n_vertices: nv,
                    });
                }
            }
            if t[0] == t[1] || t[0] == t[2] {
                return Err(BuildError::RepeatedVertex {
                    face: f,
                    vertex: t[0],
                });
            }
            if t[1] == t[2] {
                return Err(BuildError::RepeatedVertex {
                    face: f,
                    vertex: t[1],
                });
            }
        }

        // Corner half-edge i = 3f + k runs faces[f][k] -> faces[f][k+1].
        let org = |i: usize| faces[i / 3][i % 3];
        let dst = |i: usize| faces[i / 3][(i % 3 + 1) % 3];
        let third = |i: usize| faces[i / 3][(i % 3 + 2) % 3];

        // Outgoing corner half-edges per vertex, each with its tip beside it
        // (twin searches read no face rows): twins are found without hashing.
        let ring = Csr::corners_by_vertex(nv, faces, |f, k| {
            ((3 * f + k) as u32, faces[f][(k + 1) % 3])
        })
        .ok_or(BuildError::TooLarge)?;
        let out = |k: usize| ring.items[k].0;
        let outd = |k: usize| ring.items[k].1;
        let outs = |v: u32| ring.row(v as usize).iter().map(|&(c, _)| c);
        let range = |v: u32| ring.range(v as usize);

        let mut twin = vec![NONE; 3 * nf];
        for (i, tw) in twin.iter_mut().enumerate() {
            let (a, b) = (org(i), dst(i));
            // Another face running a -> b too?
            if let Some(k) = range(a).find(|&k| out(k) as usize != i && outd(k) == b) {
                let j = out(k) as usize;
                let (first, later) = (i.min(j) / 3, i.max(j) / 3);
                if third(i) == third(j) {
                    return Err(BuildError::DuplicateFace { face: later, first });
                }
                let count = outs(a).filter(|&k| dst(k as usize) == b).count()
                    + outs(b).filter(|&k| dst(k as usize) == a).count();
                if count >= 3 {
                    return Err(BuildError::NonManifoldEdge { a, b, faces: count });
                }
                return Err(BuildError::InconsistentOrientation {
                    face: later,
                    first,
                    a,
                    b,
                });
            }
            if let Some(k) = range(b).find(|&k| outd(k) == a) {
                let j = out(k) as usize;
                if third(i) == third(j) {
                    return Err(BuildError::DuplicateFace {
                        face: i.max(j) / 3,
                        first: i.min(j) / 3,
                    });
                }
                *tw = j as u32;
            }
        }

        // A twinless corner a -> b leaves a boundary half-edge b -> a: at most one per vertex.
        let mut bout = vec![NONE; nv];
        for (i, &tw) in twin.iter().enumerate() {
            if tw == NONE {
                let b = dst(i) as usize;
                if bout[b] != NONE {
                    return Err(BuildError::NonManifoldVertex { vertex: b as u32 });
                }
                bout[b] = i as u32;
            }
        }

        // Fans, on the flat arrays: from the corner with no clockwise neighbour
        // (or any corner of a closed fan), walking counter-clockwise — to the
        // twin of the corner before it in its face — must reach every corner.
        let prevc = |j: usize| 3 * (j / 3) + (j % 3 + 2) % 3;
        for v in 0..nv {
            let r = range(v as u32);
            let deg = r.len();
            if deg == 0 {
                continue;
            }
            let mut first = out(r.start) as usize;
            let mut ends = 0;
            for k in r {
                if twin[out(k) as usize] == NONE {
                    ends += 1;
                    first = out(k) as usize;
                }
            }
            let mut count = 0;
            let mut j = first;
            while ends <= 1 && count <= deg {
                count += 1;
                match twin[prevc(j)] {
                    NONE => break,
                    t if t as usize == first => break,
                    t => j = t as usize,
                }
            }
            if ends > 1 || count != deg {
                return Err(BuildError::NonManifoldVertex { vertex: v as u32 });
            }
        }

        // Exact sizes up front: no regrowth while building, no slack left behind.
        let ne = twin
            .iter()
            .enumerate()
            .filter(|&(i, &t)| t == NONE || t as usize > i)
            .count();
        let mut mesh = Mesh::with_capacity(nv, ne, nf);
        // A fresh store hands out slots 1, 2, … in order: input vertex i is
        // slot i + 1, input face f is slot f + 1.
        for &p in positions {
            mesh.add_vertex(p, 0);
        }
        for _ in 0..nf {
            mesh.add_face(NONE, 0);
        }
        debug_assert_eq!(mesh.vs.slots(), nv + 1);
        debug_assert_eq!(mesh.fs.slots(), nf + 1);
        // Half-edge slot of every corner; the opposite side of a twinless
        // corner is its boundary half-edge.
        let mut hid = vec![0u32; 3 * nf];
        for (i, &tw) in twin.iter().enumerate() {
            if tw != NONE && (tw as usize) < i {
                continue;
            }
            let e = mesh.add_edge(0);
            hid[i] = 2 * e;
            if tw != NONE {
                hid[tw as usize] = 2 * e + 1;
            }
        }
        for i in 0..3 * nf {
            let f = i / 3;
            let k = i % 3;
            let h = hid[i];
            // Each corner writes its own tip; a boundary twin's tip is the
            // corner's origin (and so a half-edge's origin is its twin's tip).
            *mesh.rl_mut(h) = RingLink {
                prev: hid[3 * f + (k + 2) % 3],
                tip: dst(i) + 1,
            };
            *mesh.fl_mut(h) = FaceLink {
                next: hid[3 * f + (k + 1) % 3],
                face: f as u32 + 1,
            };
            if twin[i] == NONE {
                // Boundary half-edge dst(i) -> org(i); its next leaves org(i) along the boundary.
                let a = org(i) as usize;
                let nb = bout[a] as usize; // exists: a has an incoming twinless corner too
                let next = hid[nb] ^ 1;
                let bh = h ^ 1;
                mesh.rl_mut(bh).tip = org(i) + 1;
                *mesh.fl_mut(bh) = FaceLink { next, face: NIL };
                mesh.set_prev(next, bh);
            }
        }
        for f in 0..nf {
            mesh.fs.rec[f + 1].he = hid[3 * f];
        }
        for v in 0..nv {
            let o = if bout[v] != NONE {
                hid[bout[v] as usize] ^ 1
            } else if let Some(&(c, _)) = ring.row(v).first() {
                hid[c as usize]
            } else {
                NIL
            };
            mesh.set_out(v as u32 + 1, o);
        }
        Ok(mesh)
    }

    /// Exports to dense arrays, rows in slot order, with the handle of each row.
    pub fn to_indexed(&self) -> Indexed<P> {
        let mut row = vec![NONE; self.vs.slots()];
        let n = self.n_vertices();
        let mut positions = Vec::with_capacity(n);
        let mut vertex_ids = Vec::with_capacity(n);
        let mut vertex_tags = Vec::with_capacity(n);
        for (i, v) in self.vs.live().enumerate() {
            row[v as usize] = i as u32;
            positions.push(self.pos[v as usize]);
            vertex_ids.push(self.vk(v));
            vertex_tags.push(self.vtag[v as usize]);
        }
        let r = |v: u32| row[v as usize];
        let mut faces = Vec::with_capacity(self.n_faces());
        let mut face_ids = Vec::with_capacity(self.n_faces());
        let mut face_tags = Vec::with_capacity(self.n_faces());
        for f in self.fs.live() {
            faces.push(self.face_corners(f).map(r));
            face_ids.push(self.fk(f));
            face_tags.push(self.fs.rec[f as usize].tag);
        }
        let tagged_edges = self
            .es
            .live()
            .filter(|&e| self.es.rec[e as usize].tag != 0)
            .map(|e| {
                let h = 2 * e;
                (
                    [r(self.origin_ix(h)), r(self.tip_ix(h))],
                    self.es.rec[e as usize].tag,
                )
            })
            .collect();
        Indexed {
            positions,
            faces,
            vertex_ids,
            face_ids,
            vertex_tags,
            face_tags,
            tagged_edges,
        }
    }

    /// A copy with dense slots (handles renumbered in slot order), with all
    /// tags and attribute columns carried over (attribute handles stay valid
    /// on the copy). After many collapses this returns the memory of the
    /// freed slots and restores cache-friendly order.
    ///
    /// Fails only when the mesh holds a non-finite position (see
    /// [`Mesh::set_position`]).
    pub fn compacted(&self) -> Result<Mesh<P>, BuildError> {
        let ix = self.to_indexed();
        let mut m = Mesh::from_indexed(&ix.positions, &ix.faces)?;
        // Row i is slot i + 1 of the fresh mesh.
        m.vtag[1..].copy_from_slice(&ix.vertex_tags);
        for (r, &t) in m.fs.rec[1..].iter_mut().zip(&ix.face_tags) {
            r.tag = t;
        }
        for &([a, b], t) in &ix.tagged_edges {
            if let Some(h) = m.find_ix(a + 1, b + 1) {
                m.es.rec[(h >> 1) as usize].tag = t;
            }
        }
        let live: Vec<u32> = self.vs.live().collect();
        m.vattr = self.vattr.gather(&live);
        let live: Vec<u32> = self.fs.live().collect();
        m.fattr = self.fattr.gather(&live);
        if !self.eattr.is_empty() {
            // Edge slots are renumbered by the rebuild: slot i + 1 of the
            // copy is the old edge between the same two vertices.
            let mut row = vec![NONE; self.vs.slots()];
            for (i, v) in self.vs.live().enumerate() {
                row[v as usize] = i as u32 + 1;
            }
            let mut old = vec![NIL; m.es.slots() - 1];
            for e in self.es.live() {
                let (a, b) = (self.origin_ix(2 * e), self.tip_ix(2 * e));
                if let Some(h) = m.find_ix(row[a as usize], row[b as usize]) {
                    old[(h >> 1) as usize - 1] = e;
                }
            }
            m.eattr = self.eattr.gather(&old);
        }
        Ok(m)
    }
}
