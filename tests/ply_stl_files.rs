//! The Stanford scan (PLY, made elsewhere) reads with its documented counts and topology,
//! and goes through every PLY and STL encoding unchanged.

use halfmesh::io::{self, ply, stl, MeshData};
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

fn scan() -> MeshData {
    ply::read_ply(&shared("realworld/StanfordBunny.ply")).unwrap()
}

#[test]
fn scan_round_trips_through_every_ply_encoding() {
    let m = scan();
    for enc in [
        ply::PlyEncoding::Ascii,
        ply::PlyEncoding::BinaryLittleEndian,
        ply::PlyEncoding::BinaryBigEndian,
    ] {
        let back = ply::read_ply_bytes(&ply::ply_to_bytes(&m, enc), "scan.ply").unwrap();
        assert!(back == m, "{enc:?}");
    }
}

/// STL stores corners: the scan (f32 coordinates, so exact in binary STL too) comes
/// back with the same triangle corners, welded to no more vertices than it had.
#[test]
fn scan_round_trips_through_both_stl_encodings() {
    let m = scan();
    for enc in [stl::StlEncoding::Binary, stl::StlEncoding::Ascii] {
        let bytes = stl::stl_to_bytes(&m, enc).unwrap();
        let back = stl::read_stl_bytes(&bytes, "scan.stl").unwrap();
        assert_eq!(back.triangles.len(), m.triangles.len(), "{enc:?}");
        assert!(back.positions.len() <= m.positions.len(), "{enc:?}");
        let corners = |d: &MeshData| -> Vec<[f64; 3]> {
            d.triangles
                .iter()
                .flatten()
                .map(|&v| d.positions[v as usize])
                .collect()
        };
        assert!(corners(&back) == corners(&m), "{enc:?}");
        // Written again from what was read, the file is the same byte for byte.
        assert!(stl::stl_to_bytes(&back, enc).unwrap() == bytes, "{enc:?}");
    }
}
