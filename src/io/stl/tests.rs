use super::*;

/// A tetrahedron whose vertices are numbered in order of first appearance, with
/// coordinates exact in f32, so both encodings read back exactly.
fn tetra() -> MeshData {
    MeshData {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.5, 0.0, 0.0],
            [0.0, 2.0, -0.0],
            [0.25, 0.5, 3.0],
        ],
        triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]],
        triangle_tags: vec![0; 4],
        ..MeshData::default()
    }
}

#[test]
fn both_encodings_round_trip_and_weld() {
    for enc in [StlEncoding::Binary, StlEncoding::Ascii] {
        let bytes = stl_to_bytes(&tetra(), enc).unwrap();
        assert_eq!(detect_encoding(&bytes), enc);
        assert_eq!(read_stl_bytes(&bytes, "t.stl").unwrap(), tetra(), "{enc:?}");
    }
}

#[test]
fn ascii_keeps_f64_and_binary_rounds_to_f32() {
    let mut m = tetra();
    m.positions[3] = [0.1, 1.0 / 3.0, 1e300];
    let ascii = stl_to_bytes(&m, StlEncoding::Ascii).unwrap();
    assert_eq!(read_stl_bytes(&ascii, "a.stl").unwrap(), m);
    let e = stl_to_bytes(&m, StlEncoding::Binary).unwrap_err();
    assert!(e.contains("does not fit"), "{e}");
    m.positions[3][2] = 3.0;
    let back = read_stl_bytes(&stl_to_bytes(&m, StlEncoding::Binary).unwrap(), "b.stl").unwrap();
    assert_eq!(
        back.positions[3],
        [f64::from(0.1f32), f64::from(1.0f32 / 3.0), 3.0]
    );
}

#[test]
fn welding_is_bit_exact() {
    // -0.0 and 0.0 compare equal but are different bits: two vertices, as documented.
    let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\n\
                vertex -0.0 0 0\nvertex 1 0 0\nvertex 1e0 1 0\nendloop\nendfacet\nendsolid s\n";
    let m = read_stl_bytes(text.as_bytes(), "w.stl").unwrap();
    assert_eq!(m.positions.len(), 5);
    assert_eq!(m.triangles, vec![[0, 1, 2], [3, 1, 4]]);
}

#[test]
fn binary_header_starting_with_solid_is_binary() {
    let mut bytes = stl_to_bytes(&tetra(), StlEncoding::Binary).unwrap();
    bytes[..6].copy_from_slice(b"solid ");
    assert_eq!(read_stl_bytes(&bytes, "s.stl").unwrap(), tetra());
}

#[test]
fn ascii_errors_name_the_line() {
    let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 zero 0\n";
    match read_stl_bytes(text.as_bytes(), "e.stl").unwrap_err() {
        IoError::Parse { line: 5, msg, .. } => assert!(msg.contains("zero"), "{msg}"),
        e => panic!("{e:?}"),
    }
    let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                vertex nan 1 0\nendloop\nendfacet\nendsolid\n";
    match read_stl_bytes(text.as_bytes(), "n.stl").unwrap_err() {
        IoError::NonFinite {
            vertex: 2,
            line: Some(6),
            ..
        } => {}
        e => panic!("{e:?}"),
    }
    match read_stl_bytes(b"solid s\nendsolid s\n", "z.stl").unwrap_err() {
        IoError::Empty { .. } => {}
        e => panic!("{e:?}"),
    }
}

#[test]
fn binary_count_must_match_the_size() {
    let good = stl_to_bytes(&tetra(), StlEncoding::Binary).unwrap();
    let mut more = good.clone();
    more[80] = 5;
    match read_stl_bytes(&more, "m.stl").unwrap_err() {
        IoError::SizeMismatch {
            declared: 5,
            holds: 4,
            ..
        } => {}
        e => panic!("{e:?}"),
    }
    match read_stl_bytes(&good[..good.len() - 7], "t.stl").unwrap_err() {
        IoError::Truncated { what, .. } => assert!(what.contains("triangle 3 of 4"), "{what}"),
        e => panic!("{e:?}"),
    }
    let mut extra = good.clone();
    extra.extend_from_slice(&[0; 50]);
    assert!(matches!(
        read_stl_bytes(&extra, "x.stl").unwrap_err(),
        IoError::SizeMismatch { holds: 5, .. }
    ));
}
