//! Repair from triangle soups and damaged meshes to valid oriented manifolds.

use halfmesh::geom::orient2d;
use halfmesh::repair::{
    repair, validate, NonOrientablePolicy, RemovalReason, RepairError, RepairOptions, Repaired,
    WeldTolerance,
};
use halfmesh::{Mesh2, Mesh3};
use quickcheck::{QuickCheck, TestResult};
use std::collections::{HashMap, HashSet};

// ---------------------------------------------------------------- helpers

/// A small deterministic generator (64-bit LCG, high bits).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Every triangle gets its own three vertices; faces are shuffled, some are
/// flipped and the corners of each are rotated. Returns the soup and which
/// input faces were flipped.
fn soup(
    p: &[[f64; 3]],
    t: &[[u32; 3]],
    rng: &mut Rng,
    flip: bool,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut order: Vec<usize> = (0..t.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut sp = Vec::new();
    let mut st = Vec::new();
    for &f in &order {
        let mut tri = t[f];
        tri.rotate_left(rng.below(3));
        if flip && rng.below(2) == 1 {
            tri.swap(1, 2);
        }
        let base = sp.len() as u32;
        sp.extend(tri.iter().map(|&v| p[v as usize]));
        st.push([base, base + 1, base + 2]);
    }
    (sp, st)
}

fn edge_counts(t: &[[u32; 3]]) -> HashMap<(u32, u32), usize> {
    let mut m = HashMap::new();
    for tri in t {
        for e in 0..3 {
            let (a, b) = (tri[e], tri[(e + 1) % 3]);
            *m.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    m
}

fn is_closed(t: &[[u32; 3]]) -> bool {
    edge_counts(t).values().all(|&c| c == 2)
}

fn euler(p: &[[f64; 3]], t: &[[u32; 3]]) -> i64 {
    p.len() as i64 - edge_counts(t).len() as i64 + t.len() as i64
}

/// Six times the signed volume (divergence theorem).
fn volume6(p: &[[f64; 3]], t: &[[u32; 3]]) -> f64 {
    t.iter()
        .map(|&[a, b, c]| {
            let (a, b, c) = (p[a as usize], p[b as usize], p[c as usize]);
            a[0] * (b[1] * c[2] - b[2] * c[1])
                + a[1] * (b[2] * c[0] - b[0] * c[2])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum()
}

/// Oriented triangles as position triples, rotated to a canonical first corner.
fn oriented_set(p: &[[f64; 3]], t: &[[u32; 3]]) -> HashSet<[[u64; 3]; 3]> {
    let key = |v: u32| p[v as usize].map(f64::to_bits);
    t.iter()
        .map(|tri| {
            let k = [key(tri[0]), key(tri[1]), key(tri[2])];
            let m = (0..3).min_by_key(|&i| k[i]).unwrap_or(0);
            [k[m], k[(m + 1) % 3], k[(m + 2) % 3]]
        })
        .collect()
}

fn reversed(p: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let _ = p;
    t.iter().map(|&[a, b, c]| [a, c, b]).collect()
}

fn check_valid(r: &Repaired) {
    assert_eq!(validate(&r.positions, &r.triangles), Ok(()));
    // The half-edge builder accepts the result, and the mesh checks out.
    let mesh =
        Mesh3::from_indexed(&r.positions, &r.triangles).expect("builder accepts repair output");
    assert_eq!(mesh.check(), Ok(()));
    assert_eq!(
        (mesh.n_vertices(), mesh.n_faces()),
        (r.positions.len(), r.triangles.len())
    );
    assert_eq!(r.report.output_faces, r.triangles.len());
    assert_eq!(r.report.output_vertices, r.positions.len());
    assert_eq!(r.face_source.len(), r.triangles.len());
    assert_eq!(r.vertex_source.len(), r.positions.len());
    // Every input face is either kept or listed as removed, never both.
    let kept: HashSet<u32> = r.face_source.iter().copied().collect();
    let removed: HashSet<u32> = r.removed.iter().map(|f| f.face).collect();
    assert_eq!(kept.len(), r.face_source.len());
    assert!(kept.is_disjoint(&removed));
    assert_eq!(kept.len() + removed.len(), r.report.input_faces);
    assert_eq!(removed.len(), r.report.faces_removed());
    // Each output vertex sits where its input vertex was.
    for (v, &s) in r.vertex_source.iter().enumerate() {
        assert_eq!(
            r.vertex_map[s as usize].map(|m| r.positions[m as usize]),
            Some(r.positions[v])
        );
    }
}

fn cube() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let p: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64])
        .collect();
    // Outward quads (counter-clockwise from outside), split in two.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let t = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    (p, t)
}

/// A once-subdivided icosahedron (42 vertices, 80 faces), outward.
fn icosphere(levels: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p: Vec<[f64; 3]> = Vec::new();
    for s in [-1.0, 1.0] {
        for u in [-1.0, 1.0] {
            p.push([0.0, s, u * g]);
            p.push([s, u * g, 0.0]);
            p.push([u * g, 0.0, s]);
        }
    }
    let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    let mut t = Vec::new();
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                let e = |a: usize, b: usize| (d2(p[a], p[b]) - 4.0).abs() < 1e-9;
                if e(i, j) && e(j, k) && e(i, k) {
                    t.push([i as u32, j as u32, k as u32]);
                }
            }
        }
    }
    assert_eq!(t.len(), 20);
    let norm = |a: [f64; 3]| {
        let l = d2(a, [0.0; 3]).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let mut p: Vec<[f64; 3]> = p.into_iter().map(norm).collect();
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut nt = Vec::new();
        for &[a, b, c] in &t {
            let mut m = |x: u32, y: u32| {
                *mid.entry((x.min(y), x.max(y))).or_insert_with(|| {
                    let (px, py) = (p[x as usize], p[y as usize]);
                    p.push(norm([px[0] + py[0], px[1] + py[1], px[2] + py[2]]));
                    p.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            nt.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        t = nt;
    }
    // Outward: the normal points away from the centre.
    for tri in &mut t {
        let [a, b, c] = tri.map(|v| p[v as usize]);
        let (u, w) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        if n[0] * a[0] + n[1] * a[1] + n[2] * a[2] < 0.0 {
            tri.swap(1, 2);
        }
    }
    (p, t)
}

/// A planar `n × m` grid in the xy plane, counter-clockwise; `z` lifts it.
fn grid(n: u32, m: u32, lift: bool) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for j in 0..=m {
        for i in 0..=n {
            let (x, y) = (i as f64 / n as f64, j as f64 / m as f64);
            p.push([x, y, if lift { (3.0 * x).sin() * y } else { 0.0 }]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::new();
    for j in 0..m {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (p, t)
}

/// Reads the `v` and `f` lines of an OBJ (enough for the bunny).
fn read_obj_vf(text: &str) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for line in text.lines() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("v") => {
                let c: Vec<f64> = w.take(3).map(|s| s.parse().expect("coordinate")).collect();
                p.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let c: Vec<u32> = w
                    .map(|s| {
                        s.split('/')
                            .next()
                            .unwrap_or("")
                            .parse::<u32>()
                            .expect("index")
                            - 1
                    })
                    .collect();
                assert_eq!(c.len(), 3, "bunny faces are triangles");
                t.push([c[0], c[1], c[2]]);
            }
            _ => {}
        }
    }
    (p, t)
}

fn bunny() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/realworld/bunny.obj");
    let text = std::fs::read_to_string(path).expect("bunny.obj under ../shared/realworld");
    read_obj_vf(&text)
}

fn opts() -> RepairOptions {
    RepairOptions::default()
}

// ---------------------------------------------------------------- tests

#[test]
fn cube_soup_welds_to_a_closed_outward_cube() {
    let (p, t) = cube();
    assert!(volume6(&p, &t) > 0.0, "the reference cube is outward");
    let (sp, st) = soup(&p, &t, &mut Rng(7), true);
    let r = repair(&sp, &st, &opts()).unwrap();
    check_valid(&r);
    assert_eq!((r.positions.len(), r.triangles.len()), (8, 12));
    assert!(is_closed(&r.triangles));
    assert_eq!(euler(&r.positions, &r.triangles), 2);
    assert_eq!(volume6(&r.positions, &r.triangles), 6.0);
    assert_eq!(
        oriented_set(&r.positions, &r.triangles),
        oriented_set(&p, &t)
    );
    assert_eq!(r.report.welded.count, 36 - 8);
    assert_eq!(r.report.faces_removed(), 0);
    assert_eq!(r.report.orientation.closed_components, 1);
}

#[test]
fn inward_cube_is_turned_outward() {
    let (p, t) = cube();
    let inward = reversed(&p, &t);
    let r = repair(&p, &inward, &opts()).unwrap();
    assert_eq!(r.triangles, t);
    assert_eq!(r.report.orientation.reversed_components, 1);
    assert_eq!(r.report.orientation.flipped.count, 12);
    // Without outward orientation the input orientation is kept.
    let keep = RepairOptions {
        orient_outward: false,
        ..opts()
    };
    let r = repair(&p, &inward, &keep).unwrap();
    assert_eq!(r.triangles, inward);
}

#[test]
fn bowtie_of_two_tetrahedra_is_split_into_two_closed_shells() {
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, -1.0],
    ];
    // Two tetrahedra sharing only vertex 0, the second one inward.
    let t = vec![
        [0, 2, 1],
        [0, 1, 3],
        [1, 2, 3],
        [0, 3, 2],
        [0, 4, 5],
        [0, 6, 4],
        [4, 6, 5],
        [0, 5, 6],
    ];
    let r = repair(&p, &t, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.positions.len(), 8);
    assert_eq!(r.report.bowtie_vertices.first, vec![0]);
    assert_eq!(r.report.bowtie_copies, 1);
    assert_eq!(r.vertex_source.iter().filter(|&&s| s == 0).count(), 2);
    assert_eq!(r.positions[7], p[0]);
    assert_eq!(r.report.orientation.closed_components, 2);
    // Each shell has positive volume on its own.
    let first: Vec<[u32; 3]> = r.triangles[..4].to_vec();
    let second: Vec<[u32; 3]> = r.triangles[4..].to_vec();
    assert!(volume6(&r.positions, &first) > 0.0);
    assert!(volume6(&r.positions, &second) > 0.0);
    assert_eq!(euler(&r.positions, &r.triangles), 4);
}

