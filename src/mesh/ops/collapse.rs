//! Half-edge collapse.

use crate::geom::orient2d;
use crate::mesh::{FaceId, HalfedgeId, Mesh, Point, VertexId};
use thiserror::Error;

/// Why a half-edge cannot be collapsed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum CollapseError {
    /// The handle names no live half-edge.
    #[error("stale or unknown half-edge handle")]
    Stale,
    /// The target point is NaN or infinite.
    #[error("the target point is not finite")]
    NonFinitePoint,
    /// The endpoints share a neighbour that is not a corner of the edge's
    /// faces, or the edge's two opposite corners span a triangle with each
    /// endpoint: the result would not be a manifold.
    #[error("the link condition fails: the collapse would make the mesh non-manifold")]
    LinkCondition,
    /// An interior edge whose two ends lie on the boundary: collapsing it
    /// would pinch the boundary.
    #[error("both ends of an interior edge lie on the boundary")]
    BothEndsOnBoundary,
    /// A boundary loop of three edges would shrink to two.
    #[error("the boundary loop would shrink below three edges")]
    BoundaryLoopTooShort,
    /// The mesh would lose its last face.
    #[error("the mesh would lose its last triangle")]
    TooSmall,
    /// On a planar mesh, a remaining triangle would be inverted or flat.
    #[error("a remaining triangle would be inverted or flat")]
    WouldInvert,
}

struct Plan<P> {
    h: HalfedgeId,
    u: VertexId,
    v: VertexId,
    c: Option<VertexId>,
    d: Option<VertexId>,
    p: P,
}

impl<P: Point> Mesh<P> {
    /// The corner opposite `h` in its face.
    #[inline]
    fn opposite(&self, h: HalfedgeId) -> Option<VertexId> {
        self.h(h).face.map(|_| self.h(self.h(h).prev).origin)
    }

    /// Checks whether the half-edge `h` (from `u` to `v`) can be collapsed,
    /// moving `v` to `at` (its own position when `None`).
    pub fn can_collapse(&self, h: HalfedgeId, at: Option<P>) -> Result<(), CollapseError> {
        self.validate_collapse(h, at).map(|_| ())
    }

    fn validate_collapse(&self, h: HalfedgeId, at: Option<P>) -> Result<Plan<P>, CollapseError> {
        let x = self.edges.get(h.edge()).ok_or(CollapseError::Stale)?;
        let t = h.twin();
        let u = x.he[h.side() as usize].origin;
        let v = x.he[t.side() as usize].origin;
        let p = at.unwrap_or(self.vertices[v].pos);
        if !p.is_finite() {
            return Err(CollapseError::NonFinitePoint);
        }
        let c = self.opposite(h);
        let d = self.opposite(t);
        let removed = usize::from(c.is_some()) + usize::from(d.is_some());
        if self.n_faces() <= removed {
            return Err(CollapseError::TooSmall);
        }
        let boundary_edge = c.is_none() || d.is_none();
        if boundary_edge {
            let b = if c.is_none() { h } else { t };
            let n = self.h(b).next;
            if self.h(self.h(n).next).next == b {
                return Err(CollapseError::BoundaryLoopTooShort);
            }
        } else if self.is_boundary_vertex(u) && self.is_boundary_vertex(v) {
            return Err(CollapseError::BothEndsOnBoundary);
        }
        // Link condition, vertex part: common neighbours are exactly c and d.
        // The neighbours of u are gathered once (on the stack unless the
        // degree is unusual), so the test is one pass around each end.
        let mut near = [VertexId::default(); 32];
        let mut n_near = 0;
        let mut spill = Vec::new();
        for y in self.neighbors(u) {
            if y == v || Some(y) == c || Some(y) == d {
                continue;
            }
            if n_near < near.len() {
                near[n_near] = y;
                n_near += 1;
            } else {
                spill.push(y);
            }
        }
        for w in self.neighbors(v) {
            if near[..n_near].contains(&w) || spill.contains(&w) {
                return Err(CollapseError::LinkCondition);
            }
        }
        // Edge part: triangles (u, c, d) and (v, c, d) may not both exist.
        if let (Some(c), Some(d)) = (c, d) {
            if let Some(g) = self.find_halfedge(c, d) {
                let o = [self.opposite(g), self.opposite(g.twin())];
                if o.contains(&Some(u)) && o.contains(&Some(v)) {
                    return Err(CollapseError::LinkCondition);
                }
            }
        }
        if let Some(q) = p.as_planar() {
            // Every face around u or v except the two beside the edge keeps
            // its other corners and sees its u or v corner move to q.
            for w in [u, v] {
                for g in self.outgoing(w) {
                    let r = self.h(g);
                    if r.face.is_none() || g == h || g == t {
                        continue;
                    }
                    // Face (w, a, b): a is g's tip, b its prev's origin.
                    let a = self.h(g.twin()).origin;
                    let b = self.h(r.prev).origin;
                    if a == u || a == v || b == u || b == v {
                        continue; // one of the two faces that disappear
                    }
                    if orient2d(q, self.planar(a), self.planar(b)) <= 0.0 {
                        return Err(CollapseError::WouldInvert);
                    }
                }
            }
        }
        Ok(Plan { h, u, v, c, d, p })
    }

