//! Edge split.

use crate::geom::orient2d;
use crate::mesh::{EdgeId, Mesh, Point, VertexId, NIL};
use thiserror::Error;

/// Why an edge cannot be split at the given point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum SplitError {
    /// The handle names no live edge.
    #[error("stale or unknown edge handle")]
    Stale,
    /// The split point is NaN or infinite.
    #[error("the split point is not finite")]
    NonFinitePoint,
    /// On a planar mesh, a new triangle would be inverted or flat.
    #[error("a new triangle would be inverted or flat")]
    WouldInvert,
}

impl<P: Point> Mesh<P> {
    /// Checks whether `e` can be split at `at` (its midpoint when `None`).
    pub fn can_split(&self, e: EdgeId, at: Option<P>) -> Result<(), SplitError> {
        let e = self.ei(e).ok_or(SplitError::Stale)?;
        self.validate_split(e, at).map(|_| ())
    }

    /// The split's checks on edge slot `e`; the split point when valid.
    pub(crate) fn validate_split(&self, e: u32, at: Option<P>) -> Result<P, SplitError> {
        let h = 2 * e;
        let (a, b) = (self.origin_ix(h), self.tip_ix(h));
        let p = at.unwrap_or_else(|| P::midpoint(self.pos[a as usize], self.pos[b as usize]));
        if !p.is_finite() {
            return Err(SplitError::NonFinitePoint);
        }
        if let Some(m) = p.as_planar() {
            for g in [h, h ^ 1] {
                let r = self.he(g);
                if r.face == NIL {
                    continue;
                }
                // Face (u, w, c) on g's left becomes (u, m, c) and (m, w, c).
                let u = self.planar(r.origin);
                let w = self.planar(self.tip_ix(g));
                let c = self.planar(self.origin_ix(r.prev));
                if orient2d(u, m, c) <= 0.0 || orient2d(m, w, c) <= 0.0 {
                    return Err(SplitError::WouldInvert);
                }
            }
        }
        Ok(p)
    }

    /// Splits `e` at `at` (its midpoint when `None`) and returns the new vertex.
    ///
    /// Each face beside the edge is cut in two by a new edge to its opposite
    /// corner. The edge's handle now names the half from its side-0 origin to
    /// the new vertex; the other half is a new edge with the same tag. The new
    /// vertex takes the edge's tag (so a split boundary-group edge stays in its
    /// group); new faces copy the tag of the face they were cut from. User
    /// attributes follow the rules of [`crate::mesh::attrs`].
    // Inline (a handle check and two calls): see `Mesh::find_halfedge`.
    #[inline]
    pub fn split(&mut self, e: EdgeId, at: Option<P>) -> Result<VertexId, SplitError> {
        let e = self.ei(e).ok_or(SplitError::Stale)?;
        let p = self.validate_split(e, at)?;
        let m = self.split_unchecked(e, p);
        Ok(self.vk(m))
    }

    /// The split of edge slot `e` at `p`; returns the new vertex slot.
    pub(crate) fn split_unchecked(&mut self, e: u32, p: P) -> u32 {
        let h = 2 * e; // a -> b, becomes a -> m
        let t = h + 1; // b -> a, becomes m -> a
        let b = self.origin_ix(t);
        let tag = self.es.rec[e as usize].tag;
        let m = self.add_vertex(p, tag);
        if !self.vattr.is_empty() {
            let a = self.origin_ix(h);
            let s = self.edge_fraction(a, b, p);
            self.vattr.mix(m, a, b, s);
        }
        // The other half: h2 = m -> b, t2 = b -> m.
        let e2 = self.add_edge(tag);
        if !self.eattr.is_empty() {
            self.eattr.copy(e, e2);
        }
        let (h2, t2) = (2 * e2, 2 * e2 + 1);
        self.set_origin(h2, m);
        self.set_origin(t2, b);
        self.set_origin(t, m);
        if self.out_ix(b) == t {
            self.set_out(b, t2);
        }

        // Side of h: face (a, b, c) = h, hn, hp.
        let x = self.he(h);
        if x.face != NIL {
            let f = x.face;
            let (hn, hp) = (x.next, x.prev);
            let c = self.origin_ix(hp);
            let e3 = self.add_edge(0);
            let (y, z) = (2 * e3, 2 * e3 + 1); // m -> c, c -> m
            self.set_origin(y, m);
            self.set_origin(z, c);
            let g = self.add_face(h2, self.fs.rec[f as usize].tag);
            self.split_face_attrs(e3, f, g);
            self.link3(h, y, hp, f); // (a, m, c)
            self.link3(h2, hn, z, g); // (m, b, c)
            self.fs.rec[f as usize].he = h;
        } else {
            // Boundary: ... -> h -> h2 -> old next -> ...
            self.set_link(h2, x.next);
            self.set_link(h, h2);
            self.set_face(h2, NIL);
        }
        // Side of t: face (b, a, d) = t, tn, tp; t now runs m -> a.
        let x = self.he(t);
        if x.face != NIL {
            let f = x.face;
            let (tn, tp) = (x.next, x.prev);
            let d = self.origin_ix(tp);
            let e4 = self.add_edge(0);
            let (w, z) = (2 * e4, 2 * e4 + 1); // m -> d, d -> m
            self.set_origin(w, m);
            self.set_origin(z, d);
            let g = self.add_face(t2, self.fs.rec[f as usize].tag);
            self.split_face_attrs(e4, f, g);
            self.link3(t, tn, z, f); // (m, a, d)
            self.link3(t2, w, tp, g); // (b, m, d)
            self.fs.rec[f as usize].he = t;
        } else {
            // Boundary: old prev -> t2 -> t -> ...
            self.set_link(x.prev, t2);
            self.set_link(t2, t);
            self.set_face(t2, NIL);
        }
        // The new vertex's outgoing half-edge: the boundary one if on the boundary.
        let out = if self.face_ix(t) == NIL { t } else { h2 };
        self.set_out(m, out);
        m
    }

    /// Attributes of a split's new edge slot `e` (the default) and of face
    /// slot `g` cut from `f` (a copy).
    #[inline]
    fn split_face_attrs(&mut self, e: u32, f: u32, g: u32) {
        if !self.eattr.is_empty() {
            self.eattr.reset(e);
        }
        if !self.fattr.is_empty() {
            self.fattr.copy(f, g);
        }
    }

    /// Sets `x.next = y` and `y.prev = x`.
    #[inline]
    pub(crate) fn set_link(&mut self, x: u32, y: u32) {
        self.set_next(x, y);
        self.set_prev(y, x);
    }
}
