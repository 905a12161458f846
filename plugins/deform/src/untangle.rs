//! Step 2, untangling with shape control.
//!
//! Both metrics are taken on `T = A_def A_init⁻¹`, which is dimensionless:
//! the TMP shape metric `‖T − adj(T)ᵀ‖²_F`, and the untangle-beta metric on
//! `V = det T` — the deformed signed area over the element's *initial* area
//! — with `β` a fraction of the initial area (default 0.05), so an untangled
//! element keeps at least 5 % of its area.
//!
//! Two optimizers:
//!
//! * [`untangle_paper`] — the paper's: `F = c·ln(e^{F1'/c} + e^{F2'/c})`
//!   (stable log-sum-exp) with `F1' = F1 / F1(start)` and
//!   `F2' = F2 / (4β²)` (one exactly flat element contributes 1), minimized
//!   by Fletcher–Reeves NLCG over all free vertices. With these scales, as
//!   long as one element is inverted `F2' ≥ 1`, while `F1'` starts at 1 and
//!   falls; with `c = 0.1` the log-sum-exp then gives the untangling term
//!   nearly all the weight, so untangling drives the search. It stops as
//!   soon as the exact inverted count is zero.
//! * [`untangle_local`] (default) — the same objective, minimized by
//!   Polak–Ribière+ NLCG over the *tangled region* only: the free vertices
//!   within a few rings of the elements with `V < β`, with the triangles
//!   touching them. The region is rebuilt every round (and widened when a
//!   round makes no progress), so the cost follows the tangle, not the mesh.
//!   Per-vertex (Gauss–Seidel) untangling was tried and measured first: it
//!   stalls (13–18 inverted left on cylinder and bar, more than it started
//!   with on particles) because the vertices must move together.
//!
//! Neither untangles bar or particles in one go within the default
//! iteration limits: vertices that the moving body swept over must travel
//! around it. The pipeline's sub-step fallback handles that (default
//! optimizer: bar in 2 sub-steps, particles in 5, of 1/4 and 1/8 of the
//! motion).

use halfmesh::geom::orient2d;

use crate::kernels::{
    area2, chain_t, jacobian_inverse, shape_metric, target_matrix, untangle_metric,
};
use crate::nlcg::{nlcg, CgRule, NlcgOptions, Objective};
use crate::topology::{count_inverted, vertex_neighbors, vertex_triangles, Csr};

/// Settings of step 2.
#[derive(Clone, Copy, Debug)]
pub struct UntangleOptions {
    /// Untangle-beta margin as a fraction of each element's initial area.
    pub beta: f64,
    /// Log-sum-exp parameter `c` on the normalized scale (paper optimizer).
    pub c: f64,
    /// Total NLCG iteration limit.
    pub max_iterations: usize,
    /// Default optimizer: rings of neighbours around the tangled elements
    /// that may move (doubled whenever a round makes no progress).
    pub rings: usize,
    /// Default optimizer: iterations per round before the region is rebuilt.
    pub round: usize,
}

impl Default for UntangleOptions {
    fn default() -> Self {
        UntangleOptions {
            beta: 0.05,
            c: 0.1,
            max_iterations: 1000,
            rings: 3,
            round: 200,
        }
    }
}

/// What step 2 did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct UntangleReport {
    /// Sweeps (local) or NLCG iterations (paper).
    pub iterations: usize,
    /// Inverted triangles left (exact); 0 means success.
    pub inverted: usize,
}

/// Per-element inverse initial Jacobians; `None` if an initial element is flat.
fn inverses(init: &[[f64; 2]], tris: &[[u32; 3]]) -> Option<Vec<[[f64; 2]; 2]>> {
    tris.iter()
        .map(|t| {
            jacobian_inverse(
                init[t[0] as usize],
                init[t[1] as usize],
                init[t[2] as usize],
            )
        })
        .collect()
}

