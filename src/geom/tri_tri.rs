//! Exact triangle–triangle intersection in 3D, from `orient3d` and `orient2d`.
//!
//! Triangles are closed sets: touching at a point counts. The test rests on
//! one fact: two convex sets meet beyond a common point only if an extreme
//! point of their intersection lies on an edge of one of them, so
//! "the triangles meet" reduces to "some edge of one meets the other", and
//! every such segment test is a few exact sign decisions. Coplanar cases are
//! decided in an axis-aligned projection that is exactly one-to-one on the
//! plane (the one where the triangle keeps a non-zero orient2d).
//!
//! Triangles given by vertex indices may share corners; [`faces_intersect`]
//! then asks whether they meet *beyond* the shared vertex or edge, which is
//! what a self-intersection is on a mesh.
//!
//! Triangles with exactly collinear corners are outside the contract (repair
//! removes them first); [`faces_intersect`] reports them as not intersecting.

use super::predicates::{orient2d, orient3d};

type P3 = [f64; 3];

/// The sign of an exact determinant: -1, 0 or 1.
#[inline]
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// `p` without coordinate `axis`.
#[inline]
fn drop_axis(p: P3, axis: usize) -> [f64; 2] {
    match axis {
        0 => [p[1], p[2]],
        1 => [p[0], p[2]],
        _ => [p[0], p[1]],
    }
}

/// An axis whose removal keeps `a, b, c` a proper triangle (so the
/// projection is one-to-one on its plane); `None` when they are collinear.
fn projection_axis(a: P3, b: P3, c: P3) -> Option<usize> {
    (0..3)
        .rev()
        .find(|&k| orient2d(drop_axis(a, k), drop_axis(b, k), drop_axis(c, k)) != 0.0)
}

/// True when `a, b, c` are exactly collinear (a degenerate triangle).
pub fn is_degenerate(t: [P3; 3]) -> bool {
    projection_axis(t[0], t[1], t[2]).is_none()
}

/// Closed 2D segments `[a, b]` and `[c, d]` meet (exactly).
pub fn segments_meet_2d(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (o1, o2) = (sign(orient2d(a, b, c)), sign(orient2d(a, b, d)));
    let (o3, o4) = (sign(orient2d(c, d, a)), sign(orient2d(c, d, b)));
    if o1 * o2 < 0 && o3 * o4 < 0 {
        return true;
    }
    // Touching or collinear: an endpoint on the other segment.
    let within = |p: [f64; 2], q: [f64; 2], x: [f64; 2]| {
        (0..2).all(|k| p[k].min(q[k]) <= x[k] && x[k] <= p[k].max(q[k]))
    };
    (o1 == 0 && within(a, b, c))
        || (o2 == 0 && within(a, b, d))
        || (o3 == 0 && within(c, d, a))
        || (o4 == 0 && within(c, d, b))
}

/// `x` lies in the closed proper 2D triangle `t`.
fn inside_2d(t: [[f64; 2]; 3], x: [f64; 2]) -> bool {
    let s = [
        sign(orient2d(t[0], t[1], x)),
        sign(orient2d(t[1], t[2], x)),
        sign(orient2d(t[2], t[0], x)),
    ];
    s.iter().all(|&v| v >= 0) || s.iter().all(|&v| v <= 0)
}

/// Closed segment `[a, b]` meets the closed proper 2D triangle `t`.
fn segment_meets_triangle_2d(a: [f64; 2], b: [f64; 2], t: [[f64; 2]; 3]) -> bool {
    inside_2d(t, a) || (0..3).any(|k| segments_meet_2d(a, b, t[k], t[(k + 1) % 3]))
}

