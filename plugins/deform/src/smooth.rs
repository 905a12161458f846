//! Step 4, inverse-mean-ratio smoothing: minimize `Σ q_IMR²` over the free
//! vertices without ever accepting a position that inverts or flattens a
//! triangle (exact `orient2d` on every triangle that moves).
//!
//! * [`smooth_paper`] — the paper's Fletcher–Reeves NLCG over all free
//!   vertices at once; a trial point is rejected when any triangle touching a
//!   free vertex is not strictly counter-clockwise.
//! * [`smooth_local`] (default) — Gauss–Seidel sweeps of per-vertex Newton
//!   steps on the vertex's star (analytic 2×2 Hessian, backtracking under the
//!   exact validity check), worst stars first, revisiting only vertices
//!   whose neighbourhood changed. Each vertex move solves its small problem
//!   almost exactly, which pulls the worst elements down far faster than a
//!   global gradient method.

use halfmesh::geom::orient2d;

use crate::kernels::{imr_grad, imr_vertex};
use crate::nlcg::{nlcg, CgRule, NlcgOptions, Objective};
use crate::topology::{vertex_neighbors, vertex_triangles, Csr};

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
}

impl Default for SmoothOptions {
    fn default() -> Self {
        SmoothOptions {
            max_iterations: 100,
            tolerance: 1e-5,
            power: 2,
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

/// `Σ q²` over the star of `v` with `v` at `p`, or `None` if a star triangle
/// would not be strictly counter-clockwise (exact).
fn star_value(
    v: usize,
    p: [f64; 2],
    x: &[[f64; 2]],
    tris: &[[u32; 3]],
    vt: &Csr,
    power: i32,
) -> Option<f64> {
    let mut f = 0.0;
    for &ti in vt.row(v) {
        let (a, b) = oriented(tris[ti as usize], v);
        if orient2d(p, x[a], x[b]) <= 0.0 {
            return None;
        }
        let (q, _, _) = imr_vertex(p, x[a], x[b])?;
        f += q.powi(power);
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
    let n = x.len();
    let vt = vertex_triangles(n, tris);
    let nb = vertex_neighbors(n, tris, &vt);
    let mut dirty: Vec<bool> = fixed.iter().map(|f| !f).collect();
    let mut rep = SmoothReport::default();
    let mut order: Vec<(f64, u32)> = Vec::new();
    while rep.iterations < opt.max_iterations {
        order.clear();
        for v in 0..n {
            if dirty[v] {
                let worst = vt
                    .row(v)
                    .iter()
                    .map(|&ti| {
                        let (a, b) = oriented(tris[ti as usize], v);
                        imr_vertex(x[v], x[a], x[b]).map_or(f64::INFINITY, |r| r.0)
                    })
                    .fold(0.0f64, f64::max);
                order.push((worst, v as u32));
            }
        }
        if order.is_empty() {
            break;
        }
        rep.iterations += 1;
        // Worst stars first; ties by index keep the run deterministic.
        order.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for &(_, v) in &order {
            let v = v as usize;
            dirty[v] = false;
            rep.evaluations += 1;
            if let Some(gain) = newton_vertex(v, x, tris, &vt, opt.power) {
                if gain > opt.tolerance {
                    for &w in nb.row(v) {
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

/// Newton steps on the star of `v`; returns the relative decrease achieved.
fn newton_vertex(
    v: usize,
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    vt: &Csr,
    power: i32,
) -> Option<f64> {
    let pw = f64::from(power);
    let f_start = star_value(v, x[v], x, tris, vt, power)?;
    let mut f = f_start;
    for _ in 0..2 {
        let p = x[v];
        let (mut g, mut h) = ([0.0; 2], [[0.0; 2]; 2]);
        for &ti in vt.row(v) {
            let (a, b) = oriented(tris[ti as usize], v);
            let (q, gq, hq) = imr_vertex(p, x[a], x[b])?;
            // f = q^p: ∇f = p q^(p−1) ∇q, ∇²f = p (p−1) q^(p−2) ∇q∇qᵀ + p q^(p−1) ∇²q
            let d1 = pw * q.powi(power - 1);
            let d2 = pw * (pw - 1.0) * q.powi(power - 2);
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
            break;
        }
        let d = [-(c * g[0] - b * g[1]) / det, -(a * g[1] - b * g[0]) / det];
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..20 {
            let q = [p[0] + t * d[0], p[1] + t * d[1]];
            if let Some(fq) = star_value(v, q, x, tris, vt, power) {
                if fq < f {
                    x[v] = q;
                    f = fq;
                    accepted = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    Some((f_start - f) / f_start)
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
}
