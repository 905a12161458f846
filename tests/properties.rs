//! Property tests: random edit sequences on random meshes never break an
//! invariant, refused edits change nothing, and edits undo as expected.

mod common;

use common::shapes::{self, face_set};
use halfmesh::mesh::{EdgeAttr, FaceAttr, Rule, VertexAttr};
use halfmesh::{EdgeId, HalfedgeId, Mesh, Mesh2, Mesh3, Point, VertexId};
use quickcheck::{Gen, QuickCheck, TestResult};
use std::cell::Cell;

thread_local! {
    /// Successful flips, splits and collapses in this test's thread, so a
    /// property can insist that every kind of edit was really exercised.
    static DONE: [Cell<usize>; 4] = const { [Cell::new(0), Cell::new(0), Cell::new(0), Cell::new(0)] };
}

/// A test mesh with the Euler characteristic and boundary-loop count its
/// construction implies.
enum Case {
    Planar(Mesh2, i64, usize),
    Surface(Mesh3, i64, usize),
}

/// Builds one of several mesh families from `kind` and `seed`.
fn make_case(kind: u8, seed: u64) -> Option<Case> {
    let s = seed as usize;
    Some(match kind % 6 {
        0 => Case::Planar(common::random_planar(6 + s % 25, seed)?, 1, 1),
        1 => Case::Surface(shapes::icosphere(1 + (s % 2) as u32), 2, 0),
        2 => {
            let holes = 1 + s % 4;
            let m = shapes::holed_icosphere(1, holes, seed);
            let b = m.boundary_loops().len();
            Case::Surface(m, 2 - b as i64, b)
        }
        3 => Case::Planar(
            shapes::annulus(5 + (s % 6) as u32, 2 + (s % 3) as u32),
            0,
            2,
        ),
        4 => Case::Surface(shapes::grid3(3 + (s % 4) as u32), 1, 1),
        _ => Case::Planar(shapes::grid2(3 + (s % 4) as u32), 1, 1),
    })
}

/// One edit: which operation, which element (by index into the current
/// element list) and whether to use a non-default point.
type Op = (u8, u32, bool);

fn nth_edge<P: Point>(m: &Mesh<P>, i: u32) -> Option<EdgeId> {
    let n = m.n_edges();
    (n > 0).then(|| m.edges().nth(i as usize % n)).flatten()
}

fn nth_halfedge<P: Point>(m: &Mesh<P>, i: u32) -> Option<HalfedgeId> {
    let n = m.n_halfedges();
    (n > 0).then(|| m.halfedges().nth(i as usize % n)).flatten()
}

fn counts<P: Point>(m: &Mesh<P>) -> [i64; 3] {
    [m.n_vertices(), m.n_edges(), m.n_faces()].map(|x| x as i64)
}

