//! Step 3, Delaunay edge swaps, through halfmesh's constrained Delaunay
//! flipping (`halfmesh::improve::delaunay`: greedy by largest opposite
//! angle, exact in-circle test, boundary edges kept, no inverting flip,
//! at most 100 flips per edge).

use halfmesh::improve::delaunay::{make_delaunay_after_moves, make_delaunay_with, DelaunayOptions};
use halfmesh::Mesh2;
use thiserror::Error;

/// Why the swaps could not run.
#[derive(Debug, Error)]
pub enum SwapError {
    /// The flat mesh could not be turned into a half-edge mesh.
    #[error("cannot build the half-edge mesh: {0}")]
    Build(#[from] halfmesh::BuildError),
    /// The half-edge mesh came back with a different vertex set.
    #[error("the vertex set changed during edge swaps")]
    VerticesChanged,
}

/// Result of [`delaunay_swaps`].
#[derive(Clone, Debug)]
pub struct Swapped {
    /// New triangles over the unchanged vertex array.
    pub triangles: Vec<[u32; 3]>,
    /// Flips made.
    pub flips: usize,
    /// Non-Delaunay interior edges left (refused flips or flip limit).
    pub remaining: usize,
}

/// Flips interior edges of `positions` / `triangles` until the
/// triangulation is constrained Delaunay; the vertex array is unchanged.
pub fn delaunay_swaps(
    positions: &[[f64; 2]],
    triangles: &[[u32; 3]],
) -> Result<Swapped, SwapError> {
    DelaunaySwapper::new(positions, triangles)?.swap(positions)
}

/// [`delaunay_swaps`] over several rounds on one vertex set: the half-edge
/// mesh is built once and kept between rounds (only the positions change
/// in between), instead of being rebuilt from the flat arrays every round.
pub struct DelaunaySwapper {
    mesh: Mesh2,
    /// Handle of every input vertex.
    ids: Vec<halfmesh::VertexId>,
    /// Input vertex of every output row of `to_indexed`.
    row_to_input: Vec<u32>,
}

impl DelaunaySwapper {
    /// Builds the half-edge mesh of `positions` / `triangles`.
    pub fn new(positions: &[[f64; 2]], triangles: &[[u32; 3]]) -> Result<Self, SwapError> {
        let mesh = Mesh2::from_indexed(positions, triangles)?;
        let ids = mesh.to_indexed().vertex_ids;
        if ids.len() != positions.len() {
            return Err(SwapError::VerticesChanged);
        }
        let row_to_input = (0..ids.len() as u32).collect();
        Ok(DelaunaySwapper {
            mesh,
            ids,
            row_to_input,
        })
    }

    /// A swapper over a half-edge mesh someone else built, whose vertex
    /// `ids[i]` is row `i` of the flat arrays (as `to_indexed` gives them).
    pub(crate) fn from_mesh(mesh: Mesh2, ids: Vec<halfmesh::VertexId>) -> Self {
        let row_to_input = (0..ids.len() as u32).collect();
        DelaunaySwapper {
            mesh,
            ids,
            row_to_input,
        }
    }

    /// Moves the vertices to `positions` (same vertex set), flips to the
    /// constrained Delaunay triangulation and returns its triangles.
    pub fn swap(&mut self, positions: &[[f64; 2]]) -> Result<Swapped, SwapError> {
        if positions.len() != self.ids.len() {
            return Err(SwapError::VerticesChanged);
        }
        for (&v, &p) in self.ids.iter().zip(positions) {
            if !self.mesh.set_position(v, p) {
                return Err(SwapError::VerticesChanged);
            }
        }
        let rep = make_delaunay_with(&mut self.mesh, &DelaunayOptions::default());
        self.finish(rep)
    }

    /// [`DelaunaySwapper::swap`] after the last swap's triangulation, when
    /// only the vertices flagged in `moved` have moved since (the others'
    /// rows of `positions` must be where the last swap left them): only
    /// their neighbourhoods are tested
    /// ([`halfmesh::improve::delaunay::make_delaunay_after_moves`]).
    pub fn swap_after_moves(
        &mut self,
        positions: &[[f64; 2]],
        moved: &[bool],
    ) -> Result<Swapped, SwapError> {
        if positions.len() != self.ids.len() || moved.len() != self.ids.len() {
            return Err(SwapError::VerticesChanged);
        }
        let mut seeds = Vec::new();
        for ((&v, &p), _) in self.ids.iter().zip(positions).zip(moved).filter(|e| *e.1) {
            if !self.mesh.set_position(v, p) {
                return Err(SwapError::VerticesChanged);
            }
            seeds.push(v);
        }
        let rep = make_delaunay_after_moves(&mut self.mesh, seeds, &DelaunayOptions::default());
        self.finish(rep)
    }