    /// Collapses the half-edge `h` from `u` to `v`: `u` is removed, `v`
    /// survives (keeping its handle and tag) and moves to `at` (its own
    /// position when `None`). The one or two faces beside the edge disappear,
    /// and each of their other two edges merge into one, which keeps the
    /// handle of the edge at `v` and its tag (or the other's when it had none).
    pub fn collapse(&mut self, h: HalfedgeId, at: Option<P>) -> Result<VertexId, CollapseError> {
        let plan = self.validate_collapse(h, at)?;
        let v = plan.v;
        self.collapse_unchecked(plan);
        Ok(v)
    }

    fn collapse_unchecked(&mut self, plan: Plan<P>) {
        let Plan { h, u, v, c, d, p } = plan;
        let t = h.twin();
        let f0 = self.h(h).face;
        let f1 = self.h(t).face;
        // Only vertices on a boundary before can be on one after (a collapse
        // opens no hole); the others need no search for a boundary half-edge.
        let on_boundary =
            |m: &Self, w: Option<VertexId>| w.is_some_and(|w| m.is_boundary_vertex(w));
        let fix_v = on_boundary(self, Some(u)) || on_boundary(self, Some(v));
        let fix_c = on_boundary(self, c);
        let fix_d = on_boundary(self, d);
        // Everything that left u now leaves v (links are untouched, so circulate first).
        let s = self.vertices[u].out.unwrap_or(h);
        let mut g = s;
        loop {
            self.h_mut(g).origin = v;
            g = self.h(g).prev.twin();
            if g == s {
                break;
            }
        }
        if f0.is_none() {
            let (pv, nx) = (self.h(h).prev, self.h(h).next);
            self.set_link(pv, nx);
        }
        if f1.is_none() {
            let (pv, nx) = (self.h(t).prev, self.h(t).next);
            self.set_link(pv, nx);
        }
        let mut dead_edges = [h.edge(); 3];
        let mut dead_faces: [Option<FaceId>; 2] = [f0, f1];
        if let Some(f) = f0 {
            let hn = self.h(h).next; // v -> c, survives
            let hp = self.h(h).prev; // c -> u, dies
            let o1 = hn.twin(); // c -> v
            self.merge_into(hn, hp.twin());
            self.inherit_tag(hn.edge(), hp.edge());
            let c = c.unwrap_or(v);
            if self.vertices[c].out == Some(hp) {
                self.vertices[c].out = Some(o1);
            }
            dead_edges[1] = hp.edge();
            dead_faces[0] = Some(f);
        }
        if let Some(f) = f1 {
            let tn = self.h(t).next; // u -> d, dies
            let tp = self.h(t).prev; // d -> v, survives
            self.merge_into(tp, tn.twin());
            self.inherit_tag(tp.edge(), tn.edge());
            dead_edges[2] = tn.edge();
            dead_faces[1] = Some(f);
        }
        // Any live outgoing half-edge of v, before deleting.
        let start = match f0 {
            Some(_) => self.h(h).next,
            None => self.h(t).prev.twin(),
        };
        for e in dead_edges {
            self.edges.remove(e);
        }
        for f in dead_faces.into_iter().flatten() {
            self.faces.remove(f);
        }
        self.vertices.remove(u);
        self.vertices[v].pos = p;
        self.vertices[v].out = Some(start);
        if fix_v {
            self.fix_outgoing(v);
        }
        for (w, fix) in [(c, fix_c), (d, fix_d)] {
            if let (Some(w), true) = (w, fix) {
                self.fix_outgoing(w);
            }
        }
    }

    /// Moves the record of `gone` into the slot of `keep`, redirecting every
    /// reference to `gone`.
    fn merge_into(&mut self, keep: HalfedgeId, gone: HalfedgeId) {
        let data = *self.h(gone);
        *self.h_mut(keep) = data;
        self.h_mut(data.next).prev = keep;
        self.h_mut(data.prev).next = keep;
        if let Some(f) = data.face {
            if self.faces[f].he == gone {
                self.faces[f].he = keep;
            }
        }
        if self.vertices[data.origin].out == Some(gone) {
            self.vertices[data.origin].out = Some(keep);
        }
    }

    fn inherit_tag(&mut self, keep: crate::mesh::EdgeId, gone: crate::mesh::EdgeId) {
        if self.edges[keep].tag == 0 {
            self.edges[keep].tag = self.edges[gone].tag;
        }
    }

    /// Restores "a boundary vertex stores its boundary half-edge" for `v`,
    /// whose stored half-edge is live.
    pub(crate) fn fix_outgoing(&mut self, v: VertexId) {
        if let Some(b) = self.outgoing(v).find(|&g| self.h(g).face.is_none()) {
            self.vertices[v].out = Some(b);
        }
    }
}
