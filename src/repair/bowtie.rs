//! Step 6: split non-manifold ("bowtie") vertices.
//!
//! The faces around a vertex fall into fans: maximal sets connected through
//! shared edges at that vertex. A manifold vertex has one fan; a bowtie has
//! several, touching only at the vertex. Every fan after the first (in face
//! order) gets its own copy of the vertex, at the same position; copies are
//! appended in vertex order.
//!
//! Runs after step 4: an edge with three or more faces would join all of
//! them into one fan.

use super::mesh_tables::{corner_of, for_each_bowtie, Incidence};
use super::{RemovalReason, StepReport, Work};

/// What [`split_bowties`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BowtieOutcome {
    /// Vertices with more than one fan (ids: input vertices).
    pub vertices: StepReport,
    /// Copies created (one per extra fan).
    pub copies: usize,
}

/// Gives each extra fan at a vertex its own vertex copy.
pub fn split_bowties(work: &mut Work) -> BowtieOutcome {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    split_with(work, &inc)
}

/// [`split_bowties`] with the incidence table already built. The table may
/// predate orientation flips (fans do not depend on orientation), but not
/// face removals.
pub(crate) fn split_with(work: &mut Work, inc: &Incidence) -> BowtieOutcome {
    let mut out = BowtieOutcome::default();
    let mut rewrites: Vec<(u32, u32, u32)> = Vec::new(); // (face, vertex, its copy)
    let mut extra: Vec<u32> = Vec::new(); // for each copy, the vertex copied
    let base = work.positions.len() as u32;
    for_each_bowtie(inc, |v, row, labels, n_fans| {
        if n_fans < 2 {
            return;
        }
        out.vertices.push(work.vertex_source[v as usize]);
        let first = base + extra.len() as u32;
        for (c, &l) in row.iter().zip(labels) {
            if l > 0 {
                rewrites.push((c.face(), v, first + l - 1));
            }
        }
        extra.extend(std::iter::repeat_n(v, n_fans as usize - 1));
    });
    out.copies = extra.len();
    for v in extra {
        work.positions.push(work.positions[v as usize]);
        work.vertex_source.push(work.vertex_source[v as usize]);
    }
    for (f, v, copy) in rewrites {
        let t = &mut work.triangles[f as usize];
        if let Some(k) = corner_of(*t, v) {
            t[k] = copy;
        }
    }
    out
}

/// Rounds of [`remove_small_fans`]: each removal can pinch a neighbour.
const FAN_ROUNDS: usize = 8;

/// Removes, at every bowtie vertex, the faces of all fans but the largest
/// (the first on a tie), so the holes that touch there merge into one loop
/// that hole filling can close; repeated while removals make new bowties
/// (at most a few rounds; [`split_bowties`] handles any left). Returns the
/// faces removed (ids: input faces).
pub fn remove_small_fans(work: &mut Work) -> StepReport {
    let mut removed = StepReport::default();
    for _ in 0..FAN_ROUNDS {
        let inc = Incidence::new(work.positions.len(), &work.triangles);
        let mut dead: Vec<Option<RemovalReason>> = vec![None; work.triangles.len()];
        let mut any = false;
        let source = &work.vertex_source;
        for_each_bowtie(&inc, |v, row, labels, n_fans| {
            let mut size = vec![0usize; n_fans as usize];
            for &l in labels {
                size[l as usize] += 1;
            }
            let keep = (0..n_fans as usize)
                .rev()
                .max_by_key(|&l| size[l])
                .unwrap_or(0) as u32;
            for (c, &l) in row.iter().zip(labels) {
                if l != keep {
                    dead[c.face() as usize] = Some(RemovalReason::BowtieFan {
                        vertex: source[v as usize],
                    });
                    any = true;
                }
            }
        });
        if !any {
            break;
        }
        work.remove_faces(&dead, |_, src| removed.push(src));
    }
    removed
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