/// Applies `op`, then asserts the invariants, the expected element counts, the
/// Euler characteristic and boundary-loop count, or — on refusal — an
/// unchanged mesh and agreement with the dry run.
fn apply<P: Point>(m: &mut Mesh<P>, op: Op, chi: i64, loops: usize) {
    let before = m.to_indexed();
    let c0 = counts(m);
    let (kind, i, alt) = op;
    let delta: [i64; 3] = match kind % 3 {
        0 => {
            let Some(e) = nth_edge(m, i) else { return };
            let dry = m.can_flip(e);
            let r = m.flip(e);
            assert_eq!(dry, r, "can_flip and flip disagree");
            if r.is_err() {
                assert_eq!(m.to_indexed(), before, "refused flip changed the mesh");
                return;
            }
            [0, 0, 0]
        }
        1 => {
            let Some(e) = nth_edge(m, i) else { return };
            let boundary = m.is_boundary_edge(e);
            let [a, b] = m.edge_vertices(e).unwrap();
            let (pa, pb) = (m.position(a).unwrap(), m.position(b).unwrap());
            let at = alt.then(|| P::midpoint(P::midpoint(pa, pb), pa));
            let dry = m.can_split(e, at);
            match m.split(e, at) {
                Ok(v) => {
                    assert_eq!(dry, Ok(()));
                    assert_eq!(m.position(v), Some(at.unwrap_or(P::midpoint(pa, pb))));
                    assert_eq!(m.degree(v), if boundary { 3 } else { 4 });
                    assert!(m.find_edge(a, b).is_none());
                    assert!(m.find_edge(a, v).is_some() && m.find_edge(v, b).is_some());
                    if boundary {
                        [1, 2, 1]
                    } else {
                        [1, 3, 2]
                    }
                }
                Err(err) => {
                    assert_eq!(dry, Err(err));
                    assert_eq!(m.to_indexed(), before, "refused split changed the mesh");
                    return;
                }
            }
        }
        _ => {
            let Some(h) = nth_halfedge(m, i) else { return };
            let boundary = m.is_boundary_edge(h.edge());
            let (u, v) = (m.origin(h).unwrap(), m.tip(h).unwrap());
            let (pu, pv) = (m.position(u).unwrap(), m.position(v).unwrap());
            let at = alt.then(|| P::midpoint(pu, pv));
            let dry = m.can_collapse(h, at);
            match m.collapse(h, at) {
                Ok(s) => {
                    assert_eq!(dry, Ok(()));
                    assert_eq!(s, v, "the tip survives");
                    assert!(!m.contains_vertex(u));
                    assert!(!m.contains_halfedge(h));
                    assert_eq!(m.position(v), Some(at.unwrap_or(pv)));
                    if boundary {
                        [-1, -2, -1]
                    } else {
                        [-1, -3, -2]
                    }
                }
                Err(err) => {
                    assert_eq!(dry, Err(err));
                    assert_eq!(m.to_indexed(), before, "refused collapse changed the mesh");
                    return;
                }
            }
        }
    };
    DONE.with(|d| {
        let c = &d[(kind % 3) as usize];
        c.set(c.get() + 1)
    });
    if let Err(e) = m.check() {
        panic!("invariant broken after op {op:?}: {e}");
    }
    let c1 = counts(m);
    assert_eq!(
        [c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]],
        delta,
        "element counts after op {op:?}"
    );
    assert_eq!(m.euler_characteristic(), chi);
    assert_eq!(m.boundary_loops().len(), loops);
}

fn run_ops<P: Point>(m: &mut Mesh<P>, ops: &[Op], chi: i64, loops: usize) {
    m.check().expect("test meshes start valid");
    assert_eq!(m.euler_characteristic(), chi);
    assert_eq!(m.boundary_loops().len(), loops);
    for &op in ops {
        apply(m, op, chi, loops);
    }
}

fn qc(tests: u64) -> QuickCheck {
    QuickCheck::new()
        .tests(tests)
        .max_tests(10 * tests)
        .rng(Gen::new(40))
}

#[test]
fn random_edit_sequences_keep_every_invariant() {
    fn prop(kind: u8, seed: u64, ops: Vec<Op>) -> TestResult {
        match make_case(kind, seed) {
            None => return TestResult::discard(),
            Some(Case::Planar(mut m, chi, b)) => run_ops(&mut m, &ops, chi, b),
            Some(Case::Surface(mut m, chi, b)) => run_ops(&mut m, &ops, chi, b),
        }
        TestResult::passed()
    }
    qc(400).quickcheck(prop as fn(u8, u64, Vec<Op>) -> TestResult);
    let done = DONE.with(|d| [d[0].get(), d[1].get(), d[2].get()]);
    for (name, n) in ["flips", "splits", "collapses"].iter().zip(done) {
        assert!(n > 100, "too few successful {name}: {n}");
    }
}

