//! The `halfmesh-deform` command line, end to end.

use std::path::{Path, PathBuf};
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_halfmesh-deform"))
}

/// Runs `cmd`, asserting exit 0 (stderr shown otherwise).
fn succeed(cmd: &mut Command) -> std::process::Output {
    let o = cmd.output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs `cmd`, asserting exit 1 (invalid input); returns its stderr.
fn refused(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn bench(case: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/bench")
        .join(case)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("halfmesh-deform-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn cylinder_case_succeeds_and_writes_everything() {
    let out = tmp("cyl");
    let o = exe()
        .arg(bench("cylinder").join("mesh.msh"))
        .arg(bench("cylinder").join("motion.json"))
        .arg("-o")
        .arg(&out)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["success"], true);
    assert_eq!(report["mesh"]["triangles"], 1991);
    assert_eq!(report["mesh"]["vertices"], 1061);
    let steps = report["steps"].as_array().unwrap();
    let names: Vec<_> = steps.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["femwarp", "untangle", "swap", "smooth"]);
    assert_eq!(steps[0]["quality"]["inverted"], 19);
    assert_eq!(steps[3]["quality"]["inverted"], 0);
    for key in ["min", "avg", "rms", "max", "std", "inverted"] {
        assert!(report["initial"].get(key).is_some(), "{key}");
    }
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(on_disk, report);
    for f in [
        "00_initial.vtk",
        "00_initial.png",
        "01_boundary_moved_zoom.png",
        "02_femwarp.vtk",
        "03_untangle_zoom.png",
        "04_swap.png",
        "05_smooth.vtk",
        "05_smooth_zoom.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The step pictures' VTK files carry the states the report describes.
    let warped = halfmesh::io::vtk::read_vtk(&out.join("02_femwarp.vtk"))
        .unwrap()
        .0;
    let q = halfmesh::geom::QualityStats::of(&warped.positions_2d(), &warped.triangles);
    assert_eq!(q.inverted, 19);
    assert!(
        !out.join("06_final.vtk").exists(),
        "the last step is the final mesh"
    );
    // The final mesh keeps its physical groups and reads back as a valid mesh.
    let m = halfmesh::io::read(&out.join("deformed.msh"), None).unwrap();
    assert_eq!(m.triangles.len(), 1991);
    assert!(m.group_tag(1, "cylinder").is_some());
    let hm = halfmesh::Mesh2::from_indexed(&m.positions_2d(), &m.triangles).unwrap();
    hm.check().unwrap();
}

#[test]
fn bad_motion_is_a_clear_error_with_exit_1() {
    let out = tmp("bad");
    let motion = out.join("motion.json");
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "nosuchbody", "translate": [1, 0]}]}"#,
    )
    .unwrap();
    let err = refused(
        exe()
            .arg(bench("cylinder").join("mesh.msh"))
            .arg(&motion)
            .arg("-o")
            .arg(out.join("res")),
    );
    assert!(err.contains("nosuchbody"), "{err}");
    assert!(err.contains("motion.json"), "{err}");
    assert!(!out.join("res").join("report.json").exists());

    let err = refused(
        exe()
            .arg(out.join("missing.msh"))
            .arg(&motion)
            .arg("-o")
            .arg(out.join("res")),
    );
    assert!(err.contains("missing.msh"), "{err}");
}

#[test]
fn usage_errors_exit_2() {
    let o = exe().arg("demo").arg("--steps").arg("7").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = exe().arg("--no-such-flag").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = exe().output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn demo_runs_without_files() {
    let out = tmp("demo");
    let o = exe()
        .arg("demo")
        .arg("-o")
        .arg(out.join("d"))
        .arg("--no-pictures")
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["success"], true);
    let fin = report["steps"].as_array().unwrap().last().unwrap()["quality"].clone();
    assert_eq!(fin["inverted"], 0);
    // The demo mesh ends better than it started (edge swaps + smoothing).
    assert!(fin["avg"].as_f64().unwrap() <= report["initial"]["avg"].as_f64().unwrap());
}

