//! PLY files made elsewhere read with their documented counts and topology.

use halfmesh::io::{self, ply};
use std::collections::HashMap;
use std::path::PathBuf;

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

/// The Stanford range scan (binary little-endian, float x y z, uchar/int face lists):
/// the counts and edge statistics documented beside it.
#[test]
fn stanford_bunny_scan_counts_and_edges() {
    let path = shared("realworld/StanfordBunny.ply");
    let m = ply::read_ply(&path).unwrap();
    assert_eq!(m.positions.len(), 50_000);
    assert_eq!(m.triangles.len(), 99_785);
    assert_eq!(io::read(&path, None).unwrap(), m);
    let mut faces_of_edge: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *faces_of_edge.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let with = |n: u32| faces_of_edge.values().filter(|&&c| c == n).count();
    assert_eq!(with(1), 353, "edges with one face (the holes)");
    assert_eq!(with(3), 132, "edges with three faces");
    let mut used = vec![false; m.positions.len()];
    m.triangles
        .iter()
        .flatten()
        .for_each(|&v| used[v as usize] = true);
    assert!(used.iter().all(|&u| u), "no unreferenced vertex");
}
