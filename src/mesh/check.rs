//! The invariant checker: the oracle every test and fuzz target trusts.
//!
//! [`Mesh::check`] runs in time linear in the size of the mesh and never
//! follows a pointer it has not validated, so it also terminates (and reports)
//! on a corrupted mesh.

use super::{FaceId, HalfedgeId, Mesh, Point, VertexId, NIL};
use rayon::prelude::*;

/// Meshes with more faces than this are checked on several threads.
const PARALLEL_FROM: usize = 100_000;
use thiserror::Error;

/// A violated half-edge invariant, naming the offending element.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum InvariantError {
    /// A half-edge's `next` or `prev` names a deleted edge.
    #[error("half-edge {halfedge}: its {field} is a stale handle")]
    DanglingHalfedge {
        /// The half-edge holding the stale link.
        halfedge: HalfedgeId,
        /// Which link (`next` or `prev`).
        field: &'static str,
    },
    /// A half-edge's origin is a deleted vertex.
    #[error("half-edge {halfedge}: its origin is a stale vertex handle")]
    DanglingVertex {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// A half-edge's face is a deleted face.
    #[error("half-edge {halfedge}: its face is a stale face handle")]
    DanglingFace {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// `next(prev(h)) != h` or `prev(next(h)) != h`.
    #[error("half-edge {halfedge}: next and prev are not inverse")]
    NextPrevMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// The origin of `next(h)` is not the tip of `h`.
    #[error("half-edge {halfedge}: next does not start where it ends")]
    TipMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// `h` and `next(h)` name different faces (or one is boundary).
    #[error("half-edge {halfedge}: next lies in a different face")]
    FaceMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
    },
    /// A face's stored half-edge is stale or names another face.
    #[error("face {face}: its half-edge is stale or belongs elsewhere")]
    FaceHalfedge {
        /// The face.
        face: FaceId,
    },
    /// A face's cycle is not of length three.
    #[error("face {face}: its cycle has length {len}, not 3")]
    FaceNotTriangle {
        /// The face.
        face: FaceId,
        /// The cycle length found (capped at 4).
        len: usize,
    },
    /// A face uses a vertex twice.
    #[error("face {face} uses a vertex twice")]
    DegenerateFace {
        /// The face.
        face: FaceId,
    },
    /// A boundary loop is shorter than three half-edges.
    #[error("boundary loop through {halfedge} has length {len} (< 3)")]
    BoundaryLoopTooShort {
        /// A half-edge of the loop.
        halfedge: HalfedgeId,
        /// Its length.
        len: usize,
    },
    /// A vertex's stored half-edge is stale, does not leave it, or is missing.
    #[error("vertex {vertex}: its outgoing half-edge is stale, missing or does not leave it")]
    VertexHalfedge {
        /// The vertex.
        vertex: VertexId,
    },
    /// The faces around a vertex do not form one fan.
    #[error("vertex {vertex} is non-manifold")]
    NonManifoldVertex {
        /// The vertex.
        vertex: VertexId,
    },
    /// A boundary vertex's stored half-edge is not its boundary half-edge.
    #[error("boundary vertex {vertex} does not store its boundary half-edge")]
    BoundaryVertexHalfedge {
        /// The vertex.
        vertex: VertexId,
    },
    /// Two edges join the same two vertices.
    #[error("vertices {a} and {b} are joined by more than one edge")]
    DuplicateEdge {
        /// One endpoint.
        a: VertexId,
        /// The other endpoint.
        b: VertexId,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position")]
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
    /// The element records and the slotmap that allocated them disagree on
    /// how many elements are live.
    #[error("{kind} records disagree with their slotmap on the live count")]
    StoreMismatch {
        /// `"vertex"`, `"edge"` or `"face"`.
        kind: &'static str,
    },
    /// A face of a planar mesh is not strictly counter-clockwise (exact).
    #[error("face {face} is inverted or flat")]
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
        if P::default().as_planar().is_none() {
            return Ok(());
        }
        // Links are valid now. Large meshes are split in fixed slot ranges
        // over threads; the lowest failing slot is reported either way.
        let n = self.fs.slots() as u32;
        let first_inverted = |lo: u32, hi: u32| {
            (lo.max(1)..hi).find(|&f| {
                self.fs.is_live(f) && {
                    let [a, b, c] = self.face_corners(f).map(|v| self.planar(v));
                    crate::geom::orient2d(a, b, c) <= 0.0
                }
            })
        };
        let bad = if n as usize > PARALLEL_FROM {
            let chunk = (n / 8).max(1);
            (0..n.div_ceil(chunk))
                .into_par_iter()
                .filter_map(|i| first_inverted(i * chunk, ((i + 1) * chunk).min(n)))
                .min()
        } else {
            first_inverted(0, n)
        };
        match bad {
            Some(f) => Err(InvariantError::InvertedFace { face: self.fk(f) }),
            None => Ok(()),
        }
    }

    /// The purely topological part of [`Mesh::check`].
    pub fn check_topology(&self) -> Result<(), InvariantError> {
        self.check_topology_in(self.fs.len() > PARALLEL_FROM)
    }

    /// [`Mesh::check_topology`], on two threads or one.
    fn check_topology_in(&self, parallel: bool) -> Result<(), InvariantError> {
        // Few passes, each a sweep through one record array. Every link is
        // validated by the edge pass before the passes that follow links use
        // it; the gathering of degrees, components and boundary half-edges
        // and the face pass read links defensively. So on large meshes the
        // edge checks (the longest pass) run as two slot halves, one beside
        // the gathering and one beside the face pass, and the vertex pass
        // as two halves, one beside the loop and Euler passes. Errors are
        // reported in pass order, then slot order, either way.
        let mut s = Scratch::new(self);
        let ne = self.es.slots() as u32;
        let (first, second, faces) = if parallel {
            let mid = ne / 2;
            let ((first, ()), (second, faces)) = rayon::join(
                || (self.edge_pass(0, mid), self.gather(&mut s)),
                || (self.edge_pass(mid, ne), self.face_pass()),
            );
            (first, second, faces)
        } else {
            let first = self.edge_pass(0, ne);
            self.gather(&mut s);
            let faces = if first.is_ok() {
                self.face_pass()
            } else {
                Ok(())
            };
            (first, Ok(0), faces)
        };
        if first? + second? != self.es.len() {
            return Err(InvariantError::StoreMismatch { kind: "edge" });
        }
        faces?;
        let deg = std::mem::take(&mut s.deg);
        let rest = |s: &mut Scratch| {
            let loop_starts = self.loop_pass(s)?;
            self.check_euler(&deg, s, &loop_starts)
        };
        let nv = self.vs.slots() as u32;
        let (first, second, rest) = if parallel {
            let mid = nv / 2;
            let (first, (second, rest)) = rayon::join(
                || self.vertex_pass(0, mid, &deg),
                || (self.vertex_pass(mid, nv, &deg), rest(&mut s)),
            );
            (first, second, rest)
        } else {
            let first = self.vertex_pass(0, nv, &deg);
            let rest = if first.is_ok() { rest(&mut s) } else { Ok(()) };
            (first, Ok(0), rest)
        };
        if first? + second? != self.vs.len() {
            return Err(InvariantError::StoreMismatch { kind: "vertex" });
        }
        rest
    }

    /// True when half-edge slot `h` is in range and its edge is live.
    #[inline]
    fn live_he(&self, h: u32) -> bool {
        (h as usize) < self.he_slots() && self.es.is_live(h >> 1)
    }

    /// Per-half-edge link checks of the live edges in slot range `lo..hi`;
    /// returns their number.
    fn edge_pass(&self, lo: u32, hi: u32) -> Result<usize, InvariantError> {
        let mut live = 0;
        for e in (lo..hi).filter(|&e| self.es.is_live(e)) {
            live += 1;
            let (h0, h1) = (2 * e, 2 * e + 1);
            let (r0, r1) = (self.he(h0), self.he(h1));
            for (h, r) in [(h0, r0), (h1, r1)] {
                if !self.vs.is_live(r.origin) {
                    return Err(InvariantError::DanglingVertex {
                        halfedge: self.hk(h),
                    });
                }
            }
            for (h, r, tip) in [(h0, r0, r1.origin), (h1, r1, r0.origin)] {
                if !self.live_he(r.next) {
                    return Err(InvariantError::DanglingHalfedge {
                        halfedge: self.hk(h),
                        field: "next",
                    });
                }
                if !self.live_he(r.prev) {
                    return Err(InvariantError::DanglingHalfedge {
                        halfedge: self.hk(h),
                        field: "prev",
                    });
                }
                if r.face != NIL && !self.fs.is_live(r.face) {
                    return Err(InvariantError::DanglingFace {
                        halfedge: self.hk(h),
                    });
                }
                // prev ∘ next = id on every half-edge makes `next` injective,
                // so a bijection, and `prev` its inverse: next ∘ prev = id
                // needs no second lookup.
                let nx = self.he(r.next);
                if nx.prev != h {
                    return Err(InvariantError::NextPrevMismatch {
                        halfedge: self.hk(h),
                    });
                }
                if nx.origin != tip {
                    return Err(InvariantError::TipMismatch {
                        halfedge: self.hk(h),
                    });
                }
                if nx.face != r.face {
                    return Err(InvariantError::FaceMismatch {
                        halfedge: self.hk(h),
                    });
                }
            }
        }
        Ok(live)
    }

    /// Fills degrees, components and the list of boundary half-edges in `s`.
    /// Reads defensively: it may run beside the edge pass on a mesh that
    /// fails it (whose error is then reported instead).
    fn gather(&self, s: &mut Scratch) {
        let n = s.deg.len();
        for e in self.es.live() {
            let (h0, h1) = (2 * e, 2 * e + 1);
            let (o0, o1) = (self.origin_ix(h0), self.origin_ix(h1));
            if o0 as usize >= n || o1 as usize >= n {
                continue;
            }
            for (h, o) in [(h0, o0), (h1, o1)] {
                let d = &mut s.deg[o as usize];
                d[0] += 1;
                if self.face_ix(h) == NIL {
                    d[1] += 1;
                    s.boundary.push(h);
                }
            }
            s.union(o0, o1);
        }
    }

    /// Every face is a 3-cycle of half-edges naming it, with three corners.
    fn face_pass(&self) -> Result<(), InvariantError> {
        let mut live = 0;
        for f in self.fs.live() {
            live += 1;
            let a = self.fs.rec[f as usize].he;
            if !self.live_he(a) || self.face_ix(a) != f {
                return Err(InvariantError::FaceHalfedge { face: self.fk(f) });
            }
            // Read defensively: this pass may run before the edge pass has
            // validated the links (a bad link is then reported by that pass).
            let next = |h: u32| {
                self.fl
                    .get(h as usize)
                    .map_or(NIL, |r| if r.face == f { r.next } else { NIL })
            };
            let b = next(a);
            let c = next(b);
            let len = if b == a {
                1
            } else if c == a {
                2
            } else if next(c) == a {
                3
            } else {
                4
            };
            if len != 3 {
                return Err(InvariantError::FaceNotTriangle {
                    face: self.fk(f),
                    len,
                });
            }
            let (va, vb, vc) = (self.origin_ix(a), self.origin_ix(b), self.origin_ix(c));
            if va == vb || vb == vc || va == vc {
                return Err(InvariantError::DegenerateFace { face: self.fk(f) });
            }
        }
        if live != self.fs.len() {
            return Err(InvariantError::StoreMismatch { kind: "face" });
        }
        Ok(())
    }

    /// Boundary loops are closed by next/prev consistency; each must have at
    /// least three half-edges. Returns one half-edge per loop.
    fn loop_pass(&self, s: &Scratch) -> Result<Vec<u32>, InvariantError> {
        let mut seen = vec![false; self.he_slots()];
        let mut starts = Vec::new();
        for &h in &s.boundary {
            if seen[h as usize] {
                continue;
            }
            let mut len = 0;
            let mut g = h;
            loop {
                seen[g as usize] = true;
                len += 1;
                g = self.next_ix(g);
                if g == h {
                    break;
                }
            }
            if len < 3 {
                return Err(InvariantError::BoundaryLoopTooShort {
                    halfedge: self.hk(h),
                    len,
                });
            }
            starts.push(h);
        }
        Ok(starts)
    }

    /// Vertex records and fans of the live vertices in slot range `lo..hi`:
    /// one cycle covering all outgoing half-edges, no repeated neighbour, the
    /// boundary half-edge stored for boundary vertices; returns their number.
    fn vertex_pass(&self, lo: u32, hi: u32, degrees: &[[u32; 2]]) -> Result<usize, InvariantError> {
        let mut stamp = vec![NIL; self.vs.slots()];
        let mut live = 0;
        for v in (lo..hi).filter(|&v| self.vs.is_live(v)) {
            live += 1;
            if !self.pos[v as usize].is_finite() {
                return Err(InvariantError::NonFinitePosition { vertex: self.vk(v) });
            }
            let [deg, bdeg] = degrees[v as usize];
            let out = self.out_ix(v);
            if out == NIL {
                if deg != 0 {
                    return Err(InvariantError::VertexHalfedge { vertex: self.vk(v) });
                }
                continue;
            }
            if !self.live_he(out) || self.origin_ix(out) != v {
                return Err(InvariantError::VertexHalfedge { vertex: self.vk(v) });
            }
            if bdeg > 1 {
                return Err(InvariantError::NonManifoldVertex { vertex: self.vk(v) });
            }
            if bdeg == 1 && self.face_ix(out) != NIL {
                return Err(InvariantError::BoundaryVertexHalfedge { vertex: self.vk(v) });
            }
            let mut h = out;
            let mut count = 0u32;
            loop {
                let tip = self.tip_ix(h);
                if stamp[tip as usize] == v {
                    return Err(InvariantError::DuplicateEdge {
                        a: self.vk(v),
                        b: self.vk(tip),
                    });
                }
                stamp[tip as usize] = v;
                count += 1;
                h = self.prev_ix(h) ^ 1;
                if h == out || count > deg {
                    break;
                }
            }
            if count != deg {
                return Err(InvariantError::NonManifoldVertex { vertex: self.vk(v) });
            }
        }
        Ok(live)
    }

    /// Per connected component, `V − E + F = 2 − 2g − b` must hold for some genus `g ≥ 0`.
    ///
    /// Counted per vertex from degrees: a vertex with `k` outgoing half-edges,
    /// `b` of them boundary, owns `k/2` edges and `(k − b)/3` faces, so six
    /// times a component's characteristic is the sum of `6 − k − 2b`.
    fn check_euler(
        &self,
        deg: &[[u32; 2]],
        s: &mut Scratch,
        loop_starts: &[u32],
    ) -> Result<(), InvariantError> {
        let n = deg.len();
        let mut chi6 = vec![0i64; n];
        let mut loops = vec![0usize; n];
        for v in self.vs.live() {
            if self.out_ix(v) != NIL {
                let r = s.find(v) as usize;
                let [k, b] = deg[v as usize];
                chi6[r] += 6 - i64::from(k) - 2 * i64::from(b);
            }
        }
        for &h in loop_starts {
            let r = s.find(self.origin_ix(h)) as usize;
            loops[r] += 1;
        }
        for v in self.vs.live() {
            let sv = v as usize;
            if self.out_ix(v) == NIL || s.parent[sv] != v {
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
}

/// Per-vertex-slot scratch arrays of the checker.
struct Scratch {
    /// Outgoing and outgoing-boundary half-edge counts.
    deg: Vec<[u32; 2]>,
    /// Union-find forest over vertex slots (connected components).
    parent: Vec<u32>,
    boundary: Vec<u32>,
}

impl Scratch {
    fn new<P: Point>(m: &Mesh<P>) -> Self {
        let n = m.vs.slots();
        Scratch {
            deg: vec![[0; 2]; n],
            parent: (0..n as u32).collect(),
            boundary: Vec::new(),
        }
    }

    #[inline]
    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let g = self.parent[self.parent[i as usize] as usize];
            self.parent[i as usize] = g;
            i = g;
        }
        i
    }

    #[inline]
    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.parent[a.max(b) as usize] = a.min(b);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mesh::{EdgeId, Mesh2, Mesh3};

    /// An n×n vertex grid of unit squares, each cut along its rising
    /// diagonal (2(n−1)² faces).
    pub(crate) fn grid(n: u32) -> Mesh2 {
        let p: Vec<[f64; 2]> = (0..n * n)
            .map(|k| [(k % n) as f64, (k / n) as f64])
            .collect();
        let mut f = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let v = j * n + i;
                f.push([v, v + 1, v + n + 1]);
                f.push([v, v + n + 1, v + n]);
            }
        }
        Mesh2::from_indexed(&p, &f).unwrap()
    }

    #[test]
    fn two_threads_report_what_one_does() {
        let m = grid(40);
        assert_eq!(m.check_topology_in(true), Ok(()));
        let ne = m.es.slots() as u32;
        let nv = m.vs.slots() as u32;
        let (early, late) = (ne / 4, 3 * ne / 4);
        let mut cases = Vec::new();
        // An edge error in the second half alone, and behind one in the first.
        let mut c = m.clone();
        c.set_next(2 * late, 2 * early);
        cases.push(c.clone());
        c.set_face(2 * early + 1, c.face_ix(2 * early));
        cases.push(c);
        // A face error with an edge error in the second half: the edge pass wins.
        let mut c = m.clone();
        let f = c.face_ix(2 * early);
        c.fs.rec[f as usize].he = 2 * late;
        cases.push(c.clone());
        c.set_next(2 * late + 1, 2 * late + 1);
        cases.push(c);
        // Vertex errors in either half, and a vertex slot the store does not know.
        for v in [nv / 4, 3 * nv / 4] {
            let mut c = m.clone();
            let o = c.out_ix(v);
            c.set_out(v, c.prev_ix(o));
            cases.push(c);
        }
        // Records out of step with the slotmap: an edge and a vertex killed
        // behind its back.
        use crate::mesh::store::Versioned;
        for edge in [true, false] {
            let mut c = m.clone();
            if edge {
                let (a, b) = (c.origin_ix(2 * late), c.tip_ix(2 * late));
                let e = c.add_edge(0);
                c.set_origin(2 * e, a);
                c.set_origin(2 * e + 1, b);
                let r = &mut c.es.rec[e as usize];
                r.set_ver(r.ver() + 1);
            } else {
                let v = c.add_vertex([0.5, 0.5], 0);
                let r = &mut c.vs.rec[v as usize];
                r.set_ver(r.ver() + 1);
            }
            cases.push(c);
        }
        for c in &cases {
            let (two, one) = (c.check_topology_in(true), c.check_topology_in(false));
            assert!(two.is_err(), "{two:?}");
            assert_eq!(two, one);
        }
    }

    /// The 3×3 vertex grid, 8 triangles.
    fn square() -> Mesh2 {
        grid(3)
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
        let (ei, oi) = (m.ei(e).unwrap(), m.ei(other).unwrap());
        m.set_next(2 * ei, 2 * oi);
        assert!(matches!(
            m.check(),
            Err(InvariantError::NextPrevMismatch { .. })
        ));
    }

    #[test]
    fn detects_dangling_next() {
        let mut m = square();
        let e = interior_edge(&m);
        let dead = m.add_edge(0);
        m.es.remove(dead);
        let ei = m.ei(e).unwrap();
        m.set_next(2 * ei, 2 * dead);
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
        let v = m.add_vertex([0.0, 0.0], 0);
        m.vs.remove(v);
        let mut m2 = m.clone();
        let ei = m.ei(e).unwrap();
        m.set_origin(2 * ei + 1, v);
        assert!(matches!(
            m.check(),
            Err(InvariantError::DanglingVertex { .. })
        ));
        let f = m2.add_face(NIL, 0);
        m2.fs.remove(f);
        m2.set_face(2 * ei + 1, f);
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
        let ei = m.ei(e).unwrap();
        m.set_origin(2 * ei, m.vi(b).unwrap());
        m.set_origin(2 * ei + 1, m.vi(a).unwrap());
        assert!(matches!(m.check(), Err(InvariantError::TipMismatch { .. })));

        let mut m = square();
        let e = interior_edge(&m);
        let ei = m.ei(e).unwrap();
        m.set_face(2 * ei, m.face_ix(2 * ei + 1));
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
        let (fi, gi) = (m.fi(f).unwrap() as usize, m.fi(g).unwrap() as usize);
        m.fs.rec[fi].he = m.fs.rec[gi].he;
        assert_eq!(m.check(), Err(InvariantError::FaceHalfedge { face: f }));

        let mut m = square();
        let v = m.vertices().nth(4).unwrap(); // centre
        let w = m.vertices().next().unwrap();
        let (vi, wi) = (m.vi(v).unwrap(), m.vi(w).unwrap());
        m.set_out(vi, m.out_ix(wi));
        assert_eq!(m.check(), Err(InvariantError::VertexHalfedge { vertex: v }));

        let mut m = square();
        let v = m.vertices().nth(1).unwrap(); // boundary, degree 4
        let inner = m.outgoing(v).find(|&h| m.face(h).is_some()).unwrap();
        let (vi, hi) = (m.vi(v).unwrap(), m.hi(inner).unwrap());
        m.set_out(vi, hi);
        assert_eq!(
            m.check(),
            Err(InvariantError::BoundaryVertexHalfedge { vertex: v })
        );

        let mut m = square();
        let v = m.vertices().nth(4).unwrap();
        let vi = m.vi(v).unwrap() as usize;
        m.pos[vi] = [f64::NAN, 0.0];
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
    fn errors_name_elements_by_their_index_in_the_input() {
        // Triangle 1 of the input is flat: the message names face 1.
        let p = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]];
        let m = crate::Mesh2::from_indexed(&p, &[[0, 1, 3], [0, 2, 1]]).unwrap();
        let e = m.check().unwrap_err();
        assert_eq!(e.to_string(), "face 1 is inverted or flat");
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
        let [h0, h1, h2, last] = [h0, h1, h2, last].map(|h| m.hi(h).unwrap());
        m.set_link(h1, h0);
        // Stitch the rest into its own loop so next/prev stay inverse.
        m.set_link(last, h2);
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
        let fi = m.fi(f).unwrap();
        let hs = m.face_ring(fi);
        m.fs.remove(fi);
        for h in hs {
            m.set_face(h, NIL);
        }
        // The tetrahedron minus a face is a disk: valid.
        m.check().unwrap();
        // A face record its half-edges do not know is caught before the Euler test.
        let g = m.add_face(hs[0], 0);
        let r = m.check();
        assert_eq!(r, Err(InvariantError::FaceHalfedge { face: m.fk(g) }));
        m.fs.remove(g);
        // The local checks already imply a consistent count for a valid record
        // set, so test the Euler routine on a fabricated one: the disk's loop
        // withheld gives chi = 1 with no boundary, which no genus fits.
        let mut s = Scratch::new(&m);
        m.edge_pass(0, m.es.slots() as u32).unwrap();
        m.gather(&mut s);
        let deg = std::mem::take(&mut s.deg);
        let r = m.check_euler(&deg, &mut s, &[]);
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
        let (hi, ti) = (m.hi(h).unwrap(), m.vi(target).unwrap());
        m.set_origin(hi ^ 1, ti);
        let r = m.check_topology();
        assert!(r.is_err(), "corruption must be found");

        let mut m = square();
        let f = m.faces().next().unwrap();
        let [a, b, _] = m.face_halfedges(f).unwrap();
        let va = m.vi(m.origin(a).unwrap()).unwrap();
        let bi = m.hi(b).unwrap();
        m.set_origin(bi, va);
        assert!(m.check_topology().is_err());
    }

    #[test]
    fn detects_records_out_of_step_with_the_slotmap() {
        use crate::mesh::store::Versioned;
        let mut m = square();
        let v = m.add_vertex([5.0, 5.0], 0);
        m.check().unwrap();
        // Kill the record behind the slotmap's back.
        let r = &mut m.vs.rec[v as usize];
        r.set_ver(r.ver() + 1);
        assert_eq!(
            m.check(),
            Err(InvariantError::StoreMismatch { kind: "vertex" })
        );
    }
}
