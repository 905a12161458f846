//! Per-triangle objective kernels with analytic derivatives: the inverse
//! mean ratio (step 4) and the target-matrix shape and untangle-beta
//! metrics (step 2).

/// `4√3`: IMR = (sum of squared edge lengths) / (4√3 · area).
pub const IMR_K: f64 = 6.928_203_230_275_509;

/// Twice the signed area of `a, b, c` (floating point; for measures).
#[inline]
pub fn area2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// IMR of the triangle `x, p, q` (counter-clockwise) and its gradient and
/// Hessian with respect to `x` alone (the others held fixed). `None` when
/// the floating-point area is not positive.
#[inline]
pub fn imr_vertex(x: [f64; 2], p: [f64; 2], q: [f64; 2]) -> Option<(f64, [f64; 2], [[f64; 2]; 2])> {
    let a = 0.5 * area2(x, p, q);
    if a.is_nan() || a <= 0.0 {
        return None;
    }
    let d = |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2);
    let s = d(x, p) + d(p, q) + d(q, x);
    // ∇S = 2(x − p) + 2(x − q), ∇²S = 4I; ∇A = ½ (p_y − q_y, q_x − p_x), ∇²A = 0.
    let gs = [
        2.0 * (2.0 * x[0] - p[0] - q[0]),
        2.0 * (2.0 * x[1] - p[1] - q[1]),
    ];
    let ga = [0.5 * (p[1] - q[1]), 0.5 * (q[0] - p[0])];
    let ka = IMR_K * a;
    let v = s / ka;
    // One division: the hot loop of the smoother calls this per triangle.
    let r = 1.0 / ka;
    // ∇q = (∇S − q K ∇A) / (K A)
    let g = [
        (gs[0] - v * IMR_K * ga[0]) * r,
        (gs[1] - v * IMR_K * ga[1]) * r,
    ];
    // ∇²q = [4I − K(∇S ∇Aᵀ + ∇A ∇Sᵀ)/(K A) · ... ] written via ∇q:
    // ∇²q = (4I − K(∇q ∇Aᵀ + ∇A ∇qᵀ)) / (K A), symmetric.
    let h00 = (4.0 - 2.0 * IMR_K * g[0] * ga[0]) * r;
    let h11 = (4.0 - 2.0 * IMR_K * g[1] * ga[1]) * r;
    let h01 = -IMR_K * (g[0] * ga[1] + ga[0] * g[1]) * r;
    Some((v, g, [[h00, h01], [h01, h11]]))
}