#[test]
fn a_path_run_writes_its_frames_and_a_misspelt_key_is_refused() {
    let out = tmp("path");
    let o = exe()
        .arg(bench("cylinder").join("mesh.msh"))
        .arg(bench("cylinder").join("motion.json"))
        .args(["--frames", "3", "--json", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let frames = report["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    assert!(frames.iter().all(|f| f["quality"]["inverted"] == 0));
    for f in [
        "frames.pvd",
        "animation.png",
        "frames_histogram.png",
        "deformed.msh",
        "frames/frame_0003.vtk",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // Every frame reports how many of its edges are on size.
    assert!(frames.iter().all(|f| f["on_size"]
        .as_f64()
        .is_some_and(|s| (0.9..=1.0).contains(&s))));
    let pvd = std::fs::read_to_string(out.join("frames.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    let vtk = std::fs::read_to_string(out.join("frames/frame_0002.vtk")).unwrap();
    assert!(vtk.contains("VECTORS velocity double") && vtk.contains("VECTORS displacement double"));

    let bad = tmp("badkey");
    let motion = bad.join("motion.json");
    std::fs::write(
        &motion,
        r#"{"frame": 72, "moves": [{"boundary": "cylinder", "translate": [1, 0]}]}"#,
    )
    .unwrap();
    let err = refused(
        exe()
            .arg(bench("cylinder").join("mesh.msh"))
            .arg(&motion)
            .arg("-o")
            .arg(bad.join("out")),
    );
    assert!(err.contains("\"frame\""), "{err}");
    assert!(
        !bad.join("out").exists(),
        "nothing is written for a refused motion"
    );
}

/// Every file of `dir` (recursively), by path relative to it.
/// Frames are written by an output thread while the next is computed; a
/// frame it cannot write stops the run with that file named.
#[test]
fn a_frame_that_cannot_be_written_stops_the_run_naming_it() {
    let out = tmp("unwritable-frame");
    let blocked = out.join("frames").join("frame_0002.vtk");
    std::fs::create_dir_all(&blocked).unwrap();
    let err = refused(
        exe()
            .arg(bench("cylinder").join("mesh.msh"))
            .arg(bench("cylinder").join("motion.json"))
            .args(["--frames", "4", "-o"])
            .arg(&out),
    );
    assert!(err.contains("frame_0002.vtk"), "{err}");
    assert!(!err.contains("output thread"), "{err}");
    // Frames before it are complete, and the report of a stopped run is not
    // written as if it had finished.
    assert!(out.join("frames").join("frame_0001.vtk").is_file());
    assert!(!out.join("report.json").exists());
}

/// A rerun on a previous run's output into the same folder is refused
/// before any work (nothing written); inputs the run does not write beside
/// its outputs are fine.
#[test]
fn an_input_the_outputs_would_replace_is_refused_before_any_work() {
    let out = tmp("rerun");
    let motion = out.join("motion.json");
    std::fs::copy(bench("cylinder").join("motion.json"), &motion).unwrap();
    for name in ["deformed.msh", "frames/frame_0001.vtk"] {
        let mesh = out.join(name);
        std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
        std::fs::copy(bench("cylinder").join("mesh.msh"), &mesh).unwrap();
        let before = files_of(&out);
        let err = refused(exe().arg(&mesh).arg(&motion).arg("-o").arg(&out));
        assert!(err.contains(name.rsplit('/').next().unwrap()), "{err}");
        assert!(err.contains("overwrite"), "{err}");
        assert_eq!(files_of(&out), before, "{name}: files changed");
        std::fs::remove_file(&mesh).unwrap();
    }
    let mesh = out.join("mesh.msh");
    std::fs::copy(bench("cylinder").join("mesh.msh"), &mesh).unwrap();
    succeed(
        exe()
            .arg(&mesh)
            .arg(&motion)
            .args(["--no-pictures", "-o"])
            .arg(&out),
    );
    assert!(out.join("deformed.msh").is_file());
}

#[test]
fn the_count_of_files_written_is_the_count_in_the_folder() {
    let dir = tmp("count");
    let motion = dir.join("motion.json");
    // The cylinder 95 % of the way up: the one step falls back to
    // increments, so both runs' files are in the folder.
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "cylinder", "translate": [0.0, 1.42]}]}"#,
    )
    .unwrap();
    for (name, extra) in [("plain", None), ("bare", Some("--no-pictures"))] {
        let out = dir.join(name);
        let o = succeed(
            exe()
                .arg(bench("cylinder").join("mesh.msh"))
                .arg(&motion)
                .arg("-o")
                .arg(&out)
                .args(extra),
        );
        let text = String::from_utf8_lossy(&o.stdout);
        let said: usize = text
            .lines()
            .find_map(|l| l.strip_prefix("wrote ")?.split(' ').next()?.parse().ok())
            .unwrap_or_else(|| panic!("no count of files in {text}"));
        assert!(
            text.contains("following the motion in increments"),
            "{text}"
        );
        assert_eq!(said, files_of(&out).len(), "{name}");
    }
}

fn files_of(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// The report without its wall-clock figures.
fn without_seconds(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !k.ends_with("seconds"));
            m.values_mut().for_each(without_seconds);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_seconds),
        _ => {}
    }
}