/// The paper's step 2 (see the module docs). `init` are the positions the
/// target matrices refer to (the initial mesh), `x` the deformed positions
/// (updated in place), `fixed` the vertices that do not move.
pub fn untangle_paper(
    init: &[[f64; 2]],
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    fixed: &[bool],
    opt: &UntangleOptions,
) -> UntangleReport {
    let Some(m) = inverses(init, tris) else {
        return UntangleReport {
            iterations: 0,
            inverted: count_inverted(x, tris),
        };
    };
    let free: Vec<u32> = (0..x.len() as u32)
        .filter(|&v| !fixed[v as usize])
        .collect();
    let mut obj = PaperObjective {
        tris,
        m: &m,
        beta: opt.beta,
        c: opt.c,
        f1_scale: 1.0,
        f2_scale: 1.0 / (4.0 * opt.beta * opt.beta),
        verts: distinct_vertices(tris),
        scratch: Vec::new(),
    };
    let (f1, _) = obj.parts(x, None);
    obj.f1_scale = if f1 > 0.0 { 1.0 / f1 } else { 1.0 };
    let len = mean_edge(init, tris);
    let nl = NlcgOptions {
        max_iterations: opt.max_iterations,
        gtol: 0.0,
        max_step: 0.1 * len,
        rule: CgRule::FletcherReeves,
    };
    let mut stop = StopWhenValid { inner: obj };
    let r = nlcg(&mut stop, x, &free, &nl);
    UntangleReport {
        iterations: r.iterations,
        inverted: count_inverted(x, tris),
    }
}

/// Mean edge length of the mesh (a length scale for step limits).
pub(crate) fn mean_edge(p: &[[f64; 2]], tris: &[[u32; 3]]) -> f64 {
    let mut s = 0.0;
    for t in tris {
        for k in 0..3 {
            let (a, b) = (p[t[k] as usize], p[t[(k + 1) % 3] as usize]);
            s += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        }
    }
    s / (3 * tris.len().max(1)) as f64
}

/// Output slots for the gradients of F1 and F2.
type GradPair<'g> = (&'g mut [[f64; 2]], &'g mut [[f64; 2]]);

struct PaperObjective<'a> {
    tris: &'a [[u32; 3]],
    m: &'a [[[f64; 2]; 2]],
    beta: f64,
    c: f64,
    f1_scale: f64,
    f2_scale: f64,
    /// The distinct vertices of `tris`.
    verts: Vec<u32>,
    /// Reused buffer for the gradient of F2.
    scratch: Vec<[f64; 2]>,
}

/// The distinct vertices of `tris`, ascending.
fn distinct_vertices(tris: &[[u32; 3]]) -> Vec<u32> {
    let mut v: Vec<u32> = tris.iter().flatten().copied().collect();
    v.sort_unstable();
    v.dedup();
    v
}

impl PaperObjective<'_> {
    /// Raw (F1, F2); with `g = Some((g1, g2))` also their gradients.
    fn parts(&self, x: &[[f64; 2]], mut g: Option<GradPair<'_>>) -> (f64, f64) {
        let (mut f1, mut f2) = (0.0, 0.0);
        if let Some((g1, g2)) = g.as_mut() {
            // Only the vertices of these triangles get gradient entries (the
            // triangles may be a small region of the mesh).
            for t in self.tris {
                for &v in t {
                    g1[v as usize] = [0.0; 2];
                    g2[v as usize] = [0.0; 2];
                }
            }
        }
        for (t, m) in self.tris.iter().zip(self.m) {
            let (a, b, c) = (x[t[0] as usize], x[t[1] as usize], x[t[2] as usize]);
            let tm = target_matrix(a, b, c, m);
            let (qs, gs) = shape_metric(&tm);
            let (qu, gu) = untangle_metric(&tm, self.beta);
            f1 += qs * qs;
            f2 += qu * qu;
            if let Some((g1, g2)) = g.as_mut() {
                let scale = |gm: [[f64; 2]; 2], k: f64| gm.map(|r| r.map(|e| e * k));
                let d1 = chain_t(&scale(gs, 2.0 * qs), m);
                for k in 0..3 {
                    let v = t[k] as usize;
                    g1[v][0] += d1[k][0];
                    g1[v][1] += d1[k][1];
                }
                if qu > 0.0 {
                    let d2 = chain_t(&scale(gu, 2.0 * qu), m);
                    for k in 0..3 {
                        let v = t[k] as usize;
                        g2[v][0] += d2[k][0];
                        g2[v][1] += d2[k][1];
                    }
                }
            }
        }
        (f1, f2)
    }

    /// Stable `c·ln(e^{a/c} + e^{b/c})` and the weights of `a` and `b`.
    fn lse(&self, a: f64, b: f64) -> (f64, f64, f64) {
        let mx = a.max(b);
        let (ea, eb) = (((a - mx) / self.c).exp(), ((b - mx) / self.c).exp());
        let s = ea + eb;
        (mx + self.c * s.ln(), ea / s, eb / s)
    }
}