#[test]
fn non_manifold_edge_loses_one_face_which_is_returned() {
    // Two triangles of a square plus a fin standing on the diagonal 0-2.
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, 0.5, 1.0],
    ];
    let t = vec![[0, 1, 2], [0, 2, 3], [0, 2, 4]];
    let r = repair(&p, &t, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.triangles.len(), 2);
    assert_eq!(r.report.non_manifold_edges.first, vec![[0, 2]]);
    assert_eq!(r.report.non_manifold_faces.first, vec![2]);
    assert_eq!(r.removed.len(), 1);
    assert_eq!(
        r.removed[0].reason,
        RemovalReason::NonManifoldEdge { edge: [0, 2] }
    );
    // The fin's apex is now unused and removed, and counted.
    assert_eq!(r.report.unreferenced.first, vec![4]);
    assert_eq!(r.vertex_map[4], None);
    let (rp, rt) = r.removed_mesh(&p, &t);
    assert_eq!(rt, vec![[0, 1, 2]]);
    assert_eq!(rp, vec![p[0], p[2], p[4]]);
}

#[test]
fn duplicates_in_both_orientations_and_degenerate_faces_are_removed() {
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.0, 0.0, 0.0], // coincides with vertex 1
        [0.5, 0.0, 0.0], // on the segment 0-1
    ];
    let t = vec![
        [0, 1, 2],
        [1, 2, 0], // same face, rotated
        [2, 1, 0], // same face, reversed
        [0, 4, 2], // same face once 4 is welded to 1
        [1, 4, 2], // repeated vertex after welding
        [0, 5, 1], // zero area
        [0, 1, 3], // zero area, collinear spread out
        [1, 3, 2],
    ];
    let r = repair(&p, &t, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.face_source, vec![0, 7]);
    assert_eq!(r.report.duplicate.first, vec![1, 2, 3]);
    assert_eq!(r.report.repeated_vertex.first, vec![4]);
    assert_eq!(r.report.zero_area.first, vec![5, 6]);
    assert_eq!(r.report.faces_removed(), 6);
    assert!(r
        .removed
        .iter()
        .any(|f| f.face == 2 && f.reason == RemovalReason::Duplicate { of: 0 }));
    // Vertex 5 lost its only face; vertex 4 was welded into 1.
    assert_eq!(r.vertex_map[5], None);
    assert_eq!(r.vertex_map[4], r.vertex_map[1]);
    let shown = r.report.to_string();
    assert!(
        shown.contains("duplicate faces removed [1, 2, 3]"),
        "{shown}"
    );
}

