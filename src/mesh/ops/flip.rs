//! Edge flip.

use crate::geom::orient2d;
use crate::mesh::{EdgeId, FaceLink, Mesh, Point, NIL};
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

/// The corners around an interior edge, as slots.
struct Quad {
    h: u32,
    a: u32,
    b: u32,
    c: u32,
    d: u32,
}

impl<P: Point> Mesh<P> {
    fn flip_quad(&self, e: u32) -> Result<Quad, FlipError> {
        let h = 2 * e;
        let t = h + 1;
        let (x, y) = (self.he(h), self.he(t));
        if x.face == NIL || y.face == NIL {
            return Err(FlipError::Boundary);
        }
        // Face (a, b, c) on h's left, (b, a, d) on t's left.
        Ok(Quad {
            h,
            a: x.origin,
            b: y.origin,
            c: self.origin_ix(x.prev),
            d: self.origin_ix(y.prev),
        })
    }

    /// Checks whether `e` can be flipped, without changing anything.
    pub fn can_flip(&self, e: EdgeId) -> Result<(), FlipError> {
        let e = self.ei(e).ok_or(FlipError::Stale)?;
        self.validate_flip(e).map(|_| ())
    }

    /// The flip's checks on edge slot `e`; its side-0 half-edge when it may be flipped.
    pub(crate) fn validate_flip(&self, e: u32) -> Result<u32, FlipError> {
        let q = self.flip_quad(e)?;
        // Around c from its half-edge in the quad: no load of c's record.
        let from_c = self.prev_ix(q.h);
        if q.c == q.d || self.find_around(from_c, q.d).is_some() {
            return Err(FlipError::WouldDuplicateEdge);
        }
        // `get`, not indexing: on a surface mesh `as_planar` is None and the
        // whole test then compiles away, bounds checks included.
        let pos = |v: u32| self.pos.get(v as usize).and_then(Point::as_planar);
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
    // Inline (a handle check and two calls): see `Mesh::find_halfedge`.
    #[inline]
    pub fn flip(&mut self, e: EdgeId) -> Result<(), FlipError> {
        let e = self.ei(e).ok_or(FlipError::Stale)?;
        let h = self.validate_flip(e)?;
        self.flip_unchecked(h);
        Ok(())
    }

    /// The flip itself, for the half-edge slot of an edge known to be flippable.
    pub(crate) fn flip_unchecked(&mut self, h: u32) {
        let t = h ^ 1;
        let (x, y) = (self.he(h), self.he(t));
        let (hn, hp, tn, tp) = (x.next, x.prev, y.next, y.prev);
        let (f0, f1) = (x.face, y.face);
        let (a, b) = (x.origin, y.origin);
        let c = self.origin_ix(hp);
        let d = self.origin_ix(tp);
        // New faces: f0 = (c, a, d) = hp, tn, h;  f1 = (d, b, c) = tp, hn, t.
        self.link3(hp, tn, h, f0);
        self.link3(tp, hn, t, f1);
        self.set_origin(h, d);
        self.set_origin(t, c);
        self.fs.rec[f0 as usize].he = h;
        self.fs.rec[f1 as usize].he = t;
        if self.out_ix(a) == h {
            self.set_out(a, tn);
        }
        if self.out_ix(b) == t {
            self.set_out(b, hn);
        }
    }

    /// Links `x -> y -> z -> x` as one face `f`.
    #[inline]
    pub(crate) fn link3(&mut self, x: u32, y: u32, z: u32, f: u32) {
        for (p, q, r) in [(x, y, z), (y, z, x), (z, x, y)] {
            self.set_prev(q, p);
            *self.fl_mut(q) = FaceLink { next: r, face: f };
        }
    }
}
