//! tobj as an independent oracle for the OBJ reader: on every single-group
//! OBJ file of `../shared/realworld` and `tests/data` that our reader
//! accepts, tobj (f64 positions, triangulated) must find the same triangles
//! over the same positions.
//!
//! tobj renumbers vertices by first use, so the faces are compared up to a
//! renumbering: the map from tobj's indices to ours must be one-to-one and
//! carry every position exactly.

use halfmesh::io::obj;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn obj_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    v.sort();
    v
}

/// Compares one file; returns its triangle count.
fn compare(path: &Path) -> usize {
    let ours = obj::read_obj(path).unwrap();
    let opts = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(path, &opts)
        .unwrap_or_else(|e| panic!("{}: tobj refused a file we read: {e}", path.display()));
    assert_eq!(
        models.len(),
        1,
        "{}: not a single-group file",
        path.display()
    );
    let theirs = &models[0].mesh;
    assert_eq!(
        theirs.indices.len(),
        3 * ours.triangles.len(),
        "{}: triangle count",
        path.display()
    );
    let mut to_ours: HashMap<u32, u32> = HashMap::new();
    let mut from_ours: HashMap<u32, u32> = HashMap::new();
    for (k, t) in ours.triangles.iter().enumerate() {
        for (j, &oi) in t.iter().enumerate() {
            let ti = theirs.indices[3 * k + j];
            assert_eq!(
                *to_ours.entry(ti).or_insert(oi),
                oi,
                "{}: face {k}",
                path.display()
            );
            assert_eq!(
                *from_ours.entry(oi).or_insert(ti),
                ti,
                "{}: face {k}",
                path.display()
            );
            let p = &theirs.positions[3 * ti as usize..3 * ti as usize + 3];
            assert_eq!(
                p,
                &ours.positions[oi as usize][..],
                "{}: face {k} corner {j}",
                path.display()
            );
        }
    }
    ours.triangles.len()
}

#[test]
fn tobj_reads_the_same_triangles_and_positions() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = obj_files(&root.join("../shared/realworld"));
    files.extend(obj_files(&root.join("tests/data")));
    files.extend(obj_files(&root.join("tests/data/bad")));
    let mut compared = Vec::new();
    for f in &files {
        // Files our reader rejects (the bad-input corpus) have their own test.
        if obj::read_obj(f).is_ok() {
            compared.push((
                f.file_name().unwrap().to_string_lossy().into_owned(),
                compare(f),
            ));
        }
    }
    let names: Vec<&str> = compared.iter().map(|c| c.0.as_str()).collect();
    for must in [
        "bunny.obj",
        "square.obj",
        "bowtie.obj",
        "nonmanifold_edge.obj",
    ] {
        assert!(names.contains(&must), "{must} was not compared: {names:?}");
    }
    let bunny = compared.iter().find(|c| c.0 == "bunny.obj").unwrap();
    assert_eq!(bunny.1, 4096);
}
