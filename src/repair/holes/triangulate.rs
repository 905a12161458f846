//! Liepa's minimum-weight triangulation of one boundary loop.
//!
//! The polygon `v0 … v(n-1)` is triangulated by dynamic programming over
//! its sub-chains (Barequet–Sharir, as used by Liepa, "Filling holes in
//! meshes", 2003): `W(i, k) = min over i < m < k of W(i, m) + W(m, k) +
//! w(i, m, k)`. A weight is the pair (worst dihedral angle, total area),
//! compared lexicographically and added as (max, sum); the dihedral angles
//! of a triangle are taken with the faces it will touch: the mesh face
//! across a loop edge, or the triangle the sub-solution put across a chord.
//! Each angle is measured as `1 − cos` between the two normals (monotone in
//! the angle, so the order is Liepa's).
//!
//! A triangle is never allowed to be exactly flat (collinear corners) or to
//! add an edge that already exists; on a planar mesh it must also be
//! counter-clockwise and its chords inside the polygon, so the fill is a
//! valid planar triangulation.
//!
//! The table is O(n²) and the search O(n³), so loops longer than
//! [`DP_MAX_VERTICES`] are first cut in two along the shortest chord that
//! leaves at least a third of the loop on each side, recursively; each part
//! is then triangulated exactly as above. The cut chord has no face across
//! it yet, so the angles there are left out of the weight.

use crate::geom::orient2d;
use crate::geom::tri_tri::segments_meet_2d;
use crate::repair::degenerate::is_collinear;

/// The longest loop (in vertices) triangulated by one dynamic program.
pub const DP_MAX_VERTICES: usize = 120;

/// Why a loop could not be triangulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Refusal {
    /// Every triangulation would repeat an existing edge or contain a flat triangle.
    NoValidTriangulation,
}

/// (worst `1 − cos` dihedral, area); the infinite weight marks "impossible".
#[derive(Debug, Clone, Copy, PartialEq)]
struct Weight(f64, f64);

impl Weight {
    const ZERO: Weight = Weight(0.0, 0.0);
    const INFINITE: Weight = Weight(f64::INFINITY, f64::INFINITY);

    fn add(self, o: Weight) -> Weight {
        Weight(self.0.max(o.0), self.1 + o.1)
    }

    fn less(self, o: Weight) -> bool {
        self.0 < o.0 || (self.0 == o.0 && self.1 < o.1)
    }

    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Normal of the triangle `(a, b, c)`, length twice its area.
fn normal(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    cross(sub(b, a), sub(c, a))
}

/// `1 − cos` of the angle between two normals (2 for a zero normal).
fn bend(n: [f64; 3], m: [f64; 3]) -> f64 {
    let d = (dot(n, n) * dot(m, m)).sqrt();
    if d > 0.0 {
        1.0 - (dot(n, m) / d).clamp(-1.0, 1.0)
    } else {
        2.0
    }
}

/// One loop to triangulate: vertex ids, and for each edge `i → i+1` the
/// third vertex of the face across it, if there is one.
pub(crate) struct Polygon<'a> {
    pub(crate) positions: &'a [[f64; 3]],
    pub(crate) vertices: Vec<u32>,
    pub(crate) opposite: Vec<Option<u32>>,
    /// The mesh is planar (z = 0): fill triangles must be valid in the plane.
    pub(crate) planar: bool,
}

impl Polygon<'_> {
    fn p(&self, i: usize) -> [f64; 3] {
        self.positions[self.vertices[i] as usize]
    }

    fn xy(&self, i: usize) -> [f64; 2] {
        let p = self.p(i);
        [p[0], p[1]]
    }

    /// On a planar mesh, chord `(i, k)` meets no loop edge that does not end
    /// at `i` or `k` (that it runs inside is left to the triangles'
    /// orientation test).
    fn chord_clear(&self, i: usize, k: usize) -> bool {
        let n = self.vertices.len();
        let (a, b) = (self.xy(i), self.xy(k));
        (0..n).all(|e| {
            let f = (e + 1) % n;
            if e == i || e == k || f == i || f == k {
                return true;
            }
            !segments_meet_2d(a, b, self.xy(e), self.xy(f))
        })
    }
}

