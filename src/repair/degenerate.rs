//! Step 2: drop degenerate faces: those using a vertex twice (typically after
//! welding) and those of exactly zero area.
//!
//! Zero area is decided exactly: three points in space are collinear iff
//! the cross product `(b − a) × (c − a)` vanishes, and its three components
//! are the signed areas of the projections onto the yz, zx and xy planes, so
//! the points are collinear iff all three projections are collinear by the
//! exact [`orient2d`].

use super::{RemovalReason, StepReport, Work};
use crate::geom::orient2d;

/// What [`drop_degenerate`] removed (ids: input faces).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DegenerateOutcome {
    /// Faces with a repeated vertex index.
    pub repeated_vertex: StepReport,
    /// Faces whose three distinct corners are exactly collinear.
    pub zero_area: StepReport,
}

/// Exact test: are `a, b, c` collinear (or coincident)?
pub fn is_collinear(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
    let xy = |p: [f64; 3]| [p[0], p[1]];
    let yz = |p: [f64; 3]| [p[1], p[2]];
    let zx = |p: [f64; 3]| [p[2], p[0]];
    orient2d(xy(a), xy(b), xy(c)) == 0.0
        && orient2d(yz(a), yz(b), yz(c)) == 0.0
        && orient2d(zx(a), zx(b), zx(c)) == 0.0
}

/// Why face `t` is degenerate, if it is.
pub fn degeneracy(positions: &[[f64; 3]], t: [u32; 3]) -> Option<RemovalReason> {
    let [a, b, c] = t;
    if a == b || b == c || c == a {
        return Some(RemovalReason::RepeatedVertex);
    }
    let p = |i: u32| positions[i as usize];
    is_collinear(p(a), p(b), p(c)).then_some(RemovalReason::ZeroArea)
}

/// Removes the degenerate faces of `work`: those with a repeated vertex,
/// and, when `drop_zero_area`, those of zero area (kept otherwise, for
/// [`sliver`](super::sliver) to collapse).
pub fn drop_degenerate(work: &mut Work, drop_zero_area: bool) -> DegenerateOutcome {
    let dead: Vec<Option<RemovalReason>> = work
        .triangles
        .iter()
        .map(|&t| {
            degeneracy(&work.positions, t)
                .filter(|r| drop_zero_area || *r != RemovalReason::ZeroArea)
        })
        .collect();
    let mut out = DegenerateOutcome::default();
    work.remove_faces(&dead, |r, f| match r {
        RemovalReason::RepeatedVertex => out.repeated_vertex.push(f),
        _ => out.zero_area.push(f),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinearity_is_exact_in_every_projection() {
        let a = [0.0, 0.0, 0.0];
        assert!(is_collinear(a, [1.0, 2.0, 3.0], [2.0, 4.0, 6.0]));
        assert!(is_collinear(a, a, [5.0, 1.0, 2.0]));
        // Collinear in xy and yz projections but not in zx: not collinear.
        assert!(!is_collinear(a, [1.0, 0.0, 0.0], [1.0, 0.0, 1.0]));
        // Off by one unit in the last place of z only.
        let z = 6.0f64;
        let c = [2.0, 4.0, f64::from_bits(z.to_bits() + 1)];
        assert!(!is_collinear(a, [1.0, 2.0, 3.0], c));
        // A vertical triangle: its xy projection is a segment.
        assert!(!is_collinear(a, [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]));
    }

    #[test]
    fn drops_repeated_and_flat_faces_keeping_order() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ];
        let t = [[0, 1, 2], [0, 0, 1], [0, 1, 3], [2, 1, 0], [1, 2, 2]];
        let mut w = Work::new(&p, &t).unwrap();
        let mut keep = w.clone();
        let o = drop_degenerate(&mut keep, false);
        assert_eq!((o.repeated_vertex.count, o.zero_area.count), (2, 0));
        assert_eq!(keep.face_source, vec![0, 2, 3]);
        let o = drop_degenerate(&mut w, true);
        assert_eq!(o.repeated_vertex.first, vec![1, 4]);
        assert_eq!(o.zero_area.first, vec![2]);
        assert_eq!(w.triangles, vec![[0, 1, 2], [2, 1, 0]]);
        assert_eq!(w.face_source, vec![0, 3]);
        assert_eq!(w.removed.len(), 3);
    }
}
