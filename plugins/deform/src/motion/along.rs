//! Explicit targets carried along the boundary edges between them, for the
//! vertices the adaptation adds on the boundary.
//!
//! Explicit targets (a CSV, a target mesh) name the input's vertices. A
//! split of a boundary edge adds a vertex at a reference position on the
//! initial edge, which no target names; it gets the linear interpolation of
//! its edge's end displacements (an end without a target stays, so its
//! displacement is 0). The moved boundary is then the polyline through the
//! targets, however often its edges are split.

use super::grid::EdgeGrid;

/// "On the edge": rounding of interpolated reference positions is far
/// below this share of the edge's length, any vertex of a valid mesh far
/// above it.
const ON_EDGE: f64 = 1e-9;

/// The initial boundary edges with a moved end, bucketed for point
/// queries, and every vertex's displacement.
#[derive(Clone)]
pub struct AlongBoundary {
    positions: Vec<[f64; 2]>,
    displacement: Vec<[f64; 2]>,
    edges: Vec<[u32; 2]>,
    grid: EdgeGrid,
}

impl AlongBoundary {
    /// From the initial `positions`, the `boundary_edges` and the targets
    /// `(vertex, position)`; targets of vertices that do not exist are
    /// ignored.
    pub fn new(
        positions: &[[f64; 2]],
        boundary_edges: &[[u32; 2]],
        targets: &[(u32, [f64; 2])],
    ) -> Self {
        let n = positions.len();
        let mut displacement = vec![[0.0; 2]; n];
        let mut moved = vec![false; n];
        for &(v, p) in targets {
            if let Some(q) = positions.get(v as usize) {
                displacement[v as usize] = [p[0] - q[0], p[1] - q[1]];
                moved[v as usize] = p != *q;
            }
        }
        let edges: Vec<[u32; 2]> = boundary_edges
            .iter()
            .copied()
            .filter(|e| e.iter().all(|&v| (v as usize) < n) && e.iter().any(|&v| moved[v as usize]))
            .collect();
        let mut grid = EdgeGrid::new(positions, &edges);
        let all: Vec<u32> = (0..edges.len() as u32).collect();
        grid.fill(positions, &edges, &all);
        AlongBoundary {
            positions: positions.to_vec(),
            displacement,
            edges,
            grid,
        }
    }

    /// The displacement at `r` when it lies strictly inside a moved initial
    /// boundary edge (the ends' displacements interpolated linearly), else
    /// `None`.
    pub fn displacement(&self, r: [f64; 2]) -> Option<[f64; 2]> {
        if self.edges.is_empty() || !r.iter().all(|x| x.is_finite()) {
            return None;
        }
        let cell = self.grid.cells_of(r, r).next()?;
        self.grid.cell(cell).iter().find_map(|&i| {
            let [a, b] = self.edges[i as usize];
            let (pa, pb) = (self.positions[a as usize], self.positions[b as usize]);
            let ab = [pb[0] - pa[0], pb[1] - pa[1]];
            let ar = [r[0] - pa[0], r[1] - pa[1]];
            let len2 = ab[0] * ab[0] + ab[1] * ab[1];
            let s = (ar[0] * ab[0] + ar[1] * ab[1]) / len2;
            let off = (ab[0] * ar[1] - ab[1] * ar[0]).abs() > ON_EDGE * len2;
            (len2 > 0.0 && s > 0.0 && s < 1.0 && !off).then(|| {
                let (da, db) = (self.displacement[a as usize], self.displacement[b as usize]);
                [da[0] + s * (db[0] - da[0]), da[1] + s * (db[1] - da[1])]
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_on_moved_edges_interpolate_and_others_do_not_move() {
        // A unit square's boundary, vertex 2 moved by (0, 1), vertex 3 fixed.
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let e = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let a = AlongBoundary::new(&p, &e, &[(2, [1.0, 2.0])]);
        assert_eq!(a.displacement([1.0, 0.25]), Some([0.0, 0.25]));
        assert_eq!(a.displacement([0.5, 1.0]), Some([0.0, 0.5]));
        // On an edge no target moves, at a vertex, off every edge.
        assert_eq!(a.displacement([0.5, 0.0]), None);
        assert_eq!(a.displacement([1.0, 1.0]), None);
        assert_eq!(a.displacement([0.5, 0.5]), None);
        assert_eq!(a.displacement([0.5, 1.0 + 1e-6]), None);
        assert_eq!(a.displacement([f64::NAN, 0.0]), None);
        // Without moved targets nothing moves.
        assert_eq!(
            AlongBoundary::new(&p, &e, &[]).displacement([1.0, 0.5]),
            None
        );
    }
}
