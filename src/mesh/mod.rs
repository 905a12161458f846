//! The half-edge triangle mesh.
//!
//! [`Mesh<P>`] stores its elements in three stores (vertices, edges, faces): a
//! slotmap per kind hands out the generational keys and recycles slots, and
//! the records sit in dense vectors indexed by slot, linked by `u32` slot
//! indices (see `store`). A half-edge is two 8-byte records in two arrays:
//! `prev` and tip, all a turn around a vertex reads, and `next` and face, so
//! a one-ring sweep streams half the bytes of a 16-byte record (the origin
//! of a half-edge is the tip of its twin). Every edge owns its two
//! half-edges (see [`handles`]): half-edge `2e + s` is side `s` of edge slot
//! `e`. Handles are validated once, where the public API takes them; inside,
//! topology code follows plain indices. Boundaries are explicit:
//! a half-edge without a face is a boundary half-edge, and boundary half-edges
//! are linked by `next`/`prev` into walkable loops.
//!
//! ## Positions beside topology
//!
//! The mesh is generic over its position type `P: `[`Point`] — `[f64; 2]` for
//! planar meshes ([`Mesh2`]) and `[f64; 3]` for surfaces ([`Mesh3`]). Positions
//! are stored in their own vector by vertex slot, and no topological code
//! reads them: navigation, the invariant checker's topological part and the
//! topological half of every operation are the same for both. Geometry enters in exactly one place: an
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

pub mod attrs;
pub mod build;
pub mod check;
pub mod handles;
pub mod iter;
#[cfg(feature = "nalgebra")]
pub mod nalgebra_points;
pub mod ops;
mod store;

pub use attrs::{Attr, AttributeError, EdgeAttr, FaceAttr, Lerp, Rule, VertexAttr};
pub use build::{BuildError, Indexed};
pub use check::InvariantError;
pub use handles::{EdgeId, FaceId, HalfedgeId, VertexId};
pub use iter::{FaceVertices, Outgoing, VertexFaces, VertexNeighbors};
pub use ops::{CollapseError, FlipError, SplitError};

use std::fmt::Debug;
pub(crate) use store::NIL;
use store::{Store, Versioned};

/// A position type: `[f64; 2]` (planar) or `[f64; 3]` (surface).
pub trait Point: Copy + Default + PartialEq + Debug + Send + Sync + 'static {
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

/// The four links of a half-edge, as one value (a copy; the mesh keeps them
/// in two arrays, [`RingLink`] and [`FaceLink`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct He {
    pub(crate) next: u32,
    pub(crate) prev: u32,
    pub(crate) origin: u32,
    /// [`NIL`] for a boundary half-edge.
    pub(crate) face: u32,
}

/// The links a turn around a vertex reads: `prev` (the next outgoing
/// half-edge counter-clockwise is `prev ^ 1`) and the tip. 8 bytes, so a
/// one-ring reads one small record per step; a half-edge's origin is the
/// tip of its twin.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(8))]
pub(crate) struct RingLink {
    pub(crate) prev: u32,
    pub(crate) tip: u32,
}

/// The links a walk around a face reads besides the corners: `next` and the
/// face ([`NIL`] on the boundary).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(8))]
pub(crate) struct FaceLink {
    pub(crate) next: u32,
    pub(crate) face: u32,
}

const RING_NIL: RingLink = RingLink {
    prev: NIL,
    tip: NIL,
};
const FACE_NIL: FaceLink = FaceLink {
    next: NIL,
    face: NIL,
};

/// A vertex record: its outgoing half-edge (the boundary one for a boundary
/// vertex; [`NIL`] when isolated) and its slot's version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct VRec {
    pub(crate) out: u32,
    ver: u32,
}

/// An edge record: its slot's version and its tag (the half-edges are in `he`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ERec {
    ver: u32,
    pub(crate) tag: u32,
}

/// A face record: one of its half-edges, its slot's version and its tag
/// (the tag beside the half-edge: a split reads both).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FRec {
    pub(crate) he: u32,
    ver: u32,
    pub(crate) tag: u32,
}

macro_rules! versioned {
    ($t:ty, $vacant:expr) => {
        impl Versioned for $t {
            #[inline]
            fn ver(&self) -> u32 {
                self.ver
            }
            #[inline]
            fn set_ver(&mut self, v: u32) {
                self.ver = v;
            }
            #[inline]
            fn vacant() -> Self {
                $vacant
            }
        }
    };
}
versioned!(VRec, VRec { out: NIL, ver: 0 });
versioned!(ERec, ERec { ver: 0, tag: 0 });
versioned!(
    FRec,
    FRec {
        he: NIL,
        ver: 0,
        tag: 0
    }
);