impl Objective for PaperObjective<'_> {
    fn value(&mut self, x: &[[f64; 2]]) -> Option<f64> {
        let (f1, f2) = self.parts(x, None);
        let v = self.lse(f1 * self.f1_scale, f2 * self.f2_scale).0;
        v.is_finite().then_some(v)
    }

    fn gradient(&mut self, x: &[[f64; 2]], g: &mut [[f64; 2]]) -> f64 {
        // Only the entries of the triangles' vertices are written (the
        // optimizer reads no others).
        let mut g2 = std::mem::take(&mut self.scratch);
        g2.resize(g.len(), [0.0; 2]);
        let (f1, f2) = self.parts(x, Some((g, &mut g2)));
        let (v, w1, w2) = self.lse(f1 * self.f1_scale, f2 * self.f2_scale);
        let (k1, k2) = (w1 * self.f1_scale, w2 * self.f2_scale);
        for &i in &self.verts {
            let i = i as usize;
            let (a, b) = (g[i], g2[i]);
            g[i] = [k1 * a[0] + k2 * b[0], k1 * a[1] + k2 * b[1]];
        }
        self.scratch = g2;
        v
    }
}

struct StopWhenValid<'a> {
    inner: PaperObjective<'a>,
}

impl Objective for StopWhenValid<'_> {
    fn value(&mut self, x: &[[f64; 2]]) -> Option<f64> {
        self.inner.value(x)
    }
    fn gradient(&mut self, x: &[[f64; 2]], g: &mut [[f64; 2]]) -> f64 {
        self.inner.gradient(x, g)
    }
    fn done(&mut self, x: &[[f64; 2]]) -> bool {
        count_inverted(x, self.inner.tris) == 0
    }
}

/// The default step 2 (see the module docs); same arguments as
/// [`untangle_paper`].
pub fn untangle_local(
    init: &[[f64; 2]],
    x: &mut [[f64; 2]],
    tris: &[[u32; 3]],
    fixed: &[bool],
    opt: &UntangleOptions,
) -> UntangleReport {
    LocalUntangler::new(init, tris).attempt(x, fixed, opt, false)
}

/// What the default untangler derives from the initial mesh alone (target
/// matrices, areas, incidence), built once for all sub-steps of a motion.
pub(crate) struct LocalUntangler<'a> {
    tris: &'a [[u32; 3]],
    /// Inverse initial Jacobians, or `None` if an initial element is flat.
    m: Option<Vec<[[f64; 2]; 2]>>,
    /// 1 / (twice the initial signed area), per triangle.
    s: Vec<f64>,
    vt: Csr,
    nb: Csr,
    /// Mean initial edge length.
    len: f64,
}

impl<'a> LocalUntangler<'a> {
    /// Prepares the untangling of meshes with the triangles `tris` against
    /// the initial positions `init`.
    pub(crate) fn new(init: &[[f64; 2]], tris: &'a [[u32; 3]]) -> Self {
        let n = init.len();
        let s = tris
            .iter()
            .map(|t| {
                1.0 / area2(
                    init[t[0] as usize],
                    init[t[1] as usize],
                    init[t[2] as usize],
                )
            })
            .collect();
        let vt = vertex_triangles(n, tris);
        let nb = vertex_neighbors(n, tris, &vt);
        LocalUntangler {
            tris,
            m: inverses(init, tris),
            s,
            vt,
            nb,
            len: mean_edge(init, tris),
        }
    }

