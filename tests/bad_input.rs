//! The bad-input corpus (tests/data/bad): every file gives its specific error, with the
//! file name in the message, and no panic. The in-memory readers give the same errors.

use halfmesh::io::{self, gltf, msh, obj, ply, stl, vtk, IoError, MeshData};
use halfmesh::{BuildError, Mesh3};
use std::path::PathBuf;

fn bad(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bad")
        .join(name)
}

/// Reads `name` through the dispatcher and through the `*_bytes` reader of its format,
/// checks both fail the same way with the file named, and returns the error.
fn fails(name: &str) -> IoError {
    let path = bad(name);
    let e = match io::read(&path, None) {
        Ok(m) => panic!("{name} read fine: {} triangles", m.triangles.len()),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert!(
        msg.contains(name),
        "{name}: message does not name the file: {msg}"
    );
    let bytes = std::fs::read(&path).unwrap();
    let from_bytes = match name.rsplit('.').next().unwrap() {
        "obj" => obj::read_obj_bytes(&bytes, name).map(|_| ()),
        "msh" => msh::read_msh_bytes(&bytes, name).map(|_| ()),
        "gltf" | "glb" => gltf::read_gltf_bytes(&bytes, name).map(|_| ()),
        "vtk" => vtk::read_vtk_bytes(&bytes, name).map(|_| ()),
        "ply" => ply::read_ply_bytes(&bytes, name).map(|_| ()),
        "stl" => stl::read_stl_bytes(&bytes, name).map(|_| ()),
        _ => unreachable!(),
    };
    let e2 = from_bytes.expect_err("bytes reader accepted a bad file");
    assert_eq!(
        std::mem::discriminant(&e),
        std::mem::discriminant(&e2),
        "{name}: {e} vs {e2}"
    );
    eprintln!("{name}: {msg}");
    e
}

#[test]
fn empty_files() {
    for ext in ["obj", "msh", "glb", "vtk", "ply", "stl"] {
        assert!(matches!(
            fails(&format!("empty.{ext}")),
            IoError::Empty { .. }
        ));
    }
}

/// Well-formed files of every format that hold points or lines but no triangle are
/// refused as empty, not read as an empty mesh.
#[test]
fn files_without_a_triangle() {
    for ext in ["obj", "msh", "gltf", "vtk", "ply", "stl"] {
        let e = fails(&format!("no_triangles.{ext}"));
        assert!(matches!(e, IoError::Empty { .. }), "{ext}: {e:?}");
        assert!(e.to_string().contains("no triangle"), "{e}");
    }
}

/// A text file and a Git LFS pointer saved as OBJ: their first word is no OBJ statement.
#[test]
fn obj_text_that_is_not_obj() {
    match fails("hello.obj") {
        IoError::Parse { line: 1, msg, .. } => assert_eq!(msg, r#"unknown statement "hello""#),
        e => panic!("{e:?}"),
    }
    match fails("lfs_pointer.obj") {
        IoError::Parse { line: 1, msg, .. } => {
            assert!(msg.starts_with(r#"unknown statement "version""#), "{msg}");
            assert!(msg.contains("Git LFS pointer"), "{msg}");
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn ply_errors() {
    match fails("truncated_binary.ply") {
        IoError::Truncated { what, .. } => assert!(what.starts_with("face 3 of 4"), "{what}"),
        e => panic!("{e:?}"),
    }
    match fails("huge_count.ply") {
        IoError::CountTooLarge {
            what,
            declared,
            possible,
            ..
        } => {
            assert_eq!(declared, 1 << 31);
            assert!(possible < 100, "{possible}");
            assert!(what.contains("element vertex"), "{what}");
        }
        e => panic!("{e:?}"),
    }
    match fails("index_out_of_range.ply") {
        IoError::IndexOutOfRange {
            element,
            index: 3,
            count: 3,
            ..
        } => assert_eq!(element, "face 0 on line 13"),
        e => panic!("{e:?}"),
    }
    assert!(matches!(
        fails("nan.ply"),
        IoError::NonFinite {
            vertex: 1,
            line: Some(11),
            ..
        }
    ));
}

#[test]
fn stl_errors() {
    match fails("truncated.stl") {
        IoError::Truncated { what, .. } => assert!(what.starts_with("triangle 3 of 4"), "{what}"),
        e => panic!("{e:?}"),
    }
    assert!(matches!(
        fails("count_mismatch.stl"),
        IoError::SizeMismatch {
            declared: 6,
            holds: 4,
            size: 284,
            ..
        }
    ));
    // Triangle 0, corner 1: STL numbers corners, having no shared vertices.
    assert!(matches!(
        fails("nan.stl"),
        IoError::NonFinite {
            vertex: 1,
            line: None,
            ..
        }
    ));
}

#[test]
fn binary_garbage() {
    assert!(matches!(
        fails("garbage.obj"),
        IoError::Parse { line: 1, .. }
    ));
    assert!(matches!(
        fails("garbage.msh"),
        IoError::Parse { line: 1, .. }
    ));
    assert!(matches!(fails("garbage.glb"), IoError::Format { .. }));
    assert!(matches!(
        fails("garbage.vtk"),
        IoError::Parse { line: 1, .. }
    ));
}

#[test]
fn obj_errors() {
    assert!(matches!(fails("truncated.obj"), IoError::Truncated { .. }));
    match fails("index_out_of_range.obj") {
        IoError::IndexOutOfRange {
            element,
            index: 4,
            count: 3,
            ..
        } => {
            assert_eq!(element, "face on line 5")
        }
        e => panic!("{e:?}"),
    }
    assert!(matches!(
        fails("zero_index.obj"),
        IoError::IndexOutOfRange { index: 0, .. }
    ));
    assert!(matches!(
        fails("negative_index.obj"),
        IoError::IndexOutOfRange { index: -5, .. }
    ));
    assert!(matches!(
        fails("nan.obj"),
        IoError::NonFinite {
            vertex: 2,
            line: Some(3),
            ..
        }
    ));
    assert!(matches!(
        fails("inf.obj"),
        IoError::NonFinite {
            vertex: 1,
            line: Some(2),
            ..
        }
    ));
}

#[test]
fn gltf_errors() {
    for (name, want) in [("points.gltf", "POINTS"), ("lines.gltf", "LINES")] {
        match fails(name) {
            IoError::NotTriangles {
                mesh: 0,
                mesh_name,
                primitive: 0,
                mode,
                ..
            } => {
                assert_eq!(mesh_name, "bad");
                assert_eq!(mode, want);
            }
            e => panic!("{e:?}"),
        }
    }
    match fails("missing_buffer.gltf") {
        IoError::Missing { what, .. } => {
            assert!(
                what.starts_with("buffer 0") && what.contains("no_such_file.bin"),
                "{what}"
            )
        }
        e => panic!("{e:?}"),
    }
    assert!(matches!(fails("truncated.glb"), IoError::Truncated { .. }));
}

#[test]
fn msh_errors() {
    match fails("no_nodes.msh") {
        IoError::Missing { what, .. } => assert!(what.starts_with("$Nodes"), "{what}"),
        e => panic!("{e:?}"),
    }
    assert!(matches!(
        fails("unknown_element.msh"),
        IoError::UnsupportedElement {
            element_tag: 7,
            element_type: 999,
            line: Some(16),
            ..
        }
    ));
    for name in ["huge_count.msh", "huge_count_binary.msh"] {
        match fails(name) {
            IoError::CountTooLarge {
                declared, possible, ..
            } => {
                assert_eq!(declared, 1 << 31);
                assert!(possible < 100);
            }
            e => panic!("{e:?}"),
        }
    }
    assert!(matches!(
        fails("inf.msh"),
        IoError::NonFinite {
            vertex: 2,
            line: Some(12),
            ..
        }
    ));
}

fn build(name: &str) -> Result<Mesh3, BuildError> {
    let m: MeshData = io::read(&bad(name), None).unwrap();
    Mesh3::from_indexed(&m.positions, &m.triangles)
}

#[test]
fn non_manifold_files_read_but_do_not_build() {
    assert!(matches!(
        build("nonmanifold_edge.obj"),
        Err(BuildError::NonManifoldEdge { .. })
    ));
    assert!(matches!(
        build("bowtie.obj"),
        Err(BuildError::NonManifoldVertex { vertex: 0 })
    ));
}

/// Every prefix of a good file, and every single-byte corruption of its header, gives an
/// error or a mesh, never a panic.
#[test]
fn prefixes_and_corruptions_do_not_panic() {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let files = [
        "square.msh",
        "square_binary.msh",
        "msh22_binary.msh",
        "square.obj",
    ];
    for f in files {
        let bytes = std::fs::read(data.join(f)).unwrap();
        for cut in 0..bytes.len() {
            let b = &bytes[..cut];
            let _ = msh::read_msh_bytes(b, f);
            let _ = obj::read_obj_bytes(b, f);
        }
        for at in 0..bytes.len().min(300) {
            for v in [b'0', b'9', b'$', b'-', 0xff, 0] {
                let mut b = bytes.clone();
                b[at] = v;
                let _ = msh::read_msh_bytes(&b, f);
                let _ = obj::read_obj_bytes(&b, f);
            }
        }
    }
    let square = io::read(&data.join("square.msh"), None).unwrap();
    let texts = [
        vtk::vtk_to_string(&square, &vtk::VtkExtras::default(), true),
        gltf::gltf_embedded_to_string(&square),
    ];
    for (k, text) in texts.iter().enumerate() {
        let bytes = text.as_bytes();
        for cut in 0..bytes.len() {
            let b = &bytes[..cut];
            if k == 0 {
                let _ = vtk::read_vtk_bytes(b, "cut.vtk");
            } else {
                let _ = gltf::read_gltf_bytes(b, "cut.gltf");
            }
        }
        for at in 0..bytes.len() {
            for v in [b'0', b'9', b'-', b' ', b'"', 0xff] {
                let mut b = bytes.to_vec();
                b[at] = v;
                if k == 0 {
                    let _ = vtk::read_vtk_bytes(&b, "flip.vtk");
                } else {
                    let _ = gltf::read_gltf_bytes(&b, "flip.gltf");
                }
            }
        }
    }
    let glb = gltf::glb_to_bytes(&io::read(&data.join("square.obj"), None).unwrap());
    for cut in 0..glb.len() {
        let _ = gltf::read_gltf_bytes(&glb[..cut], "cut.glb");
    }
    for at in 0..glb.len() {
        let mut b = glb.clone();
        b[at] ^= 0x5a;
        let _ = gltf::read_gltf_bytes(&b, "flip.glb");
    }
}

#[test]
fn a_byte_order_mark_before_text_is_skipped() {
    // Editors on Windows start text files with one.
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/realworld");
    type Reader = fn(&[u8], &str) -> Result<MeshData, IoError>;
    let vtk_mesh: Reader = |b, n| vtk::read_vtk_bytes(b, n).map(|(m, _)| m);
    let cases: [(PathBuf, Reader); 7] = [
        (data.join("square.obj"), obj::read_obj_bytes),
        (data.join("square.msh"), msh::read_msh_bytes),
        (data.join("msh22.msh"), msh::read_msh_bytes),
        (data.join("meshio_ascii51.vtk"), vtk_mesh),
        (data.join("tetra_ascii.ply"), ply::read_ply_bytes),
        (data.join("tetra_ascii.stl"), stl::read_stl_bytes),
        (shared.join("Box.gltf"), gltf::read_gltf_bytes),
    ];
    for (path, read) in cases {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let plain = std::fs::read(&path).unwrap();
        let mut marked = b"\xEF\xBB\xBF".to_vec();
        marked.extend_from_slice(&plain);
        let want = read(&plain, &name).unwrap_or_else(|e| panic!("{e}"));
        let got = read(&marked, &name).unwrap_or_else(|e| panic!("with a mark: {e}"));
        assert_eq!(got, want, "{name}");
    }
}
