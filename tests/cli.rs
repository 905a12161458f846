//! The `halfmesh` binary end to end: reports, JSON, exit codes, atomic outputs, bad input.

use halfmesh::improve::delaunay::{is_delaunay, DelaunayOptions};
use halfmesh::io::{self, MeshData};
use halfmesh::Mesh2;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel)
}

fn cylinder() -> PathBuf {
    shared("bench/cylinder/mesh.msh")
}

fn bunny() -> PathBuf {
    shared("realworld/bunny.obj")
}

/// A fresh empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("halfmesh-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_halfmesh"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally, not by a signal")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs a command that must succeed with `--json` and returns the parsed report.
fn json<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Value {
    let mut all: Vec<std::ffi::OsString> = vec!["--json".into()];
    all.extend(args.iter().map(|a| a.as_ref().to_os_string()));
    let o = run(&all);
    assert_eq!(code(&o), 0, "{all:?} failed: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout(&o)))
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn info_cylinder() {
    let j = json(&["info".as_ref(), cylinder().as_os_str()]);
    assert_eq!(j["kind"], "planar");
    assert_eq!(j["format"], "msh");
    assert_eq!(j["vertices"], 1061);
    assert_eq!(j["faces"], 1991);
    // An annulus: V − E + F = 0, so E = V + F.
    assert_eq!(j["edges"], 1061 + 1991);
    assert_eq!(j["euler_characteristic"], 0);
    assert_eq!(j["isolated_vertices"], 0);
    let comps = j["components"].as_array().unwrap();
    assert_eq!(comps.len(), 1);
    assert_eq!(comps[0]["boundary_loops"], 2);
    assert_eq!(comps[0]["closed"], false);
    assert_eq!(comps[0]["genus"], 0);
    // The boundary groups of the bench README: outer 76 vertices, cylinder 55.
    let loops = j["boundary_loops"].as_array().unwrap();
    let mut got: Vec<(String, u64)> = loops
        .iter()
        .map(|l| {
            let g = l["groups"].as_array().unwrap();
            assert_eq!(g.len(), 1, "{l}");
            assert_eq!(l["untagged_edges"], 0);
            (
                g[0].as_str().unwrap().to_string(),
                l["edges"].as_u64().unwrap(),
            )
        })
        .collect();
    got.sort();
    assert_eq!(
        got,
        [("cylinder".to_string(), 55), ("outer".to_string(), 76)]
    );
    let groups = j["groups"].as_array().unwrap();
    let domain = groups.iter().find(|g| g["name"] == "domain").unwrap();
    assert_eq!(
        (domain["dim"].as_u64(), domain["elements"].as_u64()),
        (Some(2), Some(1991))
    );
    assert_eq!(j["quality"]["inverted"], 0);

    let text = run(["info".as_ref(), cylinder().as_os_str()]);
    assert_eq!(code(&text), 0);
    let t = stdout(&text);
    assert!(
        t.contains("1061 vertices, 3052 edges, 1991 triangles"),
        "{t}"
    );
    assert!(
        t.contains("outer") && t.contains("cylinder") && t.contains("genus 0"),
        "{t}"
    );
}

#[test]
fn info_bunny() {
    let j = json(&["info".as_ref(), bunny().as_os_str()]);
    assert_eq!(j["kind"], "surface");
    assert_eq!(
        (&j["vertices"], &j["edges"], &j["faces"]),
        (&Value::from(2050), &Value::from(6144), &Value::from(4096))
    );
    assert_eq!(j["boundary_loops"].as_array().unwrap().len(), 0);
    assert_eq!(j["euler_characteristic"], 2);
    let comps = j["components"].as_array().unwrap();
    assert_eq!(comps.len(), 1);
    assert_eq!(comps[0]["closed"], true);
    assert_eq!(comps[0]["genus"], 0);
    assert!(j["quality"].is_null());
    let t = stdout(&run(["info".as_ref(), bunny().as_os_str()]));
    assert!(
        t.contains("2050 vertices, 6144 edges, 4096 triangles; Euler characteristic 2"),
        "{t}"
    );
    assert!(t.contains("boundary: none") && t.contains("genus 0"), "{t}");
}

fn reference(section: &str) -> Value {
    let text = std::fs::read_to_string(shared("bench/cylinder/reference.json")).unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();
    r[section].clone()
}

fn close(a: &Value, b: &Value) -> bool {
    (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() <= 1e-12 * b.as_f64().unwrap().abs()
}

#[test]
fn quality_matches_the_reference_figures() {
    // The reference figures were computed when the bench was made, not by halfmesh.
    for (file, section) in [
        ("bench/cylinder/mesh.msh", "initial"),
        ("bench/cylinder/moved_boundary.vtk", "moved_boundary"),
    ] {
        let r = reference(section);
        let j = json(&["quality".as_ref(), shared(file).as_os_str()]);
        assert_eq!(j["triangles"], r["triangles"]);
        assert_eq!(j["inverted"], r["inverted"], "{file}");
        for k in ["min", "avg", "rms", "max", "std"] {
            assert!(close(&j[k], &r[&format!("imr_{k}")]), "{file} {k}: {j}");
        }
        let t = stdout(&run(["quality".as_ref(), shared(file).as_os_str()]));
        assert!(t.contains("inverted") && t.contains("RMS"), "{t}");
    }
    // Quality is a planar measure.
    let o = run(["quality".as_ref(), bunny().as_os_str()]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("bunny.obj") && stderr(&o).contains("planar"));
}

#[test]
fn check_ok_and_inverted() {
    for f in [cylinder(), bunny()] {
        let o = run(["check".as_ref(), f.as_os_str()]);
        assert_eq!(code(&o), 0, "{}", stderr(&o));
        assert!(stdout(&o).starts_with("OK"), "{}", stdout(&o));
        let j = json(&["check".as_ref(), f.as_os_str()]);
        assert_eq!(j["ok"], true);
    }
    // 55 triangles are inverted after the boundary moved: the invariant check fails.
    let moved = shared("bench/cylinder/moved_boundary.vtk");
    let o = run(["check".as_ref(), moved.as_os_str()]);
    assert_eq!(code(&o), 1);
    let e = stderr(&o);
    assert!(
        e.starts_with("halfmesh: error: ") && e.contains("moved_boundary.vtk"),
        "{e}"
    );
    assert!(e.contains("invariant violated"), "{e}");
    let o = run(["--json".as_ref(), "check".as_ref(), moved.as_os_str()]);
    assert_eq!(code(&o), 1);
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["ok"], false);
    assert!(j["error"].as_str().unwrap().contains("invariant"));
    assert!(!e.contains("every face turns clockwise"), "{e}");
    // Every triangle turned: named, with the way out; repair reverses it.
    let dir = scratch("clockwise");
    let mut m = io::read(&cylinder(), None).unwrap();
    m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let cw = dir.join("cw.msh");
    io::write(&cw, &m, None).unwrap();
    let o = run(["check".as_ref(), cw.as_os_str()]);
    assert_eq!(code(&o), 1);
    let e = stderr(&o);
    assert!(
        e.contains("face 0 is inverted or flat") && e.contains("`halfmesh repair` reverses it"),
        "{e}"
    );
    let fixed = dir.join("ccw.msh");
    assert_eq!(
        code(&run(["repair".as_ref(), cw.as_os_str(), fixed.as_os_str()])),
        0
    );
    assert_eq!(code(&run(["check".as_ref(), fixed.as_os_str()])), 0);
}

#[test]
fn convert_round_trips_through_every_mesh_format() {
    let dir = scratch("convert");
    let input = io::read(&cylinder(), None).unwrap();
    for ext in ["msh", "vtk", "obj", "glb", "gltf", "ply"] {
        let out = dir.join(format!("c.{ext}"));
        let j = json(&["convert".as_ref(), cylinder().as_os_str(), out.as_os_str()]);
        assert_eq!(
            (j["vertices"].as_u64(), j["triangles"].as_u64()),
            (Some(1061), Some(1991))
        );
        let back = io::read(&out, None).unwrap();
        if ext.starts_with("gl") {
            // glTF stores f32 positions.
            assert_eq!(back.positions.len(), input.positions.len());
            for (a, b) in back.positions.iter().zip(&input.positions) {
                assert!((0..3).all(|k| (a[k] - b[k]).abs() <= 1e-6 * (1.0 + b[k].abs())));
            }
        } else {
            assert_eq!(back.positions, input.positions, "{ext}");
        }
        assert_eq!(back.triangles, input.triangles, "{ext}");
        // Whatever a format cannot hold is reported, never dropped silently.
        let warnings = j["warnings"].as_array().unwrap();
        if ext == "msh" {
            assert_eq!(back, input);
            assert!(warnings.is_empty(), "{j}");
        } else if ext == "obj" {
            // OBJ keeps the lines and every group by name (its tags are
            // numbered per dimension in order of first use).
            let name = |m: &io::MeshData, dim: u8, t: u32| m.group_name(dim, t).map(str::to_owned);
            assert_eq!(back.lines, input.lines);
            for (a, b) in back.line_tags.iter().zip(&input.line_tags) {
                assert_eq!(name(&back, 1, *a), name(&input, 1, *b));
            }
            for (a, b) in back.triangle_tags.iter().zip(&input.triangle_tags) {
                assert_eq!(name(&back, 2, *a), name(&input, 2, *b));
            }
            assert!(warnings.is_empty(), "{j}");
        } else {
            let groups_kept = input
                .groups
                .iter()
                .all(|g| back.group_tag(g.dim, &g.name).is_some());
            let lost =
                back.lines != input.lines || back.line_tags != input.line_tags || !groups_kept;
            assert!(lost, "{ext} now keeps everything: tighten this test");
            assert!(!warnings.is_empty(), "{ext}: {j}");
        }
    }
    // --format overrides the extension of the output.
    let odd = dir.join("c.data");
    let j = json(&[
        "convert".as_ref(),
        cylinder().as_os_str(),
        odd.as_os_str(),
        "--format".as_ref(),
        "msh".as_ref(),
    ]);
    assert_eq!(j["format"], "msh");
    assert_eq!(io::read(&odd, Some(io::Format::Msh)).unwrap(), input);
    // Without --input-format an unknown extension is an input error.
    let o = run(["info".as_ref(), odd.as_os_str()]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("c.data"));
    let o = run([
        "info".as_ref(),
        odd.as_os_str(),
        "--format".as_ref(),
        "msh".as_ref(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        files_in(&dir),
        ["c.data", "c.glb", "c.gltf", "c.msh", "c.obj", "c.ply", "c.vtk"]
    );
}

/// The closed bunny through PLY and STL, binary and ASCII: every copy reads with the
/// same topology, and STL (which stores corners) welds them back to 2,050 vertices.
#[test]
fn ply_and_stl_binary_and_ascii_from_the_command_line() {
    let dir = scratch("ply-stl");
    let input = io::read(&bunny(), None).unwrap();
    for (name, ascii) in [
        ("b.ply", false),
        ("ba.ply", true),
        ("b.stl", false),
        ("ba.stl", true),
    ] {
        let out = dir.join(name);
        let mut args: Vec<std::ffi::OsString> =
            vec!["convert".into(), bunny().into(), out.clone().into()];
        if ascii {
            args.push("--ascii".into());
        }
        let o = run(&args);
        assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
        let bytes = std::fs::read(&out).unwrap();
        let text = bytes.starts_with(b"solid") || bytes.starts_with(b"ply\nformat ascii");
        assert_eq!(text, ascii, "{name}");
        let j = json(&["info".as_ref(), out.as_os_str()]);
        assert_eq!(
            (&j["vertices"], &j["edges"], &j["faces"]),
            (&Value::from(2050), &Value::from(6144), &Value::from(4096)),
            "{name}"
        );
        assert_eq!(j["components"][0]["genus"], 0, "{name}");
        let back = io::read(&out, None).unwrap();
        // Same triangles corner by corner (binary STL rounds to f32).
        for (s, t) in back.triangles.iter().zip(&input.triangles) {
            for k in 0..3 {
                let (p, q) = (
                    back.positions[s[k] as usize],
                    input.positions[t[k] as usize],
                );
                let tol = if name == "b.stl" { 1e-6 } else { 0.0 };
                assert!(
                    (0..3).all(|c| (p[c] - q[c]).abs() <= tol),
                    "{name}: {p:?} {q:?}"
                );
            }
        }
        let o = run(["check".as_ref(), out.as_os_str()]);
        assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
    }
}

#[test]
fn never_overwrites_an_input_without_in_place() {
    let dir = scratch("clobber");
    let copy = dir.join("m.msh");
    std::fs::copy(cylinder(), &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    for cmd in ["convert", "delaunay", "repair"] {
        let o = run([cmd.as_ref(), copy.as_os_str(), copy.as_os_str()]);
        assert_eq!(code(&o), 2, "{cmd}");
        let e = stderr(&o);
        assert!(e.contains("m.msh") && e.contains("--in-place"), "{e}");
        assert_eq!(std::fs::read(&copy).unwrap(), before, "{cmd}");
    }
    // The same file through another path is recognised too.
    let other = dir.join(".").join("m.msh");
    let o = run(["convert".as_ref(), copy.as_os_str(), other.as_os_str()]);
    assert_eq!(code(&o), 2);
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    // With --in-place the rewrite happens, atomically: no temporary is left behind.
    let o = run(["convert".as_ref(), copy.as_os_str(), "--in-place".as_ref()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(
        io::read(&copy, None).unwrap(),
        io::read(&cylinder(), None).unwrap()
    );
    assert_eq!(files_in(&dir), ["m.msh"]);
}

/// The cylinder with as many interior edges flipped as the mesh allows, so it is far
/// from Delaunay; the line elements (boundary groups) are kept.
fn scrambled_cylinder(path: &Path) -> MeshData {
    let data = io::read(&cylinder(), None).unwrap();
    let mut m = Mesh2::from_indexed(&data.positions_2d(), &data.triangles).unwrap();
    let edges: Vec<_> = m.edges().collect();
    let mut flipped = 0;
    for (i, e) in edges.into_iter().enumerate() {
        if i % 3 == 0 && m.flip(e).is_ok() {
            flipped += 1;
        }
    }
    assert!(flipped > 100, "only {flipped} flips");
    let ix = m.to_indexed();
    let out = MeshData {
        positions: ix.positions.iter().map(|p| [p[0], p[1], 0.0]).collect(),
        triangle_tags: ix.face_tags.iter().map(|_| 3).collect(),
        triangles: ix.faces,
        ..data
    };
    io::write(path, &out, None).unwrap();
    out
}

#[test]
fn delaunay_restores_the_delaunay_property_and_keeps_groups() {
    let dir = scratch("delaunay");
    let input = dir.join("scrambled.msh");
    let scrambled = scrambled_cylinder(&input);
    let out = dir.join("fixed.msh");
    let j = json(&["delaunay".as_ref(), input.as_os_str(), out.as_os_str()]);
    assert!(j["flips"].as_u64().unwrap() > 100, "{j}");
    assert_eq!(j["remaining"], 0);
    let (b, a) = (&j["quality_before"], &j["quality_after"]);
    assert!(a["avg"].as_f64() < b["avg"].as_f64(), "{j}");
    assert_eq!(a["inverted"], 0);
    let fixed = io::read(&out, None).unwrap();
    assert_eq!(fixed.positions, scrambled.positions);
    assert_eq!(fixed.lines, scrambled.lines);
    assert_eq!(fixed.line_tags, scrambled.line_tags);
    assert_eq!(fixed.groups, scrambled.groups);
    assert_eq!(fixed.triangles.len(), scrambled.triangles.len());
    assert!(fixed.triangle_tags.iter().all(|&t| t == 3));
    let m = Mesh2::from_indexed(&fixed.positions_2d(), &fixed.triangles).unwrap();
    m.check().unwrap();
    assert!(is_delaunay(&m, &DelaunayOptions::default()));
    // The cylinder itself comes from a Delaunay mesher: nothing to flip, and the
    // output is the same mesh.
    let same = dir.join("same.msh");
    let j = json(&[
        "delaunay".as_ref(),
        cylinder().as_os_str(),
        same.as_os_str(),
    ]);
    assert_eq!(j["flips"], 0);
    assert_eq!(
        io::read(&same, None).unwrap(),
        io::read(&cylinder(), None).unwrap()
    );
    // A surface has no in-circle test.
    let o = run([
        "delaunay".as_ref(),
        bunny().as_os_str(),
        dir.join("b.obj").as_os_str(),
    ]);
    assert_eq!(code(&o), 1);
    assert!(!dir.join("b.obj").exists());
}

#[test]
fn render_svg_and_png() {
    let dir = scratch("render");
    let svg = dir.join("c.svg");
    let j = json(&[
        "render".as_ref(),
        cylinder().as_os_str(),
        svg.as_os_str(),
        "--window".as_ref(),
        "1.5,1,3.5,3".as_ref(),
    ]);
    assert_eq!(j["format"], "svg");
    assert_eq!(j["window"], serde_json::json!([1.5, 1.0, 3.5, 3.0]));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    let png = dir.join("c.png");
    let o = run([
        "render".as_ref(),
        cylinder().as_os_str(),
        png.as_os_str(),
        "--width".as_ref(),
        "300".as_ref(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Width from the IHDR chunk.
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 300);
    // A surface cannot be drawn: exit 1, nothing written.
    let o = run([
        "render".as_ref(),
        bunny().as_os_str(),
        dir.join("b.svg").as_os_str(),
    ]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("bunny.obj"));
    assert_eq!(files_in(&dir), ["c.png", "c.svg"]);
}

/// The bunny as a soup (three own vertices per triangle), plus one duplicate face and
/// one face with a repeated vertex.
fn bunny_soup(path: &Path) {
    let b = io::read(&bunny(), None).unwrap();
    let mut s = MeshData::default();
    for t in &b.triangles {
        let base = s.positions.len() as u32;
        s.positions
            .extend(t.iter().map(|&v| b.positions[v as usize]));
        s.triangles.push([base, base + 1, base + 2]);
    }
    s.triangles.push([0, 1, 2]);
    s.triangles.push([3, 4, 3]);
    s.triangle_tags = vec![0; s.triangles.len()];
    io::write(path, &s, None).unwrap();
}

#[test]
fn repair_a_soup_and_keep_the_removed_faces() {
    let dir = scratch("repair");
    let soup = dir.join("soup.obj");
    bunny_soup(&soup);
    let out = dir.join("fixed.msh");
    let removed = dir.join("removed.obj");
    let j = json(&[
        "repair".as_ref(),
        soup.as_os_str(),
        out.as_os_str(),
        "--keep-removed".as_ref(),
        removed.as_os_str(),
    ]);
    let r = &j["repair"];
    assert_eq!(r["input_vertices"], 3 * 4096);
    assert_eq!(r["input_faces"], 4098);
    assert_eq!(r["duplicate"]["count"], 1);
    assert_eq!(r["repeated_vertex"]["count"], 1);
    assert_eq!(r["welded"]["count"], 3 * 4096 - 2050);
    let res = &j["result"];
    assert_eq!(
        (res["vertices"].as_u64(), res["faces"].as_u64()),
        (Some(2050), Some(4096))
    );
    assert_eq!(res["edges"], 6144);
    assert_eq!(res["euler_characteristic"], 2);
    assert_eq!(
        (
            res["components"].as_u64(),
            res["closed_components"].as_u64()
        ),
        (Some(1), Some(1))
    );
    let fixed = io::read(&out, None).unwrap();
    assert_eq!((fixed.positions.len(), fixed.triangles.len()), (2050, 4096));
    let gone = io::read(&removed, None).unwrap();
    assert_eq!(gone.triangles.len(), 2);
    // The text report names each step.
    let o = run([
        "repair".as_ref(),
        soup.as_os_str(),
        dir.join("t.obj").as_os_str(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let t = stdout(&o);
    assert!(
        t.contains("duplicate faces removed") && t.contains("2050 vertices, 6144 edges"),
        "{t}"
    );
    // --keep-removed may not name the input.
    let o = run([
        "repair".as_ref(),
        soup.as_os_str(),
        dir.join("u.obj").as_os_str(),
        "--keep-removed".as_ref(),
        soup.as_os_str(),
    ]);
    assert_eq!(code(&o), 2);
    assert!(!dir.join("u.obj").exists());
}

#[test]
fn repair_with_a_weld_tolerance() {
    let dir = scratch("weld");
    // Two triangles sharing an edge whose copies differ by 1e-9.
    let soup = dir.join("near.obj");
    std::fs::write(
        &soup,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1.000000001 0 0\nv 0 1.000000001 0\nv 1 1 0\n\
         f 1 2 3\nf 4 6 5\n",
    )
    .unwrap();
    let out = dir.join("welded.obj");
    let exact = json(&["repair".as_ref(), soup.as_os_str(), out.as_os_str()]);
    assert_eq!(exact["result"]["components"], 2);
    let welded = json(&[
        "repair".as_ref(),
        soup.as_os_str(),
        out.as_os_str(),
        "--weld-tolerance".as_ref(),
        "1e-6".as_ref(),
    ]);
    assert_eq!(welded["repair"]["welded"]["count"], 2);
    assert_eq!(welded["result"]["vertices"], 4);
    assert_eq!(welded["result"]["components"], 1);
    assert_eq!(welded["result"]["boundary_loops"], 1);
}

/// The bad-input corpus of the readers, plus a file only the command line rejects (a
/// line element that is no triangle edge).
fn bad_inputs(scratch: &Path) -> Vec<PathBuf> {
    let corpus = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "md"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "the corpus shrank: {files:?}");
    let off = scratch.join("line_off_edges.obj");
    std::fs::write(
        &off,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nl 2 4\n",
    )
    .unwrap();
    files.push(off);
    files
}

/// Files of [`bad_inputs`] that read, and that `repair` turns into valid meshes.
const REPAIRABLE: [&str; 3] = ["bowtie.obj", "nonmanifold_edge.obj", "line_off_edges.obj"];

#[test]
fn bad_input_exits_1_names_the_file_and_writes_nothing() {
    let dir = scratch("bad");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for f in bad_inputs(&dir) {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let runs: Vec<Vec<std::ffi::OsString>> = vec![
            vec!["info".into(), f.clone().into()],
            vec!["--json".into(), "info".into(), f.clone().into()],
            vec!["check".into(), f.clone().into()],
            vec!["quality".into(), f.clone().into()],
            vec!["convert".into(), f.clone().into(), out.join("x.msh").into()],
            vec![
                "delaunay".into(),
                f.clone().into(),
                out.join("x.vtk").into(),
            ],
            vec!["render".into(), f.clone().into(), out.join("x.png").into()],
        ];
        for args in runs {
            let o = run(&args);
            let e = stderr(&o);
            assert_eq!(code(&o), 1, "{args:?}: {e}");
            assert!(e.starts_with("halfmesh: error: "), "{args:?}: {e}");
            assert!(e.contains(&name), "{args:?}: {e}");
            assert!(!e.contains("panicked"), "{args:?}: {e}");
            assert!(o.stdout.is_empty(), "{args:?}: {}", stdout(&o));
            assert!(
                files_in(&out).is_empty(),
                "{args:?} left {:?}",
                files_in(&out)
            );
        }
    }
}

#[test]
fn repair_fixes_what_it_can_and_rejects_the_rest() {
    let dir = scratch("repair-bad");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    for f in bad_inputs(&dir) {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let target = out.join(format!("{name}.obj"));
        let o = run([
            "--json".as_ref(),
            "repair".as_ref(),
            f.as_os_str(),
            target.as_os_str(),
        ]);
        if REPAIRABLE.contains(&name.as_str()) {
            assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
            let j: Value = serde_json::from_slice(&o.stdout).unwrap();
            let count = |v: &Value| v.as_u64().unwrap();
            let changed = count(&j["repair"]["non_manifold_faces"]["count"])
                + count(&j["repair"]["bowtie_copies"])
                + count(&j["lines"]["dropped"]);
            assert!(changed > 0, "{name}: repair reported no change: {j}");
            let o = run(["check".as_ref(), target.as_os_str()]);
            assert_eq!(code(&o), 0, "{name}: {}", stderr(&o));
        } else {
            assert_eq!(code(&o), 1, "{name}");
            assert!(stderr(&o).contains(&name), "{}", stderr(&o));
            assert!(!target.exists(), "{name}");
        }
    }
    assert_eq!(files_in(&out).len(), REPAIRABLE.len());
}

#[test]
fn box_gltf_components_and_weld() {
    let gltf = shared("realworld/Box.gltf");
    let j = json(&["info".as_ref(), gltf.as_os_str()]);
    assert_eq!(
        (j["vertices"].as_u64(), j["faces"].as_u64()),
        (Some(24), Some(12))
    );
    let comps = j["components"].as_array().unwrap();
    assert_eq!(comps.len(), 6);
    assert!(comps
        .iter()
        .all(|c| c["faces"] == 2 && c["boundary_loops"] == 1));
    let dir = scratch("box");
    let out = dir.join("box.glb");
    let j = json(&[
        "repair".as_ref(),
        gltf.as_os_str(),
        out.as_os_str(),
        "--weld-tolerance".as_ref(),
        "1e-6".as_ref(),
    ]);
    assert_eq!(j["repair"]["welded"]["count"], 16);
    let r = &j["result"];
    assert_eq!(
        (
            r["vertices"].as_u64(),
            r["faces"].as_u64(),
            r["edges"].as_u64()
        ),
        (Some(8), Some(12), Some(18))
    );
    assert_eq!(r["euler_characteristic"], 2);
    let j = json(&["info".as_ref(), out.as_os_str()]);
    assert_eq!(j["euler_characteristic"], 2);
    assert_eq!(j["components"][0]["closed"], true);
    assert_eq!(j["components"][0]["genus"], 0);
}

#[test]
fn usage_errors_exit_2() {
    let c = cylinder();
    let c = c.to_str().unwrap();
    let cases: [&[&str]; 9] = [
        &[],
        &["frobnicate"],
        &["info"],
        &["convert", c],
        &["info", c, "--format", "step"],
        &["render", c, "x.svg", "--width", "0"],
        &["render", c, "x.svg", "--window", "1,2,3"],
        &["repair", c, "x.obj", "--weld-tolerance", "-1"],
        &["render", c, "x.obj"],
    ];
    for args in cases {
        let o = run(args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).is_empty());
        assert!(!Path::new("x.svg").exists() && !Path::new("x.obj").exists());
    }
    let o = run(["--help"]);
    assert_eq!(code(&o), 0);
    assert!(stdout(&o).contains("repair"));
}

/// A Möbius strip of `n` quads (two triangles each).
fn moebius(path: &Path, n: usize) {
    let mut s = String::new();
    let point = |i: usize, side: f64| {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        let (r, w) = (
            2.0 + 0.5 * side * (t / 2.0).cos(),
            0.5 * side * (t / 2.0).sin(),
        );
        (r * t.cos(), r * t.sin(), w)
    };
    for i in 0..n {
        for side in [1.0, -1.0] {
            let (x, y, z) = point(i, side);
            s.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    // OBJ indices: top of quad i is 2i+1, bottom 2i+2; the last quad joins swapped.
    for i in 0..n {
        let (t0, b0) = (2 * i + 1, 2 * i + 2);
        let (t1, b1) = if i + 1 < n {
            (2 * i + 3, 2 * i + 4)
        } else {
            (2, 1)
        };
        s.push_str(&format!("f {t0} {b0} {b1}\nf {t0} {b1} {t1}\n"));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn repair_options_in_place_and_non_orientable() {
    let dir = scratch("repair-opts");
    let strip = dir.join("moebius.obj");
    moebius(&strip, 8);
    let fixed = dir.join("cut.obj");
    let o = run([
        "repair".as_ref(),
        strip.as_os_str(),
        fixed.as_os_str(),
        "--fail-on-non-orientable".as_ref(),
    ]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("moebius.obj") && stderr(&o).contains("non-orientable"));
    assert!(!fixed.exists());
    let j = json(&["repair".as_ref(), strip.as_os_str(), fixed.as_os_str()]);
    assert!(j["repair"]["orientation"]["non_orientable_removed"]["count"].as_u64() > Some(0));
    let o = run(["check".as_ref(), fixed.as_os_str()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // --in-place rewrites the input itself, atomically.
    let soup = dir.join("soup.obj");
    bunny_soup(&soup);
    let j = json(&[
        "repair".as_ref(),
        soup.as_os_str(),
        "--in-place".as_ref(),
        "--collapse-slivers".as_ref(),
    ]);
    assert_eq!(j["output"], soup.display().to_string());
    assert!(j["repair"]["slivers"].is_object(), "{j}");
    let back = io::read(&soup, None).unwrap();
    assert_eq!((back.positions.len(), back.triangles.len()), (2050, 4096));
    assert_eq!(files_in(&dir), ["cut.obj", "moebius.obj", "soup.obj"]);
}

fn keys(v: &Value) -> Vec<&str> {
    let mut k: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    k.sort_unstable();
    k
}

/// Scripts depend on the JSON field names: renaming one must be a deliberate change.
#[test]
fn json_field_names_are_stable() {
    let c = cylinder();
    let info = json(&["info".as_ref(), c.as_os_str()]);
    assert_eq!(
        keys(&info),
        [
            "boundary_loops",
            "components",
            "edges",
            "euler_characteristic",
            "faces",
            "file",
            "format",
            "groups",
            "isolated_vertices",
            "kind",
            "quality",
            "vertices"
        ]
    );
    assert_eq!(
        keys(&info["components"][0]),
        [
            "boundary_loops",
            "closed",
            "edges",
            "euler_characteristic",
            "faces",
            "genus",
            "vertices"
        ]
    );
    assert_eq!(
        keys(&info["boundary_loops"][0]),
        ["component", "edges", "groups", "untagged_edges"]
    );
    assert_eq!(
        keys(&info["groups"][0]),
        ["dim", "elements", "name", "tag", "vertices"]
    );
    let q = json(&["quality".as_ref(), c.as_os_str()]);
    assert_eq!(
        keys(&q),
        [
            "avg",
            "file",
            "imr_cap",
            "inverted",
            "max",
            "min",
            "rms",
            "std",
            "triangles"
        ]
    );
    assert_eq!(
        keys(&json(&["check".as_ref(), c.as_os_str()])),
        ["error", "file", "isolated_vertices", "kind", "ok"]
    );
    let dir = scratch("keys");
    let out = dir.join("r.msh");
    let r = json(&["repair".as_ref(), c.as_os_str(), out.as_os_str()]);
    assert_eq!(
        keys(&r),
        [
            "input",
            "lines",
            "output",
            "removed_file",
            "repair",
            "result",
            "warnings"
        ]
    );
    assert_eq!(
        keys(&r["result"]),
        [
            "boundary_loops",
            "closed_components",
            "components",
            "edges",
            "euler_characteristic",
            "faces",
            "vertices"
        ]
    );
    let d = json(&[
        "delaunay".as_ref(),
        c.as_os_str(),
        dir.join("d.msh").as_os_str(),
    ]);
    assert_eq!(
        keys(&d),
        [
            "flips",
            "input",
            "output",
            "quality_after",
            "quality_before",
            "remaining",
            "warnings"
        ]
    );
}

#[test]
fn check_names_vertices_no_face_uses() {
    // The cylinder with one vertex more, used by no triangle: valid, and
    // said so with the count and the first such vertex.
    let mut mesh = io::read(&cylinder(), None).unwrap();
    mesh.positions.push([100.0, 100.0, 0.0]);
    let path = scratch("unused").join("extra.obj");
    io::write(&path, &mesh, None).unwrap();
    let o = run(["check".as_ref(), path.as_os_str()]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let t = stdout(&o);
    assert!(
        t.contains("1062 vertices (1 isolated: used by no face, vertex 1061 first"),
        "{t}"
    );
    let j = json(&["check".as_ref(), path.as_os_str()]);
    assert_eq!(
        (j["ok"].as_bool(), j["isolated_vertices"].as_u64()),
        (Some(true), Some(1))
    );
    let j = json(&["check".as_ref(), cylinder().as_os_str()]);
    assert_eq!(j["isolated_vertices"].as_u64(), Some(0));
}
