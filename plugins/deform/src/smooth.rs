//! Step 4, inverse-mean-ratio smoothing: minimize `Σ q_IMR²` over the free
//! vertices without ever accepting a position that inverts or flattens a
//! triangle (exact `orient2d` on every triangle that moves).
//!
//! * [`smooth_paper`] — the paper's Fletcher–Reeves NLCG over all free
//!   vertices at once; a trial point is rejected when any triangle touching a
//!   free vertex is not strictly counter-clockwise.
//! * [`smooth_local`] (default) — Gauss–Seidel sweeps of per-vertex Newton
//!   steps on the vertex's star (analytic 2×2 Hessian, backtracking under the
//!   exact validity check), the first sweep worst stars first, later ones in
//!   index order, revisiting only vertices whose neighbourhood changed; the
//!   objective is `Σ q^p` (`p = 2` by default; the pipeline ends with a
//!   `p = 8` pass for the worst elements).
//! * [`repair_worst`] — after the last Delaunay round, flips around the
//!   triangles worse than the initial mesh's worst, kept when local
//!   smoothing then lowers the neighbourhood's IMRs (leximax order): it
//!   fixes fans no smoothing can (a fixed boundary vertex with two
//!   triangles and one apex).
//!
//! Measured in the full pipeline (deform_bench, default against paper
//! optimizer), final IMR average / maximum: cylinder 1.060 / 1.30 against
//! 1.062 / 1.76, bar 1.065 / 1.39 against 1.089 / 2.02, particles 1.044 /
//! 1.59 against 1.077 / 3.47.

use halfmesh::geom::orient2d;

use crate::kernels::{area2, imr_grad, imr_vertex, IMR_K};
use crate::nlcg::{nlcg, CgRule, NlcgOptions, Objective};

/// Settings of step 4.
#[derive(Clone, Copy, Debug)]
pub struct SmoothOptions {
    /// Sweep limit (local) or NLCG iteration limit (paper).
    pub max_iterations: usize,
    /// A vertex whose star objective drops by less than this fraction does
    /// not wake its neighbours (local).
    pub tolerance: f64,
    /// Exponent `p` of the per-vertex objective `Σ q^p` (local only; the
    /// paper's objective is `p = 2`). Larger `p` weighs the worst element of
    /// each star more and pulls the maximum down.
    pub power: i32,
    /// Over-relaxation of the Newton step (local only): the step tried first
    /// is this multiple of the Newton step, then the Newton step itself, then
    /// halvings. Gauss–Seidel sweeps shrink long-wavelength errors slowly,
    /// and a factor above 1 speeds that up where many sweeps add up (the
    /// frames of a path); 1 is plain Newton.
    pub relaxation: f64,
}

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            max_iterations: 50,
            tolerance: 1e-4,
            power: 2,
            relaxation: 1.0,
        }
    }
}

/// What step 4 did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SmoothReport {
    /// Sweeps (local) or NLCG iterations (paper).
    pub iterations: usize,
    /// Vertex updates (local) or objective evaluations (paper).
    pub evaluations: usize,
}

/// The other two vertices of `t` in counter-clockwise order after `v`.
#[inline]
fn oriented(t: [u32; 3], v: usize) -> (usize, usize) {
    let k = t.iter().position(|&w| w as usize == v).unwrap_or(0);
    (t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize)
}

/// For every vertex, the opposite edges of its star triangles, each
/// counter-clockwise after the vertex (so `(v, a, b)` is the triangle), in
/// triangle order: built once per call so the hot loops never search a
/// triangle for `v`.
struct Stars(halfmesh::csr::Csr<[u32; 2]>);

impl Stars {
    /// In one counting pass over the corners (`None` for a triangle naming
    /// a vertex `>= n`, which callers have ruled out).
    fn new(n: usize, tris: &[[u32; 3]]) -> Self {
        let rows = halfmesh::csr::Csr::corners_by_vertex(n, tris, |f, k| {
            let t = tris[f];
            [t[(k + 1) % 3], t[(k + 2) % 3]]
        });
        Stars(rows.unwrap_or_else(|| halfmesh::csr::Csr::empty(n)))
    }

    #[inline]
    fn row(&self, v: usize) -> &[[u32; 2]] {
        self.0.row(v)
    }
}

/// `a^n` by binary powering, for the small exponents of the star
/// objectives (the same products as `f64::powi`, without its libcall).
#[inline]
fn ipow(mut a: f64, n: i32) -> f64 {
    let mut b = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if b & 1 != 0 {
            r *= a;
        }
        b >>= 1;
        if b == 0 {
            break;
        }
        a *= a;
    }
    if n < 0 {
        1.0 / r
    } else {
        r
    }
}