/// A half-edge triangle mesh with positions of type `P`.
///
/// Build one with [`Mesh::from_indexed`]; edit it with [`Mesh::flip`],
/// [`Mesh::split`] and [`Mesh::collapse`] (each checked first, and a no-op on
/// error); verify it with [`Mesh::check`]; export it with [`Mesh::to_indexed`].
///
/// Internally every link is a `u32` slot index (a half-edge is two 8-byte
/// records); handles are validated once, where the public API takes them.
#[derive(Clone, Debug)]
pub struct Mesh<P: Point> {
    pub(crate) vs: Store<VertexId, VRec>,
    /// Positions by vertex slot.
    pub(crate) pos: Vec<P>,
    /// Vertex tags by vertex slot.
    pub(crate) vtag: Vec<u32>,
    pub(crate) es: Store<EdgeId, ERec>,
    /// Half-edge ring links by `2 · edge slot + side`.
    pub(crate) rl: Vec<RingLink>,
    /// Half-edge face links, indexed as `rl`.
    pub(crate) fl: Vec<FaceLink>,
    pub(crate) fs: Store<FaceId, FRec>,
    /// User attribute columns by vertex, edge and face slot (see [`attrs`]).
    pub(crate) vattr: attrs::Columns,
    pub(crate) eattr: attrs::Columns,
    pub(crate) fattr: attrs::Columns,
}

impl<P: Point> Default for Mesh<P> {
    fn default() -> Self {
        Self::new()
    }
}

/// Sets `v[i] = x`, growing `v` by one when `i` is a fresh slot.
#[inline]
fn put<T>(v: &mut Vec<T>, i: u32, x: T) {
    match v.get_mut(i as usize) {
        Some(y) => *y = x,
        None => {
            debug_assert_eq!(v.len(), i as usize);
            v.push(x);
        }
    }
}

