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

/// A subset of the edges by grid cell, in compressed rows (row
/// `cy * nx + cx`). Two grids of one layout can split the edges between
/// them (fixed ones bucketed once, moving ones every frame).
#[derive(Clone)]
pub(crate) struct EdgeGrid {
    lo: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    cells: halfmesh::csr::Csr<u32>,
    /// Scratch of `fill`: the next free slot of every cell.
    next: Vec<u32>,
}

impl EdgeGrid {
    /// An empty grid over the bounding box of `edges` at `positions`, with
    /// cells of about one mean edge length. Points later moved outside the
    /// box fall in the border cells: still correct, only less selective.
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
        let (nx, ny) = (side(w), side(h));
        EdgeGrid {
            lo,
            cell,
            nx,
            ny,
            cells: halfmesh::csr::Csr::empty(nx * ny),
            next: Vec::new(),
        }
    }

    /// Column (`k = 0`) or row (`k = 1`) of a coordinate, clamped to the
    /// grid. Monotone in `x`, which is all the candidate search needs.
    fn index(&self, x: f64, k: usize) -> usize {
        let n = if k == 0 { self.nx } else { self.ny };
        // `as` saturates: below the box (and NaN) is 0.
        (((x - self.lo[k]) / self.cell) as usize).min(n - 1)
    }

    /// The cells an edge's bounding box covers.
    pub(crate) fn cells_of(&self, a: [f64; 2], b: [f64; 2]) -> impl Iterator<Item = usize> {
        let (x0, x1) = (self.index(a[0].min(b[0]), 0), self.index(a[0].max(b[0]), 0));
        let (y0, y1) = (self.index(a[1].min(b[1]), 1), self.index(a[1].max(b[1]), 1));
        let nx = self.nx;
        (y0..=y1).flat_map(move |cy| (x0..=x1).map(move |cx| cy * nx + cx))
    }

    /// The cells a ray from `q` towards +x passes through.
    pub(crate) fn ray_cells(&self, q: [f64; 2]) -> std::ops::Range<usize> {
        let row = self.index(q[1], 1) * self.nx;
        row + self.index(q[0], 0)..row + self.nx
    }

    /// The edges (indices into the bucketed list) in cell `c`.
    pub(crate) fn cell(&self, c: usize) -> &[u32] {
        self.cells.row(c)
    }

    /// Buckets the edges `members` (indices into `edges`) at `positions`:
    /// a counting sort, linear in the cells and the members.
    pub(crate) fn fill(&mut self, positions: &[[f64; 2]], edges: &[[u32; 2]], members: &[u32]) {
        let n_cells = self.nx * self.ny;
        let mut start = std::mem::take(&mut self.cells.start);
        start.clear();
        start.resize(n_cells + 1, 0);
        let ends = |i: u32| {
            let e = edges[i as usize];
            (positions[e[0] as usize], positions[e[1] as usize])
        };
        for &i in members {
            let (a, b) = ends(i);
            for c in self.cells_of(a, b) {
                start[c + 1] += 1;
            }
        }
        for i in 0..n_cells {
            start[i + 1] += start[i];
        }
        let mut fill = std::mem::take(&mut self.next);
        fill.clear();
        fill.extend_from_slice(&start[..n_cells]);
        let mut items = std::mem::take(&mut self.cells.items);
        items.clear();
        items.resize(start[n_cells] as usize, 0);
        for &i in members {
            let (a, b) = ends(i);
            for c in self.cells_of(a, b) {
                items[fill[c] as usize] = i;
                fill[c] += 1;
            }
        }
        self.cells = halfmesh::csr::Csr { start, items };
        self.next = fill;
    }

    /// The first pair of bucketed edges that meet other than at a shared
    /// endpoint.
    pub(crate) fn find_crossing(
        &self,
        positions: &[[f64; 2]],
        edges: &[[u32; 2]],
    ) -> Option<(usize, usize)> {
        for c in 0..self.cells.rows() {
            let list = self.cells.row(c);
            for (k, &i) in list.iter().enumerate() {
                for &j in &list[k + 1..] {
                    let (i, j) = (i as usize, j as usize);
                    if edges_meet(positions, edges[i], edges[j]) {
                        return Some((i.min(j), i.max(j)));
                    }
                }
            }
        }
        None
    }
}