#[test]
fn planar_soup_comes_out_counter_clockwise() {
    let (p, t) = grid(6, 4, false);
    let (sp, st) = soup(&p, &t, &mut Rng(3), true);
    let r = repair(&sp, &st, &opts()).unwrap();
    check_valid(&r);
    assert!(r.report.orientation.planar);
    assert_eq!((r.positions.len(), r.triangles.len()), (p.len(), t.len()));
    let xy = |v: u32| [r.positions[v as usize][0], r.positions[v as usize][1]];
    for &[a, b, c] in &r.triangles {
        assert!(orient2d(xy(a), xy(b), xy(c)) > 0.0);
    }
    // As a planar mesh: no inverted triangle.
    let p2: Vec<[f64; 2]> = (0..r.positions.len() as u32).map(xy).collect();
    let m = Mesh2::from_indexed(&p2, &r.triangles).expect("builder accepts planar output");
    assert_eq!(m.check(), Ok(()));
}

#[test]
fn mobius_strip_loses_a_face_or_is_an_error() {
    let n = 10u32;
    let mut p = Vec::new();
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        for s in [-1.0, 1.0] {
            let r = 2.0 + 0.5 * s * (a / 2.0).cos();
            p.push([r * a.cos(), r * a.sin(), 0.5 * s * (a / 2.0).sin()]);
        }
    }
    let mut t = Vec::new();
    for i in 0..n {
        let (c, d) = if i + 1 < n {
            (2 * i + 2, 2 * i + 3)
        } else {
            (1, 0)
        };
        t.push([2 * i, c, 2 * i + 1]);
        t.push([2 * i + 1, c, d]);
    }
    let (sp, st) = soup(&p, &t, &mut Rng(11), true);
    let r = repair(&sp, &st, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.report.orientation.non_orientable_removed.count, 1);
    assert_eq!(r.triangles.len(), t.len() - 1);
    let strict = RepairOptions {
        non_orientable: NonOrientablePolicy::Error,
        ..opts()
    };
    let e = repair(&sp, &st, &strict).unwrap_err();
    assert!(matches!(e, RepairError::NonOrientable { .. }));
    assert!(e.to_string().contains("non-orientable"));
}

