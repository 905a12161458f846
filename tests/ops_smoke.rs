//! Direct tests of the local edits on small meshes.

use halfmesh::improve::delaunay::{is_delaunay, make_delaunay, DelaunayOptions};
use halfmesh::{CollapseError, FlipError, Mesh2, Mesh3, SplitError};

fn grid(n: u32) -> Mesh2 {
    let mut p = Vec::new();
    for j in 0..n {
        for i in 0..n {
            p.push([i as f64, j as f64]);
        }
    }
    let mut f = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            f.push([v, v + 1, v + n + 1]);
            f.push([v, v + n + 1, v + n]);
        }
    }
    Mesh2::from_indexed(&p, &f).unwrap()
}

fn octahedron() -> Mesh3 {
    let p = [
        [1., 0., 0.],
        [-1., 0., 0.],
        [0., 1., 0.],
        [0., -1., 0.],
        [0., 0., 1.],
        [0., 0., -1.],
    ];
    let f = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    Mesh3::from_indexed(&p, &f).unwrap()
}

#[test]
fn round_trip_and_counts() {
    let m = grid(4);
    m.check().unwrap();
    assert_eq!(m.n_vertices(), 16);
    assert_eq!(m.n_faces(), 18);
    assert_eq!(m.n_edges(), 33);
    assert_eq!(m.boundary_loops().len(), 1);
    assert_eq!(m.boundary_loops()[0].len(), 12);
    let ix = m.to_indexed();
    let m2 = Mesh2::from_indexed(&ix.positions, &ix.faces).unwrap();
    assert_eq!(m2.to_indexed().faces, ix.faces);
    let o = octahedron();
    o.check().unwrap();
    assert_eq!(o.euler_characteristic(), 2);
    assert!(o.boundary_loops().is_empty());
}

#[test]
fn flip_twice_is_identity() {
    let mut m = grid(4);
    let before = m.to_indexed();
    let mut flipped = 0;
    let edges: Vec<_> = m.edges().collect();
    for e in edges {
        let snapshot = m.to_indexed();
        match m.flip(e) {
            Ok(()) => {
                m.check().unwrap();
                m.flip(e).unwrap();
                m.check().unwrap();
                flipped += 1;
                let mut a = m.to_indexed().faces;
                let mut b = before.faces.clone();
                for f in a.iter_mut().chain(b.iter_mut()) {
                    let k = (0..3).min_by_key(|&k| f[k]).unwrap();
                    f.rotate_left(k);
                }
                a.sort();
                b.sort();
                assert_eq!(a, b);
            }
            Err(err) => {
                assert!(matches!(
                    err,
                    FlipError::Boundary | FlipError::NotConvex | FlipError::WouldDuplicateEdge
                ));
                assert_eq!(m.to_indexed(), snapshot);
            }
        }
    }
    assert!(flipped > 0);
}

#[test]
fn flip_rejections() {
    let mut m = grid(3);
    let b = m.edges().find(|&e| m.is_boundary_edge(e)).unwrap();
    assert_eq!(m.flip(b), Err(FlipError::Boundary));
    // A dart whose new diagonal would pass exactly through a corner: flat.
    let mut dart = Mesh2::from_indexed(
        &[[0., 0.], [2., 0.], [1., 1.], [3., -1.]],
        &[[0, 1, 2], [1, 0, 3]],
    )
    .unwrap();
    let e = dart.edges().find(|&e| !dart.is_boundary_edge(e)).unwrap();
    assert_eq!(dart.flip(e), Err(FlipError::NotConvex));
    // Moving the corner in makes it reflex; out makes it convex.
    let v1 = dart.vertices().nth(1).unwrap();
    dart.set_position(v1, [1.9, 0.0]);
    assert_eq!(dart.flip(e), Err(FlipError::NotConvex));
    dart.set_position(v1, [2.1, 0.0]);
    dart.flip(e).unwrap();
    dart.check().unwrap();
    // On a surface, the same flip is purely topological and allowed.
    let mut o = octahedron();
    let e = o.edges().next().unwrap();
    o.flip(e).unwrap();
    o.check().unwrap();
    // Degree-3 endpoint: flipping again around a degree-3 vertex duplicates an edge.
    let v = o.vertices().find(|&v| o.degree(v) == 3).unwrap();
    let h = o.vertex_halfedge(v).unwrap();
    assert_eq!(o.flip(h.edge()), Err(FlipError::WouldDuplicateEdge));
}

#[test]
fn split_then_collapse_restores() {
    let mut m = grid(4);
    let before = m.to_indexed().faces;
    let edges: Vec<_> = m.edges().collect();
    for e in edges {
        let [a, b] = m.edge_vertices(e).unwrap();
        let mid = m.split(e, None).unwrap();
        m.check().unwrap();
        assert_eq!(m.n_vertices(), 17);
        let h = m.find_halfedge(mid, a).unwrap();
        let keep = m.position(a);
        let s = m.collapse(h, keep).unwrap();
        assert_eq!(s, a);
        m.check().unwrap();
        assert!(m.find_edge(a, b).is_some());
        let mut x = m.to_indexed().faces;
        let mut y = before.clone();
        for f in x.iter_mut().chain(y.iter_mut()) {
            let k = (0..3).min_by_key(|&k| f[k]).unwrap();
            f.rotate_left(k);
        }
        x.sort();
        y.sort();
        assert_eq!(x, y);
    }
}