/// Triangulates `poly` (which must have at least 3 vertices); `exists(a, b)`
/// tells whether `a`–`b` is already an edge. Returns triangles oriented
/// against the loop (so they continue the faces beside it).
pub(crate) fn triangulate(
    poly: &Polygon,
    exists: &mut dyn FnMut(u32, u32) -> bool,
) -> Result<Vec<[u32; 3]>, Refusal> {
    let n = poly.vertices.len();
    if n > DP_MAX_VERTICES {
        return split_and_triangulate(poly, exists);
    }
    let mut out = Vec::with_capacity(n - 2);
    dynamic_program(poly, exists, &mut out)?;
    Ok(out)
}

/// A chord may be added: not an existing edge, and clear on planar meshes.
fn chord_ok(poly: &Polygon, exists: &mut dyn FnMut(u32, u32) -> bool, i: usize, k: usize) -> bool {
    let n = poly.vertices.len();
    if k == i + 1 || (i == 0 && k == n - 1) {
        return true; // a loop edge, not a chord
    }
    !exists(poly.vertices[i], poly.vertices[k]) && (!poly.planar || poly.chord_clear(i, k))
}

fn dynamic_program(
    poly: &Polygon,
    exists: &mut dyn FnMut(u32, u32) -> bool,
    out: &mut Vec<[u32; 3]>,
) -> Result<(), Refusal> {
    let n = poly.vertices.len();
    let at = |i: usize, k: usize| i * n + k;
    let mut w = vec![Weight::INFINITE; n * n];
    let mut apex = vec![u32::MAX; n * n];
    let mut allowed = vec![false; n * n];
    for i in 0..n {
        for k in i + 1..n {
            allowed[at(i, k)] = chord_ok(poly, exists, i, k);
        }
        if i + 1 < n {
            w[at(i, i + 1)] = Weight::ZERO;
        }
    }
    // The face across chord (i, k) as seen by the triangle on its other side:
    // the mesh face for a loop edge, else the sub-solution's triangle.
    let across = |apex: &[u32], i: usize, k: usize| -> Option<[f64; 3]> {
        if k == i + 1 {
            let o = poly.opposite[i]?;
            let q = poly.positions[o as usize];
            // Mesh face (v_i, v_k, o).
            return Some(normal(poly.p(i), poly.p(k), q));
        }
        let m = apex[at(i, k)] as usize;
        // Fill triangle of sub-chain (i, k): (v_k, v_m, v_i).
        Some(normal(poly.p(k), poly.p(m), poly.p(i)))
    };
    for span in 2..n {
        for i in 0..n - span {
            let k = i + span;
            if !allowed[at(i, k)] {
                continue;
            }
            let (pi, pk) = (poly.p(i), poly.p(k));
            let mut best = Weight::INFINITE;
            let mut best_m = u32::MAX;
            for m in i + 1..k {
                let (wl, wr) = (w[at(i, m)], w[at(m, k)]);
                if !wl.is_finite() || !wr.is_finite() {
                    continue;
                }
                let pm = poly.p(m);
                if is_collinear(pk, pm, pi) {
                    continue;
                }
                if poly.planar && orient2d(poly.xy(k), poly.xy(m), poly.xy(i)) <= 0.0 {
                    continue;
                }
                let nt = normal(pk, pm, pi);
                let mut worst: f64 = 0.0;
                for (a, b) in [(i, m), (m, k)] {
                    if let Some(nn) = across(&apex, a, b) {
                        worst = worst.max(bend(nt, nn));
                    }
                }
                if i == 0 && k == n - 1 {
                    if let Some(o) = poly.opposite[n - 1] {
                        // Mesh face (v_{n-1}, v_0, o) across the closing edge.
                        let nn = normal(pk, pi, poly.positions[o as usize]);
                        worst = worst.max(bend(nt, nn));
                    }
                }
                let here = Weight(worst, 0.5 * dot(nt, nt).sqrt());
                let total = wl.add(wr).add(here);
                if total.less(best) {
                    best = total;
                    best_m = m as u32;
                }
            }
            w[at(i, k)] = best;
            apex[at(i, k)] = best_m;
        }
    }
    if !w[at(0, n - 1)].is_finite() {
        return Err(Refusal::NoValidTriangulation);
    }
    let mut stack = vec![(0usize, n - 1)];
    while let Some((i, k)) = stack.pop() {
        if k <= i + 1 {
            continue;
        }
        let m = apex[at(i, k)] as usize;
        let v = &poly.vertices;
        out.push([v[k], v[m], v[i]]);
        stack.push((i, m));
        stack.push((m, k));
    }
    Ok(())
}