impl<P: Point> Mesh<P> {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::with_capacity(0, 0, 0)
    }

    /// An empty mesh with room for the given numbers of elements.
    pub(crate) fn with_capacity(nv: usize, ne: usize, nf: usize) -> Self {
        let mut pos = Vec::with_capacity(nv + 1);
        pos.push(P::default());
        let mut vtag = Vec::with_capacity(nv + 1);
        vtag.push(0);
        let mut rl = Vec::with_capacity(2 * ne + 2);
        rl.extend([RING_NIL; 2]);
        let mut fl = Vec::with_capacity(2 * ne + 2);
        fl.extend([FACE_NIL; 2]);
        Mesh {
            vs: Store::with_capacity(nv),
            pos,
            vtag,
            es: Store::with_capacity(ne),
            rl,
            fl,
            fs: Store::with_capacity(nf),
            vattr: attrs::Columns::default(),
            eattr: attrs::Columns::default(),
            fattr: attrs::Columns::default(),
        }
    }

    /// Makes room for `nv` more vertices, `ne` more edges and `nf` more faces,
    /// so that edits adding that many allocate nothing (a split adds one
    /// vertex, at most three edges and two faces). Growing a large mesh's
    /// arrays copies them all once; reserving first moves that cost out of
    /// the edit loop.
    pub fn reserve(&mut self, nv: usize, ne: usize, nf: usize) {
        self.vs.reserve(nv);
        self.pos.reserve(nv);
        self.vtag.reserve(nv);
        self.es.reserve(ne);
        self.rl.reserve(2 * ne);
        self.fl.reserve(2 * ne);
        self.fs.reserve(nf);
        self.vattr.reserve(nv);
        self.eattr.reserve(ne);
        self.fattr.reserve(nf);
    }

    // ----- internal: slots, keys and records -----

    #[inline]
    pub(crate) fn rl_mut(&mut self, h: u32) -> &mut RingLink {
        &mut self.rl[h as usize]
    }

    #[inline]
    pub(crate) fn fl_mut(&mut self, h: u32) -> &mut FaceLink {
        &mut self.fl[h as usize]
    }

    /// The four links of half-edge slot `h`, as a value.
    #[inline]
    pub(crate) fn he(&self, h: u32) -> He {
        let (r, f) = (self.rl[h as usize], self.fl[h as usize]);
        He {
            next: f.next,
            prev: r.prev,
            origin: self.rl[(h ^ 1) as usize].tip,
            face: f.face,
        }
    }

    /// Writes all four links of half-edge slot `h`.
    #[inline]
    pub(crate) fn set_he(&mut self, h: u32, x: He) {
        self.rl[h as usize].prev = x.prev;
        self.rl[(h ^ 1) as usize].tip = x.origin;
        self.fl[h as usize] = FaceLink {
            next: x.next,
            face: x.face,
        };
    }

    /// The half-edge after `h` in its face (or boundary loop).
    #[inline]
    pub(crate) fn next_ix(&self, h: u32) -> u32 {
        self.fl[h as usize].next
    }

    /// The half-edge before `h` in its face (or boundary loop).
    #[inline]
    pub(crate) fn prev_ix(&self, h: u32) -> u32 {
        self.rl[h as usize].prev
    }

    /// The vertex half-edge `h` leaves (the tip of its twin).
    #[inline]
    pub(crate) fn origin_ix(&self, h: u32) -> u32 {
        self.rl[(h ^ 1) as usize].tip
    }

    /// The vertex half-edge `h` points to.
    #[inline]
    pub(crate) fn tip_ix(&self, h: u32) -> u32 {
        self.rl[h as usize].tip
    }

    /// The face of `h`; [`NIL`] for a boundary half-edge.
    #[inline]
    pub(crate) fn face_ix(&self, h: u32) -> u32 {
        self.fl[h as usize].face
    }

    #[inline]
    pub(crate) fn set_next(&mut self, h: u32, x: u32) {
        self.fl[h as usize].next = x;
    }

    #[inline]
    pub(crate) fn set_prev(&mut self, h: u32, x: u32) {
        self.rl[h as usize].prev = x;
    }

    #[inline]
    pub(crate) fn set_origin(&mut self, h: u32, v: u32) {
        self.rl[(h ^ 1) as usize].tip = v;
    }

    #[inline]
    pub(crate) fn set_face(&mut self, h: u32, f: u32) {
        self.fl[h as usize].face = f;
    }

    /// Number of half-edge slots (twice the edge slots, the unused slot 0 included).
    #[inline]
    pub(crate) fn he_slots(&self) -> usize {
        self.rl.len()
    }

    /// The stored outgoing half-edge of vertex slot `v`.
    #[inline]
    pub(crate) fn out_ix(&self, v: u32) -> u32 {
        self.vs.rec[v as usize].out
    }

    #[inline]
    pub(crate) fn set_out(&mut self, v: u32, h: u32) {
        self.vs.rec[v as usize].out = h;
    }

    /// The three half-edges of face slot `f`, starting at its stored one.
    #[inline]
    pub(crate) fn face_ring(&self, f: u32) -> [u32; 3] {
        let a = self.fs.rec[f as usize].he;
        let b = self.next_ix(a);
        [a, b, self.next_ix(b)]
    }

    /// The three corner vertex slots of face slot `f`.
    #[inline]
    pub(crate) fn face_corners(&self, f: u32) -> [u32; 3] {
        self.face_ring(f).map(|h| self.origin_ix(h))
    }

    #[inline]
    pub(crate) fn vk(&self, v: u32) -> VertexId {
        self.vs.key(v)
    }

    #[inline]
    pub(crate) fn fk(&self, f: u32) -> FaceId {
        self.fs.key(f)
    }

    #[inline]
    pub(crate) fn hk(&self, h: u32) -> HalfedgeId {
        HalfedgeId::from_parts(h >> 1, self.es.rec[(h >> 1) as usize].ver, h & 1)
    }

    #[inline]
    pub(crate) fn vi(&self, v: VertexId) -> Option<u32> {
        self.vs.index(v)
    }

    #[inline]
    pub(crate) fn ei(&self, e: EdgeId) -> Option<u32> {
        self.es.index(e)
    }

    #[inline]
    pub(crate) fn fi(&self, f: FaceId) -> Option<u32> {
        self.fs.index(f)
    }

    #[inline]
    pub(crate) fn hi(&self, h: HalfedgeId) -> Option<u32> {
        let (s, v, side) = h.parts();
        match self.es.rec.get(s as usize) {
            Some(r) if r.ver == v => Some(2 * s + side),
            _ => None,
        }
    }

    /// Adds an isolated vertex; returns its slot.
    pub(crate) fn add_vertex(&mut self, p: P, tag: u32) -> u32 {
        let s = self.vs.insert(VRec { out: NIL, ver: 0 });
        put(&mut self.pos, s, p);
        put(&mut self.vtag, s, tag);
        s
    }

    /// Adds an edge with unlinked half-edges; returns its slot.
    pub(crate) fn add_edge(&mut self, tag: u32) -> u32 {
        let s = self.es.insert(ERec { ver: 0, tag });
        // A fresh slot is the next one: its two half-edges go at the end.
        if self.rl.len() == 2 * s as usize {
            self.rl.extend([RING_NIL; 2]);
            self.fl.extend([FACE_NIL; 2]);
        }
        debug_assert!(self.rl.len() >= 2 * s as usize + 2);
        s
    }

    /// Adds a face record; returns its slot.
    pub(crate) fn add_face(&mut self, he: u32, tag: u32) -> u32 {
        self.fs.insert(FRec { he, ver: 0, tag })
    }

    /// The half-edge from vertex slot `a` to `b`, by one turn around `a`.
    #[inline]
    pub(crate) fn find_ix(&self, a: u32, b: u32) -> Option<u32> {
        match self.out_ix(a) {
            NIL => None,
            h => self.find_around(h, b),
        }
    }

    /// The half-edge around the origin of half-edge slot `start` that points
    /// to vertex slot `b`.
    #[inline]
    pub(crate) fn find_around(&self, start: u32, b: u32) -> Option<u32> {
        let mut found = None;
        self.any_around(start, |h| {
            let hit = self.tip_ix(h) == b;
            if hit {
                found = Some(h);
            }
            hit
        });
        found
    }

    /// Calls `f` on the half-edges around the origin of half-edge slot
    /// `start` until it returns true (then true), or on all of them (then
    /// false); `start` first, the others in no promised order.
    ///
    /// The turn goes both ways at once, counter-clockwise by `prev ^ 1` and
    /// clockwise by `next` of the twin, until the two meet: two independent
    /// chains of loads, so on a large mesh the cache misses of one overlap
    /// those of the other (a one-way turn waits for each in sequence).
    #[inline]
    pub(crate) fn any_around(&self, start: u32, mut f: impl FnMut(u32) -> bool) -> bool {
        if f(start) {
            return true;
        }
        let (mut ccw, mut cw) = (start, start);
        loop {
            ccw = self.prev_ix(ccw) ^ 1;
            if ccw == cw {
                return false;
            }
            if f(ccw) {
                return true;
            }
            cw = self.next_ix(cw ^ 1);
            if cw == ccw {
                return false;
            }
            if f(cw) {
                return true;
            }
        }
    }

    /// True when vertex slot `v` has an outgoing boundary half-edge.
    #[inline]
    pub(crate) fn on_boundary(&self, v: u32) -> bool {
        let o = self.out_ix(v);
        o != NIL && self.face_ix(o) == NIL
    }

    /// The position of vertex slot `v` in the plane (origin for surfaces).
    #[inline]
    pub(crate) fn planar(&self, v: u32) -> [f64; 2] {
        self.pos[v as usize].as_planar().unwrap_or_default()
    }

    // ----- counts -----

    /// Number of vertices (isolated ones included).
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.vs.len()
    }

    /// Number of edges.
    #[inline]
    pub fn n_edges(&self) -> usize {
        self.es.len()
    }

    /// Number of half-edges (twice the edges; boundary half-edges included).
    #[inline]
    pub fn n_halfedges(&self) -> usize {
        2 * self.es.len()
    }

    /// Number of faces.
    #[inline]
    pub fn n_faces(&self) -> usize {
        self.fs.len()
    }

    /// Heap bytes held by the mesh: every slot of the three slotmaps (live,
    /// free or reserved; 8 bytes each) and the capacity of the record and
    /// attribute vectors.
    pub fn memory_bytes(&self) -> usize {
        fn cap<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        self.vs.memory_bytes()
            + self.es.memory_bytes()
            + self.fs.memory_bytes()
            + cap(&self.pos)
            + cap(&self.vtag)
            + cap(&self.rl)
            + cap(&self.fl)
            + self.vattr.memory_bytes()
            + self.eattr.memory_bytes()
            + self.fattr.memory_bytes()
    }

    /// Euler characteristic `V − E + F`.
    pub fn euler_characteristic(&self) -> i64 {
        self.n_vertices() as i64 - self.n_edges() as i64 + self.n_faces() as i64
    }

    // ----- liveness -----

    /// True when `v` names a live vertex.
    #[inline]
    pub fn contains_vertex(&self, v: VertexId) -> bool {
        self.vi(v).is_some()
    }

    /// True when `e` names a live edge.
    #[inline]
    pub fn contains_edge(&self, e: EdgeId) -> bool {
        self.ei(e).is_some()
    }

    /// True when `h` names a live half-edge.
    #[inline]
    pub fn contains_halfedge(&self, h: HalfedgeId) -> bool {
        self.hi(h).is_some()
    }

    /// True when `f` names a live face.
    #[inline]
    pub fn contains_face(&self, f: FaceId) -> bool {
        self.fi(f).is_some()
    }

    // ----- navigation (None for stale handles) -----

    /// The next half-edge around the face (or boundary loop) of `h`.
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.hi(h).map(|i| self.hk(self.next_ix(i)))
    }

    /// The previous half-edge around the face (or boundary loop) of `h`.
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.hi(h).map(|i| self.hk(self.prev_ix(i)))
    }

    /// The opposite half-edge, when `h` is live.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        self.contains_halfedge(h).then(|| h.twin())
    }

    /// The vertex `h` leaves.
    #[inline]
    pub fn origin(&self, h: HalfedgeId) -> Option<VertexId> {
        self.hi(h).map(|i| self.vk(self.origin_ix(i)))
    }

    /// The vertex `h` points to.
    #[inline]
    pub fn tip(&self, h: HalfedgeId) -> Option<VertexId> {
        self.hi(h).map(|i| self.vk(self.tip_ix(i)))
    }

    /// The face on the left of `h`; `None` for a boundary or stale half-edge.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> Option<FaceId> {
        let f = self.face_ix(self.hi(h)?);
        (f != NIL).then(|| self.fk(f))
    }

    /// True when `h` is a live boundary half-edge (no face on its left).
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.hi(h).is_some_and(|i| self.face_ix(i) == NIL)
    }

    /// An outgoing half-edge of `v` (the boundary one for a boundary vertex);
    /// `None` for an isolated or stale vertex.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> Option<HalfedgeId> {
        let o = self.out_ix(self.vi(v)?);
        (o != NIL).then(|| self.hk(o))
    }

    /// One half-edge of face `f`.
    #[inline]
    pub fn face_halfedge(&self, f: FaceId) -> Option<HalfedgeId> {
        self.fi(f).map(|i| self.hk(self.fs.rec[i as usize].he))
    }

    /// The three half-edges of `f`, in order, starting at its stored half-edge.
    #[inline]
    pub fn face_halfedges(&self, f: FaceId) -> Option<[HalfedgeId; 3]> {
        Some(self.face_ring(self.fi(f)?).map(|h| self.hk(h)))
    }

    /// The three corners of `f`, counter-clockwise.
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> Option<[VertexId; 3]> {
        Some(self.face_corners(self.fi(f)?).map(|v| self.vk(v)))
    }

    /// The two endpoints of `e`: origin and tip of its side-0 half-edge.
    #[inline]
    pub fn edge_vertices(&self, e: EdgeId) -> Option<[VertexId; 2]> {
        let h = 2 * self.ei(e)?;
        Some([self.vk(self.origin_ix(h)), self.vk(self.tip_ix(h))])
    }

    /// The half-edge from `a` to `b`, if there is one. O(degree of `a`).
    // Always inlined: the handle's slot then stays the found slot in the
    // caller, and an edit of it need not wait for the version's load.
    #[inline(always)]
    pub fn find_halfedge(&self, a: VertexId, b: VertexId) -> Option<HalfedgeId> {
        let (a, b) = (self.vi(a)?, self.vi(b)?);
        self.find_ix(a, b).map(|h| self.hk(h))
    }

    /// The edge joining `a` and `b`, if there is one.
    pub fn find_edge(&self, a: VertexId, b: VertexId) -> Option<EdgeId> {
        self.find_halfedge(a, b).map(HalfedgeId::edge)
    }

    /// Number of edges at `v` (0 for an isolated or stale vertex).
    pub fn degree(&self, v: VertexId) -> usize {
        self.vi(v).map_or(0, |v| self.ring(v).count())
    }

    // ----- boundary tests -----

    /// True when `v` is on a boundary (it has an outgoing boundary half-edge).
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.vi(v).is_some_and(|v| self.on_boundary(v))
    }

    /// True when `v` is live and has no edge.
    #[inline]
    pub fn is_isolated_vertex(&self, v: VertexId) -> bool {
        self.vi(v).is_some_and(|v| self.out_ix(v) == NIL)
    }

    /// True when `e` has a face on one side only.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        self.ei(e).is_some_and(|e| self.is_boundary_edge_ix(e))
    }

    #[inline]
    pub(crate) fn is_boundary_edge_ix(&self, e: u32) -> bool {
        self.face_ix(2 * e) == NIL || self.face_ix(2 * e + 1) == NIL
    }

    /// The tag of edge slot `e`.
    #[inline]
    pub(crate) fn edge_tag_ix(&self, e: u32) -> u32 {
        self.es.rec[e as usize].tag
    }

    /// The live edge slots, in order.
    #[inline]
    pub(crate) fn edge_slots(&self) -> store::Live<'_, ERec> {
        self.es.live()
    }

    /// One past the largest edge slot.
    #[inline]
    pub(crate) fn edge_slot_count(&self) -> usize {
        self.es.slots()
    }

    /// True when `f` has an edge on the boundary.
    pub fn is_boundary_face(&self, f: FaceId) -> bool {
        self.fi(f).is_some_and(|f| {
            self.face_ring(f)
                .iter()
                .any(|&h| self.face_ix(h ^ 1) == NIL)
        })
    }

    /// The boundary loops, each as its half-edges in walking order (the
    /// interior on the right of a boundary half-edge). Loops start at their
    /// smallest half-edge handle, and are sorted, so the result is deterministic.
    pub fn boundary_loops(&self) -> Vec<Vec<HalfedgeId>> {
        let mut seen = vec![false; self.he_slots()];
        let mut loops = Vec::new();
        for e in self.es.live() {
            for start in [2 * e, 2 * e + 1] {
                if self.face_ix(start) != NIL || seen[start as usize] {
                    continue;
                }
                let mut lp = Vec::new();
                let mut h = start;
                // Bounded walk: a corrupted loop cannot make this spin forever.
                for _ in 0..=self.he_slots() {
                    seen[h as usize] = true;
                    lp.push(self.hk(h));
                    h = self.next_ix(h);
                    if h == start || h as usize >= self.he_slots() {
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
        self.vi(v).map(|v| self.pos[v as usize])
    }

    /// Moves `v` to `p`; false (and nothing changes) for a stale vertex.
    ///
    /// This does not check orientation: moving vertices can invert faces of a
    /// planar mesh, which [`Mesh::check`] then reports.
    #[inline]
    pub fn set_position(&mut self, v: VertexId, p: P) -> bool {
        match self.vi(v) {
            Some(v) => {
                self.pos[v as usize] = p;
                true
            }
            None => false,
        }
    }

    /// The user tag of `v` (0 when untagged).
    #[inline]
    pub fn vertex_tag(&self, v: VertexId) -> Option<u32> {
        self.vi(v).map(|v| self.vtag[v as usize])
    }

    /// Sets the user tag of `v`; false for a stale vertex.
    pub fn set_vertex_tag(&mut self, v: VertexId, tag: u32) -> bool {
        self.vi(v).map(|v| self.vtag[v as usize] = tag).is_some()
    }

    /// The user tag of `e` (0 when untagged).
    #[inline]
    pub fn edge_tag(&self, e: EdgeId) -> Option<u32> {
        self.ei(e).map(|e| self.es.rec[e as usize].tag)
    }

    /// Sets the user tag of `e`; false for a stale edge.
    pub fn set_edge_tag(&mut self, e: EdgeId, tag: u32) -> bool {
        self.ei(e)
            .map(|e| self.es.rec[e as usize].tag = tag)
            .is_some()
    }

    /// The user tag of `f` (0 when untagged).
    #[inline]
    pub fn face_tag(&self, f: FaceId) -> Option<u32> {
        self.fi(f).map(|f| self.fs.rec[f as usize].tag)
    }

    /// Sets the user tag of `f`; false for a stale face.
    pub fn set_face_tag(&mut self, f: FaceId, tag: u32) -> bool {
        self.fi(f)
            .map(|f| self.fs.rec[f as usize].tag = tag)
            .is_some()
    }

    /// Positions of the three corners of `f`.
    #[inline]
    pub fn face_positions(&self, f: FaceId) -> Option<[P; 3]> {
        Some(self.face_corners(self.fi(f)?).map(|v| self.pos[v as usize]))
    }
}

impl Mesh2 {
    /// Number of faces that are not strictly counter-clockwise (exact).
    pub fn inverted_count(&self) -> usize {
        self.fs
            .live()
            .map(|f| self.face_corners(f).map(|v| self.pos[v as usize]))
            .filter(|&[a, b, c]| crate::geom::orient2d(a, b, c) <= 0.0)
            .count()
    }
}
