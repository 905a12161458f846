//! OBJ files made elsewhere read with their documented counts, and written back exactly.

use halfmesh::io::{msh, obj};
use std::collections::HashMap;
use std::path::PathBuf;

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

#[test]
fn bunny_counts_and_closed_manifold() {
    let m = obj::read_obj(&shared("realworld/bunny.obj")).unwrap();
    assert_eq!(m.positions.len(), 2050);
    assert_eq!(m.triangles.len(), 4096);
    assert!(m.triangle_tags.iter().all(|&t| t == 0));
    // Closed and consistently oriented: every directed edge once, its twin once.
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    assert_eq!(directed.len(), 3 * 4096);
    assert!(directed
        .keys()
        .all(|&(a, b)| directed.get(&(b, a)) == Some(&1)));
    assert_eq!(directed.len() / 2, 6144);
}

#[test]
fn bunny_round_trip() {
    let m = obj::read_obj(&shared("realworld/bunny.obj")).unwrap();
    let back = obj::read_obj_bytes(obj::obj_to_string(&m).as_bytes(), "bunny2.obj").unwrap();
    assert_eq!(back, m);
}

#[test]
fn bench_obj_equals_bench_msh() {
    for case in ["bar", "cylinder", "particles"] {
        let o = obj::read_obj(&shared(&format!("bench/{case}/mesh.obj"))).unwrap();
        let m = msh::read_msh(&shared(&format!("bench/{case}/mesh.msh"))).unwrap();
        assert_eq!(o.positions, m.positions, "{case}");
        assert_eq!(o.triangles, m.triangles, "{case}");
    }
}
