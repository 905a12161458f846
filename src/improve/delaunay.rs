//! Constrained Delaunay edge flipping (Lawson's algorithm, greedy order).
//!
//! Interior edges that fail the exact in-circle test are flipped, the edge
//! with the largest opposite angle first (the paper's order: the worst
//! violations go first, which converges in fewer flips than an arbitrary
//! order). Boundary edges, and optionally tagged edges, are constraints and
//! never flipped; every flip goes through [`Mesh::flip`](crate::Mesh::flip), so a flip that
//! would invert a triangle is never made. The result is the constrained
//! Delaunay triangulation of the vertices (for points in general position).

use crate::geom::{angle_at, incircle};
use crate::mesh::{EdgeId, Mesh2};
use serde::Serialize;
use slotmap::SecondaryMap;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Options of [`make_delaunay_with`].
#[derive(Clone, Copy, Debug)]
pub struct DelaunayOptions {
    /// At most this many flips of any one edge (the paper uses 100).
    pub max_flips_per_edge: u32,
    /// Treat edges with a non-zero tag as constraints too.
    pub keep_tagged_edges: bool,
}

impl Default for DelaunayOptions {
    fn default() -> Self {
        DelaunayOptions {
            max_flips_per_edge: 100,
            keep_tagged_edges: true,
        }
    }
}

/// What [`make_delaunay`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct DelaunayReport {
    /// Flips made.
    pub flips: usize,
    /// Non-Delaunay edges left because a flip was refused (not convex) or
    /// the per-edge limit was reached.
    pub remaining: usize,
}

#[derive(PartialEq)]
struct Candidate {
    angle: f64,
    edge: EdgeId,
}

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Candidate {
    fn cmp(&self, o: &Self) -> Ordering {
        // Largest angle first; ties by handle so the order is deterministic.
        self.angle
            .total_cmp(&o.angle)
            .then_with(|| o.edge.cmp(&self.edge))
    }
}

/// Flips `mesh` to its constrained Delaunay triangulation with default options.
pub fn make_delaunay(mesh: &mut Mesh2) -> DelaunayReport {
    make_delaunay_with(mesh, &DelaunayOptions::default())
}

/// The larger angle opposite `e` when `e` is a flippable-in-principle
/// interior edge that fails the in-circle test.
fn violation(mesh: &Mesh2, e: EdgeId, opt: &DelaunayOptions) -> Option<f64> {
    if mesh.is_boundary_edge(e) || (opt.keep_tagged_edges && mesh.edge_tag(e)? != 0) {
        return None;
    }
    let h = e.halfedge(0);
    let t = h.twin();
    let a = mesh.position(mesh.origin(h)?)?;
    let b = mesh.position(mesh.origin(t)?)?;
    let c = mesh.position(mesh.origin(mesh.prev(h)?)?)?;
    let d = mesh.position(mesh.origin(mesh.prev(t)?)?)?;
    // (a, b, c) is counter-clockwise; d inside its circumcircle means not Delaunay.
    if incircle(a, b, c, d) > 0.0 {
        Some(angle_at(a, c, b).max(angle_at(b, d, a)))
    } else {
        None
    }
}

/// Flips `mesh` to its constrained Delaunay triangulation.
pub fn make_delaunay_with(mesh: &mut Mesh2, opt: &DelaunayOptions) -> DelaunayReport {
    let mut heap = BinaryHeap::new();
    for e in mesh.edges() {
        if let Some(angle) = violation(mesh, e, opt) {
            heap.push(Candidate { angle, edge: e });
        }
    }
    let mut count: SecondaryMap<EdgeId, u32> = SecondaryMap::new();
    let mut report = DelaunayReport::default();
    while let Some(Candidate { angle, edge }) = heap.pop() {
        // Entries go stale when a neighbouring flip changed the edge: re-test.
        match violation(mesh, edge, opt) {
            Some(a) if a == angle => {}
            _ => continue,
        }
        let n = count.get(edge).copied().unwrap_or(0);
        if n >= opt.max_flips_per_edge || mesh.flip(edge).is_err() {
            continue;
        }
        count.insert(edge, n + 1);
        report.flips += 1;
        let h = edge.halfedge(0);
        for g in [h, h.twin()] {
            for k in [mesh.next(g), mesh.prev(g)].into_iter().flatten() {
                let e = k.edge();
                if let Some(angle) = violation(mesh, e, opt) {
                    heap.push(Candidate { angle, edge: e });
                }
            }
        }
    }
    report.remaining = mesh
        .edges()
        .filter(|&e| violation(mesh, e, opt).is_some())
        .count();
    report
}

/// True when every unconstrained interior edge passes the in-circle test.
pub fn is_delaunay(mesh: &Mesh2, opt: &DelaunayOptions) -> bool {
    mesh.edges().all(|e| violation(mesh, e, opt).is_none())
}
