//! Boundary edges bucketed on a uniform grid, so that "does any edge cross
//! another?" and "which loops does a ray from this point cross?" cost near
//! linear time instead of quadratic. The grid only picks candidates; every
//! decision is an exact `orient2d` test.

use halfmesh::geom::orient2d;

use super::MotionError;

/// Cells per side at most, and about this many cells per edge at most, so
/// the grid's arrays stay proportional to the number of edges.
const MAX_SIDE: usize = 2048;
const CELLS_PER_EDGE: f64 = 4.0;

/// Edges by grid cell, in compressed rows (row `cy * nx + cx`).
pub(crate) struct EdgeGrid {
    lo: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    cells: halfmesh::csr::Csr<u32>,
    /// Per edge: the ray query that saw it last (an edge spans several cells).
    seen: Vec<u32>,
    query: u32,
}

impl EdgeGrid {
    /// A grid over the bounding box of `edges` at `positions`, with cells of
    /// about one mean edge length. Points later moved outside the box fall
    /// in the border cells: still correct, only less selective.
    pub(crate) fn new(positions: &[[f64; 2]], edges: &[[u32; 2]]) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut total = 0.0;
        for e in edges {
            let (a, b) = (positions[e[0] as usize], positions[e[1] as usize]);
            for p in [a, b] {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            total += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        }
        if edges.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let n = edges.len().max(1) as f64;
        let cell = (total / n)
            .max((w * h / (CELLS_PER_EDGE * n)).sqrt())
            .max(w.max(h) / MAX_SIDE as f64)
            .max(f64::MIN_POSITIVE);
        let side = |extent: f64| (((extent / cell) as usize).saturating_add(1)).min(MAX_SIDE);
        EdgeGrid {
            lo,
            cell,
            nx: side(w),
            ny: side(h),
            cells: halfmesh::csr::Csr::empty(0),
            seen: vec![0; edges.len()],
            query: 0,
        }
    }

    /// Column (`k = 0`) or row (`k = 1`) of a coordinate, clamped to the
    /// grid. Monotone in `x`, which is all the candidate search needs.
    fn index(&self, x: f64, k: usize) -> usize {
        let n = if k == 0 { self.nx } else { self.ny };
        // `as` saturates: below the box (and NaN) is 0.
        (((x - self.lo[k]) / self.cell) as usize).min(n - 1)
    }

    /// The cell ranges of an edge's bounding box.
    fn span(&self, a: [f64; 2], b: [f64; 2]) -> ([usize; 2], [usize; 2]) {
        (
            [self.index(a[0].min(b[0]), 0), self.index(a[0].max(b[0]), 0)],
            [self.index(a[1].min(b[1]), 1), self.index(a[1].max(b[1]), 1)],
        )
    }

    /// Buckets `edges` at `positions` (a counting sort, linear time).
    pub(crate) fn fill(&mut self, positions: &[[f64; 2]], edges: &[[u32; 2]]) {
        let n_cells = self.nx * self.ny;
        let mut start = std::mem::take(&mut self.cells.start);
        start.clear();
        start.resize(n_cells + 1, 0);
        let spans: Vec<_> = edges
            .iter()
            .map(|e| self.span(positions[e[0] as usize], positions[e[1] as usize]))
            .collect();
        for (xs, ys) in &spans {
            for cy in ys[0]..=ys[1] {
                for cx in xs[0]..=xs[1] {
                    start[cy * self.nx + cx + 1] += 1;
                }
            }
        }
        for i in 0..n_cells {
            start[i + 1] += start[i];
        }
        let mut fill = start[..n_cells].to_vec();
        let mut items = std::mem::take(&mut self.cells.items);
        items.clear();
        items.resize(start[n_cells] as usize, 0);
        for (i, (xs, ys)) in spans.iter().enumerate() {
            for cy in ys[0]..=ys[1] {
                for cx in xs[0]..=xs[1] {
                    let slot = &mut fill[cy * self.nx + cx];
                    items[*slot as usize] = i as u32;
                    *slot += 1;
                }
            }
        }
        self.cells = halfmesh::csr::Csr { start, items };
    }

    /// The first pair of edges (by index into `edges`) that meet other than
    /// at a shared endpoint, skipping the pairs `skip` names (both fixed, say).
    pub(crate) fn find_crossing(
        &self,
        positions: &[[f64; 2]],
        edges: &[[u32; 2]],
        skip: impl Fn(usize, usize) -> bool,
    ) -> Option<(usize, usize)> {
        for c in 0..self.cells.rows() {
            let list = self.cells.row(c);
            for (k, &i) in list.iter().enumerate() {
                for &j in &list[k + 1..] {
                    let (i, j) = (i as usize, j as usize);
                    if !skip(i, j) && edges_meet(positions, edges[i], edges[j]) {
                        return Some((i.min(j), i.max(j)));
                    }
                }
            }
        }
        None
    }

