//! [`Point`] for nalgebra's `Point2<f64>` and `Point3<f64>` (feature
//! `nalgebra`), so that nalgebra, parry or rapier users build meshes from
//! their own points without copying them into arrays first.
//!
//! ```
//! use nalgebra::{Point2, Point3};
//! use halfmesh::Mesh;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let square = [
//!     Point2::new(0.0, 0.0),
//!     Point2::new(1.0, 0.0),
//!     Point2::new(1.0, 1.0),
//!     Point2::new(0.0, 1.0),
//! ];
//! let planar = Mesh::from_indexed(&square, &[[0, 1, 2], [0, 2, 3]])?;
//! planar.check()?; // exact orientation tests, as for [f64; 2]
//! let e = planar.edges().find(|&e| !planar.is_boundary_edge(e)).unwrap();
//! assert!(planar.can_flip(e).is_ok());
//!
//! let tetra = [
//!     Point3::new(0.0, 0.0, 0.0),
//!     Point3::new(1.0, 0.0, 0.0),
//!     Point3::new(0.0, 1.0, 0.0),
//!     Point3::new(0.0, 0.0, 1.0),
//! ];
//! let closed = Mesh::from_indexed(&tetra, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])?;
//! closed.check()?;
//! assert_eq!(closed.euler_characteristic(), 2);
//! # Ok(())
//! # }
//! ```

use nalgebra::{Point2, Point3};

use super::Point;

impl Point for Point2<f64> {
    const DIM: usize = 2;
    #[inline]
    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    #[inline]
    fn midpoint(a: Self, b: Self) -> Self {
        // Written out like the array impl, so both give the same bits.
        Point2::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y))
    }
    #[inline]
    fn as_planar(&self) -> Option<[f64; 2]> {
        Some([self.x, self.y])
    }
    #[inline]
    fn to_3d(&self) -> [f64; 3] {
        [self.x, self.y, 0.0]
    }
}

impl Point for Point3<f64> {
    const DIM: usize = 3;
    #[inline]
    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    #[inline]
    fn midpoint(a: Self, b: Self) -> Self {
        Point3::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z))
    }
    #[inline]
    fn as_planar(&self) -> Option<[f64; 2]> {
        None
    }
    #[inline]
    fn to_3d(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Mesh, Mesh2};

    #[test]
    fn nalgebra_points_build_the_same_mesh_as_arrays() {
        let arrays = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0], [0.7, 0.4]];
        let faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
        let points: Vec<Point2<f64>> = arrays.iter().map(|&p| Point2::from(p)).collect();
        let mut a = Mesh2::from_indexed(&arrays, &faces).unwrap();
        let mut n = Mesh::from_indexed(&points, &faces).unwrap();
        n.check().unwrap();
        // The same edits are allowed and refused on both (exact predicates
        // through as_planar), and splits land on the same midpoints.
        for (ea, en) in a
            .edges()
            .collect::<Vec<_>>()
            .into_iter()
            .zip(n.edges().collect::<Vec<_>>())
        {
            assert_eq!(a.can_flip(ea), n.can_flip(en));
        }
        let ea = a.edges().find(|&e| !a.is_boundary_edge(e)).unwrap();
        let en = n.edges().find(|&e| !n.is_boundary_edge(e)).unwrap();
        let va = a.split(ea, None).unwrap();
        let vn = n.split(en, None).unwrap();
        let pa = a.position(va).unwrap();
        let pn = n.position(vn).unwrap();
        assert_eq!([pn.x, pn.y], pa);
        // An inverted face is caught the same way.
        let cw = faces.map(|[a, b, c]| [a, c, b]);
        assert!(Mesh::from_indexed(&points, &cw).unwrap().check().is_err());
        assert!(Mesh2::from_indexed(&arrays, &cw).unwrap().check().is_err());
    }

    #[test]
    fn nalgebra_3d_points_reject_non_finite_coordinates() {
        let p = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, f64::NAN),
            Point3::new(0.0, 1.0, 0.0),
        ];
        assert!(Mesh::from_indexed(&p, &[[0, 1, 2]]).is_err());
        let q = [p[0], Point3::new(1.0, 0.0, 0.0), p[2]];
        let m = Mesh::from_indexed(&q, &[[0, 1, 2]]).unwrap();
        assert_eq!(m.n_faces(), 1);
        assert_eq!(Point3::midpoint(q[0], q[1]), Point3::new(0.5, 0.0, 0.0));
    }
}
