//! Lawson flipping reaches spade's Delaunay triangulation from any valid start.

mod common;

use common::shapes::SplitMix;
use halfmesh::geom::incircle;
use halfmesh::geom::orient2d;
use halfmesh::improve::delaunay::{
    is_delaunay, make_delaunay, make_delaunay_after_moves, DelaunayOptions,
};
use halfmesh::Mesh2;
use quickcheck::{QuickCheck, TestResult};
use spade::{DelaunayTriangulation, Point2};

/// True when the Delaunay triangulation is unique: no interior edge has its
/// opposite corner exactly on the circumcircle (4 cocircular points).
fn in_general_position(m: &Mesh2) -> bool {
    m.edges().filter(|&e| !m.is_boundary_edge(e)).all(|e| {
        let h = e.halfedge(0);
        let p = |v| m.position(v).unwrap();
        let a = p(m.origin(h).unwrap());
        let b = p(m.tip(h).unwrap());
        let c = p(m.origin(m.prev(h).unwrap()).unwrap());
        let d = p(m.origin(m.prev(h.twin()).unwrap()).unwrap());
        incircle(a, b, c, d) != 0.0
    })
}

/// Scrambles a triangulation with random valid flips (each one checked by
/// the mesh: convex quads only), so it is valid but, usually, not Delaunay.
fn scramble(m: &mut Mesh2, rng: &mut SplitMix, tries: usize) -> usize {
    let edges: Vec<_> = m.edges().collect();
    let mut done = 0;
    for _ in 0..tries {
        let e = edges[rng.below(edges.len())];
        if m.flip(e).is_ok() {
            done += 1;
        }
    }
    m.check().expect("valid flips keep the mesh valid");
    done
}

/// Builds the mesh from spade's triangulation, scrambles it, flips it back
/// with `make_delaunay` and compares edge sets. `None` for a degenerate draw.
fn round_trip(n: usize, seed: u64) -> Option<(usize, usize)> {
    let pts = common::random_points(n, seed);
    let dt: DelaunayTriangulation<Point2<f64>> = common::spade_dt(&pts)?;
    let faces = common::spade_faces(&dt);
    if faces.is_empty() {
        return None;
    }
    let mut m = Mesh2::from_indexed(&pts, &faces).ok()?;
    m.check().expect("spade's triangles are counter-clockwise");
    if !in_general_position(&m) {
        return None;
    }
    let want = common::spade_edges(&dt);
    assert_eq!(common::mesh_edges(&m), want);
    let mut rng = SplitMix(seed ^ 0xdead_beef);
    let tries = 4 * m.n_edges();
    let scrambled = scramble(&mut m, &mut rng, tries);
    let opt = DelaunayOptions::default();
    let was_delaunay = is_delaunay(&m, &opt);
    let r = make_delaunay(&mut m);
    m.check().expect("Delaunay flips keep the mesh valid");
    assert_eq!(r.remaining, 0);
    assert!(is_delaunay(&m, &opt));
    assert_eq!(common::mesh_edges(&m), want, "n = {n}, seed = {seed}");
    if !was_delaunay {
        assert!(r.flips > 0);
    }
    Some((scrambled, r.flips))
}

#[test]
fn make_delaunay_recovers_spade_triangulation() {
    fn prop(n: u8, seed: u64) -> TestResult {
        match round_trip(4 + n as usize % 60, seed) {
            Some(_) => TestResult::passed(),
            None => TestResult::discard(),
        }
    }
    QuickCheck::new()
        .tests(150)
        .max_tests(1500)
        .quickcheck(prop as fn(u8, u64) -> TestResult);
}

#[test]
fn larger_point_sets() {
    let mut flips = 0;
    for seed in 0..4 {
        if let Some((s, f)) = round_trip(600, seed) {
            assert!(s > 0);
            flips += f;
        }
    }
    assert!(
        flips > 100,
        "scrambled meshes needed real work: {flips} flips"
    );
}

