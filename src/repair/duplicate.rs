//! Step 3: drop duplicate faces: a face with the same three vertices as an
//! earlier face, in either orientation. The first one is kept, so the
//! result does not depend on hashing.

use super::hash::FastMap;
use super::{RemovalReason, StepReport, Work};

/// The vertex set of a face, as a sorted triple packed for hashing.
#[inline]
fn key(t: [u32; 3]) -> (u64, u32) {
    let mut s = t;
    s.sort_unstable();
    ((u64::from(s[0]) << 32) | u64::from(s[1]), s[2])
}

/// Removes duplicate faces of `work` (ids: the removed input faces).
pub fn drop_duplicates(work: &mut Work) -> StepReport {
    let mut first: FastMap<(u64, u32), u32> = FastMap::default();
    first.reserve(work.triangles.len());
    let dead: Vec<Option<RemovalReason>> = work
        .triangles
        .iter()
        .zip(&work.face_source)
        .map(|(&t, &src)| {
            let kept = *first.entry(key(t)).or_insert(src);
            (kept != src).then_some(RemovalReason::Duplicate { of: kept })
        })
        .collect();
    let mut report = StepReport::default();
    work.remove_faces(&dead, |_, f| report.push(f));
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