#[test]
fn one_and_two_threads_write_identical_files() {
    let run = |threads: &str, frames: &str| {
        let out = tmp(&format!("threads{threads}-{frames}"));
        succeed(
            exe()
                .env("RAYON_NUM_THREADS", threads)
                .arg(bench("cylinder").join("mesh.msh"))
                .arg(bench("cylinder").join("motion.json"))
                .args(["--frames", frames, "-o"])
                .arg(&out),
        );
        files_of(&out)
    };
    // One step (VTK snapshots, step pictures, histogram) and a short path
    // (frames, time series, animation).
    for frames in ["1", "2"] {
        let (mut one, mut two) = (run("1", frames), run("2", frames));
        let report = PathBuf::from("report.json");
        let mut reports = [&mut one, &mut two].map(|f| {
            let mut v: serde_json::Value =
                serde_json::from_slice(&f.remove(&report).unwrap()).unwrap();
            without_seconds(&mut v);
            v
        });
        assert!(one.len() >= 4, "{:?}", one.keys().collect::<Vec<_>>());
        assert_eq!(
            one.keys().collect::<Vec<_>>(),
            two.keys().collect::<Vec<_>>()
        );
        for (name, bytes) in &one {
            assert!(
                bytes == &two[name],
                "{} differs between 1 and 2 threads",
                name.display()
            );
        }
        let [a, b] = &mut reports;
        assert_eq!(a, b);
    }
}

#[test]
fn msh_node_data_goes_along_one_step_and_path() {
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/fields.msh");
    let (_, input) = halfmesh::io::msh::read_msh_with_data(&mesh).unwrap();
    let dir = tmp("fields");
    let motion = dir.join("motion.json");
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "bottom", "translate": [0, 0.1]}]}"#,
    )
    .unwrap();
    for frames in ["1", "3"] {
        let out = dir.join(format!("out{frames}"));
        succeed(
            exe()
                .arg(&mesh)
                .arg(&motion)
                .args(["--frames", frames, "--no-pictures", "--json", "-o"])
                .arg(&out),
        );
        let path = if frames == "1" {
            // --no-pictures writes the step meshes as VTK; the final mesh
            // with its fields comes with the pictures run below.
            let full = dir.join("full");
            succeed(exe().arg(&mesh).arg(&motion).arg("-o").arg(&full));
            full.join("deformed.msh")
        } else {
            let vtk = std::fs::read_to_string(out.join("frames/frame_0003.vtk")).unwrap();
            assert!(vtk.contains("SCALARS temperature double"), "{vtk}");
            out.join("deformed.msh")
        };
        let (m, data) = halfmesh::io::msh::read_msh_with_data(&path).unwrap();
        let names: Vec<&str> = data.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, ["temperature", "flow velocity"]);
        let t = &data[0];
        assert_eq!(t.values.len(), m.positions.len());
        if frames == "1" {
            // One step keeps the vertices: the fields are the input's.
            assert_eq!(t.values, input[0].values);
        }
        // Values stay inside the input's range (survivors keep theirs, new
        // vertices interpolate).
        assert!(
            t.values.iter().all(|v| (1.0..=2.5).contains(v)),
            "{:?}",
            t.values
        );
    }
}

