//! Step 1: weld vertices that coincide, exactly or within a tolerance.
//!
//! First-representative welding: vertices are visited in index order, and
//! each one either joins the lowest-numbered earlier representative within
//! the tolerance or becomes a representative itself. Unlike union-find this
//! never chains (every merged vertex lies within the tolerance of the
//! position it takes), and the result depends only on the vertex order.
//! The merged vertex takes the representative's position unchanged, so an
//! exact weld moves nothing.

use super::hash::{FastMap, FoldHasher, Key3};
use super::{RepairError, StepReport, Work, REMOVED};
use serde::Serialize;
use std::hash::Hasher;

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
    // Extents of huge coordinates overflow when squared (or even as
    // differences); scaling by the largest keeps the result finite whenever
    // it is representable.
    let e = [0, 1, 2].map(|k| (hi[k] / 2.0 - lo[k] / 2.0).abs());
    let m = e[0].max(e[1]).max(e[2]);
    if m == 0.0 {
        return 0.0;
    }
    2.0 * m * ((e[0] / m).powi(2) + (e[1] / m).powi(2) + (e[2] / m).powi(2)).sqrt()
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
    let (map, reps) = weld_map(&work.positions, tolerance);
    let merged = merged_report(&map, &reps, |v| work.vertex_source[v]);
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
    work.positions = reps.iter().map(|&r| work.positions[r as usize]).collect();
    work.vertex_source = reps
        .iter()
        .map(|&r| work.vertex_source[r as usize])
        .collect();
    Ok(WeldOutcome { tolerance, merged })
}

/// The vertices that were merged into another (all but the representatives).
pub(crate) fn merged_report(
    map: &[u32],
    reps: &[u32],
    source: impl Fn(usize) -> u32,
) -> StepReport {
    let mut merged = StepReport::default();
    let mut next_rep = reps.iter().peekable();
    for v in 0..map.len() {
        if next_rep.peek().is_some_and(|&&r| r as usize == v) {
            next_rep.next();
        } else {
            merged.push(source(v));
        }
    }
    merged
}

/// Welds `positions` with an absolute `tolerance` (0: exact): `map[v]` is
/// the new index of vertex `v`, and `reps[i]` the vertex kept as new vertex
/// `i` (ascending: the first occurrence of each welded group).
///
/// Tolerance welding first welds exact duplicates (fast, and most of a
/// soup), then runs the cell search on the distinct positions only. That
/// gives the same result as searching all vertices: an exact duplicate
/// always finds what its first occurrence found, or that occurrence itself.
pub(crate) fn weld_map(positions: &[[f64; 3]], tolerance: f64) -> (Vec<u32>, Vec<u32>) {
    let mut map = exact_map(positions);
    let mut reps = representatives(&map);
    if tolerance > 0.0 {
        let distinct: Vec<[f64; 3]> = reps.iter().map(|&r| positions[r as usize]).collect();
        let m2 = tolerance_map(&distinct, tolerance);
        for m in &mut map {
            *m = m2[*m as usize];
        }
        let keep = representatives(&m2);
        reps = keep.iter().map(|&i| reps[i as usize]).collect();
    }
    (map, reps)
}

/// The vertices that start a new group of a first-occurrence map.
fn representatives(map: &[u32]) -> Vec<u32> {
    let mut reps = Vec::new();
    for (v, &m) in map.iter().enumerate() {
        if m as usize == reps.len() {
            reps.push(v as u32);
        }
    }
    reps
}

/// The bit pattern welded on; adding 0.0 turns -0.0 into 0.0, so the two
/// zeros weld.
#[inline]
fn key_of(p: &[f64; 3]) -> [u64; 3] {
    [
        (p[0] + 0.0).to_bits(),
        (p[1] + 0.0).to_bits(),
        (p[2] + 0.0).to_bits(),
    ]
}

#[inline]
fn hash_of(k: &[u64; 3]) -> u64 {
    let mut h = FoldHasher::default();
    h.write_u64(k[0]);
    h.write_u64(k[1]);
    h.write_u64(k[2]);
    h.finish()
}

