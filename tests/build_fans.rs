//! The builder's fan test: every vertex's faces must form one fan.

use halfmesh::{BuildError, Mesh3};

fn tet(o: u32, a: u32, b: u32, c: u32) -> [[u32; 3]; 4] {
    [[o, b, a], [o, a, c], [a, b, c], [o, c, b]]
}

#[test]
fn two_closed_fans_at_a_vertex_are_refused() {
    // Two tetrahedra sharing only vertex 0: two closed fans, no boundary at all.
    let p: Vec<[f64; 3]> = (0..7).map(|i| [i as f64, (i * i) as f64, 1.0]).collect();
    let mut f = tet(0, 1, 2, 3).to_vec();
    f.extend(tet(0, 4, 5, 6));
    assert_eq!(
        Mesh3::from_indexed(&p, &f).err(),
        Some(BuildError::NonManifoldVertex { vertex: 0 })
    );
    // Each alone is fine.
    Mesh3::from_indexed(&p, &tet(0, 1, 2, 3))
        .unwrap()
        .check()
        .unwrap();
}

#[test]
fn closed_fan_plus_open_fan_is_refused() {
    // A tetrahedron and a separate triangle touching it at vertex 0.
    let p: Vec<[f64; 3]> = (0..6).map(|i| [i as f64, (i * i) as f64, 1.0]).collect();
    let mut f = tet(0, 1, 2, 3).to_vec();
    f.push([0, 4, 5]);
    assert_eq!(
        Mesh3::from_indexed(&p, &f).err(),
        Some(BuildError::NonManifoldVertex { vertex: 0 })
    );
}

#[test]
fn open_fans_round_trip() {
    // A fan of four triangles around vertex 0, open on one side.
    let p: Vec<[f64; 3]> = (0..6)
        .map(|i| [i as f64, 1.0 - (i % 2) as f64, 0.0])
        .collect();
    let f = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]];
    let m = Mesh3::from_indexed(&p, &f).unwrap();
    m.check().unwrap();
    assert_eq!(m.to_indexed().faces, f.to_vec());
    let v0 = m.vertices().next().unwrap();
    assert_eq!(m.degree(v0), 5);
    assert!(m.is_boundary_vertex(v0));
}
