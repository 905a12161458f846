//! Half-edge collapse.

use crate::geom::orient2d;
use crate::mesh::{HalfedgeId, Mesh, Point, VertexId, NIL};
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

/// A validated collapse, in slots.
struct Plan<P> {
    h: u32,
    u: u32,
    v: u32,
    c: u32,
    d: u32,
    p: P,
}

impl<P: Point> Mesh<P> {
    /// The corner opposite half-edge slot `h` in its face; [`NIL`] on the boundary.
    #[inline]
    fn opposite(&self, h: u32) -> u32 {
        let r = self.he(h);
        if r.face == NIL {
            NIL
        } else {
            self.origin_ix(r.prev)
        }
    }

    /// Checks whether the half-edge `h` (from `u` to `v`) can be collapsed,
    /// moving `v` to `at` (its own position when `None`).
    pub fn can_collapse(&self, h: HalfedgeId, at: Option<P>) -> Result<(), CollapseError> {
        let h = self.hi(h).ok_or(CollapseError::Stale)?;
        self.validate_collapse(h, at).map(|_| ())
    }

    fn validate_collapse(&self, h: u32, at: Option<P>) -> Result<Plan<P>, CollapseError> {
        let t = h ^ 1;
        let u = self.origin_ix(h);
        let v = self.origin_ix(t);
        let p = at.unwrap_or(self.pos[v as usize]);
        if !p.is_finite() {
            return Err(CollapseError::NonFinitePoint);
        }
        let c = self.opposite(h);
        let d = self.opposite(t);
        let removed = usize::from(c != NIL) + usize::from(d != NIL);
        if self.n_faces() <= removed {
            return Err(CollapseError::TooSmall);
        }
        if c == NIL || d == NIL {
            let b = if c == NIL { h } else { t };
            let n = self.next_ix(b);
            if self.next_ix(self.next_ix(n)) == b {
                return Err(CollapseError::BoundaryLoopTooShort);
            }
        } else if self.on_boundary(u) && self.on_boundary(v) {
            return Err(CollapseError::BothEndsOnBoundary);
        }
        // Link condition, vertex part: common neighbours are exactly c and d.
        // The neighbours of u are gathered once (on the stack unless the
        // degree is unusual), so the test is one pass around each end.
        let mut near = [NIL; 32];
        let mut n_near = 0;
        let mut spill = Vec::new();
        self.any_around(h, |g| {
            let y = self.tip_ix(g);
            if y != v && y != c && y != d {
                if n_near < near.len() {
                    near[n_near] = y;
                    n_near += 1;
                } else {
                    spill.push(y);
                }
            }
            false
        });
        let shared = self.any_around(t, |g| {
            let w = self.tip_ix(g);
            near[..n_near].contains(&w) || spill.contains(&w)
        });
        if shared {
            return Err(CollapseError::LinkCondition);
        }
        // Edge part: triangles (u, c, d) and (v, c, d) may not both exist.
        if c != NIL && d != NIL {
            if let Some(g) = self.find_ix(c, d) {
                let o = [self.opposite(g), self.opposite(g ^ 1)];
                if o.contains(&u) && o.contains(&v) {
                    return Err(CollapseError::LinkCondition);
                }
            }
        }
        if let Some(q) = p.as_planar() {
            // Every face around u or v except the two beside the edge keeps
            // its other corners and sees its u or v corner move to q.
            for w in [u, v] {
                for g in self.ring(w) {
                    let r = self.he(g);
                    if r.face == NIL || g == h || g == t {
                        continue;
                    }
                    // Face (w, a, b): a is g's tip, b its prev's origin.
                    let a = self.tip_ix(g);
                    let b = self.origin_ix(r.prev);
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
    /// User attributes follow the rules of [`crate::mesh::attrs`].
    // Inline (a handle check and two calls): see `Mesh::find_halfedge`.
    #[inline]
    pub fn collapse(&mut self, h: HalfedgeId, at: Option<P>) -> Result<VertexId, CollapseError> {
        let h = self.hi(h).ok_or(CollapseError::Stale)?;
        let plan = self.validate_collapse(h, at)?;
        let v = plan.v;
        self.collapse_unchecked(plan);
        Ok(self.vk(v))
    }

    fn collapse_unchecked(&mut self, plan: Plan<P>) {
        let Plan { h, u, v, c, d, p } = plan;
        if !self.vattr.is_empty() {
            let s = self.edge_fraction(v, u, p);
            self.vattr.mix(v, v, u, s);
        }
        let t = h ^ 1;
        let (f0, f1) = (self.face_ix(h), self.face_ix(t));
        // Only vertices on a boundary before can be on one after (a collapse
        // opens no hole); the others need no search for a boundary half-edge.
        let fix_v = self.on_boundary(u) || self.on_boundary(v);
        let fix_c = c != NIL && self.on_boundary(c);
        let fix_d = d != NIL && self.on_boundary(d);
        // Everything that left u now leaves v (links are untouched, so circulate first).
        let s = match self.out_ix(u) {
            NIL => h,
            o => o,
        };
        let mut g = s;
        loop {
            self.set_origin(g, v);
            g = self.prev_ix(g) ^ 1;
            if g == s {
                break;
            }
        }
        if f0 == NIL {
            let r = self.he(h);
            self.set_link(r.prev, r.next);
        }
        if f1 == NIL {
            let r = self.he(t);
            self.set_link(r.prev, r.next);
        }
        let mut dead_edges = [h >> 1; 3];
        let mut n_dead = 1;
        if f0 != NIL {
            let r = self.he(h);
            let (hn, hp) = (r.next, r.prev); // v -> c survives, c -> u dies
            self.merge_into(hn, hp ^ 1);
            self.inherit_tag(hn >> 1, hp >> 1);
            if self.out_ix(c) == hp {
                self.set_out(c, hn ^ 1);
            }
            dead_edges[n_dead] = hp >> 1;
            n_dead += 1;
        }
        if f1 != NIL {
            let r = self.he(t);
            let (tn, tp) = (r.next, r.prev); // u -> d dies, d -> v survives
            self.merge_into(tp, tn ^ 1);
            self.inherit_tag(tp >> 1, tn >> 1);
            dead_edges[n_dead] = tn >> 1;
            n_dead += 1;
        }
        // Any live outgoing half-edge of v, before deleting.
        let start = if f0 != NIL {
            self.next_ix(h)
        } else {
            self.prev_ix(t) ^ 1
        };
        for &e in &dead_edges[..n_dead] {
            self.es.remove(e);
        }
        for f in [f0, f1] {
            if f != NIL {
                self.fs.remove(f);
            }
        }
        self.vs.remove(u);
        self.pos[v as usize] = p;
        self.set_out(v, start);
        if fix_v {
            self.fix_outgoing(v);
        }
        if fix_c {
            self.fix_outgoing(c);
        }
        if fix_d {
            self.fix_outgoing(d);
        }
    }

    /// Moves the record of half-edge slot `gone` into `keep`, redirecting
    /// every reference to `gone`.
    fn merge_into(&mut self, keep: u32, gone: u32) {
        let r = self.he(gone);
        self.set_he(keep, r);
        self.set_prev(r.next, keep);
        self.set_next(r.prev, keep);
        if r.face != NIL && self.fs.rec[r.face as usize].he == gone {
            self.fs.rec[r.face as usize].he = keep;
        }
        if self.out_ix(r.origin) == gone {
            self.set_out(r.origin, keep);
        }
    }

    fn inherit_tag(&mut self, keep: u32, gone: u32) {
        if self.es.rec[keep as usize].tag == 0 {
            self.es.rec[keep as usize].tag = self.es.rec[gone as usize].tag;
        }
    }

    /// Restores "a boundary vertex stores its boundary half-edge" for vertex
    /// slot `v`, whose stored half-edge is live.
    pub(crate) fn fix_outgoing(&mut self, v: u32) {
        if let Some(b) = self.ring(v).find(|&g| self.face_ix(g) == NIL) {
            self.set_out(v, b);
        }
    }
}
