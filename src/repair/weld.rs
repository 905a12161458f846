//! Step 1: weld vertices that coincide, exactly or within a tolerance.
//!
//! First-representative welding: vertices are visited in index order, and
//! each one either joins the lowest-numbered earlier representative within
//! the tolerance or becomes a representative itself. Unlike union-find this
//! never chains (every merged vertex lies within the tolerance of the
//! position it takes), and the result depends only on the vertex order.
//! The merged vertex takes the representative's position unchanged, so an
//! exact weld moves nothing.

use super::hash::{FastMap, Key3};
use super::{RepairError, StepReport, Work, REMOVED};
use serde::Serialize;

/// How close two vertices must be to be welded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub enum WeldTolerance {
    /// Only bit-identical positions (with `-0.0 == 0.0`) are welded.
    #[default]
    Exact,
    /// Vertices at Euclidean distance ≤ this value are welded.
    Absolute(f64),
    /// Like `Absolute`, as a fraction of the bounding-box diagonal.
    Relative(f64),
}

/// What [`weld`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldOutcome {
    /// Absolute tolerance used (0 for exact welding).
    pub tolerance: f64,
    /// Vertices merged into an earlier one (ids: input vertices).
    pub merged: StepReport,
}

const NONE: u32 = u32::MAX;

/// The absolute tolerance `tol` means for `positions`.
pub fn absolute_tolerance(positions: &[[f64; 3]], tol: WeldTolerance) -> Result<f64, RepairError> {
    let t = match tol {
        WeldTolerance::Exact => 0.0,
        WeldTolerance::Absolute(t) => t,
        WeldTolerance::Relative(r) => {
            if !(r.is_finite() && r >= 0.0) {
                return Err(RepairError::InvalidTolerance(r));
            }
            r * bbox_diagonal(positions)
        }
    };
    if !(t.is_finite() && t >= 0.0) {
        return Err(RepairError::InvalidTolerance(t));
    }
    Ok(t)
}

/// Length of the diagonal of the axis-aligned bounding box (0 when empty).
pub fn bbox_diagonal(positions: &[[f64; 3]]) -> f64 {
    let (lo, hi) = bbox(positions);
    if positions.is_empty() {
        return 0.0;
    }
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt()
}

