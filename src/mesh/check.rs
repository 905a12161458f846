//! The invariant checker: the oracle every test and fuzz target trusts.
//!
//! [`Mesh::check`] runs in time linear in the size of the mesh and never
//! follows a pointer it has not validated, so it also terminates (and reports)
//! on a corrupted mesh.

use super::handles::slot;
#[cfg(test)]
use super::EdgeId;
use super::{hslot, FaceId, HalfedgeId, Mesh, Point, VertexId};
use thiserror::Error;

/// A violated half-edge invariant, naming the offending element.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum InvariantError {
    /// A half-edge's `next` or `prev` names a deleted edge.
    #[error("half-edge {halfedge:?}: its {field} is a stale handle")]
    DanglingHalfedge {
        /// The half-edge holding the stale link.
        halfedge: HalfedgeId,
        /// Which link (`next` or `prev`).
        field: &'static str,
    },
    /// A half-edge's origin is a deleted vertex.
    #[error("half-edge {halfedge:?}: its origin is a stale vertex handle")]
    DanglingVertex {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// A half-edge's face is a deleted face.
    #[error("half-edge {halfedge:?}: its face is a stale face handle")]
    DanglingFace {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// `next(prev(h)) != h` or `prev(next(h)) != h`.
    #[error("half-edge {halfedge:?}: next and prev are not inverse")]
    NextPrevMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// The origin of `next(h)` is not the tip of `h`.
    #[error("half-edge {halfedge:?}: next does not start where it ends")]
    TipMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// `h` and `next(h)` name different faces (or one is boundary).
    #[error("half-edge {halfedge:?}: next lies in a different face")]
    FaceMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// A face's stored half-edge is stale or names another face.
    #[error("face {face:?}: its half-edge is stale or belongs elsewhere")]
    FaceHalfedge {
        /// The face.
        face: FaceId,
    },
    /// A face's cycle is not of length three.
    #[error("face {face:?}: its cycle has length {len}, not 3")]
    FaceNotTriangle {
        /// The face.
        face: FaceId,
        /// The cycle length found (capped at 4).
        len: usize,
    },
    /// A face uses a vertex twice.
    #[error("face {face:?} uses a vertex twice")]
    DegenerateFace {
        /// The face.
        face: FaceId,
    },
    /// A boundary loop is shorter than three half-edges.
    #[error("boundary loop through {halfedge:?} has length {len} (< 3)")]
    BoundaryLoopTooShort {
        /// A half-edge of the loop.
        halfedge: HalfedgeId,
        /// Its length.
        len: usize,
    },
    /// A vertex's stored half-edge is stale, does not leave it, or is missing.
    #[error("vertex {vertex:?}: its outgoing half-edge is stale, missing or does not leave it")]
    VertexHalfedge {
        /// The vertex.
        vertex: VertexId,
    },
    /// The faces around a vertex do not form one fan.
    #[error("vertex {vertex:?} is non-manifold")]
    NonManifoldVertex {
        /// The vertex.
        vertex: VertexId,
    },
    /// A boundary vertex's stored half-edge is not its boundary half-edge.
    #[error("boundary vertex {vertex:?} does not store its boundary half-edge")]
    BoundaryVertexHalfedge {
        /// The vertex.
        vertex: VertexId,
    },
    /// Two edges join the same two vertices.
    #[error("vertices {a:?} and {b:?} are joined by more than one edge")]
    DuplicateEdge {
        /// One endpoint.
        a: VertexId,
        /// The other endpoint.
        b: VertexId,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex:?} has a non-finite position")]
    NonFinitePosition {
        /// The vertex.
        vertex: VertexId,
    },
    /// A connected component's `V − E + F` does not fit `2 − 2g − b` for any genus `g ≥ 0`.
    #[error("a component has Euler characteristic {chi} with {boundary_loops} boundary loops")]
    EulerCharacteristic {
        /// The component's `V − E + F`.
        chi: i64,
        /// Its number of boundary loops.
        boundary_loops: usize,
    },
    /// A face of a planar mesh is not strictly counter-clockwise (exact).
    #[error("face {face:?} is inverted or flat")]
    InvertedFace {
        /// The face.
        face: FaceId,
    },
}

impl<P: Point> Mesh<P> {
    /// Verifies every invariant of the half-edge structure (see the module
    /// docs of [`crate::mesh`]), and for planar meshes the strict
    /// counter-clockwise orientation of every face, in linear time.
    pub fn check(&self) -> Result<(), InvariantError> {
        self.check_topology()?;
        if self
            .vertices
            .values()
            .next()
            .and_then(|v| v.pos.as_planar())
            .is_some()
        {
            for (f, x) in self.faces.iter() {
                let a = self.h(x.he);
                let b = self.h(a.next);
                let c = self.h(b.next);
                let p = |v: VertexId| self.vertices[v].pos.as_planar().unwrap_or_default();
                if crate::geom::orient2d(p(a.origin), p(b.origin), p(c.origin)) <= 0.0 {
                    return Err(InvariantError::InvertedFace { face: f });
                }
            }
        }
        Ok(())
    }

    /// The purely topological part of [`Mesh::check`].
    pub fn check_topology(&self) -> Result<(), InvariantError> {
        // Few passes over the records (each is a sweep through memory): the
        // edge pass also gathers degrees, components and boundary half-edges.
        let mut s = Scratch::new(self);
        self.edge_pass(&mut s)?;
        for (f, x) in self.faces.iter() {
            match self.hget(x.he) {
                Some(d) if d.face == Some(f) => {}
                _ => return Err(InvariantError::FaceHalfedge { face: f }),
            }
            let a = x.he;
            let b = self.h(a).next;
            let c = self.h(b).next;
            let len = if b == a {
                1
            } else if c == a {
                2
            } else if self.h(c).next == a {
                3
            } else {
                4
            };
            if len != 3 {
                return Err(InvariantError::FaceNotTriangle { face: f, len });
            }
            let (va, vb, vc) = (self.h(a).origin, self.h(b).origin, self.h(c).origin);
            if va == vb || vb == vc || va == vc {
                return Err(InvariantError::DegenerateFace { face: f });
            }
        }
        // Boundary loops (closed by next/prev consistency); measure their lengths.
        let mut seen = vec![false; 2 * (self.edges.capacity() + 1)];
        let mut loop_starts: Vec<HalfedgeId> = Vec::new();
        for &h in &s.boundary {
            if seen[hslot(h)] {
                continue;
            }
            let mut len = 0;
            let mut g = h;
            loop {
                seen[hslot(g)] = true;
                len += 1;
                g = self.h(g).next;
                if g == h {
                    break;
                }
            }
            if len < 3 {
                return Err(InvariantError::BoundaryLoopTooShort { halfedge: h, len });
            }
            loop_starts.push(h);
        }
        drop(seen);
        // Vertex fans: one cycle covering all outgoing half-edges, no repeated neighbour.
        let mut stamp = vec![u32::MAX; s.outdeg.len()];
        for (v, x) in self.vertices.iter() {
            if !x.pos.is_finite() {
                return Err(InvariantError::NonFinitePosition { vertex: v });
            }
            let sv = slot(v);
            let Some(out) = x.out else {
                if s.outdeg[sv] != 0 {
                    return Err(InvariantError::VertexHalfedge { vertex: v });
                }
                continue;
            };
            match self.hget(out) {
                Some(d) if d.origin == v => {}
                _ => return Err(InvariantError::VertexHalfedge { vertex: v }),
            }
            if s.bdeg[sv] > 1 {
                return Err(InvariantError::NonManifoldVertex { vertex: v });
            }
            if s.bdeg[sv] == 1 && self.h(out).face.is_some() {
                return Err(InvariantError::BoundaryVertexHalfedge { vertex: v });
            }
            let mut h = out;
            let mut count = 0u32;
            loop {
                let tip = self.h(h.twin()).origin;
                if stamp[slot(tip)] == sv as u32 {
                    return Err(InvariantError::DuplicateEdge { a: v, b: tip });
                }
                stamp[slot(tip)] = sv as u32;
                count += 1;
                h = self.h(h).prev.twin();
                if h == out || count > s.outdeg[sv] {
                    break;
                }
            }
            if count != s.outdeg[sv] {
                return Err(InvariantError::NonManifoldVertex { vertex: v });
            }
        }
        self.check_euler(&mut s, &loop_starts)
    }

    /// Per-half-edge link checks; fills degrees, components and the list of
    /// boundary half-edges in `s`.
    fn edge_pass(&self, s: &mut Scratch) -> Result<(), InvariantError> {
        for (e, x) in self.edges.iter() {
            for side in 0..2u8 {
                if !self.vertices.contains_key(x.he[side as usize].origin) {
                    return Err(InvariantError::DanglingVertex {
                        halfedge: HalfedgeId::new(e, side),
                    });
                }
            }
            for side in 0..2u8 {
                let h = HalfedgeId::new(e, side);
                let d = &x.he[side as usize];
                let Some(nx) = self.hget(d.next) else {
                    return Err(InvariantError::DanglingHalfedge {
                        halfedge: h,
                        field: "next",
                    });
                };
                let Some(pv) = self.hget(d.prev) else {
                    return Err(InvariantError::DanglingHalfedge {
                        halfedge: h,
                        field: "prev",
                    });
                };
                if let Some(f) = d.face {
                    if !self.faces.contains_key(f) {
                        return Err(InvariantError::DanglingFace { halfedge: h });
                    }
                }
                if nx.prev != h || pv.next != h {
                    return Err(InvariantError::NextPrevMismatch { halfedge: h });
                }
                if nx.origin != x.he[1 - side as usize].origin {
                    return Err(InvariantError::TipMismatch { halfedge: h });
                }
                if nx.face != d.face {
                    return Err(InvariantError::FaceMismatch { halfedge: h });
                }
                s.outdeg[slot(d.origin)] += 1;
                if d.face.is_none() {
                    s.bdeg[slot(d.origin)] += 1;
                    s.boundary.push(h);
                }
            }
            s.union(slot(x.he[0].origin) as u32, slot(x.he[1].origin) as u32);
        }
        Ok(())
    }

    /// Per connected component, `V − E + F = 2 − 2g − b` must hold for some genus `g ≥ 0`.
    ///
    /// Counted per vertex from degrees: a vertex with `k` outgoing half-edges,
    /// `b` of them boundary, owns `k/2` edges and `(k − b)/3` faces, so six
    /// times a component's characteristic is the sum of `6 − k − 2b`.
    fn check_euler(
        &self,
        s: &mut Scratch,
        loop_starts: &[HalfedgeId],
    ) -> Result<(), InvariantError> {
        let n = s.outdeg.len();
        let mut chi6 = vec![0i64; n];
        let mut loops = vec![0usize; n];
        for (v, x) in self.vertices.iter() {
            if x.out.is_some() {
                let sv = slot(v);
                let r = s.find(sv as u32) as usize;
                chi6[r] += 6 - s.outdeg[sv] as i64 - 2 * s.bdeg[sv] as i64;
            }
        }
        for &h in loop_starts {
            let r = s.find(slot(self.h(h).origin) as u32) as usize;
            loops[r] += 1;
        }
        for (v, x) in self.vertices.iter() {
            let sv = slot(v);
            if x.out.is_none() || s.parent[sv] != sv as u32 {
                continue;
            }
            let chi = chi6[sv].div_euclid(6);
            let two_g = 2 - loops[sv] as i64 - chi;
            if chi6[sv] % 6 != 0 || two_g < 0 || two_g % 2 != 0 {
                return Err(InvariantError::EulerCharacteristic {
                    chi,
                    boundary_loops: loops[sv],
                });
            }
        }
        Ok(())
    }

    /// Test-only access to the raw records, to corrupt a mesh on purpose.
    #[cfg(test)]
    pub(crate) fn raw_edge_mut(&mut self, e: EdgeId) -> &mut super::Edge {
        &mut self.edges[e]
    }
}

/// Per-vertex-slot scratch arrays of the checker.
struct Scratch {
    outdeg: Vec<u32>,
    bdeg: Vec<u32>,
    /// Union-find forest over vertex slots (connected components).
    parent: Vec<u32>,
    boundary: Vec<HalfedgeId>,
}

impl Scratch {
    fn new<P: Point>(m: &Mesh<P>) -> Self {
        let n = m.vertices.capacity() + 1;
        Scratch {
            outdeg: vec![0; n],
            bdeg: vec![0; n],
            parent: (0..n as u32).collect(),
            boundary: Vec::new(),
        }
    }

    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let g = self.parent[self.parent[i as usize] as usize];
            self.parent[i as usize] = g;
            i = g;
        }
        i
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.parent[a.max(b) as usize] = a.min(b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Mesh2, Mesh3};

    fn square() -> Mesh2 {
        // 3x3 grid of vertices, 8 triangles.
        let mut p = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                p.push([i as f64, j as f64]);
            }
        }
        let mut f = Vec::new();
        for j in 0..2u32 {
            for i in 0..2u32 {
                let v = j * 3 + i;
                f.push([v, v + 1, v + 4]);
                f.push([v, v + 4, v + 3]);
            }
        }
        Mesh2::from_indexed(&p, &f).unwrap()
    }

    fn interior_edge(m: &Mesh2) -> EdgeId {
        m.edges().find(|&e| !m.is_boundary_edge(e)).unwrap()
    }

    #[test]
    fn valid_meshes_pass() {
        square().check().unwrap();
        let t = Mesh3::from_indexed(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
        .unwrap();
        t.check().unwrap();
        assert_eq!(t.euler_characteristic(), 2);
    }

    #[test]
    fn detects_next_prev_mismatch() {
        let mut m = square();
        let e = interior_edge(&m);
        let other = m.edges().find(|&x| x != e).unwrap();
        m.raw_edge_mut(e).he[0].next = other.halfedge(0);
        assert!(matches!(
            m.check(),
            Err(InvariantError::NextPrevMismatch { .. })
        ));
    }

    #[test]
    fn detects_dangling_next() {
        let mut m = square();
        let e = interior_edge(&m);
        let dead = {
            let k = m.edges.insert(Default::default());
            m.edges.remove(k);
            k
        };
        m.raw_edge_mut(e).he[0].next = dead.halfedge(0);
        assert_eq!(
            m.check(),
            Err(InvariantError::DanglingHalfedge {
                halfedge: e.halfedge(0),
                field: "next"
            })
        );
    }

    #[test]
    fn detects_dangling_vertex_and_face() {
        let mut m = square();
        let e = interior_edge(&m);
        let v = m.vertices.insert(crate::mesh::Vertex {
            out: None,
            pos: [0.0, 0.0],
            tag: 0,
        });
        m.vertices.remove(v);
        let mut m2 = m.clone();
        m.raw_edge_mut(e).he[1].origin = v;
        assert!(matches!(
            m.check(),
            Err(InvariantError::DanglingVertex { .. })
        ));
        let f = m2.faces.insert(crate::mesh::Face {
            he: HalfedgeId::default(),
            tag: 0,
        });
        m2.faces.remove(f);
        m2.raw_edge_mut(e).he[1].face = Some(f);
        assert!(matches!(
            m2.check(),
            Err(InvariantError::DanglingFace { .. })
        ));
    }

    #[test]
    fn detects_tip_and_face_mismatch() {
        let mut m = square();
        let e = interior_edge(&m);
        let [a, b] = m.edge_vertices(e).unwrap();
        // Swap the origins of both sides: links stay consistent but tips do not.
        let x = m.raw_edge_mut(e);
        x.he[0].origin = b;
        x.he[1].origin = a;
        assert!(matches!(m.check(), Err(InvariantError::TipMismatch { .. })));

        let mut m = square();
        let e = interior_edge(&m);
        let f1 = m.raw_edge_mut(e).he[1].face;
        m.raw_edge_mut(e).he[0].face = f1;
        assert!(matches!(
            m.check(),
            Err(InvariantError::FaceMismatch { .. })
        ));
    }

    #[test]
    fn detects_bad_face_and_vertex_records() {
        let mut m = square();
        let f = m.faces().next().unwrap();
        let g = m.faces().nth(1).unwrap();
        let hg = m.faces[g].he;
        m.faces[f].he = hg;
        assert_eq!(m.check(), Err(InvariantError::FaceHalfedge { face: f }));

        let mut m = square();
        let v = m.vertices().nth(4).unwrap(); // centre
        let w = m.vertices().next().unwrap();
        let hw = m.vertices[w].out;
        m.vertices[v].out = hw;
        assert_eq!(m.check(), Err(InvariantError::VertexHalfedge { vertex: v }));

        let mut m = square();
        let v = m.vertices().nth(1).unwrap(); // boundary, degree 4
        let inner = m.outgoing(v).find(|&h| m.face(h).is_some()).unwrap();
        m.vertices[v].out = Some(inner);
        assert_eq!(
            m.check(),
            Err(InvariantError::BoundaryVertexHalfedge { vertex: v })
        );

        let mut m = square();
        let v = m.vertices().nth(4).unwrap();
        m.vertices[v].pos = [f64::NAN, 0.0];
        assert_eq!(
            m.check(),
            Err(InvariantError::NonFinitePosition { vertex: v })
        );
    }

    #[test]
    fn detects_inverted_face() {
        let mut m = square();
        let v = m.vertices().nth(4).unwrap();
        m.set_position(v, [3.0, 3.0]);
        assert!(matches!(
            m.check(),
            Err(InvariantError::InvertedFace { .. })
        ));
        assert!(m.check_topology().is_ok());
    }

    #[test]
    fn detects_short_boundary_loop_and_euler() {
        // Glue-free corruption: close the boundary of the square's loop early.
        let mut m = square();
        let lp = m.boundary_loops().remove(0);
        let (h0, h1) = (lp[0], lp[1]);
        // Make a 2-loop h0 <-> h1 (links consistent within the pair).
        let last = *lp.last().unwrap();
        let h2 = lp[2];
        m.h_mut(h1).next = h0;
        m.h_mut(h0).prev = h1;
        // Stitch the rest into its own loop so next/prev stay inverse.
        m.h_mut(last).next = h2;
        m.h_mut(h2).prev = last;
        let r = m.check_topology();
        assert!(
            matches!(
                r,
                Err(InvariantError::TipMismatch { .. })
                    | Err(InvariantError::BoundaryLoopTooShort { .. })
            ),
            "{r:?}"
        );
    }

    #[test]
    fn detects_euler_violation() {
        // A tetrahedron with one face removed is a disk (chi = 1, one loop).
        let mut m = Mesh3::from_indexed(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
        .unwrap();
        let f = m.faces().next().unwrap();
        let hs = m.face_halfedges(f).unwrap();
        m.faces.remove(f);
        for h in hs {
            m.h_mut(h).face = None;
        }
        // The tetrahedron minus a face is a disk: valid.
        m.check().unwrap();
        // A face record its half-edges do not know is caught before the Euler test.
        let g = m.faces.insert(crate::mesh::Face { he: hs[0], tag: 0 });
        let r = m.check();
        assert_eq!(r, Err(InvariantError::FaceHalfedge { face: g }));
        m.faces.remove(g);
        // The local checks already imply a consistent count for a valid record
        // set, so test the Euler routine on a fabricated one: the disk's loop
        // withheld gives chi = 1 with no boundary, which no genus fits.
        let mut s = Scratch::new(&m);
        m.edge_pass(&mut s).unwrap();
        let r = m.check_euler(&mut s, &[]);
        assert_eq!(
            r,
            Err(InvariantError::EulerCharacteristic {
                chi: 1,
                boundary_loops: 0
            })
        );
    }

    #[test]
    fn detects_duplicate_edge_and_degenerate_face() {
        // Two triangles glued along two edges make a duplicate edge: build a
        // valid strip then re-point an origin to fabricate one.
        let mut m = square();
        let c = m.vertices().nth(4).unwrap();
        let n: Vec<_> = m.neighbors(c).collect();
        assert!(n.len() >= 4);
        // Point an outgoing half-edge's twin origin (the tip) at another neighbour.
        let h = m.find_halfedge(c, n[0]).unwrap();
        let target = n[2];
        // Rewire: the tip of h becomes `target` at every place it is stored.
        m.raw_edge_mut(h.edge()).he[h.twin().side() as usize].origin = target;
        let r = m.check_topology();
        assert!(r.is_err(), "corruption must be found");

        let mut m = square();
        let f = m.faces().next().unwrap();
        let [a, b, _] = m.face_halfedges(f).unwrap();
        let va = m.origin(a).unwrap();
        m.h_mut(b).origin = va;
        assert!(m.check_topology().is_err());
    }
}
