//! Self-intersections: the pairs of triangles of one mesh that intersect
//! other than in the vertices and edges they share.
//!
//! The exact decision is [`faces_intersect`]; the candidates come from a
//! uniform grid whose cell is the mean triangle extent, so each triangle
//! lands in a few cells and each cell holds a few triangles: near-linear
//! time on meshes of roughly even density (scans, refined surfaces). A pair
//! is examined only in the cell holding the lowest corner of the overlap of
//! its two bounding boxes, so every pair is decided once without a set.
//! Cells are visited in parallel; the result is sorted, hence the same on
//! any number of threads.

use crate::geom::faces_intersect;
use crate::geom::tri_tri::{is_degenerate, proper_faces_intersect};
use rayon::prelude::*;

type Aabb = ([f64; 3], [f64; 3]);

fn aabb(positions: &[[f64; 3]], t: [u32; 3]) -> Aabb {
    let mut lo = positions[t[0] as usize];
    let mut hi = lo;
    for &v in &t[1..] {
        let p = positions[v as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn overlap(a: &Aabb, b: &Aabb) -> bool {
    (0..3).all(|k| a.0[k] <= b.1[k] && b.0[k] <= a.1[k])
}

/// The uniform grid: origin, cell size and cells per axis.
struct Grid {
    origin: [f64; 3],
    cell: f64,
    dims: [u64; 3],
}

impl Grid {
    fn new(boxes: &[Aabb]) -> Grid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut extent = 0.0;
        for b in boxes {
            for k in 0..3 {
                lo[k] = lo[k].min(b.0[k]);
                hi[k] = hi[k].max(b.1[k]);
            }
            extent += (0..3).map(|k| b.1[k] - b.0[k]).fold(0.0, f64::max);
        }
        let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        // The mean extent, but at most 2^20 cells along the longest axis (so
        // keys fit in 60 bits) and never zero.
        let mut cell = (extent / boxes.len().max(1) as f64).max(span / (1u64 << 20) as f64);
        if !(cell > 0.0 && cell.is_finite()) {
            cell = 1.0;
        }
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / cell) as u64 + 1).min(1 << 20));
        Grid {
            origin: lo,
            cell,
            dims,
        }
    }

    fn coord(&self, x: f64, k: usize) -> u64 {
        (((x - self.origin[k]) / self.cell).max(0.0) as u64).min(self.dims[k] - 1)
    }

    fn key(&self, c: [u64; 3]) -> u64 {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }
}

/// Every pair `[f, g]` (`f < g`, ascending) of faces of `triangles` that
/// intersect beyond their shared vertices and edges, decided exactly.
///
/// Indices must be in range (as [`Work`](super::Work) guarantees).
pub fn self_intersections(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let boxes: Vec<Aabb> = triangles.par_iter().map(|&t| aabb(positions, t)).collect();
    // Degenerate triangles never count (see `faces_intersect`): decided once each.
    let proper: Vec<bool> = triangles
        .par_iter()
        .map(|t| !is_degenerate(t.map(|v| positions[v as usize])))
        .collect();
    let grid = Grid::new(&boxes);
    // (cell key, face), sorted: the faces of each cell become one run.
    let mut entries: Vec<(u64, u32)> = boxes
        .par_iter()
        .enumerate()
        .flat_map_iter(|(f, b)| {
            let lo = [0, 1, 2].map(|k| grid.coord(b.0[k], k));
            let hi = [0, 1, 2].map(|k| grid.coord(b.1[k], k));
            let g = &grid;
            (lo[0]..=hi[0]).flat_map(move |x| {
                (lo[1]..=hi[1])
                    .flat_map(move |y| (lo[2]..=hi[2]).map(move |z| (g.key([x, y, z]), f as u32)))
            })
        })
        .collect();
    entries.par_sort_unstable();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut s = 0;
    for i in 1..=entries.len() {
        if i == entries.len() || entries[i].0 != entries[s].0 {
            if i - s > 1 {
                runs.push((s, i));
            }
            s = i;
        }
    }
    let mut pairs: Vec<[u32; 2]> = runs
        .par_iter()
        .flat_map_iter(|&(s, e)| {
            let run = &entries[s..e];
            let key = run[0].0;
            let mut found = Vec::new();
            for (i, &(_, f)) in run.iter().enumerate() {
                if !proper[f as usize] {
                    continue;
                }
                for &(_, g) in &run[i + 1..] {
                    if !proper[g as usize] {
                        continue;
                    }
                    let (bf, bg) = (&boxes[f as usize], &boxes[g as usize]);
                    if !overlap(bf, bg) {
                        continue;
                    }
                    let corner = [0, 1, 2].map(|k| grid.coord(bf.0[k].max(bg.0[k]), k));
                    if grid.key(corner) != key {
                        continue;
                    }
                    let (t, u) = (triangles[f as usize], triangles[g as usize]);
                    if proper_faces_intersect(positions, t, u) {
                        found.push([f.min(g), f.max(g)]);
                    }
                }
            }
            found
        })
        .collect();
    pairs.par_sort_unstable();
    pairs
}

/// The same pairs as [`self_intersections`] by testing all of them: the
/// quadratic reference, for tests and tiny meshes.
pub fn self_intersections_brute(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut pairs = Vec::new();
    for f in 0..triangles.len() {
        for g in f + 1..triangles.len() {
            if faces_intersect(positions, triangles[f], triangles[g]) {
                pairs.push([f as u32, g as u32]);
            }
        }
    }
    pairs
}

/// The faces that take part in at least one of `pairs`, ascending.
pub fn faces_of(pairs: &[[u32; 2]]) -> Vec<u32> {
    let mut f: Vec<u32> = pairs.iter().flatten().copied().collect();
    f.sort_unstable();
    f.dedup();
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_crossing_squares_and_a_clean_one() {
        // A horizontal square, a vertical square through it, and a far one.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, -0.5, -0.5],
            [0.5, 1.5, -0.5],
            [0.5, 1.5, 0.5],
            [0.5, -0.5, 0.5],
            [5.0, 5.0, 5.0],
            [6.0, 5.0, 5.0],
            [6.0, 6.0, 5.0],
        ];
        let t = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7], [8, 9, 10]];
        let found = self_intersections(&p, &t);
        assert_eq!(found, self_intersections_brute(&p, &t));
        assert_eq!(found, vec![[0, 2], [0, 3], [1, 2], [1, 3]]);
        assert_eq!(faces_of(&found), vec![0, 1, 2, 3]);
    }
}
