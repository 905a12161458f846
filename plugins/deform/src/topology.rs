//! Flat-array connectivity the numeric kernels need: boundary vertices,
//! vertex–triangle incidence and vertex neighbours, all in compressed rows.

use halfmesh::geom::orient2d;

/// Compressed rows of vertex or triangle indices (halfmesh's [`halfmesh::csr::Csr`]).
pub type Csr = halfmesh::csr::Csr<u32>;

/// For every vertex, the triangles that use it (ascending triangle index).
///
/// Every index must be `< n_vertices` (the pipeline checks its input first);
/// a violation gives empty rows (and fails debug builds) rather than a panic.
pub fn vertex_triangles(n_vertices: usize, triangles: &[[u32; 3]]) -> Csr {
    let rows = Csr::corners_by_vertex(n_vertices, triangles, |f, _| f as u32);
    debug_assert!(rows.is_some(), "triangle indices are checked first");
    rows.unwrap_or_else(|| Csr::empty(n_vertices))
}

/// For every vertex, its distinct edge neighbours (ascending).
pub fn vertex_neighbors(n_vertices: usize, triangles: &[[u32; 3]], vt: &Csr) -> Csr {
    let mut start = Vec::with_capacity(n_vertices + 1);
    let mut items = Vec::with_capacity(vt.items.len() * 2);
    start.push(0u32);
    let mut scratch = Vec::new();
    for v in 0..n_vertices {
        scratch.clear();
        for &t in vt.row(v) {
            for &w in &triangles[t as usize] {
                if w as usize != v {
                    scratch.push(w);
                }
            }
        }
        scratch.sort_unstable();
        scratch.dedup();
        items.extend_from_slice(&scratch);
        start.push(items.len() as u32);
    }
    Csr { start, items }
}

/// `true` for every vertex on an edge used by exactly one triangle.
pub fn boundary_vertices(n_vertices: usize, triangles: &[[u32; 3]]) -> Vec<bool> {
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    let mut on_boundary = vec![false; n_vertices];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j] == edges[i] {
            j += 1;
        }
        if j - i == 1 {
            on_boundary[edges[i].0 as usize] = true;
            on_boundary[edges[i].1 as usize] = true;
        }
        i = j;
    }
    on_boundary
}

/// The vertices of `0..n` that no triangle uses, ascending.
pub fn unused_vertices(n: usize, triangles: &[[u32; 3]]) -> Vec<u32> {
    let used = halfmesh::repair::compact::used_vertices(n, triangles);
    (0..n as u32).filter(|&v| !used[v as usize]).collect()
}

/// Why a mesh with vertices no triangle uses is refused (`None` when
/// there are none): such a vertex is in no element the method could move
/// it with, and FEMWARP's system has no equation for it.
pub fn unused_vertices_error(n: usize, triangles: &[[u32; 3]]) -> Option<String> {
    let unused = unused_vertices(n, triangles);
    let first = *unused.first()?;
    Some(format!(
        "vertex {first} is used by no triangle ({} such vertices of {n}): remove them first (`halfmesh repair` does)",
        unused.len()
    ))
}

/// Directed boundary edges `(a, b)` (edges used by one triangle, in that
/// triangle's orientation).
pub fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<((u32, u32), [u32; 2])> = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push(((a.min(b), a.max(b)), [a, b]));
        }
    }
    edges.sort_unstable_by_key(|e| e.0);
    let mut out = Vec::new();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 {
            j += 1;
        }
        if j - i == 1 {
            out.push(edges[i].1);
        }
        i = j;
    }
    out
}

/// `true` when the triangle is strictly counter-clockwise (exact).
#[inline]
pub fn is_valid(positions: &[[f64; 2]], t: [u32; 3]) -> bool {
    orient2d(
        positions[t[0] as usize],
        positions[t[1] as usize],
        positions[t[2] as usize],
    ) > 0.0
}

