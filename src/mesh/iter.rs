//! Element iterators and vertex circulators.
//!
//! All are concrete types that borrow the mesh and allocate nothing.

use super::{EdgeId, FaceId};
use super::{HalfedgeId, Mesh, Point, VertexId};

/// Iterator over the outgoing half-edges of a vertex, counter-clockwise.
///
/// For a boundary vertex it starts at the outgoing boundary half-edge, so the
/// whole fan is visited in order from one boundary side to the other.
#[derive(Clone)]
pub struct Outgoing<'a, P: Point> {
    mesh: &'a Mesh<P>,
    start: Option<HalfedgeId>,
    cur: Option<HalfedgeId>,
}

impl<P: Point> Iterator for Outgoing<'_, P> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        let h = self.cur?;
        let n = self.mesh.h(h).prev.twin();
        self.cur = if Some(n) == self.start { None } else { Some(n) };
        Some(h)
    }
}

/// Iterator over the neighbouring vertices of a vertex, counter-clockwise.
#[derive(Clone)]
pub struct VertexNeighbors<'a, P: Point>(Outgoing<'a, P>);

impl<P: Point> Iterator for VertexNeighbors<'_, P> {
    type Item = VertexId;
    #[inline]
    fn next(&mut self) -> Option<VertexId> {
        let h = self.0.next()?;
        Some(self.0.mesh.h(h.twin()).origin)
    }
}

/// Iterator over the faces around a vertex, counter-clockwise.
#[derive(Clone)]
pub struct VertexFaces<'a, P: Point>(Outgoing<'a, P>);

impl<P: Point> Iterator for VertexFaces<'_, P> {
    type Item = FaceId;
    #[inline]
    fn next(&mut self) -> Option<FaceId> {
        loop {
            let h = self.0.next()?;
            if let Some(f) = self.0.mesh.h(h).face {
                return Some(f);
            }
        }
    }
}

/// Iterator over the corners of a face (three vertices).
pub type FaceVertices = std::array::IntoIter<VertexId, 3>;

/// Iterator over the live vertices.
pub struct Vertices<'a, P: Point>(
    slotmap::basic::Keys<'a, VertexId, ()>,
    std::marker::PhantomData<&'a P>,
);
/// Iterator over the live edges.
pub struct Edges<'a>(slotmap::basic::Keys<'a, EdgeId, ()>);
/// Iterator over the live faces.
pub struct Faces<'a>(slotmap::basic::Keys<'a, FaceId, ()>);
/// Iterator over the live half-edges (both sides of every edge).
pub struct Halfedges<'a> {
    edges: slotmap::basic::Keys<'a, EdgeId, ()>,
    pending: Option<HalfedgeId>,
}

impl<P: Point> Iterator for Vertices<'_, P> {
    type Item = VertexId;
    #[inline]
    fn next(&mut self) -> Option<VertexId> {
        self.0.next()
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.0.size_hint()
    }
}

impl Iterator for Edges<'_> {
    type Item = EdgeId;
    #[inline]
    fn next(&mut self) -> Option<EdgeId> {
        self.0.next()
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.0.size_hint()
    }
}

impl Iterator for Faces<'_> {
    type Item = FaceId;
    #[inline]
    fn next(&mut self) -> Option<FaceId> {
        self.0.next()
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.0.size_hint()
    }
}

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
    /// The outgoing half-edges of `v`, counter-clockwise (empty when `v` is
    /// isolated or stale).
    #[inline]
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_, P> {
        let start = self.vertex_halfedge(v);
        Outgoing {
            mesh: self,
            start,
            cur: start,
        }
    }

    /// The neighbours of `v`, counter-clockwise.
    #[inline]
    pub fn neighbors(&self, v: VertexId) -> VertexNeighbors<'_, P> {
        VertexNeighbors(self.outgoing(v))
    }

    /// The faces around `v`, counter-clockwise.
    #[inline]
    pub fn vertex_faces(&self, v: VertexId) -> VertexFaces<'_, P> {
        VertexFaces(self.outgoing(v))
    }

    /// The live vertices, in slot order.
    #[inline]
    pub fn vertices(&self) -> Vertices<'_, P> {
        Vertices(self.vertices.keys(), std::marker::PhantomData)
    }

    /// The live edges, in slot order.
    #[inline]
    pub fn edges(&self) -> Edges<'_> {
        Edges(self.edges.keys())
    }

    /// The live faces, in slot order.
    #[inline]
    pub fn faces(&self) -> Faces<'_> {
        Faces(self.faces.keys())
    }

    /// The live half-edges: both sides of each edge, in slot order.
    #[inline]
    pub fn halfedges(&self) -> Halfedges<'_> {
        Halfedges {
            edges: self.edges.keys(),
            pending: None,
        }
    }
}
