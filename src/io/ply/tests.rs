use super::*;

#[test]
fn ascii_quad_and_extra_properties() {
    let text = "ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\n\
                property float y\nproperty float z\nproperty uchar red\nelement face 1\n\
                property uchar flags\nproperty list uchar int vertex_indices\nend_header\n\
                0 0 0 255\n1 0 0 0\n1 1 0 7\n0 1 0 9\n0 4 0 1 2 3\n";
    let m = read_ply_bytes(text.as_bytes(), "q.ply").unwrap();
    assert_eq!(m.positions.len(), 4);
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.triangle_tags, vec![0, 0]);
}

fn square_pyramid() -> MeshData {
    MeshData {
        positions: vec![
            [0.1, 1.0 / 3.0, -2.5e-300],
            [1e300, 0.0, -0.0],
            [std::f64::consts::PI, 5e-324, 7.0],
            [-1.0, 2.0, 3.0],
        ],
        triangles: vec![[0, 1, 2], [2, 1, 3], [0, 2, 3], [3, 1, 0]],
        triangle_tags: vec![0; 4],
        ..MeshData::default()
    }
}

#[test]
fn every_encoding_round_trips_exactly() {
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        let bytes = ply_to_bytes(&square_pyramid(), enc);
        let back = read_ply_bytes(&bytes, "r.ply").unwrap();
        assert_eq!(back, square_pyramid(), "{enc:?}");
        assert!(back.positions[1][2].is_sign_negative());
    }
}

/// A binary big-endian file with float coordinates, a short count and ushort indices, a
/// vertex normal, a face colour and an extra element with a list, all skipped.
#[test]
fn big_endian_with_other_types_and_elements() {
    let mut b = b"ply\r\nformat binary_big_endian 1.0\r\nelement vertex 3\r\nproperty float x\r\n\
property float y\r\nproperty float z\r\nproperty float nx\r\nelement material 1\r\n\
property list int uchar name\r\nelement face 1\r\nproperty uchar red\r\n\
property list short ushort vertex_index\r\nend_header\r\n"
        .to_vec();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.5], [0.0, 1.0, 0.25]] {
        for c in p.iter().chain(&[9.0]) {
            b.extend_from_slice(&c.to_be_bytes());
        }
    }
    b.extend_from_slice(&2i32.to_be_bytes());
    b.extend_from_slice(b"ab");
    b.push(200);
    b.extend_from_slice(&3i16.to_be_bytes());
    for i in [2u16, 1, 0] {
        b.extend_from_slice(&i.to_be_bytes());
    }
    let m = read_ply_bytes(&b, "be.ply").unwrap();
    assert_eq!(
        m.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.5], [0.0, 1.0, 0.25]]
    );
    assert_eq!(m.triangles, vec![[2, 1, 0]]);
}

#[test]
fn errors_name_the_element_row_and_line() {
    let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n\
                property double z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n";
    let bad = |body: &str| read_ply_bytes(format!("{head}{body}").as_bytes(), "e.ply").unwrap_err();
    match bad("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n") {
        IoError::IndexOutOfRange {
            element,
            index: 3,
            count: 3,
            ..
        } => assert_eq!(element, "face 0 on line 13"),
        e => panic!("{e:?}"),
    }
    match bad("0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n") {
        IoError::NonFinite {
            vertex: 1,
            line: Some(11),
            ..
        } => {}
        e => panic!("{e:?}"),
    }
    match bad("0 0 0\n1 0\n0 1 0\n3 0 1 2\n") {
        IoError::Parse { line: 11, msg, .. } => assert!(msg.contains("vertex 1"), "{msg}"),
        e => panic!("{e:?}"),
    }
    match bad("0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n") {
        IoError::Parse { line: 11, .. } => {}
        e => panic!("{e:?}"),
    }
    // Three vertex rows need at least 18 bytes: refused before reading any.
    match bad("0 0 0\n1 0 0\n") {
        IoError::CountTooLarge {
            declared: 3,
            possible: 2,
            ..
        } => {}
        e => panic!("{e:?}"),
    }
    let binary = ply_to_bytes(&square_pyramid(), PlyEncoding::BinaryLittleEndian);
    match read_ply_bytes(&binary[..binary.len() - 5], "t.ply").unwrap_err() {
        IoError::Truncated { what, .. } => assert!(what.contains("face 3 of 4"), "{what}"),
        e => panic!("{e:?}"),
    }
    match bad("0 0 0\n1 0 0\n0 1 0\n2 0 1\n") {
        IoError::Parse { line: 13, msg, .. } => assert!(msg.contains("at least 3"), "{msg}"),
        e => panic!("{e:?}"),
    }
    match read_ply_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 99999999\nproperty float x\n\
property float y\nproperty float z\nend_header\n0 0 0\n",
        "c.ply",
    )
    .unwrap_err()
    {
        IoError::CountTooLarge {
            declared: 99_999_999,
            possible: 1,
            ..
        } => {}
        e => panic!("{e:?}"),
    }
    match read_ply_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
property float y\nproperty float z\nend_header\n0 0 0\n",
        "p.ply",
    )
    .unwrap_err()
    {
        IoError::Empty { .. } => {}
        e => panic!("{e:?}"),
    }
    match read_ply_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty foo x\n",
        "h.ply",
    )
    .unwrap_err()
    {
        IoError::Parse { line: 4, msg, .. } => assert!(msg.contains("foo"), "{msg}"),
        e => panic!("{e:?}"),
    }
}
