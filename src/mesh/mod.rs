//! The half-edge triangle mesh.
//!
//! [`Mesh<P>`] stores its elements in three stores (vertices, edges, faces): a
//! slotmap per kind hands out the generational keys and tracks liveness, and
//! the records sit in a dense vector indexed by slot (see `store`);
//! every edge owns its two half-edges (see [`handles`]). Boundaries are explicit:
//! a half-edge without a face is a boundary half-edge, and boundary half-edges
//! are linked by `next`/`prev` into walkable loops.
//!
//! ## Positions beside topology
//!
//! The mesh is generic over its position type `P: `[`Point`] — `[f64; 2]` for
//! planar meshes ([`Mesh2`]) and `[f64; 3]` for surfaces ([`Mesh3`]). Positions
//! are stored inline in the vertex record (one cache line with the vertex's
//! outgoing half-edge), but no topological code reads them: navigation, the
//! invariant checker's topological part and the topological half of every
//! operation are the same for both. Geometry enters in exactly one place: an
//! operation's *validity* on a planar mesh (a flip that is not strictly convex,
//! a split or collapse that would invert or flatten a triangle) is decided with
//! exact predicates through [`Point::as_planar`]. A surface mesh gets the
//! purely topological rules.
//!
//! ## Invariants (checked by [`Mesh::check`])
//!
//! * `next`/`prev` are inverse; a half-edge's tip is its twin's origin and its
//!   `next`'s origin;
//! * every face is a cycle of exactly three half-edges naming that face;
//! * boundary half-edges form closed loops of length ≥ 3;
//! * every vertex fan is a single disk or half-disk (manifold), with at most one
//!   outgoing boundary half-edge, and a boundary vertex's stored outgoing
//!   half-edge *is* that boundary half-edge (so boundary tests are O(1));
//! * no two edges join the same pair of vertices;
//! * on planar meshes, every face is strictly counter-clockwise (exact).

pub mod build;
pub mod check;
pub mod handles;
pub mod iter;
pub mod ops;
mod store;

pub use build::{BuildError, Indexed};
pub use check::InvariantError;
pub use handles::{EdgeId, FaceId, HalfedgeId, VertexId};
pub use iter::{FaceVertices, Outgoing, VertexFaces, VertexNeighbors};
pub use ops::{CollapseError, FlipError, SplitError};

use std::fmt::Debug;
use store::Store;

/// A position type: `[f64; 2]` (planar) or `[f64; 3]` (surface).
pub trait Point: Copy + PartialEq + Debug + Send + Sync + 'static {
    /// Number of coordinates.
    const DIM: usize;
    /// True when every coordinate is finite.
    fn is_finite(&self) -> bool;
    /// The midpoint of `a` and `b`.
    fn midpoint(a: Self, b: Self) -> Self;
    /// The point in the plane, for planar position types; `None` for surfaces.
    /// Planar meshes get exact geometric validity rules from this.
    fn as_planar(&self) -> Option<[f64; 2]>;
    /// The coordinates, padded with zeros to three.
    fn to_3d(&self) -> [f64; 3];
}