#[test]
fn tolerance_welding_closes_a_jittered_soup() {
    let (p, t) = icosphere(1);
    let (mut sp, st) = soup(&p, &t, &mut Rng(5), true);
    let mut rng = Rng(99);
    for q in &mut sp {
        for x in q.iter_mut() {
            *x += (rng.below(2001) as f64 - 1000.0) * 1e-9;
        }
    }
    let exact = repair(&sp, &st, &opts()).unwrap();
    assert_eq!(
        exact.positions.len(),
        sp.len(),
        "jitter defeats exact welding"
    );
    let o = RepairOptions {
        weld: WeldTolerance::Absolute(1e-5),
        ..opts()
    };
    let r = repair(&sp, &st, &o).unwrap();
    check_valid(&r);
    assert_eq!((r.positions.len(), r.triangles.len()), (p.len(), t.len()));
    assert!(is_closed(&r.triangles));
    assert!(volume6(&r.positions, &r.triangles) > 0.0);
    let o = RepairOptions {
        weld: WeldTolerance::Relative(1e-5),
        ..opts()
    };
    assert_eq!(repair(&sp, &st, &o).unwrap().positions.len(), p.len());
}

#[test]
fn tags_follow_the_kept_faces() {
    let (p, t) = cube();
    let mut t2 = t.clone();
    t2.insert(3, t[0]); // a duplicate to be removed
    let tags: Vec<u32> = (0..t2.len() as u32).map(|i| 100 + i).collect();
    let r = repair(&p, &t2, &opts()).unwrap();
    let out = r.face_tags(&tags).unwrap();
    assert_eq!(out.len(), 12);
    assert!(!out.contains(&103));
    for (o, &s) in out.iter().zip(&r.face_source) {
        assert_eq!(*o, tags[s as usize]);
    }
    assert!(matches!(
        r.face_tags(&tags[1..]),
        Err(RepairError::TagCount {
            expected: 13,
            got: 12
        })
    ));
}

