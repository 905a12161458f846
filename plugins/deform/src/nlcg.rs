//! Nonlinear conjugate gradients (Fletcher–Reeves, the paper's optimizer for
//! steps 2 and 4, or Polak–Ribière+) over the free vertices of a mesh, with a backtracking
//! Armijo line search whose trial points may be vetoed (step 4 rejects every
//! step that inverts or flattens a triangle).

/// What the optimizer sees: the objective and its gradient over all
/// positions (entries of fixed vertices are ignored).
pub trait Objective {
    /// Objective value, or `None` when the positions are not admissible.
    fn value(&mut self, x: &[[f64; 2]]) -> Option<f64>;
    /// Objective value and gradient into `g` (same length as `x`).
    fn gradient(&mut self, x: &[[f64; 2]], g: &mut [[f64; 2]]) -> f64;
    /// Called after each accepted iteration; `true` stops the run.
    fn done(&mut self, _x: &[[f64; 2]]) -> bool {
        false
    }
}

/// Settings of [`nlcg`].
#[derive(Clone, Copy, Debug)]
pub struct NlcgOptions {
    /// Iteration limit.
    pub max_iterations: usize,
    /// Stop when the gradient norm falls below this times its initial norm.
    pub gtol: f64,
    /// Longest first trial step, as a displacement of the fastest vertex.
    pub max_step: f64,
    /// How the next direction mixes in the previous one.
    pub rule: CgRule,
}

/// The conjugate-gradient update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CgRule {
    /// Fletcher–Reeves, `β = |g₊|² / |g|²` (the paper's).
    FletcherReeves,
    /// Polak–Ribière+, `β = max(0, g₊·(g₊ − g) / |g|²)`: restarts by itself
    /// when progress stalls, usually far fewer iterations.
    PolakRibierePlus,
}

/// Outcome of [`nlcg`].
#[derive(Clone, Copy, Debug, Default)]
pub struct NlcgReport {
    /// Accepted iterations.
    pub iterations: usize,
    /// Objective evaluations (values and gradients).
    pub evaluations: usize,
    /// Whether [`Objective::done`] stopped the run.
    pub stopped_by_callback: bool,
}

fn dot(a: &[[f64; 2]], b: &[[f64; 2]], free: &[u32]) -> f64 {
    free.iter()
        .map(|&v| {
            let (p, q) = (a[v as usize], b[v as usize]);
            p[0] * q[0] + p[1] * q[1]
        })
        .sum()
}

/// Minimizes `obj` over the vertices listed in `free`, starting from `x`
/// (updated in place; only accepted points are written).
pub fn nlcg(
    obj: &mut impl Objective,
    x: &mut [[f64; 2]],
    free: &[u32],
    opt: &NlcgOptions,
) -> NlcgReport {
    let n = x.len();
    let mut rep = NlcgReport::default();
    let mut g = vec![[0.0; 2]; n];
    let mut f = obj.gradient(x, &mut g);
    rep.evaluations += 1;
    let mut d = vec![[0.0; 2]; n];
    for &v in free {
        let v = v as usize;
        d[v] = [-g[v][0], -g[v][1]];
    }
    let mut gg = dot(&g, &g, free);
    let g0 = gg.sqrt();
    let mut trial = x.to_vec();
    let mut g_old = if opt.rule == CgRule::PolakRibierePlus {
        g.clone()
    } else {
        Vec::new()
    };
    let mut step = f64::NAN;
    if obj.done(x) {
        rep.stopped_by_callback = true;
        return rep;
    }
    while rep.iterations < opt.max_iterations && gg.sqrt() > opt.gtol * g0 && gg > 0.0 {
        let mut slope = dot(&g, &d, free);
        if slope >= 0.0 {
            // Not a descent direction: restart along the steepest descent.
            for &v in free {
                let v = v as usize;
                d[v] = [-g[v][0], -g[v][1]];
            }
            slope = -gg;
        }
        let dmax = free
            .iter()
            .map(|&v| d[v as usize][0].abs().max(d[v as usize][1].abs()))
            .fold(0.0f64, f64::max);
        if dmax == 0.0 {
            break;
        }
        let cap = opt.max_step / dmax;
        let mut t = if step.is_finite() {
            (2.0 * step).min(cap)
        } else {
            cap
        };
        let mut accepted = None;
        for _ in 0..40 {
            for &v in free {
                let v = v as usize;
                trial[v] = [x[v][0] + t * d[v][0], x[v][1] + t * d[v][1]];
            }
            rep.evaluations += 1;
            if let Some(ft) = obj.value(&trial) {
                if ft <= f + 1e-4 * t * slope {
                    accepted = Some(ft);
                    break;
                }
            }
            t *= 0.5;
        }
        if accepted.is_none() {
            break;
        }
        step = t;
        if opt.rule == CgRule::PolakRibierePlus {
            // Only free entries are read (the region may be a small part).
            for &v in free {
                g_old[v as usize] = g[v as usize];
            }
        }
        for &v in free {
            x[v as usize] = trial[v as usize];
        }
        rep.iterations += 1;
        f = obj.gradient(x, &mut g);
        rep.evaluations += 1;
        if obj.done(x) {
            rep.stopped_by_callback = true;
            break;
        }
        let gg_new = dot(&g, &g, free);
        let beta = match opt.rule {
            CgRule::FletcherReeves => gg_new / gg,
            CgRule::PolakRibierePlus => ((gg_new - dot(&g, &g_old, free)) / gg).max(0.0),
        };
        gg = gg_new;
        for &v in free {
            let v = v as usize;
            d[v] = [-g[v][0] + beta * d[v][0], -g[v][1] + beta * d[v][1]];
        }
    }
    rep
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Quadratic;
    impl Objective for Quadratic {
        fn value(&mut self, x: &[[f64; 2]]) -> Option<f64> {
            Some(
                x.iter()
                    .map(|p| 3.0 * p[0] * p[0] + 0.5 * p[1] * p[1])
                    .sum(),
            )
        }
        fn gradient(&mut self, x: &[[f64; 2]], g: &mut [[f64; 2]]) -> f64 {
            for (gi, p) in g.iter_mut().zip(x) {
                *gi = [6.0 * p[0], p[1]];
            }
            self.value(x).unwrap_or(0.0)
        }
    }

    #[test]
    fn minimizes_a_quadratic_and_keeps_fixed_entries() {
        let x = vec![[1.0, 2.0], [5.0, 5.0], [-1.0, 0.5]];
        let opt = NlcgOptions {
            max_iterations: 200,
            gtol: 1e-10,
            max_step: 1.0,
            rule: CgRule::FletcherReeves,
        };
        for rule in [CgRule::FletcherReeves, CgRule::PolakRibierePlus] {
            let mut x = x.clone();
            let r = nlcg(
                &mut Quadratic,
                &mut x,
                &[0, 2],
                &NlcgOptions { rule, ..opt },
            );
            assert!(r.iterations > 0);
            assert_eq!(x[1], [5.0, 5.0]);
            for v in [0, 2] {
                assert!(x[v][0].abs() < 1e-6 && x[v][1].abs() < 1e-6, "{x:?}");
            }
        }
    }
}