/// Number of triangles that are not strictly counter-clockwise (exact).
pub fn count_inverted(positions: &[[f64; 2]], triangles: &[[u32; 3]]) -> usize {
    triangles
        .iter()
        .filter(|t| !is_valid(positions, **t))
        .count()
}

/// How a planar triangle list turns (exact `orient2d`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// Every triangle strictly counter-clockwise (or no triangle).
    CounterClockwise,
    /// Every triangle strictly clockwise: the mesh of a surface whose
    /// normal points down (Gmsh's, from a curve loop drawn clockwise).
    Clockwise,
    /// Some triangle is flat, or turns against the first one.
    Mixed {
        /// The first triangle (index) that is flat or turns against
        /// triangle 0.
        first_bad: usize,
    },
}

/// The orientation of `triangles` at `positions` (indices must be in
/// range).
pub fn orientation(positions: &[[f64; 2]], triangles: &[[u32; 3]]) -> Orientation {
    let sign = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        orient2d(a, b, c).partial_cmp(&0.0)
    };
    use std::cmp::Ordering::{Equal, Greater};
    let want = match triangles.first().map(sign) {
        None => return Orientation::CounterClockwise,
        Some(Some(o)) if o != Equal => o,
        Some(_) => return Orientation::Mixed { first_bad: 0 },
    };
    match triangles.iter().position(|t| sign(t) != Some(want)) {
        Some(first_bad) => Orientation::Mixed { first_bad },
        None if want == Greater => Orientation::CounterClockwise,
        None => Orientation::Clockwise,
    }
}

/// Reverses every triangle (the same corners, turning the other way).
pub fn reverse(triangles: &mut [[u32; 3]]) {
    triangles.iter_mut().for_each(|t| t.swap(1, 2));
}

/// The orientation of `triangles` ([`orientation`]), reversing them when
/// it is [`Orientation::Clockwise`] (so they are counter-clockwise after).
pub fn make_counter_clockwise(positions: &[[f64; 2]], triangles: &mut [[u32; 3]]) -> Orientation {
    let o = orientation(positions, triangles);
    if o == Orientation::Clockwise {
        reverse(triangles);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_of_turned_and_mixed_lists() {
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 0.0]];
        let ccw = [[0, 1, 2], [0, 2, 3]];
        assert_eq!(orientation(&p, &ccw), Orientation::CounterClockwise);
        let cw = [[0, 2, 1], [0, 3, 2]];
        assert_eq!(orientation(&p, &cw), Orientation::Clockwise);
        assert_eq!(
            orientation(&p, &[[0, 1, 2], [0, 3, 2]]),
            Orientation::Mixed { first_bad: 1 }
        );
        // A flat triangle first, or later.
        assert_eq!(
            orientation(&p, &[[0, 1, 4], [0, 1, 2]]),
            Orientation::Mixed { first_bad: 0 }
        );
        assert_eq!(
            orientation(&p, &[[0, 2, 1], [0, 1, 4]]),
            Orientation::Mixed { first_bad: 1 }
        );
        assert_eq!(orientation(&p, &[]), Orientation::CounterClockwise);
        let mut turned = cw;
        assert_eq!(
            make_counter_clockwise(&p, &mut turned),
            Orientation::Clockwise
        );
        assert_eq!(turned, [[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn square_of_two_triangles() {
        let tris = [[0, 1, 2], [0, 2, 3]];
        let b = boundary_vertices(4, &tris);
        assert_eq!(b, vec![true; 4]);
        assert_eq!(boundary_edges(&tris).len(), 4);
        let vt = vertex_triangles(4, &tris);
        assert_eq!(vt.row(0), &[0, 1]);
        assert_eq!(vt.row(1), &[0]);
        let nb = vertex_neighbors(4, &tris, &vt);
        assert_eq!(nb.row(0), &[1, 2, 3]);
        assert_eq!(nb.row(1), &[0, 2]);
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(count_inverted(&p, &tris), 0);
        assert_eq!(count_inverted(&p, &[[0, 2, 1]]), 1);
    }
}