#[test]
fn bad_input_gives_typed_errors() {
    let p = [[0.0, 0.0, 0.0], [1.0, f64::NAN, 0.0], [0.0, 1.0, 0.0]];
    let e = repair(&p, &[[0, 1, 2]], &opts()).unwrap_err();
    assert!(matches!(e, RepairError::NonFinite { vertex: 1, axis: 'y', value } if value.is_nan()));
    assert!(e.to_string().contains("vertex 1"));
    let p = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let e = repair(&p, &[[0, 1, 2], [0, 1, 7]], &opts()).unwrap_err();
    assert_eq!(
        e,
        RepairError::IndexOutOfRange {
            face: 1,
            index: 7,
            n_vertices: 3
        }
    );
    let o = RepairOptions {
        weld: WeldTolerance::Absolute(-1.0),
        ..opts()
    };
    assert!(matches!(
        repair(&p, &[[0, 1, 2]], &o),
        Err(RepairError::InvalidTolerance(_))
    ));
    let empty = repair(&[], &[], &opts()).unwrap();
    assert!(empty.triangles.is_empty() && empty.report.is_clean());
}

#[test]
fn report_serialises_to_json() {
    let (p, t) = cube();
    let (sp, st) = soup(&p, &t, &mut Rng(1), true);
    let r = repair(&sp, &st, &opts()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&r.report.to_json()).unwrap();
    assert_eq!(v["welded"]["count"], 28);
    assert_eq!(v["output_vertices"], 8);
    assert_eq!(v["orientation"]["closed_components"], 1);
    assert_eq!(
        v["orientation"]["flipped"]["count"],
        r.report.orientation.flipped.count
    );
    let removed = serde_json::to_value(RemovalReason::Duplicate { of: 4 }).unwrap();
    assert_eq!(removed["kind"], "duplicate");
    assert_eq!(removed["of"], 4);
}

#[test]
fn bunny_passes_unchanged() {
    let (p, t) = bunny();
    assert_eq!((p.len(), t.len()), (2050, 4096));
    let r = repair(&p, &t, &opts()).unwrap();
    assert!(r.report.is_clean(), "{}", r.report);
    assert_eq!(r.positions, p);
    assert_eq!(r.triangles, t);
    assert!(r.removed.is_empty());
    assert_eq!(r.report.orientation.flipped.count, 0);
    assert_eq!(r.vertex_map, (0..2050).map(Some).collect::<Vec<_>>());
}