/// A fan from the leftmost point over points sorted by angle: a valid
/// triangulation of a star-shaped polygon, far from Delaunay, whose
/// boundary is not the convex hull; the constrained result must still be
/// Delaunay inside the fixed boundary.
#[test]
fn fan_triangulation_becomes_delaunay() {
    let mut rng = SplitMix(11);
    let n = 40;
    let mut pts: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = std::f64::consts::PI * (i as f64 + 0.5 * rng.unit()) / n as f64;
            let r = 1.0 + 0.3 * rng.unit();
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    pts.push([0.0, -0.05]); // the fan's centre, below all others
    let c = n as u32;
    let faces: Vec<[u32; 3]> = (0..c - 1).map(|i| [c, i, i + 1]).collect();
    let mut m = Mesh2::from_indexed(&pts, &faces).unwrap();
    m.check().unwrap();
    let opt = DelaunayOptions::default();
    assert!(!is_delaunay(&m, &opt));
    let r = make_delaunay(&mut m);
    assert!(r.flips > 0);
    assert_eq!(r.remaining, 0);
    assert!(is_delaunay(&m, &opt));
    m.check().unwrap();
}

/// Moves up to `k` interior vertices of `m` at random, each only as far as
/// keeps its triangles counter-clockwise (exact), and returns them.
fn jiggle(m: &mut Mesh2, rng: &mut SplitMix, k: usize, reach: f64) -> Vec<halfmesh::VertexId> {
    let inner: Vec<_> = m.vertices().filter(|&v| !m.is_boundary_vertex(v)).collect();
    let mut moved = Vec::new();
    for _ in 0..k.min(inner.len()) {
        let v = inner[rng.below(inner.len())];
        let p = m.position(v).unwrap();
        let mut d = [reach * (rng.unit() - 0.5), reach * (rng.unit() - 0.5)];
        for _ in 0..20 {
            let q = [p[0] + d[0], p[1] + d[1]];
            m.set_position(v, q);
            let ccw = m.vertex_faces(v).collect::<Vec<_>>().iter().all(|&f| {
                let c = m.face_vertices(f).unwrap().map(|w| m.position(w).unwrap());
                orient2d(c[0], c[1], c[2]) > 0.0
            });
            if ccw {
                moved.push(v);
                break;
            }
            m.set_position(v, p);
            d = [0.5 * d[0], 0.5 * d[1]];
        }
    }
    moved
}

/// After a few vertices of a Delaunay mesh move, flipping only around them
/// gives the same triangulation as a full pass, and a Delaunay one.
#[test]
fn flips_after_moves_match_a_full_pass() {
    fn prop(n: u8, k: u8, seed: u64) -> TestResult {
        let pts = common::random_points(8 + n as usize % 200, seed);
        let Some(dt) = common::spade_dt(&pts) else {
            return TestResult::discard();
        };
        let faces = common::spade_faces(&dt);
        let Ok(mut m) = Mesh2::from_indexed(&pts, &faces) else {
            return TestResult::discard();
        };
        let mut rng = SplitMix(seed ^ 0x5eed);
        let moved = jiggle(&mut m, &mut rng, 1 + k as usize % 12, 2.0);
        if moved.is_empty() || !in_general_position(&m) {
            return TestResult::discard();
        }
        let opt = DelaunayOptions::default();
        let mut full = m.clone();
        make_delaunay(&mut full);
        let r = make_delaunay_after_moves(&mut m, moved, &opt);
        m.check().expect("flips keep the mesh valid");
        assert_eq!(r.remaining, 0);
        assert!(is_delaunay(&m, &opt));
        assert_eq!(common::mesh_edges(&m), common::mesh_edges(&full));
        TestResult::passed()
    }
    QuickCheck::new()
        .tests(150)
        .max_tests(1500)
        .quickcheck(prop as fn(u8, u8, u64) -> TestResult);
}

/// The seeds matter: with the moved vertices left out, nothing is tested
/// and a mesh that needs flips keeps its non-Delaunay edges.
#[test]
fn flips_after_moves_start_from_the_moved_vertices() {
    let mut seen = 0;
    for seed in 0..40 {
        let pts = common::random_points(300, seed);
        let dt = common::spade_dt(&pts).unwrap();
        let faces = common::spade_faces(&dt);
        let mut m = Mesh2::from_indexed(&pts, &faces).unwrap();
        let mut rng = SplitMix(seed);
        let moved = jiggle(&mut m, &mut rng, 30, 3.0);
        let opt = DelaunayOptions::default();
        if is_delaunay(&m, &opt) {
            continue;
        }
        seen += 1;
        let r = make_delaunay_after_moves(&mut m, Vec::new(), &opt);
        assert_eq!(r.flips, 0);
        assert!(!is_delaunay(&m, &opt));
        let r = make_delaunay_after_moves(&mut m, moved, &opt);
        assert!(r.flips > 0);
        assert!(is_delaunay(&m, &opt));
    }
    assert!(seen > 10, "only {seen} draws needed flips");
}
