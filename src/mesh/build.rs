//! Building a mesh from indexed triangles, and exporting it back.

use super::store::Store;
use super::{Edge, Face, Halfedge, HalfedgeId, Mesh, Point, Vertex};
use super::{FaceId, VertexId};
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
        if nv >= NONE as usize || 3 * nf >= NONE as usize {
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

        // Outgoing corner half-edges per vertex (CSR), to find twins without hashing.
        let mut start = vec![0u32; nv + 1];
        for t in faces {
            for &a in t {
                start[a as usize + 1] += 1;
            }
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut out = vec![0u32; 3 * nf];
        // The tip of each entry of `out`, beside it: twin searches read no face rows.
        let mut outd = vec![0u32; 3 * nf];
        for i in 0..3 * nf {
            let a = org(i) as usize;
            out[fill[a] as usize] = i as u32;
            outd[fill[a] as usize] = dst(i);
            fill[a] += 1;
        }
        drop(fill);
        let outs = |v: u32| &out[start[v as usize] as usize..start[v as usize + 1] as usize];
        let range = |v: u32| start[v as usize] as usize..start[v as usize + 1] as usize;

        let mut twin = vec![NONE; 3 * nf];
        for (i, tw) in twin.iter_mut().enumerate() {
            let (a, b) = (org(i), dst(i));
            // Another face running a -> b too?
            if let Some(k) = range(a).find(|&k| out[k] as usize != i && outd[k] == b) {
                let j = out[k] as usize;
                let (first, later) = (i.min(j) / 3, i.max(j) / 3);
                if third(i) == third(j) {
                    return Err(BuildError::DuplicateFace { face: later, first });
                }
                let count = outs(a).iter().filter(|&&k| dst(k as usize) == b).count()
                    + outs(b).iter().filter(|&&k| dst(k as usize) == a).count();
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
            if let Some(k) = range(b).find(|&k| outd[k] == a) {
                let j = out[k] as usize;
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
            let mut first = out[r.start] as usize;
            let mut ends = 0;
            for k in r {
                if twin[out[k] as usize] == NONE {
                    ends += 1;
                    first = out[k] as usize;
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
        drop(outd);

        // Exact sizes up front: no regrowth while building, no slack left behind.
        let ne = twin
            .iter()
            .enumerate()
            .filter(|&(i, &t)| t == NONE || t as usize > i)
            .count();
        let mut mesh = Mesh {
            vertices: Store::with_capacity_and_key(nv),
            edges: Store::with_capacity_and_key(ne),
            faces: Store::with_capacity_and_key(nf),
        };
        let mut vids = Vec::with_capacity(nv);
        for &p in positions {
            vids.push(mesh.vertices.insert(Vertex {
                out: None,
                pos: p,
                tag: 0,
            }));
        }
        let mut fids = Vec::with_capacity(nf);
        for _ in 0..nf {
            fids.push(mesh.faces.insert(Face {
                he: HalfedgeId::default(),
                tag: 0,
            }));
        }
        // Half-edge handle of every corner, and of the boundary half-edge opposite a twinless corner.
        let mut hid = vec![HalfedgeId::default(); 3 * nf];
        for (i, &tw) in twin.iter().enumerate() {
            if tw != NONE && (tw as usize) < i {
                continue;
            }
            let e = mesh.edges.insert(Edge::default());
            hid[i] = e.halfedge(0);
            if tw != NONE {
                hid[tw as usize] = e.halfedge(1);
            }
        }
        for i in 0..3 * nf {
            let f = i / 3;
            let k = i % 3;
            let h = hid[i];
            *mesh.h_mut(h) = Halfedge {
                next: hid[3 * f + (k + 1) % 3],
                prev: hid[3 * f + (k + 2) % 3],
                origin: vids[org(i) as usize],
                face: Some(fids[f]),
            };
            if twin[i] == NONE {
                // Boundary half-edge dst(i) -> org(i); its next leaves org(i) along the boundary.
                let a = org(i) as usize;
                let nb = bout[a] as usize; // exists: a has an incoming twinless corner too
                let next = hid[nb].twin();
                let bh = h.twin();
                let x = mesh.h_mut(bh);
                x.origin = vids[dst(i) as usize];
                x.face = None;
                x.next = next;
                mesh.h_mut(next).prev = bh;
            }
        }
        for (f, &fid) in fids.iter().enumerate() {
            mesh.faces[fid].he = hid[3 * f];
        }
        for v in 0..nv {
            let o = if bout[v] != NONE {
                Some(hid[bout[v] as usize].twin())
            } else if start[v] < start[v + 1] {
                Some(hid[out[start[v] as usize] as usize])
            } else {
                None
            };
            mesh.vertices[vids[v]].out = o;
        }
        Ok(mesh)
    }

    /// Exports to dense arrays, rows in slot order, with the handle of each row.
    pub fn to_indexed(&self) -> Indexed<P> {
        let mut row = vec![NONE; self.vertices.capacity() + 1];
        let mut positions = Vec::with_capacity(self.n_vertices());
        let mut vertex_ids = Vec::with_capacity(self.n_vertices());
        let mut vertex_tags = Vec::with_capacity(self.n_vertices());
        for (i, (v, x)) in self.vertices.iter().enumerate() {
            grow_set(&mut row, super::handles::slot(v), i as u32);
            positions.push(x.pos);
            vertex_ids.push(v);
            vertex_tags.push(x.tag);
        }
        let r = |v: VertexId| row[super::handles::slot(v)];
        let mut faces = Vec::with_capacity(self.n_faces());
        let mut face_ids = Vec::with_capacity(self.n_faces());
        let mut face_tags = Vec::with_capacity(self.n_faces());
        for (f, x) in self.faces.iter() {
            let a = self.h(x.he);
            let b = self.h(a.next);
            let c = self.h(b.next);
            faces.push([r(a.origin), r(b.origin), r(c.origin)]);
            face_ids.push(f);
            face_tags.push(x.tag);
        }
        let tagged_edges = self
            .edges
            .values()
            .filter(|e| e.tag != 0)
            .map(|e| ([r(e.he[0].origin), r(e.he[1].origin)], e.tag))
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
    /// tags carried over. After many collapses this returns the memory of the
    /// freed slots and restores cache-friendly order.
    ///
    /// Fails only when the mesh holds a non-finite position (see
    /// [`Mesh::set_position`]).
    pub fn compacted(&self) -> Result<Mesh<P>, BuildError> {
        let ix = self.to_indexed();
        let mut m = Mesh::from_indexed(&ix.positions, &ix.faces)?;
        let keys: Vec<VertexId> = m.vertices.keys().collect();
        for (&v, &t) in keys.iter().zip(&ix.vertex_tags) {
            m.vertices[v].tag = t;
        }
        let fkeys: Vec<FaceId> = m.faces.keys().collect();
        for (&f, &t) in fkeys.iter().zip(&ix.face_tags) {
            m.faces[f].tag = t;
        }
        for &([a, b], t) in &ix.tagged_edges {
            if let Some(e) = m.find_edge(keys[a as usize], keys[b as usize]) {
                m.edges[e].tag = t;
            }
        }
        Ok(m)
    }
}

fn grow_set(v: &mut Vec<u32>, i: usize, x: u32) {
    if i >= v.len() {
        v.resize(i + 1, NONE);
    }
    v[i] = x;
}
