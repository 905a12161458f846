//! Edge split.

use crate::geom::orient2d;
use crate::mesh::{EdgeId, Face, HalfedgeId, Mesh, Point, Vertex, VertexId};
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
        self.validate_split(e, at).map(|_| ())
    }

    fn validate_split(&self, e: EdgeId, at: Option<P>) -> Result<P, SplitError> {
        let x = self.edges.get(e).ok_or(SplitError::Stale)?;
        let (a, b) = (x.he[0].origin, x.he[1].origin);
        let p = at.unwrap_or_else(|| P::midpoint(self.vertices[a].pos, self.vertices[b].pos));
        if !p.is_finite() {
            return Err(SplitError::NonFinitePoint);
        }
        if let Some(m) = p.as_planar() {
            for side in 0..2u8 {
                let h = e.halfedge(side);
                if self.h(h).face.is_none() {
                    continue;
                }
                // Face (u, w, c) on h's left becomes (u, m, c) and (m, w, c).
                let u = self.planar(self.h(h).origin);
                let w = self.planar(self.h(h.twin()).origin);
                let c = self.planar(self.h(self.h(h).prev).origin);
                if orient2d(u, m, c) <= 0.0 || orient2d(m, w, c) <= 0.0 {
                    return Err(SplitError::WouldInvert);
                }
            }
        }
        Ok(p)
    }

    #[inline]
    pub(crate) fn planar(&self, v: VertexId) -> [f64; 2] {
        self.vertices[v].pos.as_planar().unwrap_or_default()
    }

    /// Splits `e` at `at` (its midpoint when `None`) and returns the new vertex.
    ///
    /// Each face beside the edge is cut in two by a new edge to its opposite
    /// corner. The edge's handle now names the half from its side-0 origin to
    /// the new vertex; the other half is a new edge with the same tag. The new
    /// vertex takes the edge's tag (so a split boundary-group edge stays in its
    /// group); new faces copy the tag of the face they were cut from.
    pub fn split(&mut self, e: EdgeId, at: Option<P>) -> Result<VertexId, SplitError> {
        let p = self.validate_split(e, at)?;
        Ok(self.split_unchecked(e, p))
    }

    pub(crate) fn split_unchecked(&mut self, e: EdgeId, p: P) -> VertexId {
        let h = e.halfedge(0); // a -> b, becomes a -> m
        let t = h.twin(); // b -> a, becomes m -> a
        let b = self.h(t).origin;
        let tag = self.edges[e].tag;
        let m = self.vertices.insert(Vertex {
            out: None,
            pos: p,
            tag,
        });
        // The other half: h2 = m -> b, t2 = b -> m.
        let e2 = self.edges.insert(Default::default());
        self.edges[e2].tag = tag;
        let h2 = e2.halfedge(0);
        let t2 = e2.halfedge(1);
        self.h_mut(h2).origin = m;
        self.h_mut(t2).origin = b;
        self.h_mut(t).origin = m;
        if self.vertices[b].out == Some(t) {
            self.vertices[b].out = Some(t2);
        }

        // Side of h: face (a, b, c) = h, hn, hp.
        match self.h(h).face {
            Some(f) => {
                let hn = self.h(h).next;
                let hp = self.h(h).prev;
                let c = self.h(hp).origin;
                let e3 = self.edges.insert(Default::default());
                let (x, y) = (e3.halfedge(0), e3.halfedge(1)); // m -> c, c -> m
                self.h_mut(x).origin = m;
                self.h_mut(y).origin = c;
                let g = self.faces.insert(Face {
                    he: h2,
                    tag: self.faces[f].tag,
                });
                self.link3(h, x, hp, f); // (a, m, c)
                self.link3(h2, hn, y, g); // (m, b, c)
                self.faces[f].he = h;
            }
            None => {
                // Boundary: ... -> h -> h2 -> old next -> ...
                let n = self.h(h).next;
                self.set_link(h, h2);
                self.set_link(h2, n);
                self.h_mut(h2).face = None;
            }
        }
        // Side of t: face (b, a, d) = t, tn, tp; t now runs m -> a.
        match self.h(t).face {
            Some(f) => {
                let tn = self.h(t).next;
                let tp = self.h(t).prev;
                let d = self.h(tp).origin;
                let e4 = self.edges.insert(Default::default());
                let (w, z) = (e4.halfedge(0), e4.halfedge(1)); // m -> d, d -> m
                self.h_mut(w).origin = m;
                self.h_mut(z).origin = d;
                let g = self.faces.insert(Face {
                    he: t2,
                    tag: self.faces[f].tag,
                });
                self.link3(t, tn, z, f); // (m, a, d)
                self.link3(t2, w, tp, g); // (b, m, d)
                self.faces[f].he = t;
            }
            None => {
                // Boundary: old prev -> t2 -> t -> ...
                let pv = self.h(t).prev;
                self.set_link(pv, t2);
                self.set_link(t2, t);
                self.h_mut(t2).face = None;
            }
        }
        // The new vertex's outgoing half-edge: the boundary one if on the boundary.
        let out = if self.h(h2).face.is_none() {
            h2
        } else if self.h(t).face.is_none() {
            t
        } else {
            h2
        };
        self.vertices[m].out = Some(out);
        m
    }

    /// Sets `x.next = y` and `y.prev = x`.
    #[inline]
    pub(crate) fn set_link(&mut self, x: HalfedgeId, y: HalfedgeId) {
        self.h_mut(x).next = y;
        self.h_mut(y).prev = x;
    }
}