/// Every edge that flips flips back to the same faces.
fn flip_twice<P: Point>(m: &mut Mesh<P>) {
    let orig = face_set(m);
    let edges: Vec<EdgeId> = m.edges().collect();
    let mut flipped = 0;
    for e in edges {
        let [a, b] = m.edge_vertices(e).unwrap();
        if m.flip(e).is_err() {
            continue;
        }
        flipped += 1;
        m.check().unwrap();
        assert!(m.find_edge(a, b).is_none());
        m.flip(e).expect("a flipped edge flips back");
        m.check().unwrap();
        assert_eq!(face_set(m), orig);
        let [x, y] = m.edge_vertices(e).unwrap();
        assert!([x, y] == [a, b] || [x, y] == [b, a]);
    }
    DONE.with(|d| d[3].set(d[3].get() + flipped));
}

#[test]
fn flip_twice_is_identity() {
    fn prop(kind: u8, seed: u64, ops: Vec<Op>) -> TestResult {
        // Scramble the mesh a little first so not only pristine meshes are tried.
        match make_case(kind, seed) {
            None => return TestResult::discard(),
            Some(Case::Planar(mut m, chi, b)) => {
                run_ops(&mut m, &ops[..ops.len().min(8)], chi, b);
                flip_twice(&mut m);
            }
            Some(Case::Surface(mut m, chi, b)) => {
                run_ops(&mut m, &ops[..ops.len().min(8)], chi, b);
                flip_twice(&mut m);
            }
        }
        TestResult::passed()
    }
    qc(150).quickcheck(prop as fn(u8, u64, Vec<Op>) -> TestResult);
    let n = DONE.with(|d| d[3].get());
    assert!(n > 1000, "too few flips tried twice: {n}");
}

/// Splitting an edge and collapsing the new vertex back into an endpoint
/// restores the faces (as vertex-handle triples) and positions.
fn split_collapse<P: Point>(m: &mut Mesh<P>, picks: &[u32]) {
    let orig = face_set(m);
    let pos: Vec<(VertexId, P)> = m.vertices().map(|v| (v, m.position(v).unwrap())).collect();
    for &i in picks {
        let e = nth_edge(m, i).unwrap();
        let [a, b] = m.edge_vertices(e).unwrap();
        let Ok(mid) = m.split(e, None) else {
            // Only a planar midpoint that rounds off the segment is refused.
            assert!(P::DIM == 2);
            continue;
        };
        m.check().unwrap();
        let h = m
            .find_halfedge(mid, if i % 2 == 0 { a } else { b })
            .unwrap();
        let keep = m.tip(h).unwrap();
        let at = m.position(keep);
        let s = m
            .collapse(h, at)
            .expect("collapsing a split vertex back is valid");
        assert_eq!(s, keep);
        m.check().unwrap();
        assert!(!m.contains_vertex(mid));
        assert_eq!(face_set(m), orig);
        for &(v, p) in &pos {
            assert_eq!(m.position(v), Some(p));
        }
    }
}

#[test]
fn split_then_collapse_restores_connectivity() {
    fn prop(kind: u8, seed: u64, ops: Vec<Op>, picks: Vec<u32>) -> TestResult {
        match make_case(kind, seed) {
            None => return TestResult::discard(),
            Some(Case::Planar(mut m, chi, b)) => {
                run_ops(&mut m, &ops[..ops.len().min(8)], chi, b);
                split_collapse(&mut m, &picks);
            }
            Some(Case::Surface(mut m, chi, b)) => {
                run_ops(&mut m, &ops[..ops.len().min(8)], chi, b);
                split_collapse(&mut m, &picks);
            }
        }
        TestResult::passed()
    }
    qc(200).quickcheck(prop as fn(u8, u64, Vec<Op>, Vec<u32>) -> TestResult);
}

