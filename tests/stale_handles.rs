//! Handles of deleted elements are detected everywhere: `None`, `false` or
//! `Err(Stale)`, never a panic or another element.

mod common;

use common::shapes;
use halfmesh::{CollapseError, FlipError, Mesh, Point, SplitError};

fn stale_after_collapse<P: Point>(mut m: Mesh<P>) {
    // An interior half-edge that can collapse.
    let h = m
        .halfedges()
        .find(|&h| !m.is_boundary_edge(h.edge()) && m.can_collapse(h, None).is_ok())
        .expect("a collapsible edge");
    let u = m.origin(h).unwrap();
    let v = m.tip(h).unwrap();
    let f0 = m.face(h).unwrap();
    let f1 = m.face(h.twin()).unwrap();
    let dead_prev = m.prev(h).unwrap(); // c -> u: merged away
    let pu = m.position(u).unwrap();
    m.set_vertex_tag(u, 9);
    let survivor = m.collapse(h, None).unwrap();
    assert_eq!(survivor, v);
    m.check().unwrap();

    // Vertex queries.
    assert!(!m.contains_vertex(u));
    assert_eq!(m.position(u), None);
    assert!(!m.set_position(u, pu));
    assert_eq!(m.vertex_tag(u), None);
    assert!(!m.set_vertex_tag(u, 1));
    assert_eq!(m.vertex_halfedge(u), None);
    assert_eq!(m.outgoing(u).count(), 0);
    assert_eq!(m.neighbors(u).count(), 0);
    assert_eq!(m.vertex_faces(u).count(), 0);
    assert_eq!(m.degree(u), 0);
    assert!(!m.is_boundary_vertex(u));
    assert!(!m.is_isolated_vertex(u));
    assert_eq!(m.find_halfedge(u, v), None);
    assert_eq!(m.find_halfedge(v, u), None);
    assert_eq!(m.find_edge(v, u), None);
    assert!(m.neighbors(v).all(|w| w != u));

    // Half-edge and edge queries.
    for g in [h, h.twin(), dead_prev, dead_prev.twin()] {
        assert!(!m.contains_halfedge(g));
        assert_eq!(m.next(g), None);
        assert_eq!(m.prev(g), None);
        assert_eq!(m.twin(g), None);
        assert_eq!(m.origin(g), None);
        assert_eq!(m.tip(g), None);
        assert_eq!(m.face(g), None);
        assert!(!m.is_boundary_halfedge(g));
        assert_eq!(m.collapse(g, None), Err(CollapseError::Stale));
        assert_eq!(m.can_collapse(g, None), Err(CollapseError::Stale));
    }
    for e in [h.edge(), dead_prev.edge()] {
        assert!(!m.contains_edge(e));
        assert_eq!(m.edge_vertices(e), None);
        assert_eq!(m.edge_tag(e), None);
        assert!(!m.set_edge_tag(e, 3));
        assert!(!m.is_boundary_edge(e));
        assert_eq!(m.flip(e), Err(FlipError::Stale));
        assert_eq!(m.can_flip(e), Err(FlipError::Stale));
        assert_eq!(m.split(e, None), Err(SplitError::Stale));
        assert_eq!(m.can_split(e, None), Err(SplitError::Stale));
    }

    // Face queries.
    for f in [f0, f1] {
        assert!(!m.contains_face(f));
        assert_eq!(m.face_halfedge(f), None);
        assert_eq!(m.face_halfedges(f), None);
        assert_eq!(m.face_vertices(f), None);
        assert_eq!(m.face_positions(f), None);
        assert_eq!(m.face_tag(f), None);
        assert!(!m.set_face_tag(f, 2));
        assert!(!m.is_boundary_face(f));
    }
    let snapshot = m.to_indexed();

    // Refill the freed slots: old handles must not name the new elements.
    let mut fresh = Vec::new();
    for e in m.edges().take(6).collect::<Vec<_>>() {
        if let Ok(w) = m.split(e, None) {
            fresh.push(w);
        }
    }
    assert!(!fresh.is_empty());
    m.check().unwrap();
    assert!(fresh.iter().all(|&w| w != u));
    assert_eq!(m.position(u), None);
    assert_eq!(m.vertex_tag(u), None);
    for g in [h, dead_prev] {
        assert_eq!(m.origin(g), None);
        assert_eq!(m.flip(g.edge()), Err(FlipError::Stale));
        assert_eq!(m.split(g.edge(), None), Err(SplitError::Stale));
        assert_eq!(m.collapse(g, None), Err(CollapseError::Stale));
    }
    for f in [f0, f1] {
        assert_eq!(m.face_vertices(f), None);
    }
    assert_ne!(m.to_indexed(), snapshot);
    // Stale handles in the new mesh's element lists: none.
    assert!(m.vertices().all(|w| w != u));
    assert!(m.faces().all(|f| f != f0 && f != f1));
    assert!(m.edges().all(|e| e != h.edge() && e != dead_prev.edge()));
}

#[test]
fn planar_mesh_answers_stale_handles() {
    stale_after_collapse(shapes::grid2(5));
}

#[test]
fn surface_mesh_answers_stale_handles() {
    stale_after_collapse(shapes::icosphere(1));
    stale_after_collapse(shapes::holed_icosphere(1, 2, 3));
}

#[test]
fn null_handles_name_nothing() {
    let mut m = shapes::grid2(3);
    let before = m.to_indexed();
    let h = halfmesh::HalfedgeId::default();
    assert_eq!(m.origin(h), None);
    assert_eq!(m.next(h), None);
    assert_eq!(m.flip(h.edge()), Err(FlipError::Stale));
    assert_eq!(m.split(h.edge(), None), Err(SplitError::Stale));
    assert_eq!(m.collapse(h, None), Err(CollapseError::Stale));
    assert_eq!(m.position(Default::default()), None);
    assert_eq!(m.face_vertices(Default::default()), None);
    assert_eq!(m.to_indexed(), before);
}
