//! Step 4: resolve non-manifold edges (three or more faces on one edge) by
//! removing faces until two remain.
//!
//! Greedy and deterministic: edges are visited in face order, and at each
//! edge one pair of the faces still present is kept. The pair chosen has
//! the fewest non-manifold edges between its two faces (so a stray face
//! that touches several such edges, like an internal membrane or a fin, is
//! the one removed, once, instead of a face of the surface at each of its
//! edges); among those, a pair that traverses the edge in opposite
//! directions (consistently oriented); then the lowest face indices. Each
//! removal can only lower the face count of other edges, so one pass
//! suffices.

use super::hash::FastMap;
use super::mesh_tables::{has_directed, neighbours, Incidence, MULTIPLE};
use super::{RemovalReason, StepReport, Work, FIRST_IDS};
use serde::Serialize;

/// Edges counted with the first few listed, as input vertex pairs.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct EdgeReport {
    /// Number of edges.
    pub count: usize,
    /// The first [`FIRST_IDS`] edges, as input vertex ids (smaller first).
    pub first: Vec<[u32; 2]>,
}

/// What [`resolve_edges`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NonManifoldOutcome {
    /// Edges that had three or more faces.
    pub edges: EdgeReport,
    /// Faces removed (ids: input faces).
    pub faces_removed: StepReport,
}

/// Removes faces of `work` until every edge has at most two.
pub fn resolve_edges(work: &mut Work) -> NonManifoldOutcome {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    let adj = neighbours(&inc, work.triangles.len());
    resolve_with(work, &inc, &adj)
}

/// [`resolve_edges`] with the tables of the current faces already built.
pub(crate) fn resolve_with(work: &mut Work, inc: &Incidence, adj: &[u32]) -> NonManifoldOutcome {
    let tris = &work.triangles;
    let mut out = NonManifoldOutcome::default();
    if !adj.contains(&MULTIPLE) {
        return out;
    }
    let mut dead: Vec<Option<RemovalReason>> = vec![None; tris.len()];
    // Number of non-manifold edges of each face.
    let bad: Vec<u32> = adj
        .chunks_exact(3)
        .map(|e| e.iter().filter(|&&x| x == MULTIPLE).count() as u32)
        .collect();
    let mut done: FastMap<(u32, u32), ()> = FastMap::default();
    let mut faces = Vec::new();
    for (i, &n) in adj.iter().enumerate() {
        if n != MULTIPLE {
            continue;
        }
        let t = tris[i / 3];
        let (a, b) = (t[i % 3], t[(i % 3 + 1) % 3]);
        if done.insert((a.min(b), a.max(b)), ()).is_some() {
            continue;
        }
        let src = {
            let (x, y) = (
                work.vertex_source[a as usize],
                work.vertex_source[b as usize],
            );
            [x.min(y), x.max(y)]
        };
        out.edges.count += 1;
        if out.edges.first.len() < FIRST_IDS {
            out.edges.first.push(src);
        }
        faces.clear();
        inc.edge_faces(a, b, &mut faces);
        faces.retain(|&g| dead[g as usize].is_none());
        if faces.len() <= 2 {
            continue; // an earlier removal already fixed this edge
        }
        let fwd = |g: u32| has_directed(tris[g as usize], a, b);
        let score = |g: u32| bad[g as usize];
        let mut keep = (faces[0], faces[1]);
        let mut best = (u32::MAX, true);
        for (i, &g) in faces.iter().enumerate() {
            for &h in &faces[i + 1..] {
                // Lexicographic: fewer non-manifold edges, then consistent;
                // strict `<` keeps the lowest indices among equals.
                let key = (score(g) + score(h), fwd(g) == fwd(h));
                if key < best {
                    best = key;
                    keep = (g, h);
                }
            }
        }
        for &g in &faces {
            if g != keep.0 && g != keep.1 {
                dead[g as usize] = Some(RemovalReason::NonManifoldEdge { edge: src });
            }
        }
    }
    let mut removed = StepReport::default();
    work.remove_faces(&dead, |_, f| removed.push(f));
    out.faces_removed = removed;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_faces_on_an_edge_lose_one_keeping_a_consistent_pair() {
        // Edge 0-1 carries faces 0 (0→1), 1 (0→1, same direction) and 2 (1→0).
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ];
        let t = [[0, 1, 2], [0, 1, 4], [1, 0, 3]];
        let mut w = Work::new(&p, &t).unwrap();
        let o = resolve_edges(&mut w);
        assert_eq!(o.edges.count, 1);
        assert_eq!(o.edges.first, vec![[0, 1]]);
        assert_eq!(o.faces_removed.first, vec![1]);
        assert_eq!(w.triangles, vec![[0, 1, 2], [1, 0, 3]]);
        assert_eq!(
            w.removed[0].reason,
            RemovalReason::NonManifoldEdge { edge: [0, 1] }
        );
    }

    #[test]
    fn an_internal_face_is_removed_once_instead_of_three_surface_faces() {
        // Two tetrahedra glued along face 0-1-2, which stays inside as a
        // membrane (listed first): each of its edges has three faces.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.2, 0.2, 1.0],
            [0.2, 0.2, -1.0],
        ];
        let t = [
            [0, 1, 2],
            [0, 3, 1],
            [1, 3, 2],
            [2, 3, 0],
            [0, 1, 4],
            [1, 2, 4],
            [2, 0, 4],
        ];
        let mut w = Work::new(&p, &t).unwrap();
        let o = resolve_edges(&mut w);
        assert_eq!(o.edges.count, 3);
        assert_eq!(o.faces_removed.first, vec![0]);
        assert_eq!(w.face_source, vec![1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn four_faces_on_an_edge_lose_two_and_manifold_input_is_untouched() {
        let p = [[0.0; 3]; 6];
        let t = [[0, 1, 2], [0, 1, 3], [1, 0, 4], [1, 0, 5]];
        let mut w = Work::new(&p, &t).unwrap();
        let o = resolve_edges(&mut w);
        assert_eq!(o.faces_removed.count, 2);
        assert_eq!(w.triangles, vec![[0, 1, 2], [1, 0, 4]]);
        let before = w.clone();
        assert_eq!(resolve_edges(&mut w), NonManifoldOutcome::default());
        assert_eq!(w, before);
    }
}
