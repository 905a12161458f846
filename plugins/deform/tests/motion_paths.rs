//! Motion paths on the bench meshes: every shared motion.json parses with
//! its old meaning, the stirrer's turn passes through the half turn, the
//! example paths stay inside their domains frame by frame, and a bar sent
//! out of its box is refused before any work.

mod common;

use halfmesh_deform::motion::{boundary_groups, Motion, MotionError};
use halfmesh_deform::topology::boundary_edges;
use std::path::{Path, PathBuf};

/// A bench mesh with its boundary groups and edges.
struct Domain {
    positions: Vec<[f64; 2]>,
    edges: Vec<[u32; 2]>,
    groups: Vec<(String, Vec<u32>)>,
}

fn domain(case: &str) -> Domain {
    let path = common::bench_dir().join(case).join("mesh.msh");
    let msh = halfmesh::io::msh::read_msh(&path).unwrap_or_else(|e| panic!("{case}: {e}"));
    Domain {
        positions: msh.positions_2d(),
        edges: boundary_edges(&msh.triangles),
        groups: boundary_groups(&msh),
    }
}

fn read(path: &Path) -> Motion {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Motion::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn example_motions() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/motions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shared_motion_file_parses() {
    let mut seen = 0;
    for entry in std::fs::read_dir(common::bench_dir()).unwrap() {
        let path = entry.unwrap().path().join("motion.json");
        if !path.exists() {
            continue;
        }
        let m = read(&path);
        let folder = path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy();
        assert_eq!(m.case.as_deref(), Some(&*folder), "{}", path.display());
        assert!(!m.moves.is_empty() && m.paper_coefficients.is_some());
        // One steady move per body: no keyframes, so one frame unless given.
        assert_eq!(m.time_span(), (0.0, 1.0));
        let expect = if folder == "stirrer" { 72 } else { 1 };
        assert_eq!(m.frame_count(), expect, "{folder}");
        seen += 1;
    }
    assert!(seen >= 6, "only {seen} bench cases found");
}

#[test]
fn the_stirrer_turns_a_full_turn_through_the_half_turn() {
    let d = domain("stirrer");
    let m = read(&common::bench_dir().join("stirrer/motion.json"));
    let n = m.frame_count();
    let stirrer = &d.groups.iter().find(|g| g.0 == "stirrer").unwrap().1;
    let half = m
        .resolve_at(&d.positions, &d.groups, m.frame_time(36, n))
        .unwrap();
    assert_eq!(half.len(), stirrer.len());
    for &(v, q) in &half {
        let p = d.positions[v as usize];
        assert_eq!(
            q,
            [-p[0], -p[1]],
            "vertex {v}: the half turn about the origin"
        );
    }
    let quarter = m
        .resolve_at(&d.positions, &d.groups, m.frame_time(18, n))
        .unwrap();
    for &(v, q) in &quarter {
        let p = d.positions[v as usize];
        assert_eq!(q, [-p[1], p[0]], "vertex {v}: a quarter turn");
    }
    // The end equals the start, but every frame between is a real turn.
    for &(v, q) in &m.resolve(&d.positions, &d.groups).unwrap() {
        assert_eq!(q, d.positions[v as usize]);
    }
    m.check_path(&d.positions, &d.edges, &d.groups, n).unwrap();
}

#[test]
fn example_paths_stay_inside_their_domains() {
    let files = example_motions();
    assert!(files.len() >= 3);
    for path in files {
        let m = read(&path);
        let d = domain(m.case.as_deref().unwrap());
        m.check_path(&d.positions, &d.edges, &d.groups, m.frame_count())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/motions");
    assert_eq!(read(&dir.join("bar_up_and_back.json")).frame_count(), 40);
    assert_eq!(
        read(&dir.join("stirrer_half_turn.json")).time_span(),
        (0.0, 1.0)
    );
}

#[test]
fn a_bar_sent_out_of_its_box_is_refused() {
    let d = domain("bar");
    let motion = |dy: f64, frames: &str| {
        Motion::from_json(&format!(
            r#"{{"moves": [{{"boundary": "bar", "translate": [0, {dy}]}}]{frames}}}"#
        ))
        .unwrap()
    };
    let check = |m: &Motion| m.check_path(&d.positions, &d.edges, &d.groups, m.frame_count());
    // The bench motion and 95 % of the gap are fine.
    check(&motion(2.4, "")).unwrap();
    check(&motion(2.85, "")).unwrap();
    // 10 up puts the bar wholly above the box in its one frame.
    match check(&motion(10.0, "")) {
        Err(e @ MotionError::LeavesDomain { frame: 1, .. }) => {
            let text = e.to_string();
            assert!(text.contains("bar") && text.contains("outer"), "{text}");
        }
        r => panic!("{r:?}"),
    }
    // Frame by frame it meets the top wall at 3.0 (frame 3 of 10).
    match check(&motion(10.0, r#", "frames": 10"#)) {
        Err(MotionError::Crossing {
            frame,
            a_body,
            b_body,
            ..
        }) => {
            assert_eq!(frame, 3);
            let mut bodies = [a_body, b_body];
            bodies.sort();
            assert_eq!(bodies, ["bar".to_string(), "outer".to_string()]);
        }
        r => panic!("{r:?}"),
    }
}