/// A few edges by cell of an [`EdgeGrid`]'s layout, as sorted
/// `(cell, edge)` pairs: the moving edges of a frame, rebucketed in time
/// proportional to their number rather than to the grid's size.
#[derive(Default)]
pub(crate) struct SparseCells {
    entries: Vec<(u32, u32)>,
}

impl SparseCells {
    /// Buckets `members` (indices into `edges`) at `positions` on `layout`.
    pub(crate) fn fill(
        &mut self,
        layout: &EdgeGrid,
        positions: &[[f64; 2]],
        edges: &[[u32; 2]],
        members: &[u32],
    ) {
        self.entries.clear();
        for &i in members {
            let e = edges[i as usize];
            let cells = layout.cells_of(positions[e[0] as usize], positions[e[1] as usize]);
            self.entries.extend(cells.map(|c| (c as u32, i)));
        }
        self.entries.sort_unstable();
    }

    /// The entries cell by cell (each run shares its cell, `run[0].0`).
    pub(crate) fn cells(&self) -> impl Iterator<Item = &[(u32, u32)]> {
        self.entries.chunk_by(|a, b| a.0 == b.0)
    }

    /// The entries of the cells `cells` (a range of cell indices).
    pub(crate) fn range(&self, cells: std::ops::Range<usize>) -> &[(u32, u32)] {
        let from = self
            .entries
            .partition_point(|e| (e.0 as usize) < cells.start);
        let to = self.entries.partition_point(|e| (e.0 as usize) < cells.end);
        &self.entries[from..to]
    }
}

/// Does the ray from `q` towards +x cross the edge `ab`? Half-open in y,
/// so a ray through a vertex counts it once; a point exactly on the edge
/// counts as no crossing (callers exclude touching first).
pub(crate) fn ray_crosses(a: [f64; 2], b: [f64; 2], q: [f64; 2]) -> bool {
    match (a[1] > q[1], b[1] > q[1]) {
        (false, true) => orient2d(a, b, q) > 0.0,
        (true, false) => orient2d(a, b, q) < 0.0,
        _ => false,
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
pub(crate) fn edges_meet(positions: &[[f64; 2]], e: [u32; 2], f: [u32; 2]) -> bool {
    let p = |v: u32| positions[v as usize];
    // Disjoint bounding boxes (exact comparisons) cannot meet: most
    // candidate pairs of a cell end here, before any orientation test.
    let (a, b, c, d) = (p(e[0]), p(e[1]), p(f[0]), p(f[1]));
    for k in 0..2 {
        if a[k].max(b[k]) < c[k].min(d[k]) || c[k].max(d[k]) < a[k].min(b[k]) {
            return false;
        }
    }
    let shared = |v: u32| f.contains(&v);
    match (shared(e[0]), shared(e[1])) {
        (false, false) => segments_intersect(p(e[0]), p(e[1]), p(f[0]), p(f[1])),
        (true, true) => true,
        (s0, _) => {
            let (s, eo) = if s0 { (e[0], e[1]) } else { (e[1], e[0]) };
            let fo = if f[0] == s { f[1] } else { f[0] };
            let (ps, pe, pf) = (p(s), p(eo), p(fo));
            orient2d(ps, pe, pf) == 0.0
                && (pe[0] - ps[0]) * (pf[0] - ps[0]) + (pe[1] - ps[1]) * (pf[1] - ps[1]) > 0.0
        }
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
    let all: Vec<u32> = (0..edges.len() as u32).collect();
    grid.fill(positions, edges, &all);
    match grid.find_crossing(positions, edges) {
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