/// IMR of the triangle `x, p, q` alone (the value of [`imr_vertex`], same
/// arithmetic), or `None` when the floating-point area is not positive.
#[inline]
pub(crate) fn imr_value(x: [f64; 2], p: [f64; 2], q: [f64; 2]) -> Option<f64> {
    let a = 0.5 * area2(x, p, q);
    if a.is_nan() || a <= 0.0 {
        return None;
    }
    let d = |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2);
    let s = d(x, p) + d(p, q) + d(q, x);
    Some(s / (IMR_K * a))
}

/// `Σ q^power` over the star of `v` with `v` at `p`, or `None` if a star
/// triangle would not be strictly counter-clockwise (exact).
#[inline]
fn star_value(p: [f64; 2], x: &[[f64; 2]], star: &[[u32; 2]], power: i32) -> Option<f64> {
    let mut f = 0.0;
    for &[a, b] in star {
        let (pa, pb) = (x[a as usize], x[b as usize]);
        if orient2d(p, pa, pb) <= 0.0 {
            return None;
        }
        f += ipow(imr_value(p, pa, pb)?, power);
    }
    Some(f)
}

/// The default step 4 (see the module docs). `x` is updated in place.
pub fn smooth_local(
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    fixed: &[bool],
    opt: &SmoothOptions,
) -> SmoothReport {
    smooth_local_from(x, tris, fixed, opt, None)
}

/// [`smooth_local`] starting from the vertices marked in `start` only (all
/// free vertices when `None`); others join when a neighbour moves.
pub fn smooth_local_from(
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    fixed: &[bool],
    opt: &SmoothOptions,
    start: Option<&[bool]>,
) -> SmoothReport {
    let n = x.len();
    let stars = Stars::new(n, tris);
    let mut dirty: Vec<bool> = match start {
        Some(s) if s.len() == n => (0..n).map(|v| s[v] && !fixed[v]).collect(),
        _ => fixed.iter().map(|f| !f).collect(),
    };
    let mut rep = SmoothReport::default();
    let mut order: Vec<(f64, u32)> = Vec::new();
    while rep.iterations < opt.max_iterations {
        order.clear();
        // The first sweep goes worst star first; later ones in index order,
        // which is as good for the quality and much kinder to the cache
        // (measured: step 4 on particles 0.46 s -> 0.30 s, same average).
        let sorted = rep.iterations == 0;
        for v in 0..n {
            if dirty[v] {
                let worst = if sorted {
                    let p = x[v];
                    stars
                        .row(v)
                        .iter()
                        .map(|&[a, b]| {
                            imr_value(p, x[a as usize], x[b as usize]).unwrap_or(f64::INFINITY)
                        })
                        .fold(0.0f64, f64::max)
                } else {
                    0.0
                };
                order.push((worst, v as u32));
            }
        }
        if order.is_empty() {
            break;
        }
        rep.iterations += 1;
        // Ties by index keep the run deterministic.
        if sorted {
            order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        }
        for &(_, v) in &order {
            let v = v as usize;
            dirty[v] = false;
            rep.evaluations += 1;
            if let Some(gain) = newton_vertex(v, x, stars.row(v), opt.power, opt.relaxation) {
                if gain > opt.tolerance {
                    // The star's far edges hold every neighbour (twice over
                    // in the interior; marking is idempotent).
                    for &w in stars.row(v).iter().flatten() {
                        if !fixed[w as usize] {
                            dirty[w as usize] = true;
                        }
                    }
                    dirty[v] = true;
                }
            }
        }
    }
    rep
}

