//! Small test meshes without extra dependencies, shared by the integration
//! tests and (through `#[path]`) by the fuzz targets.
#![allow(dead_code)]

use halfmesh::{Mesh2, Mesh3};
use std::collections::HashMap;

/// SplitMix64: a tiny deterministic generator, so shapes depend only on a seed.
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform double in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform index below `n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// The n×n grid of the benchmark: vertex (i, j) at (i, j), two faces per cell.
pub fn grid_arrays(n: u32) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            p.push([i as f64, j as f64]);
        }
    }
    let mut f = Vec::new();
    for j in 0..n.saturating_sub(1) {
        for i in 0..n - 1 {
            let v = j * n + i;
            f.push([v, v + 1, v + n + 1]);
            f.push([v, v + n + 1, v + n]);
        }
    }
    (p, f)
}

/// The planar n×n grid.
pub fn grid2(n: u32) -> Mesh2 {
    let (p, f) = grid_arrays(n);
    Mesh2::from_indexed(&p, &f).expect("grid is valid")
}

/// The same grid as a surface mesh (z = 0): only topological rules apply.
pub fn grid3(n: u32) -> Mesh3 {
    let (p, f) = grid_arrays(n);
    let p: Vec<[f64; 3]> = p.iter().map(|q| [q[0], q[1], 0.0]).collect();
    Mesh3::from_indexed(&p, &f).expect("grid is valid")
}

/// Vertices and outward counter-clockwise faces of an icosphere after
/// `level` midpoint subdivisions of the icosahedron.
pub fn icosphere_arrays(level: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p: Vec<[f64; 3]> = vec![
        [-1., t, 0.],
        [1., t, 0.],
        [-1., -t, 0.],
        [1., -t, 0.],
        [0., -1., t],
        [0., 1., t],
        [0., -1., -t],
        [0., 1., -t],
        [t, 0., -1.],
        [t, 0., 1.],
        [-t, 0., -1.],
        [-t, 0., 1.],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let norm = |q: [f64; 3]| {
        let l = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        [q[0] / l, q[1] / l, q[2] / l]
    };
    for q in p.iter_mut() {
        *q = norm(*q);
    }
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut g = Vec::with_capacity(4 * f.len());
        for &[a, b, c] in &f {
            let mut m = |x: u32, y: u32| {
                *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                    let (px, py) = (p[x as usize], p[y as usize]);
                    p.push(norm([px[0] + py[0], px[1] + py[1], px[2] + py[2]]));
                    (p.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            g.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = g;
    }
    (p, f)
}

/// A closed icosphere surface.
pub fn icosphere(level: u32) -> Mesh3 {
    let (p, f) = icosphere_arrays(level);
    Mesh3::from_indexed(&p, &f).expect("icosphere is valid")
}

/// An icosphere with up to `holes` triangular holes, chosen from `seed`.
/// Removed faces share no vertex, so every hole is a simple loop and every
/// vertex keeps a single fan.
pub fn holed_icosphere(level: u32, holes: usize, seed: u64) -> Mesh3 {
    let (p, f) = icosphere_arrays(level);
    let mut rng = SplitMix(seed);
    let mut used = vec![false; p.len()];
    let mut gone = vec![false; f.len()];
    for _ in 0..4 * holes {
        if gone.iter().filter(|&&g| g).count() == holes {
            break;
        }
        let k = rng.below(f.len());
        if f[k].iter().any(|&v| used[v as usize]) {
            continue;
        }
        for &v in &f[k] {
            used[v as usize] = true;
        }
        gone[k] = true;
    }
    let kept: Vec<[u32; 3]> = f
        .iter()
        .zip(&gone)
        .filter(|(_, &g)| !g)
        .map(|(t, _)| *t)
        .collect();
    Mesh3::from_indexed(&p, &kept).expect("holes keep the surface manifold")
}

/// A planar annulus: `rings` rings of `k ≥ 5` vertices, so it has two
/// boundary loops. Each ring is turned half a step and 1.5 times wider than
/// the one inside: a face with two corners on the outer ring stays convex
/// while the radius ratio is below cos(π/k) (0.81 for k = 5).
pub fn annulus(k: u32, rings: u32) -> Mesh2 {
    let mut p = Vec::new();
    for r in 0..rings {
        let rad = 1.5f64.powi(r as i32);
        for i in 0..k {
            let a = std::f64::consts::TAU * (i as f64 + 0.5 * r as f64) / k as f64;
            p.push([rad * a.cos(), rad * a.sin()]);
        }
    }
    let mut f = Vec::new();
    for r in 0..rings - 1 {
        for i in 0..k {
            let a = r * k + i;
            let b = r * k + (i + 1) % k;
            let c = (r + 1) * k + i;
            let d = (r + 1) * k + (i + 1) % k;
            // Ring r+1 is rotated half a step ahead of ring r.
            f.push([a, c, b]);
            f.push([b, c, d]);
        }
    }
    Mesh2::from_indexed(&p, &f).expect("annulus is valid")
}

/// Faces as sets of vertex handles, each rotated to start at its smallest
/// handle and sorted: connectivity up to the order of rows and corners.
pub fn face_set<P: halfmesh::Point>(m: &halfmesh::Mesh<P>) -> Vec<[halfmesh::VertexId; 3]> {
    let mut out: Vec<_> = m
        .faces()
        .filter_map(|f| m.face_vertices(f))
        .map(|mut t| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            t.rotate_left(k);
            t
        })
        .collect();
    out.sort();
    out
}

/// Vertices and outward counter-clockwise faces of a torus with `n` × `m`
/// quads (major radius 2, minor radius 0.7), each cut into two triangles.
pub fn torus_arrays(n: u32, m: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity((n * m) as usize);
    for i in 0..n {
        let u = std::f64::consts::TAU * i as f64 / n as f64;
        for j in 0..m {
            let v = std::f64::consts::TAU * j as f64 / m as f64;
            let r = 2.0 + 0.7 * v.cos();
            p.push([r * u.cos(), r * u.sin(), 0.7 * v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut f = Vec::with_capacity(2 * (n * m) as usize);
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    (p, f)
}