/// Cuts a long loop along its shortest admissible chord and triangulates
/// the two parts.
fn split_and_triangulate(
    poly: &Polygon,
    exists: &mut dyn FnMut(u32, u32) -> bool,
) -> Result<Vec<[u32; 3]>, Refusal> {
    let n = poly.vertices.len();
    let third = n / 3;
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..n {
        for k in i + third..n {
            if n - (k - i) < third {
                break;
            }
            let d = sub(poly.p(i), poly.p(k));
            let d = dot(d, d);
            if best.is_some_and(|b| b.0 <= d) || !chord_ok(poly, exists, i, k) {
                continue;
            }
            best = Some((d, i, k));
        }
    }
    let Some((_, i, k)) = best else {
        return Err(Refusal::NoValidTriangulation);
    };
    let part = |range: Vec<usize>| Polygon {
        positions: poly.positions,
        vertices: range.iter().map(|&j| poly.vertices[j]).collect(),
        // The last edge of each part is the chord: no face across it yet.
        opposite: range
            .iter()
            .enumerate()
            .map(|(r, &j)| (r + 1 < range.len()).then(|| poly.opposite[j]).flatten())
            .collect(),
        planar: poly.planar,
    };
    let first = part((i..=k).collect());
    let second = part((k..n).chain(0..=i).collect());
    // The two parts share only the chord, which each sees as a loop edge.
    let mut tris = triangulate(&first, exists)?;
    tris.extend(triangulate(&second, exists)?);
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(n: usize, wobble: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                [a.cos(), a.sin(), wobble * (3.0 * a).sin()]
            })
            .collect()
    }

    fn fill(p: &[[f64; 3]], planar: bool) -> Result<Vec<[u32; 3]>, Refusal> {
        let poly = Polygon {
            positions: p,
            vertices: (0..p.len() as u32).collect(),
            opposite: vec![None; p.len()],
            planar,
        };
        triangulate(&poly, &mut |_, _| false)
    }

    #[test]
    fn n_minus_two_triangles_using_every_loop_edge_once() {
        for (n, wobble) in [(3, 0.0), (7, 0.2), (40, 0.3), (300, 0.1)] {
            let p = ring(n, wobble);
            let t = fill(&p, false).unwrap();
            assert_eq!(t.len(), n - 2, "n = {n}");
            // Each loop edge i → i+1 appears reversed exactly once.
            let mut count = std::collections::HashMap::new();
            for tri in &t {
                for k in 0..3 {
                    *count.entry((tri[k], tri[(k + 1) % 3])).or_insert(0) += 1;
                }
            }
            for i in 0..n as u32 {
                let j = (i + 1) % n as u32;
                assert_eq!(count.get(&(j, i)), Some(&1), "n = {n}, edge {i}");
                assert_eq!(count.get(&(i, j)), None);
            }
        }
    }

    #[test]
    fn planar_fill_is_counter_clockwise_in_a_clockwise_notch() {
        // A clockwise (hole-direction) L-shaped loop: its fill must be
        // counter-clockwise and must not use the outside diagonal.
        let p = [
            [0.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [2.0, 2.0, 0.0],
            [2.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        let t = fill(&p, true).unwrap();
        assert_eq!(t.len(), 4);
        for tri in &t {
            let q = tri.map(|v| [p[v as usize][0], p[v as usize][1]]);
            assert!(orient2d(q[0], q[1], q[2]) > 0.0, "{tri:?}");
        }
    }

    #[test]
    fn refuses_when_every_chord_exists() {
        let p = ring(4, 0.0);
        let poly = Polygon {
            positions: &p,
            vertices: vec![0, 1, 2, 3],
            opposite: vec![None; 4],
            planar: false,
        };
        let r = triangulate(&poly, &mut |a, b| (a + b) % 2 == 0);
        assert_eq!(r, Err(Refusal::NoValidTriangulation));
    }
}
