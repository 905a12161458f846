//! Step 3: drop duplicate faces: a face with the same three vertices as an
//! earlier face, in either orientation. The first one is kept.

use super::mesh_tables::Incidence;
use super::{RemovalReason, StepReport, Work};

/// Removes duplicate faces of `work` (ids: the removed input faces).
pub fn drop_duplicates(work: &mut Work) -> StepReport {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    drop_with(work, &inc)
}

/// [`drop_duplicates`] with the incidence table of the current faces.
///
/// Every face is found in the row of its smallest vertex `v`, as the corner
/// whose other two vertices are both larger than `v`; duplicates are the
/// corners of one row with the same pair. Rows are scanned in order (no
/// random access), and within a row faces are in index order, so the first
/// match is the first face with that vertex set.
pub(crate) fn drop_with(work: &mut Work, inc: &Incidence) -> StepReport {
    let mut dead: Vec<Option<RemovalReason>> = vec![None; work.triangles.len()];
    let mut any = false;
    let mut pairs: Vec<(u32, u32, u32)> = Vec::new(); // (low, high, face)
    for v in 0..inc.n_vertices() {
        pairs.clear();
        for c in inc.corners(v) {
            if c.next as usize > v && c.prev as usize > v {
                pairs.push((c.next.min(c.prev), c.next.max(c.prev), c.face()));
            }
        }
        if pairs.len() < 2 {
            continue;
        }
        // Stable sort: equal pairs stay in face order.
        pairs.sort_by_key(|&(a, b, _)| (a, b));
        let mut start = 0; // first pair of the current run of equal pairs
        for w in 1..pairs.len() {
            let (a, b, f) = pairs[w];
            if (pairs[start].0, pairs[start].1) != (a, b) {
                start = w;
                continue;
            }
            let of = work.face_source[pairs[start].2 as usize];
            dead[f as usize] = Some(RemovalReason::Duplicate { of });
            any = true;
        }
    }
    let mut report = StepReport::default();
    if any {
        work.remove_faces(&dead, |_, f| report.push(f));
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_in_both_orientations_keep_the_first() {
        let p = [[0.0; 3]; 4];
        let t = [
            [0, 1, 2],
            [1, 2, 0],
            [2, 1, 0],
            [0, 1, 3],
            [3, 1, 0],
            [0, 2, 1],
        ];
        let mut w = Work::new(&p, &t).unwrap();
        let r = drop_duplicates(&mut w);
        assert_eq!(r.count, 4);
        assert_eq!(r.first, vec![1, 2, 4, 5]);
        assert_eq!(w.triangles, vec![[0, 1, 2], [0, 1, 3]]);
        assert_eq!(
            w.removed.iter().map(|r| r.reason).collect::<Vec<_>>(),
            vec![
                RemovalReason::Duplicate { of: 0 },
                RemovalReason::Duplicate { of: 0 },
                RemovalReason::Duplicate { of: 3 },
                RemovalReason::Duplicate { of: 0 }
            ]
        );
    }
}