/// IMR of `a, b, c` and its gradient with respect to each vertex. `None`
/// when the floating-point area is not positive.
#[inline]
pub fn imr_grad(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<(f64, [[f64; 2]; 3])> {
    let ar = 0.5 * area2(a, b, c);
    if ar.is_nan() || ar <= 0.0 {
        return None;
    }
    let d = |u: [f64; 2], v: [f64; 2]| (u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2);
    let s = d(a, b) + d(b, c) + d(c, a);
    let ka = IMR_K * ar;
    let v = s / ka;
    let pts = [a, b, c];
    let mut g = [[0.0; 2]; 3];
    for i in 0..3 {
        let (x, p, q) = (pts[i], pts[(i + 1) % 3], pts[(i + 2) % 3]);
        let gs = [
            2.0 * (2.0 * x[0] - p[0] - q[0]),
            2.0 * (2.0 * x[1] - p[1] - q[1]),
        ];
        let ga = [0.5 * (p[1] - q[1]), 0.5 * (q[0] - p[0])];
        g[i] = [
            (gs[0] - v * IMR_K * ga[0]) / ka,
            (gs[1] - v * IMR_K * ga[1]) / ka,
        ];
    }
    Some((v, g))
}

/// Inverse of the initial Jacobian `A_init = [b − a, c − a]` of a triangle,
/// row-major, or `None` when it is singular.
#[inline]
pub fn jacobian_inverse(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<[[f64; 2]; 2]> {
    let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // A = [[e1x, e2x], [e1y, e2y]]
    Some([[e2[1] / det, -e2[0] / det], [-e1[1] / det, e1[0] / det]])
}

/// `T = A_def · M` with `M` the initial Jacobian inverse, row-major.
#[inline]
pub fn target_matrix(a: [f64; 2], b: [f64; 2], c: [f64; 2], m: &[[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let ad = [[b[0] - a[0], c[0] - a[0]], [b[1] - a[1], c[1] - a[1]]];
    let mut t = [[0.0; 2]; 2];
    for r in 0..2 {
        for j in 0..2 {
            t[r][j] = ad[r][0] * m[0][j] + ad[r][1] * m[1][j];
        }
    }
    t
}

/// Gradients with respect to `a, b, c` of a function of `T` whose
/// derivative is `G = ∂φ/∂T`.
#[inline]
pub fn chain_t(gt: &[[f64; 2]; 2], m: &[[f64; 2]; 2]) -> [[f64; 2]; 3] {
    // ∂T_rj/∂b_r = M_0j, ∂T_rj/∂c_r = M_1j, ∂T_rj/∂a_r = −(M_0j + M_1j).
    let mut gb = [0.0; 2];
    let mut gc = [0.0; 2];
    for r in 0..2 {
        gb[r] = gt[r][0] * m[0][0] + gt[r][1] * m[0][1];
        gc[r] = gt[r][0] * m[1][0] + gt[r][1] * m[1][1];
    }
    [[-gb[0] - gc[0], -gb[1] - gc[1]], gb, gc]
}

/// TMP shape metric `‖T − adj(T)ᵀ‖²_F = 2((t00 − t11)² + (t01 + t10)²)` and
/// `∂/∂T`. Zero exactly when `T` is an orientation-preserving similarity.
#[inline]
pub fn shape_metric(t: &[[f64; 2]; 2]) -> (f64, [[f64; 2]; 2]) {
    let u = t[0][0] - t[1][1];
    let w = t[0][1] + t[1][0];
    (
        2.0 * (u * u + w * w),
        [[4.0 * u, 4.0 * w], [4.0 * w, -4.0 * u]],
    )
}

/// Untangle-beta metric `|V − β| − (V − β) = 2 max(0, β − V)` on the
/// dimensionless area `V = det T` (deformed over initial area) and
/// `∂/∂T`.
#[inline]
pub fn untangle_metric(t: &[[f64; 2]; 2], beta: f64) -> (f64, [[f64; 2]; 2]) {
    let det = t[0][0] * t[1][1] - t[0][1] * t[1][0];
    if det >= beta {
        return (0.0, [[0.0; 2]; 2]);
    }
    // ∂q/∂T = −2 ∂det/∂T = −2 [[t11, −t10], [−t01, t00]]
    (
        2.0 * (beta - det),
        [
            [-2.0 * t[1][1], 2.0 * t[1][0]],
            [2.0 * t[0][1], -2.0 * t[0][0]],
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd<F: Fn([[f64; 2]; 3]) -> f64>(f: F, p: [[f64; 2]; 3]) -> [[f64; 2]; 3] {
        let h = 1e-6;
        let mut g = [[0.0; 2]; 3];
        for i in 0..3 {
            for k in 0..2 {
                let (mut u, mut l) = (p, p);
                u[i][k] += h;
                l[i][k] -= h;
                g[i][k] = (f(u) - f(l)) / (2.0 * h);
            }
        }
        g
    }

    fn close(a: [[f64; 2]; 3], b: [[f64; 2]; 3], tol: f64) {
        for i in 0..3 {
            for k in 0..2 {
                let scale = 1.0 + a[i][k].abs().max(b[i][k].abs());
                assert!((a[i][k] - b[i][k]).abs() < tol * scale, "{a:?} vs {b:?}");
            }
        }
    }

    const P: [[f64; 2]; 3] = [[0.1, 0.2], [1.3, -0.1], [0.4, 0.9]];
    const INIT: [[f64; 2]; 3] = [[0.0, 0.0], [1.0, 0.1], [0.2, 1.1]];

    #[test]
    fn imr_gradients_match_finite_differences() {
        let (_, g) = imr_grad(P[0], P[1], P[2]).unwrap();
        let num = fd(|p| imr_grad(p[0], p[1], p[2]).unwrap().0, P);
        close(g, num, 1e-6);
        // Per-vertex gradient and Hessian.
        let (v, gv, h) = imr_vertex(P[1], P[2], P[0]).unwrap();
        assert!((v - imr_grad(P[0], P[1], P[2]).unwrap().0).abs() < 1e-12);
        assert!((gv[0] - g[1][0]).abs() < 1e-12 && (gv[1] - g[1][1]).abs() < 1e-12);
        let e = 1e-6;
        for k in 0..2 {
            let mut u = P[1];
            let mut l = P[1];
            u[k] += e;
            l[k] -= e;
            let gu = imr_vertex(u, P[2], P[0]).unwrap().1;
            let gl = imr_vertex(l, P[2], P[0]).unwrap().1;
            for i in 0..2 {
                let num = (gu[i] - gl[i]) / (2.0 * e);
                assert!((h[i][k] - num).abs() < 1e-5 * (1.0 + num.abs()), "{h:?}");
            }
        }
    }

    #[test]
    fn tmp_gradients_match_finite_differences() {
        let m = jacobian_inverse(INIT[0], INIT[1], INIT[2]).unwrap();
        // T of the initial triangle itself is the identity.
        let t = target_matrix(INIT[0], INIT[1], INIT[2], &m);
        assert!((t[0][0] - 1.0).abs() < 1e-12 && t[0][1].abs() < 1e-12);
        assert!(shape_metric(&t).0.abs() < 1e-20);
        for beta in [0.05, 2.0] {
            let f = |p: [[f64; 2]; 3]| {
                let t = target_matrix(p[0], p[1], p[2], &m);
                shape_metric(&t).0.powi(2) + untangle_metric(&t, beta).0.powi(2)
            };
            let t = target_matrix(P[0], P[1], P[2], &m);
            let (qs, gs) = shape_metric(&t);
            let (qu, gu) = untangle_metric(&t, beta);
            let mut gt = [[0.0; 2]; 2];
            for r in 0..2 {
                for c in 0..2 {
                    gt[r][c] = 2.0 * qs * gs[r][c] + 2.0 * qu * gu[r][c];
                }
            }
            close(chain_t(&gt, &m), fd(f, P), 1e-6);
        }
        // An inverted triangle has a positive untangle metric.
        let t = target_matrix(P[0], P[2], P[1], &m);
        assert!(untangle_metric(&t, 0.05).0 > 0.1);
    }
}
