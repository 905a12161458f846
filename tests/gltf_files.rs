//! glTF made elsewhere (Khronos Box) and GLB written here.

use halfmesh::io::{gltf, Group, MeshData};
use std::path::PathBuf;

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

#[test]
fn box_gltf_with_node_matrix() {
    let path = shared("realworld/Box.gltf");
    let m = gltf::read_gltf(&path).unwrap();
    assert_eq!(m.positions.len(), 24);
    assert_eq!(m.triangles.len(), 12);
    assert_eq!(m.groups.len(), 1);
    // The same document without the root's matrix gives the raw positions; the matrix
    // (columns (1,0,0), (0,0,-1), (0,1,0)) maps (x, y, z) to (x, z, -y).
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    doc["nodes"][0].as_object_mut().unwrap().remove("matrix");
    let raw = gltf::read_gltf_bytes(doc.to_string().as_bytes(), "raw.gltf").unwrap();
    assert_eq!(raw.triangles, m.triangles);
    assert!(raw.positions.iter().any(|p| p[1] != p[2]));
    for (r, p) in raw.positions.iter().zip(&m.positions) {
        assert_eq!(*p, [r[0], r[2], -r[1]]);
    }
}

#[test]
fn glb_round_trip_is_f32_exact() {
    let m = MeshData {
        positions: vec![
            [0.1, 0.2, 0.3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 1e-3],
            [1.0, 1.0, -7.25],
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2], [0, 2, 3]],
        triangle_tags: vec![1, 1, 2],
        groups: vec![
            Group {
                dim: 2,
                tag: 1,
                name: "left".into(),
            },
            Group {
                dim: 2,
                tag: 2,
                name: "right".into(),
            },
        ],
        ..MeshData::default()
    };
    for bytes in [
        gltf::glb_to_bytes(&m),
        gltf::gltf_embedded_to_string(&m).into_bytes(),
    ] {
        let back = gltf::read_gltf_bytes(&bytes, "rt.glb").unwrap();
        let f32_exact: Vec<[f64; 3]> = m
            .positions
            .iter()
            .map(|p| p.map(|c| f64::from(c as f32)))
            .collect();
        assert_eq!(back.positions, f32_exact);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.triangle_tags, m.triangle_tags);
        assert_eq!(back.groups, m.groups);
    }
}