#[test]
fn bunny_soup_welds_back_closed_with_euler_two() {
    let (p, t) = bunny();
    let (sp, st) = soup(&p, &t, &mut Rng(2026), true);
    assert_eq!(sp.len(), 3 * 4096);
    let r = repair(&sp, &st, &opts()).unwrap();
    check_valid(&r);
    assert_eq!((r.positions.len(), r.triangles.len()), (2050, 4096));
    assert!(is_closed(&r.triangles));
    assert_eq!(edge_counts(&r.triangles).len(), 6144);
    assert_eq!(euler(&r.positions, &r.triangles), 2);
    assert_eq!(r.report.faces_removed(), 0);
    // The same oriented surface as the file (which is outward).
    assert!(volume6(&p, &t) > 0.0);
    assert_eq!(
        oriented_set(&r.positions, &r.triangles),
        oriented_set(&p, &t)
    );
}

/// Repairing a shuffled, flipped, soup-ified icosphere or grid gives back the
/// original surface: same counts, valid, and the orientation the rules fix
/// (outward when closed, counter-clockwise when planar, consistent otherwise).
#[test]
fn quickcheck_soups_repair_to_the_original() {
    fn prop(seed: u64, kind: u8, size: u8) -> TestResult {
        let s = u32::from(size % 6) + 1;
        let (p, t) = match kind % 3 {
            0 => icosphere(usize::from(size % 3)),
            1 => grid(s + 1, s, false),
            _ => grid(s, s + 2, true),
        };
        let (sp, st) = soup(&p, &t, &mut Rng(seed), true);
        let r = match repair(&sp, &st, &RepairOptions::default()) {
            Ok(r) => r,
            Err(e) => return TestResult::error(e.to_string()),
        };
        if validate(&r.positions, &r.triangles).is_err()
            || Mesh3::from_indexed(&r.positions, &r.triangles).is_err()
            || r.positions.len() != p.len()
            || r.triangles.len() != t.len()
            || r.report.faces_removed() != 0
        {
            return TestResult::failed();
        }
        let got = oriented_set(&r.positions, &r.triangles);
        let same = got == oriented_set(&p, &t);
        let flipped = got == oriented_set(&p, &reversed(&p, &t));
        TestResult::from_bool(if kind % 3 == 2 { same || flipped } else { same })
    }
    QuickCheck::new()
        .tests(60)
        .quickcheck(prop as fn(u64, u8, u8) -> TestResult);
}

/// The cube with a zero-area cap on edge 0-1: the face running 1 -> 0 is
/// split at the midpoint 8 of that edge, and the cap (1, 0, 8), face 13,
/// closes the gap.
fn cube_with_cap() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let (mut p, t) = cube();
    p.push([0.5, 0.0, 0.0]);
    let mut out = Vec::new();
    for tri in t {
        // The face holding the directed edge 1 -> 0 is split at 8.
        let k = (0..3).find(|&k| tri[k] == 1 && tri[(k + 1) % 3] == 0);
        match k {
            Some(k) => {
                let c = tri[(k + 2) % 3];
                out.push([1, 8, c]);
                out.push([8, 0, c]);
            }
            None => out.push(tri),
        }
    }
    out.push([1, 0, 8]);
    (p, out)
}