#[test]
fn reserve_makes_room_for_the_splits() {
    let mut m = grid(6);
    let edges: Vec<_> = m.edges().collect();
    m.reserve(edges.len(), 3 * edges.len(), 2 * edges.len());
    let bytes = m.memory_bytes();
    for e in edges {
        m.split(e, None).unwrap();
    }
    m.check().unwrap();
    // 85 edges (20 on the boundary): each adds a vertex and one face per side.
    assert_eq!((m.n_vertices(), m.n_faces()), (36 + 85, 50 + 2 * 65 + 20));
    assert_eq!(m.memory_bytes(), bytes, "no array grew");
}

#[test]
fn split_rejections_and_tags() {
    let mut m = grid(3);
    let e = m.edges().find(|&e| m.is_boundary_edge(e)).unwrap();
    m.set_edge_tag(e, 7);
    let [a, b] = m.edge_vertices(e).unwrap();
    let pa = m.position(a).unwrap();
    let pb = m.position(b).unwrap();
    // A point beyond an endpoint flattens or inverts a new triangle.
    let far = [2.0 * pb[0] - pa[0], 2.0 * pb[1] - pa[1]];
    assert_eq!(m.split(e, Some(far)), Err(SplitError::WouldInvert));
    assert_eq!(
        m.split(e, Some([f64::NAN, 0.0])),
        Err(SplitError::NonFinitePoint)
    );
    let v = m.split(e, None).unwrap();
    m.check().unwrap();
    assert_eq!(m.vertex_tag(v), Some(7));
    assert!(m.is_boundary_vertex(v));
    let e1 = m.find_edge(a, v).unwrap();
    let e2 = m.find_edge(v, b).unwrap();
    assert_eq!(m.edge_tag(e1), Some(7));
    assert_eq!(m.edge_tag(e2), Some(7));
}

#[test]
fn collapse_rules() {
    let mut m = grid(4);
    // Interior edge joining two boundary vertices: (0,1)-(1,0)? In this grid the
    // diagonal from (1,0) to (0,1) does not exist; use the edge (1,0)-(1,1)... it
    // has one boundary end. Build the pinch case: corner vertex 1 and vertex 4
    // are both on the boundary and joined by the interior edge 1 - 5? No: find one.
    let e = m
        .edges()
        .find(|&e| {
            let [a, b] = m.edge_vertices(e).unwrap();
            !m.is_boundary_edge(e) && m.is_boundary_vertex(a) && m.is_boundary_vertex(b)
        })
        .unwrap();
    let before = m.to_indexed();
    assert_eq!(
        m.collapse(e.halfedge(0), None),
        Err(CollapseError::BothEndsOnBoundary)
    );
    assert_eq!(m.to_indexed(), before);
    // Single triangle: cannot lose its last face.
    let mut t = Mesh2::from_indexed(&[[0., 0.], [1., 0.], [0., 1.]], &[[0, 1, 2]]).unwrap();
    let e = t.edges().next().unwrap();
    assert!(matches!(
        t.collapse(e.halfedge(0), None),
        Err(CollapseError::TooSmall | CollapseError::BoundaryLoopTooShort)
    ));
    // Tetrahedron: every collapse would leave two faces on the same three vertices.
    let mut tet = Mesh3::from_indexed(
        &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
        &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    )
    .unwrap();
    for e in tet.edges().collect::<Vec<_>>() {
        assert_eq!(
            tet.collapse(e.halfedge(1), None),
            Err(CollapseError::LinkCondition)
        );
    }
    // Octahedron: an edge collapse is fine and leaves a valid closed mesh.
    let mut o = octahedron();
    let h = o.edges().next().unwrap().halfedge(0);
    o.collapse(h, None).unwrap();
    o.check().unwrap();
    assert_eq!((o.n_vertices(), o.n_faces()), (5, 6));
    // ... and then a vertex of degree 3 has a neighbour pair that fails the link condition.
    let refused = o
        .halfedges()
        .filter(|&h| o.can_collapse(h, None) == Err(CollapseError::LinkCondition))
        .count();
    assert!(refused > 0);
    // Planar inversion: collapsing a vertex onto a far point.
    let mut m = grid(4);
    let c = m.vertices().nth(5).unwrap(); // interior (1,1)
    let n = m.vertices().nth(6).unwrap(); // interior (2,1)
    let h = m.find_halfedge(c, n).unwrap();
    assert_eq!(
        m.collapse(h, Some([10.0, 10.0])),
        Err(CollapseError::WouldInvert)
    );
    let v = m.collapse(h, None).unwrap();
    assert_eq!(v, n);
    m.check().unwrap();
    assert_eq!(m.n_faces(), 16);
}

#[test]
fn delaunay_on_a_sheared_grid() {
    let mut m = grid(6);
    // Shear so that many diagonals become non-Delaunay.
    let vs: Vec<_> = m.vertices().collect();
    for v in vs {
        let p = m.position(v).unwrap();
        m.set_position(v, [p[0] + 0.9 * p[1], p[1] * 0.8]);
    }
    m.check().unwrap();
    let opt = DelaunayOptions::default();
    assert!(!is_delaunay(&m, &opt));
    let r = make_delaunay(&mut m);
    assert!(r.flips > 0);
    assert_eq!(r.remaining, 0);
    m.check().unwrap();
    assert!(is_delaunay(&m, &opt));
}