impl Point for [f64; 2] {
    const DIM: usize = 2;
    #[inline]
    fn is_finite(&self) -> bool {
        self[0].is_finite() && self[1].is_finite()
    }
    #[inline]
    fn midpoint(a: Self, b: Self) -> Self {
        [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
    }
    #[inline]
    fn as_planar(&self) -> Option<[f64; 2]> {
        Some(*self)
    }
    #[inline]
    fn to_3d(&self) -> [f64; 3] {
        [self[0], self[1], 0.0]
    }
}

impl Point for [f64; 3] {
    const DIM: usize = 3;
    #[inline]
    fn is_finite(&self) -> bool {
        self.iter().all(|c| c.is_finite())
    }
    #[inline]
    fn midpoint(a: Self, b: Self) -> Self {
        [
            0.5 * (a[0] + b[0]),
            0.5 * (a[1] + b[1]),
            0.5 * (a[2] + b[2]),
        ]
    }
    #[inline]
    fn as_planar(&self) -> Option<[f64; 2]> {
        None
    }
    #[inline]
    fn to_3d(&self) -> [f64; 3] {
        *self
    }
}

/// A planar triangle mesh.
pub type Mesh2 = Mesh<[f64; 2]>;
/// A surface triangle mesh in 3D.
pub type Mesh3 = Mesh<[f64; 3]>;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Halfedge {
    pub(crate) next: HalfedgeId,
    pub(crate) prev: HalfedgeId,
    pub(crate) origin: VertexId,
    pub(crate) face: Option<FaceId>,
}

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Edge {
    pub(crate) he: [Halfedge; 2],
    pub(crate) tag: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Vertex<P> {
    /// An outgoing half-edge; the boundary one for boundary vertices; `None` when isolated.
    pub(crate) out: Option<HalfedgeId>,
    pub(crate) pos: P,
    pub(crate) tag: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Face {
    pub(crate) he: HalfedgeId,
    pub(crate) tag: u32,
}

/// A half-edge triangle mesh with positions of type `P`.
///
/// Build one with [`Mesh::from_indexed`]; edit it with [`Mesh::flip`],
/// [`Mesh::split`] and [`Mesh::collapse`] (each checked first, and a no-op on
/// error); verify it with [`Mesh::check`]; export it with [`Mesh::to_indexed`].
#[derive(Clone, Debug)]
pub struct Mesh<P: Point> {
    pub(crate) vertices: Store<VertexId, Vertex<P>>,
    pub(crate) edges: Store<EdgeId, Edge>,
    pub(crate) faces: Store<FaceId, Face>,
}

impl<P: Point> Default for Mesh<P> {
    fn default() -> Self {
        Self::new()
    }
}

impl<P: Point> Mesh<P> {
    /// An empty mesh.
    pub fn new() -> Self {
        Mesh {
            vertices: Store::with_key(),
            edges: Store::with_key(),
            faces: Store::with_key(),
        }
    }

    // ----- internal unchecked access (keys known valid) -----

    #[inline]
    pub(crate) fn h(&self, h: HalfedgeId) -> &Halfedge {
        &self.edges[h.edge()].he[h.side() as usize]
    }

    #[inline]
    pub(crate) fn h_mut(&mut self, h: HalfedgeId) -> &mut Halfedge {
        &mut self.edges[h.edge()].he[h.side() as usize]
    }

    #[inline]
    pub(crate) fn hget(&self, h: HalfedgeId) -> Option<&Halfedge> {
        self.edges.get(h.edge()).map(|e| &e.he[h.side() as usize])
    }

    // ----- counts -----

    /// Number of vertices (isolated ones included).
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Number of edges.
    #[inline]
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }

    /// Number of half-edges (twice the edges; boundary half-edges included).
    #[inline]
    pub fn n_halfedges(&self) -> usize {
        2 * self.edges.len()
    }

    /// Number of faces.
    #[inline]
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// Heap bytes held by the element stores: every slot of the three
    /// slotmaps (live, free or reserved; 8 bytes each: the empty value's
    /// free-list link and the version) plus the record vectors' capacity.
    pub fn memory_bytes(&self) -> usize {
        self.vertices.memory_bytes() + self.edges.memory_bytes() + self.faces.memory_bytes()
    }

    /// Euler characteristic `V − E + F`.
    pub fn euler_characteristic(&self) -> i64 {
        self.n_vertices() as i64 - self.n_edges() as i64 + self.n_faces() as i64
    }

    // ----- liveness -----

    /// True when `v` names a live vertex.
    #[inline]
    pub fn contains_vertex(&self, v: VertexId) -> bool {
        self.vertices.contains_key(v)
    }

    /// True when `e` names a live edge.
    #[inline]
    pub fn contains_edge(&self, e: EdgeId) -> bool {
        self.edges.contains_key(e)
    }

    /// True when `h` names a live half-edge.
    #[inline]
    pub fn contains_halfedge(&self, h: HalfedgeId) -> bool {
        self.edges.contains_key(h.edge())
    }

    /// True when `f` names a live face.
    #[inline]
    pub fn contains_face(&self, f: FaceId) -> bool {
        self.faces.contains_key(f)
    }

    // ----- navigation (None for stale handles) -----

    /// The next half-edge around the face (or boundary loop) of `h`.
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.hget(h).map(|x| x.next)
    }

    /// The previous half-edge around the face (or boundary loop) of `h`.
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.hget(h).map(|x| x.prev)
    }

