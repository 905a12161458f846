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
use crate::mesh::Mesh2;
use serde::Serialize;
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
    /// Edge slot.
    edge: u32,
}

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Candidate {
    fn cmp(&self, o: &Self) -> Ordering {
        // Largest angle first; ties by slot (the edge handles' order) so the
        // order is deterministic.
        self.angle
            .total_cmp(&o.angle)
            .then_with(|| o.edge.cmp(&self.edge))
    }
}

/// Flips `mesh` to its constrained Delaunay triangulation with default options.
pub fn make_delaunay(mesh: &mut Mesh2) -> DelaunayReport {
    make_delaunay_with(mesh, &DelaunayOptions::default())
}

/// The larger angle opposite edge slot `e` when `e` is an unconstrained
/// interior edge that fails the in-circle test.
fn violation(mesh: &Mesh2, e: u32, opt: &DelaunayOptions) -> Option<f64> {
    if mesh.is_boundary_edge_ix(e) || (opt.keep_tagged_edges && mesh.edge_tag_ix(e) != 0) {
        return None;
    }
    let (x, y) = (mesh.he(2 * e), mesh.he(2 * e + 1));
    let p = |v: u32| mesh.pos[v as usize];
    let (a, b) = (p(x.origin), p(y.origin));
    let c = p(mesh.origin_ix(x.prev));
    let d = p(mesh.origin_ix(y.prev));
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
    for e in mesh.edge_slots() {
        if let Some(angle) = violation(mesh, e, opt) {
            heap.push(Candidate { angle, edge: e });
        }
    }
    let mut report = flip_queue(mesh, heap, opt, None);
    report.remaining = mesh
        .edge_slots()
        .filter(|&e| violation(mesh, e, opt).is_some())
        .count();
    report
}

/// [`make_delaunay_with`] for a mesh that was constrained Delaunay before
/// the vertices `moved` moved (stale handles are skipped). An edge's
/// in-circle test reads its two ends and the two opposite corners, so only
/// the edges of the triangles around a moved vertex can fail it now: they
/// seed the queue, and flips spread from them as far as they need. For a
/// few moved vertices this costs their neighbourhoods instead of a test of
/// every edge. Same flips as the full pass when the precondition holds;
/// `remaining` counts the refused edges among those this call tested.
pub fn make_delaunay_after_moves(
    mesh: &mut Mesh2,
    moved: impl IntoIterator<Item = crate::VertexId>,
    opt: &DelaunayOptions,
) -> DelaunayReport {
    let mut seeds = Vec::new();
    for v in moved {
        let Some(v) = mesh.vi(v) else { continue };
        for h in mesh.ring(v) {
            seeds.push(h >> 1);
            if mesh.face_ix(h) != crate::mesh::NIL {
                seeds.push(mesh.next_ix(h) >> 1);
            }
        }
    }
    seeds.sort_unstable();
    seeds.dedup();
    let mut heap = BinaryHeap::new();
    let mut queued = Vec::new();
    for &e in &seeds {
        if let Some(angle) = violation(mesh, e, opt) {
            heap.push(Candidate { angle, edge: e });
            queued.push(e);
        }
    }
    let mut report = flip_queue(mesh, heap, opt, Some(&mut queued));
    // An edge failing now was queued: it failed among the seeds, or it is
    // a side of a flipped quad (tested after every flip); any other edge
    // kept its corners and its Delaunay state.
    queued.sort_unstable();
    queued.dedup();
    report.remaining = queued
        .into_iter()
        .filter(|&e| violation(mesh, e, opt).is_some())
        .count();
    report
}

/// The flips of [`make_delaunay_with`] from an initial queue, noting every
/// edge queued in `queued`; `remaining` is left to the caller.
fn flip_queue(
    mesh: &mut Mesh2,
    mut heap: BinaryHeap<Candidate>,
    opt: &DelaunayOptions,
    mut queued: Option<&mut Vec<u32>>,
) -> DelaunayReport {
    // Flips create no edges, so the slot range is fixed.
    let mut count = vec![0u32; mesh.edge_slot_count()];
    let mut report = DelaunayReport::default();
    while let Some(Candidate { angle, edge }) = heap.pop() {
        // Entries go stale when a neighbouring flip changed the edge: re-test.
        match violation(mesh, edge, opt) {
            Some(a) if a == angle => {}
            _ => continue,
        }
        let n = &mut count[edge as usize];
        if *n >= opt.max_flips_per_edge {
            continue;
        }
        let Ok(h) = mesh.validate_flip(edge) else {
            continue;
        };
        mesh.flip_unchecked(h);
        *n += 1;
        report.flips += 1;
        for g in [h, h ^ 1] {
            let r = mesh.he(g);
            for k in [r.next, r.prev] {
                let e = k >> 1;
                if let Some(angle) = violation(mesh, e, opt) {
                    heap.push(Candidate { angle, edge: e });
                    if let Some(q) = queued.as_deref_mut() {
                        q.push(e);
                    }
                }
            }
        }
    }
    report
}

/// True when every unconstrained interior edge passes the in-circle test.
pub fn is_delaunay(mesh: &Mesh2, opt: &DelaunayOptions) -> bool {
    mesh.edge_slots().all(|e| violation(mesh, e, opt).is_none())
}