/// One Newton step on the star of `v` (one per visit: the sweeps revisit
/// every vertex whose neighbourhood moved anyway, and a second step at once
/// bought no quality for 40 % more time, measured on the bench); returns
/// the relative decrease achieved. The current star is valid (only
/// positions checked by [`star_value`] are ever written), so its value
/// comes with the derivatives.
fn newton_vertex(
    v: usize,
    x: &mut [[f64; 2]],
    star: &[[u32; 2]],
    power: i32,
    relaxation: f64,
) -> Option<f64> {
    let pw = f64::from(power);
    let p = x[v];
    let mut f_start = 0.0;
    let (mut g, mut h) = ([0.0; 2], [[0.0; 2]; 2]);
    for &[a, b] in star {
        let (q, gq, hq) = imr_vertex(p, x[a as usize], x[b as usize])?;
        f_start += ipow(q, power);
        // f = q^p: ∇f = p q^(p−1) ∇q, ∇²f = p (p−1) q^(p−2) ∇q∇qᵀ + p q^(p−1) ∇²q
        let d1 = pw * ipow(q, power - 1);
        let d2 = pw * (pw - 1.0) * ipow(q, power - 2);
        for i in 0..2 {
            g[i] += d1 * gq[i];
            for j in 0..2 {
                h[i][j] += d2 * gq[i] * gq[j] + d1 * hq[i][j];
            }
        }
    }
    // Make the 2×2 Hessian positive definite if it is not.
    let tr = h[0][0] + h[1][1];
    let mut mu = 0.0;
    let (ev_min, _) = eig2(&h);
    if ev_min <= 1e-12 * tr.abs().max(1e-300) {
        mu = -ev_min + 1e-6 * tr.abs().max(1e-300);
    }
    let (a, b, c) = (h[0][0] + mu, h[0][1], h[1][1] + mu);
    let det = a * c - b * b;
    if det.is_nan() || det <= 0.0 {
        return Some(0.0);
    }
    let d = [-(c * g[0] - b * g[1]) / det, -(a * g[1] - b * g[0]) / det];
    let mut t = relaxation.max(1.0);
    for _ in 0..20 {
        let q = [p[0] + t * d[0], p[1] + t * d[1]];
        if let Some(fq) = star_value(q, x, star, power) {
            if fq < f_start {
                x[v] = q;
                return Some((f_start - fq) / f_start);
            }
        }
        t = if t > 1.0 { 1.0 } else { 0.5 * t };
    }
    Some(0.0)
}

