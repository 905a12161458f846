//! Step 6: split non-manifold ("bowtie") vertices.
//!
//! The faces around a vertex fall into fans: maximal sets connected through
//! shared edges at that vertex. A manifold vertex has one fan; a bowtie has
//! several, touching only at the vertex. Every fan after the first (in face
//! order) gets its own copy of the vertex, at the same position.
//!
//! Needs at most two faces per edge (step 4), since a fan is walked through
//! the unique neighbour across each edge.

use super::mesh_tables::{corner_of, neighbours, Incidence, MULTIPLE};
use super::{StepReport, Work};

/// What [`split_bowties`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BowtieOutcome {
    /// Vertices with more than one fan (ids: input vertices).
    pub vertices: StepReport,
    /// Copies created (one per extra fan).
    pub copies: usize,
}

/// Groups the corners (`3 f + k`) of `tris` into fans, calling `fan(v, corners)`
/// for each, in the order of their first corner.
pub(crate) fn for_each_fan(n_vertices: usize, tris: &[[u32; 3]], mut fan: impl FnMut(u32, &[u32])) {
    let inc = Incidence::new(n_vertices, tris);
    let adj = neighbours(&inc, tris);
    let mut seen = vec![false; tris.len() * 3];
    let mut corners: Vec<u32> = Vec::new();
    for c0 in 0..tris.len() * 3 {
        if seen[c0] {
            continue;
        }
        let v = tris[c0 / 3][c0 % 3];
        seen[c0] = true;
        corners.clear();
        corners.push(c0 as u32);
        let mut head = 0;
        while head < corners.len() {
            let c = corners[head] as usize;
            head += 1;
            let (f, k) = (c / 3, c % 3);
            // The two edges of face f at corner k: k → k+1 and k+2 → k.
            for e in [k, (k + 2) % 3] {
                let g = adj[3 * f + e];
                if g >= MULTIPLE {
                    continue;
                }
                if let Some(j) = corner_of(tris[g as usize], v) {
                    let cg = 3 * g as usize + j;
                    if !seen[cg] {
                        seen[cg] = true;
                        corners.push(cg as u32);
                    }
                }
            }
        }
        fan(v, &corners);
    }
}

/// Gives each extra fan at a vertex its own vertex copy.
pub fn split_bowties(work: &mut Work) -> BowtieOutcome {
    let n = work.positions.len();
    let mut has_fan = vec![false; n];
    let mut reported = vec![false; n];
    let mut rewrites: Vec<(u32, u32)> = Vec::new(); // (corner, new vertex)
    let mut out = BowtieOutcome::default();
    let mut next = n as u32;
    for_each_fan(n, &work.triangles, |v, corners| {
        let vi = v as usize;
        if !has_fan[vi] {
            has_fan[vi] = true;
            return;
        }
        if !reported[vi] {
            reported[vi] = true;
            out.vertices.push(work.vertex_source[vi]);
        }
        out.copies += 1;
        rewrites.extend(corners.iter().map(|&c| (c, next)));
        next += 1;
        work.positions.push(work.positions[vi]);
        work.vertex_source.push(work.vertex_source[vi]);
    });
    for (c, v) in rewrites {
        work.triangles[c as usize / 3][c as usize % 3] = v;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bowtie_of_two_triangles_and_of_three_gets_copies() {
        // Two triangles touching at vertex 0 only.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
        ];
        let t = [[0, 1, 2], [0, 3, 4]];
        let mut w = Work::new(&p, &t).unwrap();
        let o = split_bowties(&mut w);
        assert_eq!((o.vertices.first.clone(), o.copies), (vec![0], 1));
        assert_eq!(w.triangles, vec![[0, 1, 2], [5, 3, 4]]);
        assert_eq!(w.positions[5], p[0]);
        assert_eq!(w.vertex_source[5], 0);

        // A fan of two faces plus a separate face: the fan stays together.
        let t = [[0, 1, 2], [0, 3, 4], [0, 2, 5]];
        let mut p6 = p.to_vec();
        p6.push([0.0, 1.0, 0.0]);
        let mut w = Work::new(&p6, &t).unwrap();
        let o = split_bowties(&mut w);
        assert_eq!(o.copies, 1);
        assert_eq!(w.triangles, vec![[0, 1, 2], [6, 3, 4], [0, 2, 5]]);
    }

    #[test]
    fn closed_fans_are_not_split() {
        // An octahedron: every vertex has one closed fan.
        let p = [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let t = [
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let mut w = Work::new(&p, &t).unwrap();
        assert_eq!(split_bowties(&mut w), BowtieOutcome::default());
        assert_eq!(w.triangles, t.to_vec());
    }
}