#[test]
fn zero_area_cap_is_deleted_by_default_and_collapsed_on_request() {
    let (p, t) = cube_with_cap();
    assert_eq!(
        validate(&p, &t),
        Ok(()),
        "the capped cube is a valid closed mesh"
    );
    let r = repair(&p, &t, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.report.zero_area.first, vec![13]);
    assert!(!is_closed(&r.triangles), "deleting the cap opens a hole");

    let o = RepairOptions {
        collapse_slivers: true,
        ..opts()
    };
    let r = repair(&p, &t, &o).unwrap();
    check_valid(&r);
    let s = r.report.slivers.clone().expect("sliver report");
    assert_eq!(s.collapsed.first, vec![13]);
    assert_eq!(s.neighbours_removed.count, 1);
    assert_eq!(s.vertices_merged.first, vec![8]);
    assert!(s.kept.is_empty());
    assert_eq!(r.report.zero_area.count, 0);
    assert_eq!(r.report.faces_removed(), 2);
    assert_eq!(r.removed.len(), 2);
    assert!(r
        .removed
        .iter()
        .any(|f| f.face == 13 && f.reason == RemovalReason::ZeroAreaCollapsed));
    assert_eq!((r.positions.len(), r.triangles.len()), (8, 12));
    assert!(is_closed(&r.triangles));
    let (cp, ct) = cube();
    assert_eq!(
        oriented_set(&r.positions, &r.triangles),
        oriented_set(&cp, &ct)
    );
    // The merged vertex (the midpoint, equally near both ends) maps to its survivor.
    let v8 = r.vertex_map[8];
    assert!(v8.is_some() && (v8 == r.vertex_map[0] || v8 == r.vertex_map[1]));
    let tags: Vec<u32> = (0..t.len() as u32).collect();
    assert_eq!(r.face_tags(&tags).unwrap(), r.face_source);
    let shown = r.report.to_string();
    assert!(shown.contains("zero-area faces collapsed [13]"), "{shown}");
}

#[test]
fn planar_sliver_collapse_keeps_every_triangle_counter_clockwise() {
    // A 3 x 3 grid; the interior edge between its faces 8 and 9 gets a cap.
    let (mut p, t) = grid(3, 3, false);
    let (a, b) = (t[8][0], t[8][2]); // the diagonal of the middle quad
    let m = p.len() as u32;
    let (pa, pb) = (p[a as usize], p[b as usize]);
    p.push([(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0, 0.0]);
    let mut out: Vec<[u32; 3]> = Vec::new();
    for (i, &tri) in t.iter().enumerate() {
        if i == 8 {
            // tri = [a, x, b]: split at m on edge b -> a.
            out.push([a, tri[1], m]);
            out.push([m, tri[1], b]);
        } else {
            out.push(tri);
        }
    }
    out.push([b, a, m]);
    // The cap is collinear in the plane only if the midpoint is exact.
    assert_eq!(
        orient2d(
            [pa[0], pa[1]],
            [pb[0], pb[1]],
            [p[m as usize][0], p[m as usize][1]]
        ),
        0.0
    );
    assert_eq!(validate(&p, &out), Ok(()));
    let o = RepairOptions {
        collapse_slivers: true,
        ..opts()
    };
    let r = repair(&p, &out, &o).unwrap();
    check_valid(&r);
    let s = r.report.slivers.clone().expect("sliver report");
    assert_eq!(s.collapsed.count, 1);
    assert_eq!(
        (r.positions.len(), r.triangles.len()),
        (p.len() - 1, t.len())
    );
    let xy = |v: u32| [r.positions[v as usize][0], r.positions[v as usize][1]];
    for &[a, b, c] in &r.triangles {
        assert!(orient2d(xy(a), xy(b), xy(c)) > 0.0);
    }
}

fn damaged(seed: u64, nv: u8, nf: u8) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let nv = usize::from(nv % 12) + 3;
    let nf = usize::from(nf % 40) + 1;
    let mut rng = Rng(seed);
    let p: Vec<[f64; 3]> = (0..nv)
        .map(|_| {
            [
                rng.below(3) as f64,
                rng.below(3) as f64,
                rng.below(2) as f64,
            ]
        })
        .collect();
    let t: Vec<[u32; 3]> = (0..nf)
        .map(|_| [0, 0, 0].map(|_: u32| rng.below(nv) as u32))
        .collect();
    (p, t)
}

