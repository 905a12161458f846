//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod shapes;

use halfmesh::Mesh2;
use shapes::SplitMix;
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// `n` random points in the box [0, 10)², drawn from `seed`.
pub fn random_points(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = SplitMix(seed);
    (0..n)
        .map(|_| [10.0 * rng.unit(), 10.0 * rng.unit()])
        .collect()
}

/// spade's Delaunay triangulation of `pts`, or `None` when a point repeats
/// (spade would merge it, and vertex indices would no longer match).
pub fn spade_dt(pts: &[[f64; 2]]) -> Option<DelaunayTriangulation<Point2<f64>>> {
    let mut t = DelaunayTriangulation::<Point2<f64>>::new();
    for (i, p) in pts.iter().enumerate() {
        let h = t.insert(Point2::new(p[0], p[1])).ok()?;
        if h.index() != i {
            return None;
        }
    }
    Some(t)
}

/// The triangles of a spade triangulation, counter-clockwise, by input index.
pub fn spade_faces(t: &DelaunayTriangulation<Point2<f64>>) -> Vec<[u32; 3]> {
    t.inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect()
}

/// The undirected edges of a spade triangulation by input index, sorted.
pub fn spade_edges(t: &DelaunayTriangulation<Point2<f64>>) -> Vec<[u32; 2]> {
    let mut e: Vec<[u32; 2]> = t
        .undirected_edges()
        .map(|e| {
            let [a, b] = e.vertices().map(|v| v.fix().index() as u32);
            [a.min(b), a.max(b)]
        })
        .collect();
    e.sort();
    e
}

/// A planar mesh of spade's Delaunay triangulation of `n` random points.
pub fn random_planar(n: usize, seed: u64) -> Option<Mesh2> {
    let pts = random_points(n, seed);
    let t = spade_dt(&pts)?;
    let f = spade_faces(&t);
    if f.is_empty() {
        return None;
    }
    Mesh2::from_indexed(&pts, &f).ok()
}

/// The undirected edges of a mesh by export row, sorted.
pub fn mesh_edges(m: &Mesh2) -> Vec<[u32; 2]> {
    let ix = m.to_indexed();
    let mut e: Vec<[u32; 2]> = ix
        .faces
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]])
        .map(|[a, b]| [a.min(b), a.max(b)])
        .collect();
    e.sort();
    e.dedup();
    e
}