#[test]
fn writing_during_the_run_gives_the_files_of_writing_after_it() {
    use halfmesh_deform::output::{
        deform_and_write, write_snapshots, zoom_window, OutputOptions, Snapshot,
    };
    let case = halfmesh_deform::bench::BenchCase::load(&bench("cylinder")).unwrap();
    let mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    let targets = case.targets();
    let positions = mesh.positions_2d();
    let moving: Vec<u32> = targets.iter().map(|t| t.0).collect();
    let oo = OutputOptions {
        zoom: zoom_window(&moving, &positions, &case.moved, 0.2),
        final_name: Some("deformed.msh".into()),
        ..Default::default()
    };
    let opt = halfmesh_deform::Options {
        keep_snapshots: true,
        ..Default::default()
    };
    // After: the run, then every snapshot in parallel.
    let d = halfmesh_deform::deform(&positions, &mesh.triangles, &targets, &opt).unwrap();
    let mut snaps = vec![
        Snapshot {
            label: "initial",
            positions: &positions,
            triangles: &mesh.triangles,
        },
        Snapshot {
            label: "boundary_moved",
            positions: &case.moved,
            triangles: &mesh.triangles,
        },
    ];
    for s in &d.snapshots {
        snaps.push(Snapshot {
            label: &s.name,
            positions: &s.positions,
            triangles: &s.triangles,
        });
    }
    let after = tmp("after");
    let listed_after = write_snapshots(&after, &mesh, &positions, &snaps, &oo).unwrap();
    // During: each snapshot as the run makes it.
    let during = tmp("during");
    let (d2, files) = deform_and_write(&during, &mesh, &targets, &opt, &oo, &mut |_| {}).unwrap();
    let listed_during = files.unwrap();
    assert_eq!(d2.positions, d.positions);
    let names = |l: &[PathBuf]| -> Vec<String> {
        l.iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    };
    assert_eq!(names(&listed_during), names(&listed_after));
    assert!(listed_after.len() >= 10, "{:?}", names(&listed_after));
    let (a, b) = (files_of(&after), files_of(&during));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "{} differs", name.display());
    }
}

/// A valid one step that squeezes a gap to a sliver misses the quality
/// targets; the increments' collapses reach them, so their mesh is written.
#[test]
fn a_valid_one_step_short_of_the_quality_targets_gives_way_to_increments() {
    let out = tmp("squeeze");
    let motion = out.join("motion.json");
    // The cylinder 95 % of the way to the top wall.
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "cylinder", "translate": [0.0, 1.42]}]}"#,
    )
    .unwrap();
    let o = succeed(
        exe()
            .arg(bench("cylinder").join("mesh.msh"))
            .arg(&motion)
            .arg("-o")
            .arg(&out)
            .args(["--json", "--no-pictures"]),
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ratio = |q: &serde_json::Value, key: &str| {
        q[key].as_f64().unwrap() / report["initial"][key].as_f64().unwrap()
    };
    // The one step stays in the report: valid, but short of the targets.
    let one = &report["steps"].as_array().unwrap().last().unwrap()["quality"];
    assert_eq!(one["inverted"], 0);
    assert!(ratio(one, "avg") > 1.05 || ratio(one, "max") > 1.5);
    let last = &report["frames"].as_array().unwrap().last().unwrap()["quality"];
    assert_eq!(report["success"], true);
    assert!(ratio(last, "avg") <= 1.05, "{last}");
    assert!(ratio(last, "max") <= 1.5, "{last}");
    let m = halfmesh::io::read(&out.join("deformed.msh"), None).unwrap();
    let q = halfmesh::geom::QualityStats::of(&m.positions_2d(), &m.triangles);
    assert_eq!(q.inverted, 0);
    assert!((q.max / last["max"].as_f64().unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn a_whole_turn_in_one_frame_is_named_on_stderr() {
    // The cylinder turned 360° about its centre: one frame sees only its
    // end (the start), so the command says how to follow the turn.
    let dir = tmp("turn");
    let motion = dir.join("motion.json");
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "cylinder", "rotate": {"center": [2.5, 2], "degrees": 360}}]}"#,
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let o = succeed(
            exe()
                .arg(bench("cylinder").join("mesh.msh"))
                .arg(&motion)
                .arg("-o")
                .arg(dir.join("out"))
                .arg("--no-pictures")
                .args(extra),
        );
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let one = run(&[]);
    assert!(
        one.contains("cylinder turns 360° in one frame") && one.contains("\"frames\""),
        "{one}"
    );
    let four = run(&["--frames", "4"]);
    assert!(!four.contains("note:"), "{four}");
}