    /// [`untangle_local`] of `x` (same vertex count as `init`); with
    /// `give_up_on_growth`, stops after the first round if it left more
    /// inverted triangles than there were at the start, or after the
    /// second if it has not halved them (for callers with a fallback, such
    /// as the pipeline's sub-steps).
    pub(crate) fn attempt(
        &self,
        x: &mut [[f64; 2]],
        fixed: &[bool],
        opt: &UntangleOptions,
        give_up_on_growth: bool,
    ) -> UntangleReport {
        untangle_region(self, x, fixed, opt, give_up_on_growth)
    }
}

/// The rounds of [`LocalUntangler::attempt`].
fn untangle_region(
    u: &LocalUntangler<'_>,
    x: &mut [[f64; 2]],
    fixed: &[bool],
    opt: &UntangleOptions,
    give_up_on_growth: bool,
) -> UntangleReport {
    let tris = u.tris;
    let n = x.len();
    let start_inverted = count_inverted(x, tris);
    let Some(m) = u.m.as_ref() else {
        return UntangleReport {
            iterations: 0,
            inverted: start_inverted,
        };
    };
    let (s, vt, nb, len) = (&u.s, &u.vt, &u.nb, u.len);
    let mut iterations = 0;
    let mut in_region = vec![false; n];
    let mut tri_mark = vec![false; tris.len()];
    let mut rings = opt.rings.max(1);
    let mut last_inverted = usize::MAX;
    let mut rounds = 0;
    while iterations < opt.max_iterations {
        let inverted = count_inverted(x, tris);
        if inverted == 0 {
            break;
        }
        // A first round that leaves more inverted than it started with has
        // never led to success on the bench (the motion is too large for
        // one step): give the attempt up early when the caller can retry.
        if give_up_on_growth && iterations > 0 && inverted > start_inverted {
            break;
        }
        // Two rounds that have not halved the count: successful attempts
        // on the bench halve it in two (bar 70 → 10, cylinder 19 → 0,
        // particles 125 → 7), while the failing ones of the bar moved 95 %
        // of its gap (125 → 91, 132 → 75) grind on to the limit.
        if give_up_on_growth && rounds == 2 && 2 * inverted > start_inverted {
            break;
        }
        // Widen the region when a round made no progress.
        if inverted >= last_inverted {
            rings *= 2;
        }
        last_inverted = inverted;
        // Region: free vertices within `rings` rings of elements below the margin.
        in_region.fill(false);
        let mut frontier: Vec<u32> = Vec::new();
        for (t, &st) in tris.iter().zip(s) {
            let p = |k: usize| x[t[k] as usize];
            if st * area2(p(0), p(1), p(2)) < opt.beta || orient2d(p(0), p(1), p(2)) <= 0.0 {
                for &w in t {
                    if !in_region[w as usize] {
                        in_region[w as usize] = true;
                        frontier.push(w);
                    }
                }
            }
        }
        for _ in 0..rings {
            let mut next = Vec::new();
            for &v in &frontier {
                for &w in nb.row(v as usize) {
                    if !in_region[w as usize] {
                        in_region[w as usize] = true;
                        next.push(w);
                    }
                }
            }
            frontier = next;
        }
        let free: Vec<u32> = (0..n as u32)
            .filter(|&v| in_region[v as usize] && !fixed[v as usize])
            .collect();
        tri_mark.fill(false);
        for &v in &free {
            for &t in vt.row(v as usize) {
                tri_mark[t as usize] = true;
            }
        }
        let local: Vec<usize> = (0..tris.len()).filter(|&t| tri_mark[t]).collect();
        let lt: Vec<[u32; 3]> = local.iter().map(|&t| tris[t]).collect();
        let lm: Vec<[[f64; 2]; 2]> = local.iter().map(|&t| m[t]).collect();
        let mut obj = PaperObjective {
            tris: &lt,
            m: &lm,
            beta: opt.beta,
            c: opt.c,
            f1_scale: 1.0,
            f2_scale: 1.0 / (4.0 * opt.beta * opt.beta),
            verts: distinct_vertices(&lt),
            scratch: Vec::new(),
        };
        let (f1, _) = obj.parts(x, None);
        obj.f1_scale = if f1 > 0.0 { 1.0 / f1 } else { 1.0 };
        let nl = NlcgOptions {
            max_iterations: opt.round.min(opt.max_iterations - iterations),
            gtol: 0.0,
            max_step: 0.1 * len,
            rule: CgRule::PolakRibierePlus,
        };
        let mut stop = StopWhenValid { inner: obj };
        let r = nlcg(&mut stop, x, &free, &nl);
        iterations += r.iterations.max(1);
        rounds += 1;
        if rings > n {
            break;
        }
    }
    UntangleReport {
        iterations,
        inverted: count_inverted(x, tris),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fan around vertex 0 at the origin; returns (init, tangled, tris, fixed).
    type Fan = (Vec<[f64; 2]>, Vec<[f64; 2]>, Vec<[u32; 3]>, Vec<bool>);

    fn fan() -> Fan {
        let mut init = vec![[0.0, 0.0]];
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            init.push([a.cos(), a.sin()]);
        }
        let tris: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
        let mut x = init.clone();
        x[0] = [1.5, 0.3]; // outside the hexagon: tangled
        let mut fixed = vec![true; 7];
        fixed[0] = false;
        (init, x, tris, fixed)
    }

    #[test]
    fn both_optimizers_untangle_a_fan() {
        let (init, x0, tris, fixed) = fan();
        assert!(count_inverted(&x0, &tris) > 0);
        for paper in [false, true] {
            let mut x = x0.clone();
            let r = if paper {
                untangle_paper(&init, &mut x, &tris, &fixed, &UntangleOptions::default())
            } else {
                untangle_local(&init, &mut x, &tris, &fixed, &UntangleOptions::default())
            };
            assert_eq!(r.inverted, 0, "paper = {paper}");
            assert_eq!(count_inverted(&x, &tris), 0);
            assert_eq!(&x[1..], &x0[1..]);
        }
    }

    #[test]
    fn an_attempt_with_a_fallback_gives_up_when_two_rounds_do_not_halve() {
        // Every vertex fixed: nothing can move, the count stays. With a
        // fallback the attempt stops after its second round; without, it
        // widens its region until the whole mesh is in it.
        let (init, mut x0, tris, mut fixed) = fan();
        x0[0] = [0.0, 0.0];
        x0[1] = [-0.5, 0.2];
        fixed[0] = true;
        let before = count_inverted(&x0, &tris);
        assert!(before > 0);
        let u = LocalUntangler::new(&init, &tris);
        let opt = UntangleOptions {
            rings: 1,
            ..UntangleOptions::default()
        };
        let mut x = x0.clone();
        let quick = u.attempt(&mut x, &fixed, &opt, true);
        assert_eq!((quick.iterations, quick.inverted), (2, before));
        let mut x = x0.clone();
        let slow = u.attempt(&mut x, &fixed, &opt, false);
        assert_eq!(slow.inverted, before);
        assert!(slow.iterations > 2, "{slow:?}");
    }

    #[test]
    fn paper_gradient_matches_finite_differences() {
        let (init, mut x, tris, _) = fan();
        x[3] = [0.2, -0.4];
        let m = inverses(&init, &tris).unwrap();
        let mut obj = PaperObjective {
            tris: &tris,
            m: &m,
            beta: 0.05,
            c: 0.1,
            f1_scale: 0.3,
            f2_scale: 2.0,
            verts: distinct_vertices(&tris),
            scratch: Vec::new(),
        };
        let mut g = vec![[0.0; 2]; x.len()];
        obj.gradient(&x, &mut g);
        let h = 1e-6;
        for v in 0..x.len() {
            for k in 0..2 {
                let (mut u, mut l) = (x.clone(), x.clone());
                u[v][k] += h;
                l[v][k] -= h;
                let num = (obj.value(&u).unwrap() - obj.value(&l).unwrap()) / (2.0 * h);
                assert!(
                    (num - g[v][k]).abs() < 1e-5 * (1.0 + num.abs()),
                    "{v} {k}: {num} vs {}",
                    g[v][k]
                );
            }
        }
    }
}