/// Closed segment `[a, b]` meets the closed proper triangle `t` (3D).
pub fn segment_meets_triangle(a: P3, b: P3, t: [P3; 3]) -> bool {
    let Some(axis) = projection_axis(t[0], t[1], t[2]) else {
        return false;
    };
    let (sa, sb) = (
        sign(orient3d(t[0], t[1], t[2], a)),
        sign(orient3d(t[0], t[1], t[2], b)),
    );
    if sa * sb > 0 {
        return false;
    }
    if sa == 0 && sb == 0 {
        let q = t.map(|p| drop_axis(p, axis));
        return segment_meets_triangle_2d(drop_axis(a, axis), drop_axis(b, axis), q);
    }
    // The segment crosses the plane at one point; it is in the triangle when
    // the line sees the three edges turning the same way (zero = on an edge).
    let s = [
        sign(orient3d(a, b, t[0], t[1])),
        sign(orient3d(a, b, t[1], t[2])),
        sign(orient3d(a, b, t[2], t[0])),
    ];
    s.iter().all(|&v| v >= 0) || s.iter().all(|&v| v <= 0)
}

/// The closed proper triangles `t` and `u` (3D) have a common point.
pub fn triangles_meet(t: [P3; 3], u: [P3; 3]) -> bool {
    // Cheap rejection: `u` strictly on one side of `t`'s plane, or back.
    let side = |t: &[P3; 3], u: &[P3; 3]| {
        let s = u.map(|p| sign(orient3d(t[0], t[1], t[2], p)));
        s.iter().all(|&v| v > 0) || s.iter().all(|&v| v < 0)
    };
    if side(&t, &u) || side(&u, &t) {
        return false;
    }
    (0..3).any(|k| segment_meets_triangle(t[k], t[(k + 1) % 3], u))
        || (0..3).any(|k| segment_meets_triangle(u[k], u[(k + 1) % 3], t))
}

/// The ray from corner `a` of the proper triangle `(a, d, e)` towards `b`
/// enters the triangle: `b` is in its plane and in the closed wedge at `a`.
fn enters_wedge(a: P3, d: P3, e: P3, b: P3) -> bool {
    if orient3d(a, d, e, b) != 0.0 {
        return false;
    }
    let Some(axis) = projection_axis(a, d, e) else {
        return false;
    };
    let [a2, d2, e2, b2] = [a, d, e, b].map(|p| drop_axis(p, axis));
    let o = sign(orient2d(a2, d2, e2));
    o * sign(orient2d(a2, d2, b2)) >= 0 && o * sign(orient2d(a2, b2, e2)) >= 0
}

/// Triangles `t` and `u` of `positions` (vertex indices) intersect other
/// than in the vertices and edge they share.
///
/// - No shared index: any common point counts, touching included.
/// - One shared vertex: they intersect when they have another common point.
/// - A shared edge: only when they overlap, i.e. are coplanar and on the
///   same side of the edge.
/// - The same three vertices: always (the faces coincide).
///
/// Triangles with collinear corners never count (see the module notes).
/// Indices must be in range.
pub fn faces_intersect(positions: &[P3], t: [u32; 3], u: [u32; 3]) -> bool {
    let p = |v: u32| positions[v as usize];
    if is_degenerate(t.map(p)) || is_degenerate(u.map(p)) {
        return false;
    }
    proper_faces_intersect(positions, t, u)
}

