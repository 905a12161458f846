//! The Gmsh meshes of the deformation bench read with the figures of their README and
//! reference.json, and written back without loss.

use halfmesh::io::{msh, MeshData};
use std::path::PathBuf;

fn bench(case: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/bench")
        .join(case)
        .join(file)
}

/// `v x y z` lines of the bench OBJ, parsed independently of the OBJ reader.
fn obj_positions(case: &str) -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(bench(case, "mesh.obj")).unwrap();
    text.lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

fn reference(case: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(bench(case, "reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn check_case(case: &str, bodies: &[&str]) -> MeshData {
    let m = msh::read_msh(&bench(case, "mesh.msh")).unwrap();
    let r = reference(case);
    assert_eq!(m.triangles.len() as u64, r["triangles"].as_u64().unwrap());
    assert_eq!(m.positions.len() as u64, r["vertices"].as_u64().unwrap());
    assert_eq!(m.triangle_tags.len(), m.triangles.len());
    assert_eq!(m.line_tags.len(), m.lines.len());
    // Node tag t is vertex t-1 of mesh.obj: same coordinates, bit for bit.
    assert_eq!(m.positions, obj_positions(case));
    assert!(m.is_planar());
    // All triangles carry the 2D physical group `domain`.
    let domain = m.group_tag(2, "domain").expect("group domain");
    assert!(m.triangle_tags.iter().all(|&t| t == domain));
    let per_group = r["boundary_vertices_per_group"].as_object().unwrap();
    assert_eq!(per_group.len(), bodies.len() + 1);
    let mut total = 0;
    for name in std::iter::once(&"outer").chain(bodies) {
        let tag = m
            .group_tag(1, name)
            .unwrap_or_else(|| panic!("group {name}"));
        let n = m.line_vertices(tag).len();
        assert_eq!(n as u64, per_group[*name].as_u64().unwrap(), "group {name}");
        total += n;
    }
    assert_eq!(total as u64, r["boundary_vertices"].as_u64().unwrap());
    // Every line element is tagged with a named group.
    assert!(m.line_tags.iter().all(|&t| m.group_name(1, t).is_some()));
    m
}

#[test]
fn bar() {
    check_case("bar", &["bar"]);
}

#[test]
fn cylinder() {
    check_case("cylinder", &["cylinder"]);
}

#[test]
fn particles() {
    check_case("particles", &["p1", "p2", "p3", "p4", "p5", "p6"]);
}

#[test]
fn boundary_vertices_match_the_list() {
    let m = msh::read_msh(&bench("cylinder", "mesh.msh")).unwrap();
    let text = std::fs::read_to_string(bench("cylinder", "boundary_vertices.txt")).unwrap();
    let want: Vec<u32> = text.lines().map(|l| l.trim().parse().unwrap()).collect();
    let mut got: Vec<u32> = m.lines.iter().flat_map(|l| l.iter().copied()).collect();
    got.sort_unstable();
    got.dedup();
    assert_eq!(got, want);
}

#[test]
fn write_then_read_is_lossless() {
    for case in ["bar", "cylinder"] {
        let m = msh::read_msh(&bench(case, "mesh.msh")).unwrap();
        let text = msh::msh_to_string(&m);
        let back = msh::read_msh_bytes(text.as_bytes(), "roundtrip.msh").unwrap();
        assert_eq!(back.positions, m.positions, "{case}: bit-exact positions");
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.triangle_tags, m.triangle_tags);
        // Lines are written grouped by tag; compare as tagged sets.
        let sorted = |d: &MeshData| {
            let mut v: Vec<_> = d
                .lines
                .iter()
                .zip(&d.line_tags)
                .map(|(l, t)| (*t, *l))
                .collect();
            v.sort_unstable();
            v
        };
        assert_eq!(sorted(&back), sorted(&m));
        let mut g1 = back.groups.clone();
        let mut g0 = m.groups.clone();
        g1.sort_by_key(|g| (g.dim, g.tag));
        g0.sort_by_key(|g| (g.dim, g.tag));
        assert_eq!(g1, g0);
    }
}

#[test]
fn to_half_edge_mesh_with_boundary_tags_and_back() {
    use halfmesh::io::convert;
    let m = msh::read_msh(&bench("particles", "mesh.msh")).unwrap();
    let mesh = convert::to_mesh2(&m).unwrap();
    mesh.check().unwrap();
    assert_eq!(mesh.n_vertices(), m.positions.len());
    assert_eq!(mesh.n_faces(), m.triangles.len());
    let r = reference("particles");
    let per_group = r["boundary_vertices_per_group"].as_object().unwrap();
    let ix = mesh.to_indexed();
    for (name, n) in per_group {
        let tag = m.group_tag(1, name).unwrap();
        let count = ix.vertex_tags.iter().filter(|&&t| t == tag).count();
        assert_eq!(count as u64, n.as_u64().unwrap(), "{name}");
    }
    // Every tagged edge is a boundary edge, and every boundary edge is tagged.
    for e in mesh.edges() {
        assert_eq!(mesh.is_boundary_edge(e), mesh.edge_tag(e) != Some(0));
    }
    let back = convert::from_mesh2(&mesh, &m.groups);
    assert_eq!(back.positions, m.positions);
    assert_eq!(back.triangles, m.triangles);
    let key = |d: &MeshData| {
        let mut v: Vec<_> = d
            .lines
            .iter()
            .zip(&d.line_tags)
            .map(|(l, &t)| (t, l[0].min(l[1]), l[0].max(l[1])))
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(key(&back), key(&m));
}