/// Repairs the worst triangles by flips that smoothing makes worthwhile.
/// Each triangle whose IMR exceeds `threshold` (worst first) tries the flip
/// of each of its interior edges (both new triangles strictly
/// counter-clockwise, exact), followed by a few `power`-objective Newton
/// passes on the free vertices of the flipped quad; the first flip after
/// which the largest IMR around the quad is lower is kept, otherwise the
/// flip and the moves are undone. Smoothing alone cannot fix some fans — a
/// fixed boundary vertex with two triangles and one apex keeps them obtuse
/// wherever the apex goes — and the Delaunay criterion keeps such fans, so
/// this runs after the last Delaunay round. Positions stay valid: each move
/// is checked exactly. Returns the flips kept and the vertices whose
/// triangles changed.
pub fn repair_worst(
    x: &mut [[f64; 2]],
    tris: &mut [[u32; 3]],
    fixed: &[bool],
    threshold: f64,
    power: i32,
) -> (usize, Vec<bool>) {
    let n = x.len();
    let mut changed = vec![false; n];
    let tq = |x: &[[f64; 2]], t: [u32; 3]| {
        imr_value(x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]).unwrap_or(f64::INFINITY)
    };
    let mut bad: Vec<(f64, u32)> = tris
        .iter()
        .enumerate()
        .map(|(i, &t)| (tq(x, t), i as u32))
        .filter(|e| e.0 > threshold)
        .collect();
    if bad.is_empty() {
        return (0, changed);
    }
    bad.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    // Vertex → triangles; the triangle that has the directed edge (a, b) is
    // found among a's (a handful), kept current through the flips.
    let mut vt: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (i, t) in tris.iter().enumerate() {
        for &v in t {
            vt[v as usize].push(i as u32);
        }
    }
    let owner = |tris: &[[u32; 3]], vt: &[Vec<u32>], a: u32, b: u32| {
        vt[a as usize].iter().copied().find(|&t| {
            let t = tris[t as usize];
            (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
        })
    };
    // IMRs around the quad, worst first: the same triangle slots before and
    // after a flip (the union of the four stars).
    let region = |x: &[[f64; 2]], tris: &[[u32; 3]], vt: &[Vec<u32>], patch: &[u32]| {
        let mut ts: Vec<u32> = patch
            .iter()
            .flat_map(|&v| vt[v as usize].iter().copied())
            .collect();
        ts.sort_unstable();
        ts.dedup();
        let mut q: Vec<f64> = ts.iter().map(|&t| tq(x, tris[t as usize])).collect();
        q.sort_unstable_by(|a, b| b.total_cmp(a));
        q
    };
    let star_of = |tris: &[[u32; 3]], vt: &[Vec<u32>], v: u32| -> Vec<[u32; 2]> {
        vt[v as usize]
            .iter()
            .map(|&t| {
                let (a, b) = oriented(tris[t as usize], v as usize);
                [a as u32, b as u32]
            })
            .collect()
    };
    let mut flips = 0;
    for &(_, ti) in &bad {
        let t1 = tris[ti as usize];
        if tq(x, t1) <= threshold {
            continue;
        }
        for k in 0..3 {
            let (a, b, c) = (t1[k], t1[(k + 1) % 3], t1[(k + 2) % 3]);
            let Some(tj) = owner(tris, &vt, b, a) else {
                continue; // boundary edge
            };
            let t2 = tris[tj as usize];
            let Some(&d) = t2.iter().find(|&&w| w != a && w != b) else {
                continue;
            };
            let (n1, n2) = ([a, d, c], [d, b, c]);
            let ok =
                |t: [u32; 3]| orient2d(x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]) > 0.0;
            if !ok(n1)
                || !ok(n2)
                || owner(tris, &vt, c, d).is_some()
                || owner(tris, &vt, d, c).is_some()
            {
                continue;
            }
            let quad = [a, b, c, d];
            // The quad and its neighbours move; the triangles touching them
            // are compared (the same slots before and after the flip).
            let mut patch: Vec<u32> = quad.to_vec();
            for &v in &quad {
                for &t in &vt[v as usize] {
                    patch.extend_from_slice(&tris[t as usize]);
                }
            }
            patch.sort_unstable();
            patch.dedup();
            let before = region(x, tris, &vt, &patch);
            let saved: Vec<[f64; 2]> = patch.iter().map(|&v| x[v as usize]).collect();
            let set = |tris: &mut [[u32; 3]], vt: &mut [Vec<u32>], flip: bool| {
                let (p1, p2) = if flip { (n1, n2) } else { (t1, t2) };
                tris[ti as usize] = p1;
                tris[tj as usize] = p2;
                // a leaves tj, b leaves ti, c joins tj, d joins ti (or back).
                let (del, add) = if flip {
                    ([(a, tj), (b, ti)], [(c, tj), (d, ti)])
                } else {
                    ([(c, tj), (d, ti)], [(a, tj), (b, ti)])
                };
                for (v, t) in del {
                    vt[v as usize].retain(|&e| e != t);
                }
                for (v, t) in add {
                    vt[v as usize].push(t);
                }
            };
            set(tris, &mut vt, true);
            for _ in 0..REPAIR_PASSES {
                for &v in &patch {
                    if !fixed[v as usize] {
                        let star = star_of(tris, &vt, v);
                        newton_vertex(v as usize, x, &star, power, 1.0);
                    }
                }
            }
            let after = region(x, tris, &vt, &patch);
            if leximax_less(&after, &before) {
                for &v in &patch {
                    changed[v as usize] = true;
                }
                flips += 1;
                break;
            }
            set(tris, &mut vt, false);
            for (v, p) in patch.iter().zip(saved) {
                x[*v as usize] = p;
            }
        }
    }
    (flips, changed)
}

/// Newton passes over a repair patch after a tentative flip.
const REPAIR_PASSES: usize = 4;

/// Whether `a` is better than `b` in the leximax order (both sorted worst
/// first, same length): the first entry that differs by more than a
/// relative 1e-9 decides. A flip that fixes one of two bad triangles
/// sharing a vertex counts as progress, though the largest value stays.
fn leximax_less(a: &[f64], b: &[f64]) -> bool {
    for (x, y) in a.iter().zip(b) {
        if *x < *y * (1.0 - 1e-9) {
            return true;
        }
        if *x > *y * (1.0 + 1e-9) {
            return false;
        }
    }
    false
}

/// Eigenvalues of a symmetric 2×2 matrix, ascending.
fn eig2(h: &[[f64; 2]; 2]) -> (f64, f64) {
    let m = 0.5 * (h[0][0] + h[1][1]);
    let d = (0.25 * (h[0][0] - h[1][1]).powi(2) + h[0][1] * h[1][0])
        .max(0.0)
        .sqrt();
    (m - d, m + d)
}