    /// The opposite half-edge, when `h` is live.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.contains_halfedge(h).then(|| h.twin())
    }

    /// The vertex `h` leaves.
    #[inline]
    pub fn origin(&self, h: HalfedgeId) -> Option<VertexId> {
        self.hget(h).map(|x| x.origin)
    }

    /// The vertex `h` points to.
    #[inline]
    pub fn tip(&self, h: HalfedgeId) -> Option<VertexId> {
        self.hget(h.twin()).map(|x| x.origin)
    }

    /// The face on the left of `h`; `None` for a boundary or stale half-edge.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> Option<FaceId> {
        self.hget(h).and_then(|x| x.face)
    }

    /// True when `h` is a live boundary half-edge (no face on its left).
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.hget(h).is_some_and(|x| x.face.is_none())
    }

    /// An outgoing half-edge of `v` (the boundary one for a boundary vertex);
    /// `None` for an isolated or stale vertex.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfedgeId> {
        self.vertices.get(v).and_then(|x| x.out)
    }

    /// One half-edge of face `f`.
    #[inline]
    pub fn face_halfedge(&self, f: FaceId) -> Option<HalfedgeId> {
        self.faces.get(f).map(|x| x.he)
    }

    /// The three half-edges of `f`, in order, starting at its stored half-edge.
    #[inline]
    pub fn face_halfedges(&self, f: FaceId) -> Option<[HalfedgeId; 3]> {
        let a = self.faces.get(f)?.he;
        let b = self.h(a).next;
        let c = self.h(b).next;
        Some([a, b, c])
    }

    /// The three corners of `f`, counter-clockwise.
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> Option<[VertexId; 3]> {
        let [a, b, c] = self.face_halfedges(f)?;
        Some([self.h(a).origin, self.h(b).origin, self.h(c).origin])
    }

    /// The two endpoints of `e`: origin and tip of its side-0 half-edge.
    #[inline]
    pub fn edge_vertices(&self, e: EdgeId) -> Option<[VertexId; 2]> {
        let x = self.edges.get(e)?;
        Some([x.he[0].origin, x.he[1].origin])
    }

    /// The half-edge from `a` to `b`, if there is one. O(degree of `a`).
    pub fn find_halfedge(&self, a: VertexId, b: VertexId) -> Option<HalfedgeId> {
        self.outgoing(a).find(|&h| self.h(h.twin()).origin == b)
    }

    /// The edge joining `a` and `b`, if there is one.
    pub fn find_edge(&self, a: VertexId, b: VertexId) -> Option<EdgeId> {
        self.find_halfedge(a, b).map(HalfedgeId::edge)
    }

    /// Number of edges at `v` (0 for an isolated or stale vertex).
    pub fn degree(&self, v: VertexId) -> usize {
        self.outgoing(v).count()
    }

    // ----- boundary tests -----

    /// True when `v` is on a boundary (it has an outgoing boundary half-edge).
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.vertex_halfedge(v)
            .is_some_and(|h| self.h(h).face.is_none())
    }

    /// True when `v` is live and has no edge.
    #[inline]
    pub fn is_isolated_vertex(&self, v: VertexId) -> bool {
        self.vertices.get(v).is_some_and(|x| x.out.is_none())
    }

    /// True when `e` has a face on one side only.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.edges
            .get(e)
            .is_some_and(|x| x.he[0].face.is_none() || x.he[1].face.is_none())
    }

    /// True when `f` has an edge on the boundary.
    pub fn is_boundary_face(&self, f: FaceId) -> bool {
        self.face_halfedges(f)
            .is_some_and(|hs| hs.iter().any(|&h| self.h(h.twin()).face.is_none()))
    }

    /// The boundary loops, each as its half-edges in walking order (the
    /// interior on the right of a boundary half-edge). Loops start at their
    /// smallest half-edge handle, and are sorted, so the result is deterministic.
    pub fn boundary_loops(&self) -> Vec<Vec<HalfedgeId>> {
        let mut seen = vec![false; 2 * self.edges.capacity() + 2];
        let mut loops = Vec::new();
        for (e, x) in self.edges.iter() {
            for side in 0..2u8 {
                if x.he[side as usize].face.is_some() {
                    continue;
                }
                let start = HalfedgeId::new(e, side);
                if seen[hslot(start)] {
                    continue;
                }
                let mut lp = Vec::new();
                let mut h = start;
                // Bounded walk: a corrupted loop cannot make this spin forever.
                for _ in 0..=self.n_halfedges() {
                    seen[hslot(h)] = true;
                    lp.push(h);
                    h = self.h(h).next;
                    if h == start {
                        break;
                    }
                }
                let m = lp
                    .iter()
                    .enumerate()
                    .min_by_key(|(_, &h)| h)
                    .map(|(i, _)| i);
                lp.rotate_left(m.unwrap_or(0));
                loops.push(lp);
            }
        }
        loops.sort();
        loops
    }

    // ----- attributes -----

    /// The position of `v`.
    #[inline]
    pub fn position(&self, v: VertexId) -> Option<P> {
        self.vertices.get(v).map(|x| x.pos)
    }

    /// Moves `v` to `p`; false (and nothing changes) for a stale vertex.
    ///
    /// This does not check orientation: moving vertices can invert faces of a
    /// planar mesh, which [`Mesh::check`] then reports.
    #[inline]
    pub fn set_position(&mut self, v: VertexId, p: P) -> bool {
        match self.vertices.get_mut(v) {
            Some(x) => {
                x.pos = p;
                true
            }
            None => false,
        }
    }

    /// The user tag of `v` (0 when untagged).
    #[inline]
    pub fn vertex_tag(&self, v: VertexId) -> Option<u32> {
        self.vertices.get(v).map(|x| x.tag)
    }

    /// Sets the user tag of `v`; false for a stale vertex.
    pub fn set_vertex_tag(&mut self, v: VertexId, tag: u32) -> bool {
        self.vertices.get_mut(v).map(|x| x.tag = tag).is_some()
    }

    /// The user tag of `e` (0 when untagged).
    #[inline]
    pub fn edge_tag(&self, e: EdgeId) -> Option<u32> {
        self.edges.get(e).map(|x| x.tag)
    }

    /// Sets the user tag of `e`; false for a stale edge.
    pub fn set_edge_tag(&mut self, e: EdgeId, tag: u32) -> bool {
        self.edges.get_mut(e).map(|x| x.tag = tag).is_some()
    }

    /// The user tag of `f` (0 when untagged).
    #[inline]
    pub fn face_tag(&self, f: FaceId) -> Option<u32> {
        self.faces.get(f).map(|x| x.tag)
    }

    /// Sets the user tag of `f`; false for a stale face.
    pub fn set_face_tag(&mut self, f: FaceId, tag: u32) -> bool {
        self.faces.get_mut(f).map(|x| x.tag = tag).is_some()
    }

    /// Positions of the three corners of `f`.
    #[inline]
    pub fn face_positions(&self, f: FaceId) -> Option<[P; 3]> {
        let [a, b, c] = self.face_vertices(f)?;
        Some([
            self.vertices[a].pos,
            self.vertices[b].pos,
            self.vertices[c].pos,
        ])
    }
}

impl Mesh2 {
    /// Number of faces that are not strictly counter-clockwise (exact).
    pub fn inverted_count(&self) -> usize {
        self.faces
            .keys()
            .filter_map(|f| self.face_positions(f))
            .filter(|&[a, b, c]| crate::geom::orient2d(a, b, c) <= 0.0)
            .count()
    }
}

/// Dense index of a half-edge's slot for scratch arrays.
#[inline]
pub(crate) fn hslot(h: HalfedgeId) -> usize {
    2 * handles::slot(h.edge()) + h.side() as usize
}
