//! A small MSH 4.1 file in ASCII and in binary (the binary one written by meshio).

use halfmesh::io::{self, msh, obj};
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn ascii_and_binary_agree() {
    let a = msh::read_msh(&data("square.msh")).unwrap();
    let b = msh::read_msh(&data("square_binary.msh")).unwrap();
    let o = obj::read_obj(&data("square.obj")).unwrap();
    assert_eq!(a.positions, o.positions);
    assert_eq!(a.triangles, o.triangles);
    assert_eq!(a.positions.len(), 9);
    assert_eq!(a.lines.len(), 8);
    let rest = a.group_tag(1, "rest of boundary").unwrap();
    let bottom = a.group_tag(1, "bottom").unwrap();
    assert_eq!(a.line_vertices(bottom), vec![0, 1, 2]);
    assert_eq!(a.line_vertices(rest), vec![0, 2, 3, 5, 6, 7, 8]);
    assert!(a
        .triangle_tags
        .iter()
        .all(|&t| Some(t) == a.group_tag(2, "domain")));
    // meshio writes no curve entities, so its binary file loses the line groups.
    assert_eq!(b.positions, a.positions);
    assert_eq!(b.triangles, a.triangles);
    assert_eq!(b.lines, a.lines);
    assert_eq!(b.triangle_tags, a.triangle_tags);
    assert_eq!(b.groups, a.groups);
    assert!(b.line_tags.iter().all(|&t| t == 0));
}

#[test]
fn binary_writer_round_trip() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/bench/cylinder/mesh.msh");
    for m in [
        msh::read_msh(&data("square.msh")).unwrap(),
        msh::read_msh(&path).unwrap(),
    ] {
        let b = msh::msh_to_binary(&m);
        let back = msh::read_msh_bytes(&b, "bin.msh").unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.triangles, m.triangles);
        assert_eq!(back.triangle_tags, m.triangle_tags);
        let sorted = |d: &io::MeshData| {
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
        assert_eq!(back.groups, m.groups);
    }
}

#[test]
fn dispatch_by_extension_and_override() {
    let m = io::read(&data("square.msh"), None).unwrap();
    let same = io::read(&data("square.msh"), Some(io::Format::Msh)).unwrap();
    assert_eq!(m, same);
    let wrong = io::read(&data("square.msh"), Some(io::Format::Obj));
    assert!(wrong.is_err());
    assert_eq!("GLB".parse::<io::Format>(), Ok(io::Format::Glb));
    assert_eq!("STL".parse::<io::Format>(), Ok(io::Format::Stl));
    assert_eq!("ply".parse::<io::Format>(), Ok(io::Format::Ply));
    assert!("step".parse::<io::Format>().is_err());
    assert!(matches!(
        io::read(&data("square.step"), None),
        Err(io::IoError::UnknownFormat { .. })
    ));
}

#[test]
fn write_refuses_to_clobber_the_input_and_converts() {
    let dir = std::env::temp_dir().join(format!("halfmesh-conv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.msh");
    std::fs::copy(data("square.msh"), &input).unwrap();
    let m = io::read(&input, None).unwrap();
    let e = io::write_guarded(&input, &m, None, &[&input]).unwrap_err();
    assert!(matches!(e, io::IoError::WouldClobber { .. }));
    assert_eq!(
        std::fs::read(&input).unwrap(),
        std::fs::read(data("square.msh")).unwrap()
    );
    for ext in ["obj", "msh", "vtk", "glb", "gltf", "svg", "png"] {
        let out = dir.join(format!("out.{ext}"));
        io::write_guarded(&out, &m, None, &[&input]).unwrap();
        if !matches!(ext, "svg" | "png") {
            let back = io::read(&out, None).unwrap();
            assert_eq!(back.triangles.len(), m.triangles.len(), "{ext}");
            assert_eq!(back.positions.len(), m.positions.len(), "{ext}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