/// The paper's step 4 (see the module docs). `x` is updated in place.
pub fn smooth_paper(
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    fixed: &[bool],
    opt: &SmoothOptions,
) -> SmoothReport {
    let free: Vec<u32> = (0..x.len() as u32)
        .filter(|&v| !fixed[v as usize])
        .collect();
    // Only triangles touching a free vertex can change.
    let moving: Vec<[u32; 3]> = tris
        .iter()
        .filter(|t| t.iter().any(|&v| !fixed[v as usize]))
        .copied()
        .collect();
    let len = crate::untangle::mean_edge(x, tris);
    let mut obj = ImrObjective { tris: &moving };
    let nl = NlcgOptions {
        max_iterations: opt.max_iterations,
        gtol: 1e-9,
        max_step: 0.1 * len,
        rule: CgRule::FletcherReeves,
    };
    let r = nlcg(&mut obj, x, &free, &nl);
    SmoothReport {
        iterations: r.iterations,
        evaluations: r.evaluations,
    }
}

struct ImrObjective<'a> {
    tris: &'a [[u32; 3]],
}

impl Objective for ImrObjective<'_> {
    fn value(&mut self, x: &[[f64; 2]]) -> Option<f64> {
        let mut f = 0.0;
        for t in self.tris {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            if orient2d(a, b, c) <= 0.0 {
                return None;
            }
            let (q, _) = imr_grad(a, b, c)?;
            f += q * q;
        }
        Some(f)
    }

    fn gradient(&mut self, x: &[[f64; 2]], g: &mut [[f64; 2]]) -> f64 {
        g.fill([0.0; 2]);
        let mut f = 0.0;
        for t in self.tris {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            if let Some((q, gq)) = imr_grad(a, b, c) {
                f += q * q;
                for k in 0..3 {
                    let v = t[k] as usize;
                    g[v][0] += 2.0 * q * gq[k][0];
                    g[v][1] += 2.0 * q * gq[k][1];
                }
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::count_inverted;
    use halfmesh::geom::QualityStats;

    fn fan() -> (Vec<[f64; 2]>, Vec<[u32; 3]>, Vec<bool>) {
        let mut x = vec![[0.6, 0.1]];
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            x.push([a.cos(), a.sin()]);
        }
        let tris: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
        let mut fixed = vec![true; 7];
        fixed[0] = false;
        (x, tris, fixed)
    }

    #[test]
    fn both_optimizers_center_the_fan_vertex() {
        for paper in [false, true] {
            let (mut x, tris, fixed) = fan();
            let before = QualityStats::of(&x, &tris);
            let opt = SmoothOptions::default();
            if paper {
                smooth_paper(&mut x, &tris, &fixed, &opt);
            } else {
                smooth_local(&mut x, &tris, &fixed, &opt);
            }
            let after = QualityStats::of(&x, &tris);
            assert_eq!(count_inverted(&x, &tris), 0);
            assert!(after.avg < before.avg);
            assert!(
                x[0][0].abs() < 1e-4 && x[0][1].abs() < 1e-4,
                "paper={paper} {:?}",
                x[0]
            );
        }
    }

    #[test]
    fn repair_gives_a_boundary_vertex_a_third_triangle() {
        // Bottom boundary 0..3 on a line; interior vertex 6 is the apex of all
        // three bottom triangles, so boundary vertices 1 and 2 have two
        // triangles each and the outer two bottom triangles are obtuse.
        let x0 = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0],
            [3.0, 2.0],
            [0.0, 2.0],
            [1.5, 0.5],
            [1.5, 1.3],
        ];
        let t0: Vec<[u32; 3]> = vec![
            [0, 1, 6],
            [1, 2, 6],
            [2, 3, 6],
            [3, 7, 6],
            [3, 4, 7],
            [4, 5, 7],
            [5, 0, 7],
            [0, 6, 7],
        ];
        let mut fixed = vec![true; 8];
        fixed[6] = false;
        fixed[7] = false;
        let mut x = x0.clone();
        let mut t = t0.clone();
        assert_eq!(count_inverted(&x, &t), 0);
        // Smoothing alone cannot fix the fan.
        smooth_local(&mut x, &t, &fixed, &SmoothOptions::default());
        let smoothed = QualityStats::of(&x, &t);
        let (flips, changed) = repair_worst(&mut x, &mut t, &fixed, 1.3, 8);
        let repaired = QualityStats::of(&x, &t);
        assert!(flips >= 1, "{flips}");
        assert!(changed[1] || changed[2]);
        assert_eq!(count_inverted(&x, &t), 0);
        assert!(
            repaired.max < smoothed.max,
            "{} vs {}",
            repaired.max,
            smoothed.max
        );
        for v in 0..6 {
            assert_eq!(x[v], x0[v]);
        }
        // A boundary vertex of the bottom row now has three triangles.
        let tri_count = |v: u32| t.iter().filter(|f| f.contains(&v)).count();
        assert!(tri_count(1) == 3 || tri_count(2) == 3);
    }
}