/// Attribute columns of every kind ride along `ops`: an interpolated copy of
/// the positions stays equal to them (splits and collapses here put vertices
/// on the edited edge), inherited labels only ever take values that existed,
/// and compaction keeps every row.
fn attributes_follow<P: Point>(m: &mut Mesh<P>, ops: &[Op], chi: i64, loops: usize) {
    let pos: VertexAttr<[f64; 3]> = m
        .add_vertex_attribute("pos", [f64::NAN; 3], Rule::interpolate())
        .unwrap();
    let id: VertexAttr<u32> = m
        .add_vertex_attribute("id", u32::MAX, Rule::inherit())
        .unwrap();
    let ef: EdgeAttr<u32> = m.add_edge_attribute("label", 0).unwrap();
    let ff: FaceAttr<u32> = m.add_face_attribute("label", u32::MAX).unwrap();
    let ix = m.to_indexed();
    let p3: Vec<[f64; 3]> = ix.positions.iter().map(|p| p.to_3d()).collect();
    m.set_attr_rows(pos, &p3).unwrap();
    let nv = ix.positions.len() as u32;
    m.set_attr_rows(id, &(0..nv).collect::<Vec<_>>()).unwrap();
    let ne = m.n_edges() as u32;
    m.set_attr_rows(ef, &(1..=ne).collect::<Vec<_>>()).unwrap();
    let nf = m.n_faces() as u32;
    m.set_attr_rows(ff, &(0..nf).collect::<Vec<_>>()).unwrap();
    for &op in ops {
        apply(m, op, chi, loops);
    }
    let scale = p3.iter().flatten().fold(1.0f64, |s, c| s.max(c.abs()));
    for v in m.vertices() {
        let want = m.position(v).unwrap().to_3d();
        let got = m.attr(pos, v).unwrap();
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= 1e-12 * scale,
                "interpolated position {got:?} != {want:?}"
            );
        }
        assert!(*m.attr(id, v).unwrap() < nv);
    }
    assert!(m.edges().all(|e| *m.attr(ef, e).unwrap() <= ne));
    assert!(m.faces().all(|f| *m.attr(ff, f).unwrap() < nf));
    let c = m.compacted().unwrap();
    assert_eq!(c.attr_rows(pos).unwrap(), m.attr_rows(pos).unwrap());
    assert_eq!(c.attr_rows(ff).unwrap(), m.attr_rows(ff).unwrap());
    let labels = |m: &Mesh<P>| {
        let mut l: Vec<([u32; 2], u32)> = m
            .edges()
            .map(|e| {
                let [a, b] = m.edge_vertices(e).unwrap();
                let (a, b) = (*m.attr(id, a).unwrap(), *m.attr(id, b).unwrap());
                ([a.min(b), a.max(b)], *m.attr(ef, e).unwrap())
            })
            .collect();
        l.sort_unstable();
        l
    };
    assert_eq!(labels(&c), labels(m));
}

#[test]
fn attributes_follow_random_edits() {
    fn prop(kind: u8, seed: u64, ops: Vec<Op>) -> TestResult {
        match make_case(kind, seed) {
            None => return TestResult::discard(),
            Some(Case::Planar(mut m, chi, b)) => attributes_follow(&mut m, &ops, chi, b),
            Some(Case::Surface(mut m, chi, b)) => attributes_follow(&mut m, &ops, chi, b),
        }
        TestResult::passed()
    }
    qc(200).quickcheck(prop as fn(u8, u64, Vec<Op>) -> TestResult);
}

#[test]
fn shapes_are_what_they_claim() {
    for kind in 0..6u8 {
        for seed in 0..8u64 {
            match make_case(kind, seed) {
                Some(Case::Planar(m, chi, b)) => {
                    m.check().unwrap();
                    assert_eq!(
                        (m.euler_characteristic(), m.boundary_loops().len()),
                        (chi, b)
                    );
                }
                Some(Case::Surface(m, chi, b)) => {
                    m.check().unwrap();
                    assert_eq!(
                        (m.euler_characteristic(), m.boundary_loops().len()),
                        (chi, b)
                    );
                }
                None => {}
            }
        }
    }
    // Every annulus the tests and the fuzz target build is valid.
    for k in 5..13 {
        for rings in 2..5 {
            let m = shapes::annulus(k, rings);
            m.check().unwrap();
            assert_eq!(m.boundary_loops().len(), 2);
        }
    }
    // Holes really appear.
    let m = shapes::holed_icosphere(1, 3, 7);
    assert!(!m.boundary_loops().is_empty());
    assert_eq!(m.n_faces() + m.boundary_loops().len(), 80);
}