/// A vertex key with its index and hash, for the partitioned weld.
#[derive(Clone, Copy, Default)]
struct Item {
    key: [u64; 3],
    idx: u32,
    hash: u32,
}

/// `map[v]` = new index of `v`'s representative (its first occurrence);
/// representatives are numbered in order of first appearance.
///
/// A soup visits its vertices in random order, so one big hash table would
/// miss the cache on nearly every lookup. Instead the keys are first
/// scattered by the top bits of their hash into buckets of a few thousand
/// (two streaming passes), and each bucket is then welded with a small table
/// that stays in cache. The scatter keeps index order within a bucket, so
/// the first key seen in a bucket is the first occurrence.
#[inline(never)]
fn exact_map(positions: &[[f64; 3]]) -> Vec<u32> {
    let n = positions.len();
    let bits = (n / 2048).max(1).ilog2().min(16);
    let bucket = |h: u64| {
        if bits == 0 {
            0
        } else {
            (h >> (64 - bits)) as usize
        }
    };
    let mut start = vec![0usize; (1 << bits) + 1];
    for p in positions {
        start[bucket(hash_of(&key_of(p))) + 1] += 1;
    }
    for b in 0..1 << bits {
        start[b + 1] += start[b];
    }
    let mut fill = start.clone();
    let mut items = vec![Item::default(); n];
    for (i, p) in positions.iter().enumerate() {
        let key = key_of(p);
        let h = hash_of(&key);
        let slot = &mut fill[bucket(h)];
        items[*slot] = Item {
            key,
            idx: i as u32,
            hash: h as u32,
        };
        *slot += 1;
    }
    drop(fill);
    // first[v]: the first vertex with v's key.
    let mut first = vec![0u32; n];
    let mut table: Vec<u32> = Vec::new();
    for b in 0..1 << bits {
        let group = &items[start[b]..start[b + 1]];
        let size = (2 * group.len()).next_power_of_two().max(4);
        let mask = size - 1;
        table.clear();
        table.resize(size, u32::MAX);
        for (j, it) in group.iter().enumerate() {
            let mut s = it.hash as usize & mask;
            loop {
                let e = table[s];
                if e == u32::MAX {
                    table[s] = j as u32;
                    first[it.idx as usize] = it.idx;
                    break;
                }
                let o = &group[e as usize];
                if o.hash == it.hash && o.key == it.key {
                    first[it.idx as usize] = o.idx;
                    break;
                }
                s = (s + 1) & mask;
            }
        }
    }
    drop(items);
    // Number the representatives in index order; first[v] <= v, so the
    // representative is numbered before the vertices that join it.
    let mut next = 0u32;
    for v in 0..n {
        let f = first[v] as usize;
        first[v] = if f == v {
            next += 1;
            next - 1
        } else {
            first[f]
        };
    }
    first
}

/// Tolerance welding on a grid of cells of twice the tolerance: a ball of
/// radius `tol` around a point then meets at most 2 cells per axis (the
/// point's own and the nearer neighbour), so 8 cells are searched instead of
/// 27 with tolerance-sized cells. Representatives in a cell form a chain.
#[inline(never)]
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
    fn extreme_coordinates_neither_panic_nor_overflow() {
        // Squared extents overflow, the diagonal (about 9.8e307) does not.
        let p = [
            [-4e307, 0.0, 0.0],
            [4e307, 4e307, -4e307],
            [4e307, 4e307, -4e307],
            [0.0, 0.0, 5e-324],
        ];
        let d = bbox_diagonal(&p);
        assert!((d / 96f64.sqrt() - 1e307).abs() < 1e293, "{d}");
        let mut w = work(&p);
        weld(&mut w, WeldTolerance::Absolute(1e-300)).unwrap();
        assert_eq!(w.vertex_map, vec![0, 1, 1, 2]);
        let mut w = work(&p);
        weld(&mut w, WeldTolerance::Relative(1e-6)).unwrap();
        assert_eq!(w.vertex_map, vec![0, 1, 1, 2]);
        assert_eq!(bbox_diagonal(&[[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]), 5.0);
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