/// The random damage of the next test really contains every kind of defect.
#[test]
fn random_damage_covers_every_repair_step() {
    let mut seen = [0usize; 9];
    for seed in 0..300u64 {
        let (p, t) = damaged(seed, (seed % 13) as u8, (seed * 7 % 41) as u8);
        let r = repair(&p, &t, &opts()).unwrap();
        let rep = &r.report;
        let counts = [
            rep.welded.count,
            rep.repeated_vertex.count,
            rep.zero_area.count,
            rep.duplicate.count,
            rep.non_manifold_faces.count,
            rep.orientation.flipped.count,
            rep.bowtie_vertices.count,
            rep.unreferenced.count,
        ];
        for (s, c) in seen.iter_mut().zip(counts) {
            *s += usize::from(c > 0);
        }
        let o = RepairOptions {
            collapse_slivers: true,
            ..opts()
        };
        let r = repair(&p, &t, &o).unwrap();
        seen[8] += r
            .report
            .slivers
            .map_or(0, |s| usize::from(s.collapsed.count > 0));
    }
    assert!(seen.iter().all(|&s| s > 0), "{seen:?}");
}

/// Random damaged input (random triangles over a few vertices on a coarse
/// grid, so welds, degenerate faces, duplicates, non-manifold edges, bowties
/// and orientation conflicts all occur): repair always yields arrays the
/// builder accepts, accounts for every face, and the builder agrees with
/// `validate` on the raw input.
#[test]
fn quickcheck_random_damage_always_repairs_to_a_buildable_mesh() {
    fn prop(seed: u64, nv: u8, nf: u8) -> TestResult {
        let (p, t) = damaged(seed, nv, nf);
        let raw_ok = Mesh3::from_indexed(&p, &t).is_ok();
        if raw_ok != validate(&p, &t).is_ok() {
            return TestResult::error(format!("builder and validate disagree on {t:?}"));
        }
        for collapse_slivers in [false, true] {
            let o = RepairOptions {
                collapse_slivers,
                ..RepairOptions::default()
            };
            let r = match repair(&p, &t, &o) {
                Ok(r) => r,
                Err(e) => return TestResult::error(e.to_string()),
            };
            let Ok(mesh) = Mesh3::from_indexed(&r.positions, &r.triangles) else {
                return TestResult::error(format!("builder rejects the repair of {p:?} {t:?}"));
            };
            let kept: HashSet<u32> = r.face_source.iter().copied().collect();
            let removed: HashSet<u32> = r.removed.iter().map(|f| f.face).collect();
            let sources_ok = r.vertex_source.iter().enumerate().all(|(v, &s)| {
                p[s as usize] == r.positions[v] && r.vertex_map[s as usize].is_some()
            });
            if !(mesh.check().is_ok()
                && sources_ok
                && kept.len() == r.face_source.len()
                && kept.is_disjoint(&removed)
                && kept.len() + removed.len() == t.len()
                && removed.len() == r.report.faces_removed())
            {
                return TestResult::error(format!(
                    "collapse_slivers {collapse_slivers}: {p:?} {t:?}"
                ));
            }
        }
        TestResult::passed()
    }
    QuickCheck::new()
        .tests(400)
        .quickcheck(prop as fn(u64, u8, u8) -> TestResult);
}

#[test]
fn glued_tetrahedra_lose_only_their_internal_face() {
    // Two tetrahedra sharing face 0-1-2; the soup lists the shared face once
    // per tetrahedron (in opposite orientations), the first one first.
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.2, 0.2, 1.0],
        [0.2, 0.2, -1.0],
    ];
    let t = vec![
        [0, 1, 2],
        [0, 3, 1],
        [1, 3, 2],
        [2, 3, 0],
        [0, 2, 1],
        [0, 1, 4],
        [1, 2, 4],
        [2, 0, 4],
    ];
    let (sp, st) = soup(&p, &t, &mut Rng(8), false);
    let r = repair(&sp, &st, &opts()).unwrap();
    check_valid(&r);
    assert_eq!(r.report.duplicate.count, 1);
    assert_eq!(r.report.non_manifold_edges.count, 3);
    assert_eq!(r.report.non_manifold_faces.count, 1);
    assert_eq!((r.positions.len(), r.triangles.len()), (5, 6));
    assert!(is_closed(&r.triangles));
    assert_eq!(euler(&r.positions, &r.triangles), 2);
    assert!(volume6(&r.positions, &r.triangles) > 0.0);
}
