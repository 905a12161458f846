//! Edge flip.

use crate::geom::orient2d;
use crate::mesh::{EdgeId, HalfedgeId, Mesh, Point, VertexId};
use thiserror::Error;

/// Why an edge cannot be flipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum FlipError {
    /// The handle names no live edge.
    #[error("stale or unknown edge handle")]
    Stale,
    /// Boundary edges have only one face.
    #[error("boundary edges cannot be flipped")]
    Boundary,
    /// The new diagonal already exists (this includes every degree-3 endpoint).
    #[error("the flipped edge already exists")]
    WouldDuplicateEdge,
    /// On a planar mesh, the two faces do not form a strictly convex quad.
    #[error("the quad around the edge is not strictly convex")]
    NotConvex,
}

/// The four corners around an interior edge.
struct Quad {
    h: HalfedgeId,
    a: VertexId,
    b: VertexId,
    c: VertexId,
    d: VertexId,
}

impl<P: Point> Mesh<P> {
    fn flip_quad(&self, e: EdgeId) -> Result<Quad, FlipError> {
        let x = self.edges.get(e).ok_or(FlipError::Stale)?;
        if x.he[0].face.is_none() || x.he[1].face.is_none() {
            return Err(FlipError::Boundary);
        }
        let h = e.halfedge(0);
        let t = h.twin();
        // Face (a, b, c) on h's left, (b, a, d) on t's left.
        let a = x.he[0].origin;
        let b = x.he[1].origin;
        let c = self.h(self.h(h).prev).origin;
        let d = self.h(self.h(t).prev).origin;
        Ok(Quad { h, a, b, c, d })
    }

    /// Checks whether `e` can be flipped, without changing anything.
    pub fn can_flip(&self, e: EdgeId) -> Result<(), FlipError> {
        self.validate_flip(e).map(|_| ())
    }

    fn validate_flip(&self, e: EdgeId) -> Result<HalfedgeId, FlipError> {
        let q = self.flip_quad(e)?;
        if q.c == q.d || self.find_halfedge(q.c, q.d).is_some() {
            return Err(FlipError::WouldDuplicateEdge);
        }
        let pos = |v: VertexId| self.vertices[v].pos.as_planar();
        if let (Some(a), Some(b), Some(c), Some(d)) = (pos(q.a), pos(q.b), pos(q.c), pos(q.d)) {
            // The new faces (c, a, d) and (d, b, c) must both be strictly counter-clockwise.
            if orient2d(c, a, d) <= 0.0 || orient2d(d, b, c) <= 0.0 {
                return Err(FlipError::NotConvex);
            }
        }
        Ok(q.h)
    }

    /// Flips the interior edge `e` to join the two opposite corners.
    ///
    /// The edge keeps its handle and tag; both faces keep their handles.
    pub fn flip(&mut self, e: EdgeId) -> Result<(), FlipError> {
        let h = self.validate_flip(e)?;
        self.flip_unchecked(h);
        Ok(())
    }

    /// The flip itself, for an edge known to be flippable.
    pub(crate) fn flip_unchecked(&mut self, h: HalfedgeId) {
        let t = h.twin();
        let (hn, hp) = (self.h(h).next, self.h(h).prev);
        let (tn, tp) = (self.h(t).next, self.h(t).prev);
        let f0 = self.h(h).face.expect("interior");
        let f1 = self.h(t).face.expect("interior");
        let a = self.h(h).origin;
        let b = self.h(t).origin;
        let c = self.h(hp).origin;
        let d = self.h(tp).origin;
        // New faces: f0 = (c, a, d) = hp, tn, h;  f1 = (d, b, c) = tp, hn, t.
        self.link3(hp, tn, h, f0);
        self.link3(tp, hn, t, f1);
        self.h_mut(h).origin = d;
        self.h_mut(t).origin = c;
        self.faces[f0].he = h;
        self.faces[f1].he = t;
        if self.vertices[a].out == Some(h) {
            self.vertices[a].out = Some(tn);
        }
        if self.vertices[b].out == Some(t) {
            self.vertices[b].out = Some(hn);
        }
    }

    /// Links `x -> y -> z -> x` as one face.
    #[inline]
    pub(crate) fn link3(
        &mut self,
        x: HalfedgeId,
        y: HalfedgeId,
        z: HalfedgeId,
        f: crate::mesh::FaceId,
    ) {
        for (p, q, r) in [(x, y, z), (y, z, x), (z, x, y)] {
            let k = self.h_mut(q);
            k.prev = p;
            k.next = r;
            k.face = Some(f);
        }
    }
}
