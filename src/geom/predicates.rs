//! Exact geometric predicates (adaptive-precision, after Shewchuk) from `robust`.
//!
//! The returned `f64` has the exact sign of the determinant; its magnitude is
//! only an approximation and must not be used for anything but the sign.

use robust::{Coord, Coord3D};

/// The exact orientation of three points in the plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Orientation {
    /// The points turn left (positive signed area).
    CounterClockwise,
    /// The points turn right (negative signed area).
    Clockwise,
    /// The points are exactly collinear (or coincide).
    Collinear,
}

impl Orientation {
    /// Exact orientation of `a, b, c`.
    #[inline]
    pub fn of(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Self {
        let d = orient2d(a, b, c);
        if d > 0.0 {
            Orientation::CounterClockwise
        } else if d < 0.0 {
            Orientation::Clockwise
        } else {
            Orientation::Collinear
        }
    }

    /// True for a strictly counter-clockwise (positively oriented) triple.
    #[inline]
    pub fn is_ccw(self) -> bool {
        self == Orientation::CounterClockwise
    }
}

#[inline]
fn c2(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Exact sign of twice the signed area of `a, b, c`: positive when they turn left.
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// Exact in-circle test: positive when `d` lies strictly inside the circle
/// through `a, b, c` (given counter-clockwise), negative outside, zero on it.
#[inline]
pub fn incircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    robust::incircle(c2(a), c2(b), c2(c), c2(d))
}

/// Exact 3D orientation: positive when `d` lies below the plane through
/// `a, b, c` (counter-clockwise seen from above), as in Shewchuk's convention.
#[inline]
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let k = |p: [f64; 3]| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    robust::orient3d(k(a), k(b), k(c), k(d))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_signs() {
        assert!(Orientation::of([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]).is_ccw());
        assert_eq!(
            Orientation::of([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]),
            Orientation::Clockwise
        );
        // Nearly collinear points that naive arithmetic gets wrong.
        let a = [0.5, 0.5];
        let b = [12.0, 12.0];
        let c = [24.0, 24.0];
        assert_eq!(Orientation::of(a, b, c), Orientation::Collinear);
        let c = [24.0, 24.000000000000004];
        assert!(Orientation::of(a, b, c).is_ccw());
    }

    #[test]
    fn incircle_signs() {
        let (a, b, c) = ([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert!(incircle(a, b, c, [0.5, 0.5]) > 0.0 || incircle(a, b, c, [0.4, 0.4]) > 0.0);
        assert!(incircle(a, b, c, [0.4, 0.4]) > 0.0);
        assert_eq!(incircle(a, b, c, [1.0, 1.0]), 0.0);
        assert!(incircle(a, b, c, [2.0, 2.0]) < 0.0);
    }

    #[test]
    fn orient3d_sign() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert!(orient3d(a, b, c, [0.0, 0.0, -1.0]) > 0.0);
        assert!(orient3d(a, b, c, [0.0, 0.0, 1.0]) < 0.0);
        assert_eq!(orient3d(a, b, c, [5.0, 7.0, 0.0]), 0.0);
    }
}