    /// Calls `hit(edge index)` for every edge crossed by the ray from `q`
    /// towards +x (half-open in y, so a ray through a vertex counts the
    /// vertex once). A point exactly on an edge counts as no crossing of
    /// that edge; the caller excludes it first with [`Self::find_crossing`].
    pub(crate) fn ray(
        &mut self,
        positions: &[[f64; 2]],
        edges: &[[u32; 2]],
        q: [f64; 2],
        mut hit: impl FnMut(usize),
    ) {
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.seen.fill(0);
            self.query = 1;
        }
        let row = self.index(q[1], 1);
        for cx in self.index(q[0], 0)..self.nx {
            for &i in self.cells.row(row * self.nx + cx) {
                let i = i as usize;
                if self.seen[i] == self.query {
                    continue;
                }
                self.seen[i] = self.query;
                let (a, b) = (
                    positions[edges[i][0] as usize],
                    positions[edges[i][1] as usize],
                );
                let crosses = match (a[1] > q[1], b[1] > q[1]) {
                    (false, true) => orient2d(a, b, q) > 0.0,
                    (true, false) => orient2d(a, b, q) < 0.0,
                    _ => false,
                };
                if crosses {
                    hit(i);
                }
            }
        }
    }
}

/// Every edge names existing vertices.
pub(crate) fn check_edges(n_vertices: usize, edges: &[[u32; 2]]) -> Result<(), MotionError> {
    match edges
        .iter()
        .find(|e| e.iter().any(|&v| v as usize >= n_vertices))
    {
        Some(&edge) => Err(MotionError::EdgeOutOfRange {
            edge,
            vertices: n_vertices,
        }),
        None => Ok(()),
    }
}

/// Do two boundary edges meet where they should not? Edges sharing one
/// vertex may meet there only (folding back along each other is a
/// crossing); a repeated edge always counts.
fn edges_meet(positions: &[[f64; 2]], e: [u32; 2], f: [u32; 2]) -> bool {
    let p = |v: u32| positions[v as usize];
    let shared: Vec<u32> = e.iter().filter(|v| f.contains(v)).copied().collect();
    match shared.len() {
        0 => segments_intersect(p(e[0]), p(e[1]), p(f[0]), p(f[1])),
        1 => {
            let s = shared[0];
            let eo = if e[0] == s { e[1] } else { e[0] };
            let fo = if f[0] == s { f[1] } else { f[0] };
            let (ps, pe, pf) = (p(s), p(eo), p(fo));
            orient2d(ps, pe, pf) == 0.0
                && (pe[0] - ps[0]) * (pf[0] - ps[0]) + (pe[1] - ps[1]) * (pf[1] - ps[1]) > 0.0
        }
        _ => true,
    }
}

/// Exact test: do the closed segments `ab` and `cd` share a point?
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    let opposite = |x: f64, y: f64| (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0);
    if opposite(o1, o2) && opposite(o3, o4) {
        return true;
    }
    // r collinear with pq: inside the bounding box means on the segment.
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

/// Checks that no two boundary edges intersect at `positions` (edges
/// sharing a vertex may only meet there). Edges are bucketed on a uniform
/// grid of about one edge length, so the cost is near linear.
pub fn check_boundary(positions: &[[f64; 2]], edges: &[[u32; 2]]) -> Result<(), MotionError> {
    check_edges(positions.len(), edges)?;
    let mut grid = EdgeGrid::new(positions, edges);
    grid.fill(positions, edges);
    match grid.find_crossing(positions, edges, |_, _| false) {
        Some((i, j)) => Err(MotionError::SelfIntersection {
            a: edges[i],
            b: edges[j],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_self_intersection() {
        // Outer square 0..3 and an inner square 4..7.
        let mut p = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
        p.extend([[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]);
        let edges = [
            [0, 1],
            [1, 2],
            [2, 3],
            [3, 0],
            [4, 7],
            [7, 6],
            [6, 5],
            [5, 4],
        ];
        assert_eq!(check_boundary(&p, &edges), Ok(()));
        // Move the inner square through the right wall.
        for q in &mut p[4..] {
            q[0] += 2.5;
        }
        assert!(matches!(
            check_boundary(&p, &edges),
            Err(MotionError::SelfIntersection { .. })
        ));
        // Touching exactly also counts.
        for q in &mut p[4..] {
            q[0] -= 0.5;
        }
        assert!(check_boundary(&p, &edges).is_err());
    }
}