fn bbox(positions: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Welds the current vertices of `work`; faces are renumbered, and
/// representatives keep their relative order (so a mesh without coincident
/// vertices comes out unchanged).
pub fn weld(work: &mut Work, tol: WeldTolerance) -> Result<WeldOutcome, RepairError> {
    let tolerance = absolute_tolerance(&work.positions, tol)?;
    let map = if tolerance == 0.0 {
        exact_map(&work.positions)
    } else {
        tolerance_map(&work.positions, tolerance)
    };
    let mut merged = StepReport::default();
    let mut positions = Vec::new();
    let mut source = Vec::new();
    for (v, &r) in map.iter().enumerate() {
        if r as usize == positions.len() {
            positions.push(work.positions[v]);
            source.push(work.vertex_source[v]);
        } else {
            merged.push(work.vertex_source[v]);
        }
    }
    for t in &mut work.triangles {
        for i in t.iter_mut() {
            *i = map[*i as usize];
        }
    }
    for m in &mut work.vertex_map {
        if *m != REMOVED {
            *m = map[*m as usize];
        }
    }
    work.positions = positions;
    work.vertex_source = source;
    Ok(WeldOutcome { tolerance, merged })
}

/// `map[v]` = new index of `v`'s representative; representatives are
/// numbered in order of first appearance.
fn exact_map(positions: &[[f64; 3]]) -> Vec<u32> {
    let mut seen: FastMap<Key3, u32> = FastMap::default();
    seen.reserve(positions.len() / 4);
    let mut next = 0u32;
    positions
        .iter()
        .map(|p| {
            // Adding 0.0 turns -0.0 into 0.0, so the two zeros weld.
            let key = Key3([
                (p[0] + 0.0).to_bits(),
                (p[1] + 0.0).to_bits(),
                (p[2] + 0.0).to_bits(),
            ]);
            *seen.entry(key).or_insert_with(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// Tolerance welding on a grid of cells of twice the tolerance: a ball of
/// radius `tol` around a point then meets at most 2 cells per axis (the
/// point's own and the nearer neighbour), so 8 cells are searched instead of
/// 27 with tolerance-sized cells. Representatives in a cell form a chain.
fn tolerance_map(positions: &[[f64; 3]], tol: f64) -> Vec<u32> {
    let (lo, _) = bbox(positions);
    let size = 2.0 * tol;
    let tol2 = tol * tol;
    let mut heads: FastMap<Key3, u32> = FastMap::default();
    let mut chain: Vec<u32> = Vec::new();
    let mut reps: Vec<[f64; 3]> = Vec::new();
    let mut map = Vec::with_capacity(positions.len());
    for p in positions {
        let mut cell = [0i64; 3];
        let mut side = [0i64; 3];
        for k in 0..3 {
            let u = (p[k] - lo[k]) / size;
            // `as` saturates on overflow; the distance test below keeps the
            // result correct even then.
            let c = u.floor();
            cell[k] = c as i64;
            side[k] = if u - c < 0.5 { -1 } else { 1 };
        }
        let mut best = NONE;
        for corner in 0..8u32 {
            let mut key = [0u64; 3];
            for k in 0..3 {
                let step = if corner >> k & 1 == 1 { side[k] } else { 0 };
                key[k] = cell[k].saturating_add(step) as u64;
            }
            let mut r = heads.get(&Key3(key)).copied().unwrap_or(NONE);
            while r != NONE {
                let q = reps[r as usize];
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if d2 <= tol2 && r < best {
                    best = r;
                }
                r = chain[r as usize];
            }
        }
        if best == NONE {
            best = reps.len() as u32;
            reps.push(*p);
            let key = Key3([cell[0] as u64, cell[1] as u64, cell[2] as u64]);
            let head = heads.entry(key).or_insert(NONE);
            chain.push(*head);
            *head = best;
        }
        map.push(best);
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    fn work(p: &[[f64; 3]]) -> Work {
        Work::new(p, &[]).unwrap()
    }

    #[test]
    fn exact_weld_merges_only_identical_and_signed_zeros() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [-0.0, 0.0, 0.0],
            [1.0, 1e-300, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let mut w = work(&p);
        let o = weld(&mut w, WeldTolerance::Exact).unwrap();
        assert_eq!(o.merged.count, 2);
        assert_eq!(o.merged.first, vec![2, 4]);
        assert_eq!(w.vertex_map, vec![0, 1, 0, 2, 1]);
        assert_eq!(w.positions, vec![p[0], p[1], p[3]]);
        assert_eq!(w.vertex_source, vec![0, 1, 3]);
    }

    #[test]
    fn tolerance_weld_does_not_chain() {
        // 0.0, 0.6, 1.2 with tolerance 1: 0.6 joins 0.0, but 1.2 is 1.2 from
        // the representative and must stay separate (union-find would chain).
        let p = [[0.0, 0.0, 0.0], [0.6, 0.0, 0.0], [1.2, 0.0, 0.0]];
        let mut w = work(&p);
        let o = weld(&mut w, WeldTolerance::Absolute(1.0)).unwrap();
        assert_eq!(w.vertex_map, vec![0, 0, 1]);
        assert_eq!(o.merged.first, vec![1]);
    }

    #[test]
    fn tolerance_weld_matches_brute_force() {
        // Clustered pseudo-random points (a fixed LCG) straddling many cells.
        let mut s = 12345u64;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let p: Vec<[f64; 3]> = (0..600).map(|_| [rnd(), rnd(), rnd() * 0.2]).collect();
        let t = 0.05;
        let mut w = work(&p);
        weld(&mut w, WeldTolerance::Absolute(t)).unwrap();
        let d2 = |a: [f64; 3], b: [f64; 3]| {
            (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
        };
        let mut reps: Vec<usize> = Vec::new();
        let mut expect = Vec::new();
        for (i, &q) in p.iter().enumerate() {
            match reps.iter().position(|&r| d2(p[r], q) <= t * t) {
                Some(k) => expect.push(k as u32),
                None => {
                    reps.push(i);
                    expect.push(reps.len() as u32 - 1)
                }
            }
        }
        assert!(
            reps.len() < p.len() && reps.len() > 10,
            "the test must weld some, not all"
        );
        assert_eq!(w.vertex_map, expect);
    }

    #[test]
    fn relative_tolerance_and_bad_tolerances() {
        let p = [[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0 - 1e-3, 0.0]];
        let t = absolute_tolerance(&p, WeldTolerance::Relative(1e-3)).unwrap();
        assert!((t - 5e-3).abs() < 1e-15);
        let mut w = work(&p);
        weld(&mut w, WeldTolerance::Relative(1e-3)).unwrap();
        assert_eq!(w.vertex_map, vec![0, 1, 1]);
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                weld(&mut work(&p), WeldTolerance::Absolute(bad)),
                Err(RepairError::InvalidTolerance(_))
            ));
            assert!(weld(&mut work(&p), WeldTolerance::Relative(bad)).is_err());
        }
    }
}
