//! Element iterators and vertex circulators.
//!
//! All are concrete types that borrow the mesh and allocate nothing.

use super::store::{make_key, Keys, Versioned, NIL};
use super::{ERec, EdgeId, FRec, FaceId, RingLink, VRec};
use super::{HalfedgeId, Mesh, Point, VertexId};

/// Internal circulator: the outgoing half-edge slots of a vertex.
#[derive(Clone)]
pub(crate) struct Ring<'a> {
    rl: &'a [RingLink],
    start: u32,
    cur: u32,
    /// Set when the turn is back at `start` (or the vertex has none): a flag
    /// rather than a sentinel in `cur`, so the inlined loop tests one
    /// comparison per step.
    done: bool,
}

impl<'a> Ring<'a> {
    /// The ring links of half-edge slot `h`, reached from a live vertex by links.
    ///
    /// Unchecked indexing, the one measured hot spot that needs it: the
    /// circulators are the innermost loop of every traversal, and the bounds
    /// checks cost a quarter of a one-ring sweep. Sound because every link a
    /// mesh stores is the slot of a live record (`from_indexed` and the
    /// validated edits write only such slots; the checker's
    /// `DanglingHalfedge` test verifies it), and `rl` has even length, so
    /// the twin `prev ^ 1` of a stored link is in range too.
    #[inline]
    fn rec(&self, h: u32) -> &'a RingLink {
        debug_assert!((h as usize) < self.rl.len(), "link out of range");
        // SAFETY: see above; `h` is a link of a mesh that only stores live slots.
        #[allow(unsafe_code)]
        unsafe {
            self.rl.get_unchecked(h as usize)
        }
    }
}

impl Iterator for Ring<'_> {
    type Item = u32;
    #[inline]
    fn next(&mut self) -> Option<u32> {
        if self.done {
            return None;
        }
        let h = self.cur;
        let n = self.rec(h).prev ^ 1;
        self.done = n == self.start;
        self.cur = n;
        Some(h)
    }
}

/// Iterator over the outgoing half-edges of a vertex, counter-clockwise.
///
/// For a boundary vertex it starts at the outgoing boundary half-edge, so the
/// whole fan is visited in order from one boundary side to the other.
#[derive(Clone)]
pub struct Outgoing<'a, P: Point> {
    mesh: &'a Mesh<P>,
    ring: Ring<'a>,
}

impl<P: Point> Iterator for Outgoing<'_, P> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        self.ring.next().map(|h| self.mesh.hk(h))
    }
}

/// Iterator over the neighbouring vertices of a vertex, counter-clockwise.
#[derive(Clone)]
pub struct VertexNeighbors<'a, P: Point> {
    mesh: &'a Mesh<P>,
    ring: Ring<'a>,
}

impl<P: Point> Iterator for VertexNeighbors<'_, P> {
    type Item = VertexId;
    #[inline]
    fn next(&mut self) -> Option<VertexId> {
        let h = self.ring.next()?;
        let tip = self.ring.rec(h).tip;
        let rec = &self.mesh.vs.rec;
        debug_assert!((tip as usize) < rec.len(), "origin out of range");
        // SAFETY: the origin of a live half-edge is a live vertex slot (an
        // invariant of every edit; the checker's `DanglingVertex` test).
        #[allow(unsafe_code)]
        let ver = unsafe { rec.get_unchecked(tip as usize) }.ver();
        Some(make_key(tip, ver))
    }
}

/// Iterator over the faces around a vertex, counter-clockwise.
#[derive(Clone)]
pub struct VertexFaces<'a, P: Point> {
    mesh: &'a Mesh<P>,
    ring: Ring<'a>,
}

impl<P: Point> Iterator for VertexFaces<'_, P> {
    type Item = FaceId;
    #[inline]
    fn next(&mut self) -> Option<FaceId> {
        loop {
            let f = self.mesh.face_ix(self.ring.next()?);
            if f != NIL {
                return Some(self.mesh.fk(f));
            }
        }
    }
}

/// Iterator over the corners of a face (three vertices).
pub type FaceVertices = std::array::IntoIter<VertexId, 3>;

/// Iterator over the live vertices.
pub struct Vertices<'a>(Keys<'a, VertexId, VRec>);
/// Iterator over the live edges.
pub struct Edges<'a>(Keys<'a, EdgeId, ERec>);
/// Iterator over the live faces.
pub struct Faces<'a>(Keys<'a, FaceId, FRec>);
/// Iterator over the live half-edges (both sides of every edge).
pub struct Halfedges<'a> {
    edges: Keys<'a, EdgeId, ERec>,
    pending: Option<HalfedgeId>,
}

macro_rules! key_iter {
    ($t:ident, $item:ty) => {
        impl Iterator for $t<'_> {
            type Item = $item;
            #[inline]
            fn next(&mut self) -> Option<$item> {
                self.0.next()
            }
            #[inline]
            fn size_hint(&self) -> (usize, Option<usize>) {
                self.0.size_hint()
            }
        }
        impl ExactSizeIterator for $t<'_> {}
    };
}
key_iter!(Vertices, VertexId);
key_iter!(Edges, EdgeId);
key_iter!(Faces, FaceId);

impl Iterator for Halfedges<'_> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        if let Some(h) = self.pending.take() {
            return Some(h);
        }
        let e = self.edges.next()?;
        self.pending = Some(e.halfedge(1));
        Some(e.halfedge(0))
    }
}

impl<P: Point> Mesh<P> {
    /// Internal circulator over the outgoing half-edge slots of vertex slot `v`.
    #[inline]
    pub(crate) fn ring(&self, v: u32) -> Ring<'_> {
        let start = self.out_ix(v);
        Ring {
            rl: &self.rl,
            start,
            cur: start,
            done: start == NIL,
        }
    }

    /// A circulator that yields nothing (for stale vertices).
    #[inline]
    fn no_ring(&self) -> Ring<'_> {
        Ring {
            rl: &self.rl,
            start: NIL,
            cur: NIL,
            done: true,
        }
    }

    #[inline]
    fn ring_of(&self, v: VertexId) -> Ring<'_> {
        match self.vi(v) {
            Some(v) => self.ring(v),
            None => self.no_ring(),
        }
    }

    /// The outgoing half-edges of `v`, counter-clockwise (empty when `v` is
    /// isolated or stale).
    #[inline]
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_, P> {
        Outgoing {
            mesh: self,
            ring: self.ring_of(v),
        }
    }

    /// The neighbours of `v`, counter-clockwise.
    #[inline]
    pub fn neighbors(&self, v: VertexId) -> VertexNeighbors<'_, P> {
        VertexNeighbors {
            mesh: self,
            ring: self.ring_of(v),
        }
    }

    /// The faces around `v`, counter-clockwise.
    #[inline]
    pub fn vertex_faces(&self, v: VertexId) -> VertexFaces<'_, P> {
        VertexFaces {
            mesh: self,
            ring: self.ring_of(v),
        }
    }

    /// The live vertices, in slot order.
    #[inline]
    pub fn vertices(&self) -> Vertices<'_> {
        Vertices(self.vs.keys())
    }

    /// The live edges, in slot order.
    #[inline]
    pub fn edges(&self) -> Edges<'_> {
        Edges(self.es.keys())
    }

    /// The live faces, in slot order.
    #[inline]
    pub fn faces(&self) -> Faces<'_> {
        Faces(self.fs.keys())
    }

    /// The live half-edges: both sides of each edge, in slot order.
    #[inline]
    pub fn halfedges(&self) -> Halfedges<'_> {
        Halfedges {
            edges: self.es.keys(),
            pending: None,
        }
    }
}