/// [`faces_intersect`] for triangles already known to be proper (not
/// degenerate), which a search over many pairs checks once per triangle.
pub fn proper_faces_intersect(positions: &[P3], t: [u32; 3], u: [u32; 3]) -> bool {
    let p = |v: u32| positions[v as usize];
    let (tp, up) = (t.map(p), u.map(p));
    // Corners of t found in u, as (corner of t, corner of u).
    let mut shared = [(0usize, 0usize); 3];
    let mut n = 0;
    for (i, &a) in t.iter().enumerate() {
        if let Some(j) = u.iter().position(|&b| b == a) {
            shared[n] = (i, j);
            n += 1;
        }
    }
    match n {
        0 => triangles_meet(tp, up),
        1 => {
            let (i, j) = shared[0];
            let (a, b, c) = (tp[i], tp[(i + 1) % 3], tp[(i + 2) % 3]);
            let (d, e) = (up[(j + 1) % 3], up[(j + 2) % 3]);
            // The usual case on a surface: one triangle's free corners lie
            // strictly on one side of the other's plane, so the two meet only at `a`.
            let apart = |x: &[P3; 3], q: P3, r: P3| {
                sign(orient3d(x[0], x[1], x[2], q)) * sign(orient3d(x[0], x[1], x[2], r)) > 0
            };
            if apart(&tp, d, e) || apart(&up, b, c) {
                return false;
            }
            segment_meets_triangle(b, c, up)
                || segment_meets_triangle(d, e, tp)
                || enters_wedge(a, d, e, b)
                || enters_wedge(a, d, e, c)
                || enters_wedge(a, b, c, d)
                || enters_wedge(a, b, c, e)
        }
        2 => {
            // The third corners, each off the shared edge.
            let c = tp[3 - shared[0].0 - shared[1].0];
            let d = up[3 - shared[0].1 - shared[1].1];
            let (a, b) = (tp[shared[0].0], tp[shared[1].0]);
            if orient3d(a, b, c, d) != 0.0 {
                return false;
            }
            let Some(axis) = projection_axis(a, b, c) else {
                return false;
            };
            let [a2, b2, c2, d2] = [a, b, c, d].map(|q| drop_axis(q, axis));
            sign(orient2d(a2, b2, c2)) == sign(orient2d(a2, b2, d2))
        }
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [P3; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn crossing_touching_and_apart() {
        // A vertical triangle piercing T.
        let u = [[0.2, 0.2, -1.0], [0.2, 0.2, 1.0], [0.3, 0.25, 1.0]];
        assert!(triangles_meet(T, u));
        // Touching T at its corner (1, 0, 0) only.
        let u = [[1.0, 0.0, 0.0], [2.0, 0.0, 1.0], [2.0, 1.0, 1.0]];
        assert!(triangles_meet(T, u));
        // Shifted off by the smallest step in x: apart.
        let x = 1.0f64 + f64::EPSILON;
        let u = [[x, 0.0, 0.0], [2.0, 0.0, 1.0], [2.0, 1.0, 1.0]];
        assert!(!triangles_meet(T, u));
        // Above the plane.
        let u = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 2.0]];
        assert!(!triangles_meet(T, u));
    }

    #[test]
    fn coplanar_overlap_and_separation() {
        let u = [[0.4, 0.4, 0.0], [1.0, 1.0, 0.0], [0.0, 2.0, 0.0]];
        assert!(triangles_meet(T, u));
        let u = [[0.6, 0.6, 0.0], [1.0, 1.0, 0.0], [0.0, 2.0, 0.0]];
        assert!(!triangles_meet(T, u));
        // Coplanar in a vertical plane (the projection must drop x or y).
        let v = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let w = [[0.0, 0.2, 0.2], [0.0, 2.0, 2.0], [0.0, 0.1, 3.0]];
        assert!(triangles_meet(v, w));
    }

    #[test]
    fn shared_vertex_and_edge_cases() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.3, 0.3, 0.0],
            [0.0, 0.0, 1.0],
            [-1.0, 0.0, 0.0],
            [0.5, 0.2, 1.0],
            [0.5, 0.9, 0.0],
        ];
        // Shared edge 0-1: opposite sides, apart; folded flat onto each other, overlap.
        assert!(!faces_intersect(&p, [0, 1, 2], [1, 0, 3]));
        assert!(faces_intersect(&p, [0, 1, 2], [1, 0, 4]));
        // Shared edge, different planes: only the edge.
        assert!(!faces_intersect(&p, [0, 1, 2], [1, 0, 5]));
        // Shared vertex 0: a vertical triangle reaching away from T only touches it.
        assert!(!faces_intersect(&p, [0, 1, 2], [0, 5, 6]));
        // Shared vertex 0, the other triangle dips through T.
        let mut q = p.to_vec();
        q.push([0.4, 0.4, -1.0]);
        assert!(faces_intersect(&q, [0, 1, 2], [0, 7, 9]));
        // Shared vertex, coplanar, one inside the other's wedge.
        assert!(faces_intersect(&p, [0, 1, 2], [0, 4, 8]));
        // Same vertices: coincident.
        assert!(faces_intersect(&p, [0, 1, 2], [2, 1, 0]));
    }
}
