//! Boundary loops of oriented manifold triangle arrays.
//!
//! A boundary edge is a directed face edge `a → b` with no face running
//! `b → a`. After repair every vertex has a single fan, so it starts at most
//! one boundary edge and the loops are simple; a vertex starting several
//! (a bowtie left in place) makes its loops [`Loop::pinched`].

use super::super::mesh_tables::Incidence;

/// One boundary loop, in the direction of its faces' edges.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Loop {
    /// The vertices in order; edge `i` runs from `vertices[i]` to `vertices[i + 1]`
    /// (the last one back to the first).
    pub vertices: Vec<u32>,
    /// For each edge, the third vertex of the face beside it.
    pub opposite: Vec<u32>,
    /// True when a vertex of the loop starts more than one boundary edge.
    pub pinched: bool,
}

/// The boundary loops of `triangles`, each starting at its lowest-numbered
/// boundary edge's origin, in order of that vertex.
pub fn boundary_loops(n_vertices: usize, triangles: &[[u32; 3]]) -> Vec<Loop> {
    let inc = Incidence::new(n_vertices, triangles);
    boundary_loops_with(&inc)
}

pub(crate) fn boundary_loops_with(inc: &Incidence) -> Vec<Loop> {
    const NONE: u32 = u32::MAX;
    let n = inc.n_vertices();
    // For each vertex, its outgoing boundary edge: (tip, opposite vertex).
    let mut out = vec![(NONE, NONE); n];
    let mut pinched = vec![false; n];
    for (a, slot) in out.iter_mut().enumerate() {
        let row = inc.corners(a);
        for c in row {
            // Edge a → c.next of this face; its twin b → a would be a corner at a with prev = b.
            if !row.iter().any(|d| d.prev == c.next) {
                if slot.0 != NONE {
                    pinched[a] = true;
                }
                *slot = (c.next, c.prev);
            }
        }
    }
    let mut seen = vec![false; n];
    let mut loops = Vec::new();
    for start in 0..n {
        if out[start].0 == NONE || seen[start] {
            continue;
        }
        let mut l = Loop {
            vertices: Vec::new(),
            opposite: Vec::new(),
            pinched: false,
        };
        let mut v = start;
        while !seen[v] && out[v].0 != NONE {
            seen[v] = true;
            l.pinched |= pinched[v];
            l.vertices.push(v as u32);
            l.opposite.push(out[v].1);
            v = out[v].0 as usize;
        }
        // A walk that does not come back to its start ran into a pinched vertex.
        l.pinched |= v != start;
        loops.push(l);
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_has_one_loop_in_face_direction() {
        let t = [[0, 1, 2], [0, 2, 3]];
        let l = boundary_loops(4, &t);
        assert_eq!(l.len(), 1);
        assert_eq!(l[0].vertices, vec![0, 1, 2, 3]);
        assert_eq!(l[0].opposite, vec![2, 0, 0, 2]);
        assert!(!l[0].pinched);
        // A closed tetrahedron has none.
        let t = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        assert!(boundary_loops(4, &t).is_empty());
    }
}
