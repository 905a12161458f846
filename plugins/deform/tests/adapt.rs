//! The size-preserving adaptation on a structured grid: the threshold
//! rules, and the count band that brings a skewed count back.

use halfmesh::Mesh2;
use halfmesh_deform::adapt::{adapt, adapt_within, AdaptMesh, CountBand, SizeRules, VertexData};

/// An `n`×`n` grid of unit squares, each cut along a diagonal, with every
/// vertex's target length `h` and the outer loop tagged 1.
fn grid(n: usize, h: f64) -> AdaptMesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64, j as f64]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let mut boundary = Vec::new();
    for i in 0..n {
        boundary.push(([id(i, 0), id(i + 1, 0)], 1));
        boundary.push(([id(n, i), id(n, i + 1)], 1));
        boundary.push(([id(n - i, n), id(n - i - 1, n)], 1));
        boundary.push(([id(0, n - i), id(0, n - i - 1)], 1));
    }
    let nv = positions.len();
    AdaptMesh {
        reference: positions.clone(),
        triangle_tags: vec![0; triangles.len()],
        positions,
        triangles,
        boundary,
        size: vec![h; nv],
        size_factor: Vec::new(),
        data: VertexData::new(0),
    }
}

/// Valid (the core's checker) and strictly counter-clockwise.
fn assert_valid(m: &AdaptMesh) {
    let mesh = Mesh2::from_indexed(&m.positions, &m.triangles).expect("builds");
    mesh.check().expect("passes the invariant checker");
    assert_eq!(mesh.inverted_count(), 0);
}

fn band(lo: usize, hi: usize) -> CountBand {
    CountBand {
        lo,
        hi,
        collapse_below: 0.9,
        split_above: 1.1,
    }
}

#[test]
fn edges_inside_the_hysteresis_band_are_left_alone() {
    // Sides 0.55 h and diagonals 0.78 h: neither below ½ nor above 1.5.
    let m = grid(12, 1.0 / 0.55);
    let (out, rep) = adapt(&m, &SizeRules::default()).unwrap();
    assert_eq!((rep.splits, rep.collapses), (0, 0));
    assert_eq!(out.triangles.len(), m.triangles.len());
}

#[test]
fn a_count_above_the_band_collapses_the_shortest_edges_until_inside() {
    let m = grid(12, 1.0 / 0.55);
    let n = m.triangles.len();
    let hi = n * 85 / 100;
    let (out, rep) = adapt_within(&m, &SizeRules::default(), band(0, hi)).unwrap();
    assert!(rep.collapses > 0);
    assert_eq!(rep.splits, 0);
    let got = out.triangles.len();
    // Inside the band, and not far past its edge (one collapse removes at
    // most two triangles).
    assert!(got <= hi && got + 2 >= hi, "{got} triangles, band top {hi}");
    assert_valid(&out);
    // The boundary polygon keeps its corners.
    for corner in [[0.0, 0.0], [12.0, 0.0], [12.0, 12.0], [0.0, 12.0]] {
        assert!(out.positions.contains(&corner), "corner {corner:?} lost");
    }
}

#[test]
fn a_count_below_the_band_splits_the_longest_edges_until_inside() {
    // Sides on target, diagonals 1.41 h: only diagonals exceed 1.1.
    let m = grid(12, 1.0);
    let n = m.triangles.len();
    let lo = n * 115 / 100;
    let (plain, rep0) = adapt(&m, &SizeRules::default()).unwrap();
    assert_eq!(plain.triangles.len(), n, "{rep0:?}");
    let (out, rep) = adapt_within(&m, &SizeRules::default(), band(lo, usize::MAX)).unwrap();
    assert!(rep.splits > 0);
    assert_eq!(rep.collapses, 0);
    let got = out.triangles.len();
    assert!(
        got >= lo && got <= lo + 2,
        "{got} triangles, band bottom {lo}"
    );
    assert_valid(&out);
}

#[test]
fn a_count_inside_the_band_is_not_touched() {
    let m = grid(12, 1.0 / 0.55);
    let n = m.triangles.len();
    let (out, rep) = adapt_within(&m, &SizeRules::default(), band(n - 10, n + 10)).unwrap();
    assert_eq!((rep.splits, rep.collapses), (0, 0));
    assert_eq!(out.triangles.len(), n);
}

#[test]
fn boundary_points_rounded_off_a_slanted_side_still_collapse_and_corners_stay() {
    // The grid turned 30°: its sides' points are off their lines by the
    // rounding of the rotation (as a mesher's points on a slanted line, or
    // a split's midpoints, are). With targets three edges long, boundary
    // vertices along the sides collapse; the four corners stay.
    let (s, c) = 30f64.to_radians().sin_cos();
    let turn = |p: [f64; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
    let mut m = grid(12, 3.0);
    m.positions.iter_mut().for_each(|p| *p = turn(*p));
    m.reference = m.positions.clone();
    let off_line = (1..12).any(|i| {
        let (a, b, q) = (m.positions[0], m.positions[i], m.positions[12]);
        halfmesh::geom::orient2d(a, b, q) != 0.0
    });
    assert!(
        off_line,
        "the rotation left every bottom point exactly on its line"
    );
    let (out, rep) = adapt(&m, &SizeRules::default()).unwrap();
    assert!(rep.collapses > 0);
    assert_valid(&out);
    let mut on_boundary: Vec<u32> = out.boundary.iter().flat_map(|b| b.0).collect();
    on_boundary.sort_unstable();
    on_boundary.dedup();
    // Exact collinearity alone left 39 of the 48 (measured).
    assert!(
        on_boundary.len() <= 24,
        "{} boundary vertices",
        on_boundary.len()
    );
    for corner in [[0.0, 0.0], [12.0, 0.0], [12.0, 12.0], [0.0, 12.0]] {
        assert!(
            out.positions.contains(&turn(corner)),
            "corner {corner:?} lost"
        );
    }
}