    /// The triangles after a swap, over the input's vertex rows.
    fn finish(
        &mut self,
        rep: halfmesh::improve::delaunay::DelaunayReport,
    ) -> Result<Swapped, SwapError> {
        let after = self.mesh.to_indexed();
        if after.vertex_ids != self.ids {
            // Rows come out in handle order; map them through the handles.
            let mut by_id: Vec<(halfmesh::VertexId, u32)> = self
                .ids
                .iter()
                .enumerate()
                .map(|(i, &v)| (v, i as u32))
                .collect();
            by_id.sort_unstable_by_key(|e| e.0);
            self.row_to_input.clear();
            for id in &after.vertex_ids {
                let k = by_id
                    .binary_search_by_key(id, |e| e.0)
                    .map_err(|_| SwapError::VerticesChanged)?;
                self.row_to_input.push(by_id[k].1);
            }
        }
        let triangles = after
            .faces
            .iter()
            .map(|f| f.map(|v| self.row_to_input[v as usize]))
            .collect();
        Ok(Swapped {
            triangles,
            flips: rep.flips,
            remaining: rep.remaining,
        })
    }
}

/// Quality swaps: flips an interior edge whenever that lowers the larger
/// IMR of its two triangles (by more than 1e-9 relative), in sweeps until
/// none applies (at most 20 sweeps). Unlike the Delaunay criterion this can
/// raise the valence of a fixed boundary corner, whose fan otherwise keeps
/// obtuse triangles no smoothing can repair.
pub fn quality_swaps(positions: &[[f64; 2]], triangles: &[[u32; 3]]) -> Result<Swapped, SwapError> {
    use halfmesh::geom::imr;
    let mut mesh = Mesh2::from_indexed(positions, triangles)?;
    let before = mesh.to_indexed();
    let mut flips = 0;
    for _ in 0..20 {
        let mut changed = 0;
        let edges: Vec<_> = mesh.edges().collect();
        for e in edges {
            if mesh.is_boundary_edge(e) {
                continue;
            }
            let h = e.halfedge(0);
            let t = h.twin();
            let quad = (|| {
                let a = mesh.position(mesh.origin(h)?)?;
                let b = mesh.position(mesh.origin(t)?)?;
                let c = mesh.position(mesh.origin(mesh.prev(h)?)?)?;
                let d = mesh.position(mesh.origin(mesh.prev(t)?)?)?;
                Some((a, b, c, d))
            })();
            let Some((a, b, c, d)) = quad else { continue };
            // Triangles (a, b, c) and (b, a, d); after the flip (c, d, b)... as
            // (d, c, a) and (c, d, b).
            let now = imr(a, b, c).max(imr(b, a, d));
            let then = imr(d, c, a).max(imr(c, d, b));
            if then < now * (1.0 - 1e-9) && mesh.flip(e).is_ok() {
                changed += 1;
            }
        }
        flips += changed;
        if changed == 0 {
            break;
        }
    }
    let after = mesh.to_indexed();
    if after.vertex_ids != before.vertex_ids {
        return Err(SwapError::VerticesChanged);
    }
    Ok(Swapped {
        triangles: after.faces,
        flips,
        remaining: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flips_the_bad_diagonal_of_a_thin_quad() {
        // Diagonal 0–2 of this kite is the long one: Delaunay wants 1–3.
        let p = [[0.0, 0.0], [1.0, -0.2], [2.0, 0.0], [1.0, 0.2]];
        let t = [[0, 1, 2], [0, 2, 3]];
        let s = delaunay_swaps(&p, &t).unwrap();
        assert_eq!(s.flips, 1);
        assert_eq!(crate::topology::count_inverted(&p, &s.triangles), 0);
        let has_13 = s.triangles.iter().all(|t| t.contains(&1) && t.contains(&3));
        assert!(has_13, "{:?}", s.triangles);
        // The quality criterion agrees here.
        let q = quality_swaps(&p, &t).unwrap();
        assert_eq!(q.flips, 1);
        assert_eq!(crate::topology::count_inverted(&p, &q.triangles), 0);
        assert_eq!(quality_swaps(&p, &q.triangles).unwrap().flips, 0);
    }

    /// Sorted vertex sets of the triangles, sorted.
    fn canonical(t: &[[u32; 3]]) -> Vec<[u32; 3]> {
        let mut out: Vec<[u32; 3]> = t
            .iter()
            .map(|f| {
                let mut k = *f;
                k.sort_unstable();
                k
            })
            .collect();
        out.sort_unstable();
        out
    }

    #[test]
    fn the_kept_mesh_gives_the_triangulation_of_a_fresh_one() {
        // A perturbed 5 x 5 grid (no four points on a circle).
        let n = 5;
        let mut p = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let w = ((i * 7 + j * 13) % 11) as f64 / 11.0 - 0.5;
                let inner = i > 0 && j > 0 && i < n - 1 && j < n - 1;
                let d = if inner { 0.3 * w } else { 0.0 };
                p.push([i as f64 + d, j as f64 - 0.7 * d]);
            }
        }
        let id = |i: usize, j: usize| (j * n + i) as u32;
        let mut t = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let mut sw = DelaunaySwapper::new(&p, &t).unwrap();
        let first = sw.swap(&p).unwrap();
        assert_eq!(
            canonical(&first.triangles),
            canonical(&delaunay_swaps(&p, &t).unwrap().triangles)
        );
        // Move the inner vertices, swap again on the kept mesh.
        let mut q = p.clone();
        q[id(2, 2) as usize][0] += 0.45;
        q[id(1, 3) as usize][1] -= 0.35;
        assert_eq!(crate::topology::count_inverted(&q, &first.triangles), 0);
        let second = sw.swap(&q).unwrap();
        assert_eq!(
            canonical(&second.triangles),
            canonical(&delaunay_swaps(&q, &first.triangles).unwrap().triangles)
        );
        assert_eq!(crate::topology::count_inverted(&q, &second.triangles), 0);
        assert!(sw.swap(&q[1..]).is_err());
    }
}
