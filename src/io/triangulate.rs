//! Triangulation of one polygon (an OBJ face with more than three corners).
//!
//! The polygon is projected onto the coordinate plane most orthogonal to its Newell
//! normal (dropping a coordinate is exact, so the exact 2D predicates apply to the
//! projection), oriented counter-clockwise there. A strictly convex polygon (every turn
//! strictly left by `orient2d`, winding once) is fanned from its first corner; any other
//! is ear-clipped, an ear being a strictly convex corner whose triangle contains no other
//! corner (inside or on its boundary). A polygon without an ear (self-intersecting or
//! flat) is refused.

use crate::geom::orient2d;

/// Triangles (indices into `pts`) covering the polygon `pts`, or why it cannot be done.
pub(crate) fn triangulate(pts: &[[f64; 3]]) -> Result<Vec<[usize; 3]>, &'static str> {
    let n = pts.len();
    if n < 3 {
        return Err("a face needs at least 3 vertices");
    }
    if n == 3 {
        return Ok(vec![[0, 1, 2]]);
    }
    // Newell normal: robust for non-planar and non-convex polygons.
    let mut nrm = [0.0f64; 3];
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
        nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
        nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let axis = (0..3)
        .max_by(|&i, &j| nrm[i].abs().total_cmp(&nrm[j].abs()))
        .unwrap_or(2);
    if nrm[axis] == 0.0 || !nrm[axis].is_finite() {
        return Err("the polygon has no area");
    }
    // Keep (u, v) right-handed around the normal, so the projection is counter-clockwise.
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let flip = nrm[axis] < 0.0;
    let p: Vec<[f64; 2]> = pts
        .iter()
        .map(|q| if flip { [q[v], q[u]] } else { [q[u], q[v]] })
        .collect();
    // A simple polygon turns exactly once; a pentagram twice, a figure eight not at all.
    // (The turning count is far from any rounding boundary, so floating point is safe.)
    let mut turning = 0.0;
    for i in 0..n {
        let (a, b, c) = (p[i], p[(i + 1) % n], p[(i + 2) % n]);
        let (d1, d2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        turning += (d1[0] * d2[1] - d1[1] * d2[0]).atan2(d1[0] * d2[0] + d1[1] * d2[1]);
    }
    if (turning / std::f64::consts::TAU).round() != 1.0 {
        return Err("the polygon is self-intersecting");
    }
    let strictly_convex = (0..n).all(|i| orient2d(p[i], p[(i + 1) % n], p[(i + 2) % n]) > 0.0);
    if strictly_convex {
        return Ok((1..n - 1).map(|i| [0, i, i + 1]).collect());
    }
    ear_clip(&p)
}

fn ear_clip(p: &[[f64; 2]]) -> Result<Vec<[usize; 3]>, &'static str> {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    let mut out = Vec::with_capacity(p.len() - 2);
    while idx.len() > 3 {
        let m = idx.len();
        let ear = (0..m).find(|&k| {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            orient2d(p[a], p[b], p[c]) > 0.0
                && idx.iter().all(|&q| {
                    q == a
                        || q == b
                        || q == c
                        || p[q] == p[a]
                        || p[q] == p[b]
                        || p[q] == p[c]
                        || !(orient2d(p[a], p[b], p[q]) >= 0.0
                            && orient2d(p[b], p[c], p[q]) >= 0.0
                            && orient2d(p[c], p[a], p[q]) >= 0.0)
                })
        });
        let Some(k) = ear else {
            return Err(
                "the polygon is self-intersecting or degenerate and cannot be triangulated",
            );
        };
        out.push([idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]]);
        idx.remove(k);
    }
    if orient2d(p[idx[0]], p[idx[1]], p[idx[2]]) <= 0.0 {
        return Err("the polygon is self-intersecting or degenerate and cannot be triangulated");
    }
    out.push([idx[0], idx[1], idx[2]]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(pts: &[[f64; 3]], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                let (a, b, c) = (pts[t[0]], pts[t[1]], pts[t[2]]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum()
    }

    #[test]
    fn convex_quad_is_fanned() {
        let q = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(triangulate(&q).unwrap(), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn concave_polygon_is_ear_clipped_with_positive_triangles() {
        // An L shape whose fan from corner 0 would leave the polygon.
        let l = [
            [1.0, 1.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
        ];
        let t = triangulate(&l).unwrap();
        assert_eq!(t.len(), 3);
        for tri in &t {
            let p = |k: usize| [l[tri[k]][0], l[tri[k]][1]];
            assert!(orient2d(p(0), p(1), p(2)) > 0.0, "{tri:?}");
        }
        // Shoelace area of the L: 2.5, covered exactly once by positive triangles.
        assert!((area(&l, &t) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn clockwise_and_tilted_polygons() {
        let cw = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ];
        assert_eq!(triangulate(&cw).unwrap().len(), 2);
        let tilted = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 0.0],
        ];
        assert_eq!(triangulate(&tilted).unwrap(), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn pentagram_and_flat_polygons_are_not_fanned() {
        let star: Vec<[f64; 3]> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k * 2 % 5) / 5.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        assert!(triangulate(&star).is_err());
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ];
        assert!(triangulate(&flat).is_err());
    }
}