#[test]
fn an_input_mesh_the_half_edge_structure_refuses_is_named_with_its_face() {
    // The cylinder's mesh as OBJ with its first triangle given twice.
    let dir = tmp("dupface");
    let mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    let mut text = String::new();
    for p in &mesh.positions {
        text.push_str(&format!("v {} {} 0\n", p[0], p[1]));
    }
    let mut faces = mesh.triangles.clone();
    faces.insert(1, faces[0]);
    for t in &faces {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let obj = dir.join("twice.obj");
    std::fs::write(&obj, text).unwrap();
    let motion = dir.join("motion.json");
    std::fs::write(&motion, r#"{"moves": []}"#).unwrap();
    for extra in [&[][..], &["--frames", "2"][..]] {
        let err = refused(
            exe()
                .arg(&obj)
                .arg(&motion)
                .arg("-o")
                .arg(dir.join("out"))
                .args(extra),
        );
        assert!(
            err.contains("twice.obj") && err.contains("face 1 duplicates face 0"),
            "{err}"
        );
    }
}

#[test]
fn a_clockwise_mesh_is_reversed_and_a_mixed_one_names_its_triangle() {
    // The cylinder's mesh with every triangle turned clockwise (as Gmsh
    // meshes a surface facing down), and with one only.
    let dir = tmp("clockwise");
    let mut mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    mesh.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    let cw = dir.join("cw.msh");
    halfmesh::io::write(&cw, &mesh, None).unwrap();
    mesh.triangles.iter_mut().skip(1).for_each(|t| t.swap(1, 2));
    let mixed = dir.join("mixed.msh");
    halfmesh::io::write(&mixed, &mesh, None).unwrap();
    let motion = bench("cylinder").join("motion.json");
    let o = succeed(
        exe()
            .arg(&cw)
            .arg(&motion)
            .arg("-o")
            .arg(dir.join("out"))
            .arg("--no-pictures"),
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("every triangle turns clockwise"));
    let out = halfmesh::io::read(&dir.join("out/deformed.msh"), None).unwrap();
    let q = halfmesh::geom::QualityStats::of(&out.positions_2d(), &out.triangles);
    assert_eq!((q.inverted, out.triangles.len()), (0, mesh.triangles.len()));
    let err = refused(
        exe()
            .arg(&mixed)
            .arg(&motion)
            .arg("-o")
            .arg(dir.join("out2")),
    );
    assert!(
        err.contains("mixed.msh") && err.contains("triangle 1 (vertices"),
        "{err}"
    );
}

#[test]
fn an_obj_mesh_keeps_its_boundary_groups_for_a_named_motion() {
    // The cylinder's mesh written as OBJ: its boundary lines keep their
    // group names, so the bench's motion (which names "cylinder") runs.
    let dir = tmp("objgroups");
    let mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    let obj = dir.join("cylinder.obj");
    halfmesh::io::write(&obj, &mesh, None).unwrap();
    let o = succeed(
        exe()
            .arg(&obj)
            .arg(bench("cylinder").join("motion.json"))
            .arg("-o")
            .arg(dir.join("out"))
            .args(["--no-pictures", "--json"]),
    );
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["success"], true);
    let out = halfmesh::io::read(&dir.join("out").join("deformed.obj"), None).unwrap();
    let tag = out
        .group_tag(1, "cylinder")
        .expect("the cylinder group is kept");
    assert!(out.line_tags.iter().filter(|&&t| t == tag).count() > 0);
}

#[test]
fn an_interior_line_group_is_named_left_out_and_cannot_move() {
    // The cylinder's mesh with three interior edges as a line group
    // "probe" (an embedded curve of Gmsh): the run says it is left out and
    // writes the boundary groups alone; a motion of it is refused.
    let dir = tmp("interior_lines");
    let mut mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    let boundary: std::collections::HashSet<(u32, u32)> =
        halfmesh_deform::topology::boundary_edges(&mesh.triangles)
            .into_iter()
            .map(|e| (e[0].min(e[1]), e[0].max(e[1])))
            .collect();
    let probe = 1 + mesh.groups.iter().map(|g| g.tag).max().unwrap();
    let inner: Vec<[u32; 2]> = mesh
        .triangles
        .iter()
        .flat_map(|t| [[t[0], t[1]], [t[1], t[2]]])
        .filter(|e| !boundary.contains(&(e[0].min(e[1]), e[0].max(e[1]))))
        .take(3)
        .collect();
    assert_eq!(inner.len(), 3);
    let boundary_lines = mesh.lines.len();
    for e in inner {
        mesh.lines.push(e);
        mesh.line_tags.push(probe);
    }
    mesh.groups.push(halfmesh::io::Group {
        dim: 1,
        tag: probe,
        name: "probe".into(),
    });
    let input = dir.join("probe.msh");
    halfmesh::io::write(&input, &mesh, None).unwrap();
    let o = succeed(
        exe()
            .arg(&input)
            .arg(bench("cylinder").join("motion.json"))
            .arg("-o")
            .arg(dir.join("out"))
            .arg("--no-pictures"),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("3 line elements of group \"probe\" lie inside the domain"),
        "{err}"
    );
    let out = halfmesh::io::read(&dir.join("out/deformed.msh"), None).unwrap();
    assert_eq!(out.group_tag(1, "probe"), None);
    assert_eq!(out.lines.len(), boundary_lines);
    assert!(out.group_tag(1, "cylinder").is_some());
    let motion = dir.join("probe.json");
    std::fs::write(
        &motion,
        r#"{"moves": [{"boundary": "probe", "translate": [0.1, 0]}]}"#,
    )
    .unwrap();
    let err = refused(
        exe()
            .arg(&input)
            .arg(&motion)
            .arg("-o")
            .arg(dir.join("out2")),
    );
    assert!(
        err.contains("probe.json") && err.contains("\"probe\": its lines lie inside the domain"),
        "{err}"
    );
}

#[test]
fn a_vertex_no_triangle_uses_is_refused_naming_it() {
    // FEMWARP has no equation for such a vertex; before this check the run
    // ended in "the FEMWARP matrix is singular".
    let dir = tmp("unused_vertex");
    let mut mesh = halfmesh::io::read(&bench("cylinder").join("mesh.msh"), None).unwrap();
    mesh.positions.push([100.0, 100.0, 0.0]);
    let input = dir.join("extra.msh");
    halfmesh::io::write(&input, &mesh, None).unwrap();
    let err = refused(
        exe()
            .arg(&input)
            .arg(bench("cylinder").join("motion.json"))
            .arg("-o")
            .arg(dir.join("out")),
    );
    assert!(
        err.contains("extra.msh: vertex 1061 is used by no triangle (1 such vertices of 1062)")
            && err.contains("halfmesh repair"),
        "{err}"
    );
    assert!(!dir.join("out").exists(), "nothing is written");
}
