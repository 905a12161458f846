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

#[test]
fn renumbering_for_locality_keeps_the_mesh_and_what_its_vertices_carry() {
    let n = 24;
    let mut m = grid(n, 1.0);
    // Scramble the numbering first (a fixed odd stride modulo the count),
    // so that the renumbering has something to do; tag a side 2 and the
    // triangles by row, and give every vertex values to carry.
    let nv = m.positions.len();
    let stride = 7919 % nv;
    let scrambled: Vec<u32> = (0..nv).map(|i| ((i * stride) % nv) as u32).collect();
    let mut p = vec![[0.0; 2]; nv];
    for (old, &new) in scrambled.iter().enumerate() {
        p[new as usize] = m.positions[old];
    }
    m.positions = p;
    m.triangles = m
        .triangles
        .iter()
        .map(|t| t.map(|v| scrambled[v as usize]))
        .collect();
    m.triangle_tags = (0..m.triangles.len())
        .map(|t| (t / (2 * n)) as u32)
        .collect();
    for (e, tag) in &mut m.boundary {
        *e = e.map(|v| scrambled[v as usize]);
        if m.positions[e[0] as usize][1] == 0.0 && m.positions[e[1] as usize][1] == 0.0 {
            *tag = 2;
        }
    }
    m.reference = m.positions.iter().map(|q| [q[0] + 0.5, q[1]]).collect();
    m.size = m
        .positions
        .iter()
        .map(|q| 1.0 + q[0] + 100.0 * q[1])
        .collect();
    m.size_factor = m.positions.iter().map(|q| q[0] * q[1]).collect();
    m.data = VertexData {
        width: 2,
        values: m.positions.iter().flat_map(|q| [q[1], -q[0]]).collect(),
    };
    let spread = |m: &AdaptMesh| -> f64 {
        let s: u64 = m
            .triangles
            .iter()
            .map(|t| u64::from(t.iter().max().unwrap() - t.iter().min().unwrap()))
            .sum();
        s as f64 / m.triangles.len() as f64
    };
    let before = m.clone();
    m.renumber_for_locality();
    assert_valid(&m);
    // Every vertex carries its own values.
    assert_eq!(m.positions.len(), nv);
    for (v, q) in m.positions.iter().enumerate() {
        assert_eq!(m.reference[v], [q[0] + 0.5, q[1]]);
        assert_eq!(m.size[v], 1.0 + q[0] + 100.0 * q[1]);
        assert_eq!(m.size_factor[v], q[0] * q[1]);
        assert_eq!(&m.data.values[2 * v..2 * v + 2], &[q[1], -q[0]]);
    }
    // The same triangles (as corner positions, with their tags) and the
    // same tagged boundary edges.
    let corners = |m: &AdaptMesh| {
        let mut t: Vec<(Vec<[u64; 2]>, u32)> = m
            .triangles
            .iter()
            .zip(&m.triangle_tags)
            .map(|(t, &g)| {
                let mut c: Vec<[u64; 2]> = t
                    .iter()
                    .map(|&v| m.positions[v as usize].map(f64::to_bits))
                    .collect();
                c.sort_unstable();
                (c, g)
            })
            .collect();
        t.sort_unstable();
        t
    };
    assert_eq!(corners(&m), corners(&before));
    let edges = |m: &AdaptMesh| {
        let mut e: Vec<([[u64; 2]; 2], u32)> = m
            .boundary
            .iter()
            .map(|&(e, g)| (e.map(|v| m.positions[v as usize].map(f64::to_bits)), g))
            .collect();
        e.sort_unstable();
        e
    };
    assert_eq!(edges(&m), edges(&before));
    // Boundary vertices come first, and the triangles are near in memory.
    let nb = 4 * n;
    assert!(m
        .boundary
        .iter()
        .all(|(e, _)| e.iter().all(|&v| (v as usize) < nb)));
    assert!(m
        .triangles
        .windows(2)
        .all(|w| w[0].iter().min() <= w[1].iter().min()));
    assert!(
        spread(&m) * 4.0 < spread(&before),
        "{} -> {}",
        spread(&before),
        spread(&m)
    );
}
