//! Triangle measures and the inverse-mean-ratio (IMR) quality statistics.
//!
//! IMR of a triangle `a, b, c`: with `C = [b−a, c−a]` and the equilateral
//! reference `W = [[1, ½], [0, √3/2]]`, `q = ‖C W⁻¹‖²_F / (2 |det(C W⁻¹)|)`,
//! which equals the sum of squared edge lengths over `4√3 |area|`. `q = 1`
//! for an equilateral triangle and grows without bound as it degenerates.

use super::predicates::orient2d;
use serde::{Deserialize, Serialize};

/// Cap applied to |IMR| before statistics are taken, as in the paper's tables
/// (a flat triangle has infinite IMR).
pub const IMR_CAP: f64 = 1e6;

/// Signed area of `a, b, c` (positive counter-clockwise); floating point, for
/// measures only. Use [`orient2d`] for decisions.
#[inline]
pub fn signed_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
}

/// Interior angle at `b` of the corner `a, b, c`, in radians (0 for a
/// degenerate corner).
#[inline]
pub fn angle_at(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let u = [a[0] - b[0], a[1] - b[1]];
    let v = [c[0] - b[0], c[1] - b[1]];
    let cross = u[0] * v[1] - u[1] * v[0];
    let dot = u[0] * v[0] + u[1] * v[1];
    cross.abs().atan2(dot)
}

/// Inverse mean ratio of a triangle, always ≥ 1 (or infinite when flat).
#[inline]
pub fn imr(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    imr_signed(a, b, c).abs()
}

/// Inverse mean ratio with the sign of the triangle's exact orientation:
/// negative for an inverted triangle, `−∞` for an exactly flat one (flat
/// counts as inverted: it has no positive area).
#[inline]
pub fn imr_signed(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let l2 = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
    let sum = l2(a, b) + l2(b, c) + l2(c, a);
    let o = orient2d(a, b, c);
    if o == 0.0 {
        return f64::NEG_INFINITY;
    }
    let area = signed_area(a, b, c).abs();
    // The floating area can round to zero although the exact sign is not.
    let q = if area > 0.0 {
        sum / (4.0 * 3f64.sqrt() * area)
    } else {
        f64::INFINITY
    };
    if o > 0.0 {
        q
    } else {
        -q
    }
}

/// Whole-mesh quality: the figures of the paper's tables.
///
/// `min`, `avg`, `rms`, `max`, `std` are taken over all triangles of |IMR|
/// capped at [`IMR_CAP`] (inverted triangles included with their absolute
/// value); `inverted` counts triangles whose exact orientation is not
/// strictly counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct QualityStats {
    /// Smallest capped |IMR|.
    pub min: f64,
    /// Mean capped |IMR|.
    pub avg: f64,
    /// Root mean square of capped |IMR|.
    pub rms: f64,
    /// Largest capped |IMR|.
    pub max: f64,
    /// Population standard deviation of capped |IMR|.
    pub std: f64,
    /// Triangles with signed area ≤ 0 (exact).
    pub inverted: usize,
}

impl QualityStats {
    /// Statistics of the triangles `faces` over `positions`.
    ///
    /// An empty face list gives all-zero statistics.
    pub fn of(positions: &[[f64; 2]], faces: &[[u32; 3]]) -> Self {
        Self::from_triangles(faces.iter().map(|f| {
            [
                positions[f[0] as usize],
                positions[f[1] as usize],
                positions[f[2] as usize],
            ]
        }))
    }

    /// Statistics of an iterator of triangles.
    pub fn from_triangles(tris: impl IntoIterator<Item = [[f64; 2]; 3]>) -> Self {
        let mut n = 0usize;
        let (mut min, mut max, mut sum, mut sum2) = (f64::INFINITY, 0.0f64, 0.0, 0.0);
        let mut inverted = 0;
        for [a, b, c] in tris {
            let q = imr_signed(a, b, c);
            inverted += usize::from(q <= 0.0);
            let q = q.abs().min(IMR_CAP);
            n += 1;
            min = min.min(q);
            max = max.max(q);
            sum += q;
            sum2 += q * q;
        }
        if n == 0 {
            return QualityStats {
                min: 0.0,
                avg: 0.0,
                rms: 0.0,
                max: 0.0,
                std: 0.0,
                inverted: 0,
            };
        }
        let nf = n as f64;
        let avg = sum / nf;
        let rms = (sum2 / nf).sqrt();
        let std = (sum2 / nf - avg * avg).max(0.0).sqrt();
        QualityStats {
            min,
            avg,
            rms,
            max,
            std,
            inverted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilateral_is_one() {
        let h = 3f64.sqrt() / 2.0;
        let q = imr([0.0, 0.0], [1.0, 0.0], [0.5, h]);
        assert!((q - 1.0).abs() < 1e-12, "{q}");
        // Matrix form of the definition, as a cross-check of the closed form.
        let (a, b, c) = ([0.3, -0.2], [2.0, 0.1], [0.7, 1.9]);
        let cm = [[b[0] - a[0], c[0] - a[0]], [b[1] - a[1], c[1] - a[1]]];
        // W^-1 = [[1, -1/sqrt3], [0, 2/sqrt3]]
        let s = 3f64.sqrt();
        let winv = [[1.0, -1.0 / s], [0.0, 2.0 / s]];
        let mut t = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                t[i][j] = cm[i][0] * winv[0][j] + cm[i][1] * winv[1][j];
            }
        }
        let fro: f64 = t.iter().flatten().map(|x| x * x).sum();
        let det = t[0][0] * t[1][1] - t[0][1] * t[1][0];
        let q_matrix = fro / (2.0 * det.abs());
        assert!((imr(a, b, c) - q_matrix).abs() < 1e-12);
    }

    #[test]
    fn inverted_is_negative_and_counted() {
        let q = imr_signed([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]);
        assert!(q < -1.0);
        let s = QualityStats::of(
            &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 0.0]],
            &[[0, 1, 2], [0, 2, 1], [0, 1, 3]],
        );
        assert_eq!(s.inverted, 2); // one clockwise, one flat
        assert_eq!(s.max, IMR_CAP);
    }

    #[test]
    fn angles_sum_to_pi() {
        let (a, b, c) = ([0.0, 0.0], [3.0, 0.1], [1.0, 2.0]);
        let s = angle_at(c, a, b) + angle_at(a, b, c) + angle_at(b, c, a);
        assert!((s - std::f64::consts::PI).abs() < 1e-12);
    }
}
