//! The frame loop on real and random cases: every frame valid (the
//! invariant checker and the exact inverted count), the boundary at its
//! targets, the triangle count held.

use std::path::Path;
use std::sync::Arc;

use halfmesh::geom::orient2d;
use halfmesh::io::MeshData;
use halfmesh_deform::demo::{mesh_outlines, Outline};
use halfmesh_deform::frames::{follow_path, FrameReport, FrameView, PathOptions};
use halfmesh_deform::motion::Motion;
use halfmesh_deform::path::{motion_targets, start, to_mesh_data};
use halfmesh_deform::pipeline::HeadStart;
use halfmesh_deform::DeformError;
use quickcheck::{QuickCheck, TestResult};

fn bench(case: &str) -> (MeshData, Motion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench");
    let mesh = halfmesh::io::read(&dir.join(case).join("mesh.msh"), None).unwrap();
    let text = std::fs::read_to_string(dir.join(case).join("motion.json")).unwrap();
    (mesh, Motion::from_json(&text).unwrap())
}

/// Runs `motion` on `mesh` in `frames` frames, checking every frame, with
/// every frame's triangle count within `tolerance` (a fraction) of the
/// initial one. Returns (success, final triangles, final mesh, the lowest
/// share of edges on size over the frames).
fn run_counted(
    mesh: &MeshData,
    motion: &Motion,
    frames: usize,
    tolerance: f64,
) -> (bool, usize, MeshData, f64) {
    let (ok, n, data, lowest, _) = run_framed(mesh, motion, frames, tolerance);
    (ok, n, data, lowest)
}

/// [`run_counted`], with the frames' reports.
fn run_framed(
    mesh: &MeshData,
    motion: &Motion,
    frames: usize,
    tolerance: f64,
) -> (bool, usize, MeshData, f64, Vec<FrameReport>) {
    run_with(mesh, motion, frames, tolerance, &PathOptions::default())
}

/// [`run_framed`] with the loop's settings `opt`.
fn run_with(
    mesh: &MeshData,
    motion: &Motion,
    frames: usize,
    tolerance: f64,
    opt: &PathOptions,
) -> (bool, usize, MeshData, f64, Vec<FrameReport>) {
    let mut lowest = 1.0f64;
    let n0 = mesh.triangles.len() as f64;
    let s = start(mesh, &[]).unwrap();
    let times: Vec<f64> = (0..=frames).map(|k| motion.frame_time(k, frames)).collect();
    let slides = motion.slides(
        &mesh.positions_2d(),
        &halfmesh_deform::topology::boundary_edges(&mesh.triangles),
        &halfmesh_deform::motion::boundary_groups(mesh),
    );
    let targets = motion_targets(motion, slides.clone());
    let mut on_frame = |f: &FrameView| -> Result<(), DeformError> {
        let m = halfmesh::Mesh2::from_indexed(&f.mesh.positions, &f.mesh.triangles)
            .expect("a frame builds as a half-edge mesh");
        m.check().expect("every invariant holds after the frame");
        assert_eq!(m.inverted_count(), f.report.quality.inverted);
        let n = f.report.triangles as f64;
        assert!(
            (n - n0).abs() <= tolerance * n0,
            "frame {}: {n} triangles, {n0} at the start",
            f.report.frame
        );
        let share = f.report.on_size.expect("the loop adapts");
        lowest = lowest.min(share);
        // The moving boundary (walls it slides included) sits at the
        // motion's targets at this time.
        let groups = halfmesh_deform::frames::groups_of(f.mesh, &s.names);
        let want = motion
            .resolve_sliding(&f.mesh.reference, &groups, f.report.time, &slides)
            .unwrap();
        for (v, p) in want {
            assert_eq!(f.mesh.positions[v as usize], p, "vertex {v} off its target");
        }
        Ok(())
    };
    let out = follow_path(
        s.state.clone(),
        &s.names,
        &times,
        targets.as_ref(),
        opt,
        &mut on_frame,
    )
    .unwrap();
    let data = to_mesh_data(&out.mesh, mesh);
    if out.success {
        for f in &out.frames {
            assert_eq!(f.quality.inverted, 0, "frame {}", f.frame);
        }
    }
    let n = out.mesh.triangles.len();
    (out.success, n, data, lowest, out.frames)
}

#[test]
fn stirrer_full_turn_every_frame_valid_and_count_held() {
    let (mesh, motion) = bench("stirrer");
    assert_eq!(motion.frame_count(), 72);
    let (ok, n, out, on_size, frames) = run_framed(&mesh, &motion, 72, 0.1);
    assert!(ok, "the stirrer's turn must stay untangled");
    // The turn's last increment ends at an IMR average 1.041 times the
    // initial; the polish takes it under 1.04.
    let initial = halfmesh::geom::QualityStats::of(&mesh.positions_2d(), &mesh.triangles);
    let last = frames.last().unwrap();
    assert!(last.polishes >= 1);
    assert!(frames.iter().rev().skip(1).all(|f| f.polishes == 0));
    let avg = last.quality.avg / initial.avg;
    assert!(avg <= 1.04, "final average {avg} times the initial");
    assert!(
        on_size >= 0.99,
        "a frame has only {:.2} % of its edges within [1/2, 2] of their target",
        100.0 * on_size
    );
    let n0 = mesh.triangles.len() as f64;
    assert!(
        (n as f64 - n0).abs() <= 0.1 * n0,
        "{n} triangles after the turn, {n0} at the start"
    );
    // The groups survive: the written mesh still has the stirrer's lines.
    let tag = mesh.group_tag(1, "stirrer").unwrap();
    assert!(out.line_tags.iter().filter(|&&t| t == tag).count() >= 96);
}

#[test]
fn explicit_targets_refine_the_boundary_as_a_motion_does() {
    // The bar 95 % of its gap up, then stretched 1.8× about its centre,
    // given vertex by vertex (as a CSV gives it): the stretched boundary
    // edges are split (the top wall over the raised bar, the bar's own
    // sides), the new vertices follow the targets' polyline, and the
    // quality targets hold.
    let (mesh, _) = bench("bar");
    let p = mesh.positions_2d();
    let groups = halfmesh_deform::motion::boundary_groups(&mesh);
    let edges = halfmesh_deform::topology::boundary_edges(&mesh.triangles);
    let bar = mesh.group_tag(1, "bar").unwrap();
    let cases = [
        // (move, the bar's sides and faces at the end, the bar stretched)
        (
            r#"{"translate": [0, 2.85]}"#,
            [3.0, 7.0],
            [4.35, 4.85],
            false,
        ),
        (
            r#"{"scale": {"center": [5, 1.75], "factor": 1.8}}"#,
            [1.4, 8.6],
            [1.3, 2.2],
            true,
        ),
    ];
    for (mv, sides, faces, stretched) in cases {
        let json = format!(
            r#"{{"moves": [{{"boundary": "bar", {}}}]}}"#,
            &mv[1..mv.len() - 1]
        );
        let motion = Motion::from_json(&json).unwrap();
        let list = motion.resolve(&p, &groups).unwrap();
        let source = halfmesh_deform::path::Source::Targets(list);
        let (times, along) = source.schedule(&p, &edges, 1);
        let opt = PathOptions::following(
            &Default::default(),
            true,
            source.boundary_edits(),
            None,
            None,
        );
        let s = start(&mesh, &[]).unwrap();
        let mut check = |f: &FrameView| -> Result<(), DeformError> {
            for (v, q) in along(&f.mesh.reference, &[], f.report.time).unwrap() {
                assert_eq!(f.mesh.positions[v as usize], q, "vertex {v} off its target");
            }
            Ok(())
        };
        let out = follow_path(s.state, &s.names, &times, along.as_ref(), &opt, &mut check).unwrap();
        assert!(out.success, "{mv}");
        let done = to_mesh_data(&out.mesh, &mesh);
        let count = |m: &MeshData, bar_only: bool| {
            m.line_tags
                .iter()
                .filter(|&&t| !bar_only || t == bar)
                .count()
        };
        assert!(
            count(&done, false) > count(&mesh, false),
            "{mv}: no boundary split"
        );
        if stretched {
            assert!(
                count(&done, true) > count(&mesh, true),
                "{mv}: the bar kept its edges"
            );
        }
        // Every boundary vertex is on the moved bar's outline or the box's.
        let q = done.positions_2d();
        for (l, &t) in done.lines.iter().zip(&done.line_tags) {
            for v in l {
                let [x, y] = q[*v as usize];
                let (sides, faces) = if t == bar {
                    (sides, faces)
                } else {
                    ([0.0, 10.0], [0.0, 5.0])
                };
                let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
                let on_side =
                    sides.iter().any(|&s| near(x, s)) && (faces[0]..=faces[1]).contains(&y);
                let on_face =
                    faces.iter().any(|&f| near(y, f)) && (sides[0]..=sides[1]).contains(&x);
                assert!(on_side || on_face, "{mv}, group {t}: {:?}", [x, y]);
            }
        }
        let q0 = halfmesh::geom::QualityStats::of(&p, &mesh.triangles);
        let q1 = &out.frames[0].quality;
        assert!(q1.max <= 1.5 * q0.max, "{mv}: {} vs {}", q1.max, q0.max);
        assert!(q1.avg <= 1.05 * q0.avg, "{mv}: {} vs {}", q1.avg, q0.avg);
    }
}

#[test]
fn a_first_increment_share_splits_the_first_frame_only() {
    // The cylinder's motion untangles in one piece: every increment is the
    // share asked for (rounded to a power of ½), none fails.
    let (mesh, motion) = bench("cylinder");
    let s = start(&mesh, &[]).unwrap();
    let targets = motion_targets(&motion, Default::default());
    let run = |share: f64, times: &[f64]| {
        let opt = PathOptions {
            first_increment: share,
            ..PathOptions::default()
        };
        let mut quiet = |_: &FrameView| Ok::<(), DeformError>(());
        follow_path(
            s.state.clone(),
            &s.names,
            times,
            targets.as_ref(),
            &opt,
            &mut quiet,
        )
        .unwrap()
    };
    for (share, pieces) in [(1.0, 1), (0.5, 2), (0.3, 4), (0.25, 4), (0.0, 128)] {
        let out = run(share, &[0.0, 1.0]);
        assert!(out.success, "share {share}");
        let f = &out.frames[0];
        assert_eq!(
            (f.substeps, f.failed_substeps),
            (pieces, 0),
            "share {share}"
        );
    }
    let out = run(0.25, &[0.0, 0.5, 1.0]);
    let pieces: Vec<usize> = out.frames.iter().map(|f| f.substeps).collect();
    assert_eq!(pieces, [4, 1]);
}

#[test]
fn a_head_start_on_the_path_skips_the_increments_it_covers() {
    // An untangled state at half the cylinder's motion (warp and untangle
    // only, to the path's own targets at time ½), handed to the loop with
    // increments of ¼: it settles that state and runs the two quarters
    // left. Off the path, or at a share no increment ends at, it is
    // ignored and the four quarters run.
    let (mesh, motion) = bench("cylinder");
    let s = start(&mesh, &[]).unwrap();
    let targets = motion_targets(&motion, Default::default());
    let groups = halfmesh_deform::frames::groups_of(&s.state, &s.names);
    let half = motion.resolve_at(&s.state.reference, &groups, 0.5).unwrap();
    let warp_only = halfmesh_deform::Options {
        steps: [true, true, false, false],
        ..Default::default()
    };
    let d =
        halfmesh_deform::deform(&s.state.positions, &s.state.triangles, &half, &warp_only).unwrap();
    assert!(d.report.success);
    let run = |head: Option<HeadStart>| {
        let opt = PathOptions {
            first_increment: 0.25,
            head_start: head.map(Arc::new),
            ..PathOptions::default()
        };
        let mut quiet = |_: &FrameView| Ok::<(), DeformError>(());
        let out = follow_path(
            s.state.clone(),
            &s.names,
            &[0.0, 1.0],
            targets.as_ref(),
            &opt,
            &mut quiet,
        )
        .unwrap();
        assert!(out.success);
        assert_eq!(out.frames[0].failed_substeps, 0);
        let groups = halfmesh_deform::frames::groups_of(&out.mesh, &s.names);
        for (v, p) in motion
            .resolve_at(&out.mesh.reference, &groups, 1.0)
            .unwrap()
        {
            assert_eq!(
                out.mesh.positions[v as usize], p,
                "vertex {v} off its target"
            );
        }
        out.frames[0].substeps
    };
    let on_path = HeadStart {
        share: 0.5,
        positions: d.positions.clone(),
    };
    assert_eq!(run(Some(on_path.clone())), 3);
    assert_eq!(run(None), 4);
    let mut off = on_path.clone();
    let &(v, _) = half.first().unwrap();
    off.positions[v as usize][1] += 1e-6;
    assert_eq!(run(Some(off)), 4, "a boundary vertex off the path");
    let odd = HeadStart {
        share: 0.3,
        ..on_path
    };
    assert_eq!(run(Some(odd)), 4, "a share no increment ends at");
}

#[test]
fn renumbering_before_every_adaptation_keeps_every_frame_valid_and_on_target() {
    // Large meshes are renumbered for locality before every adaptation;
    // here the bar's motion in 6 frames, renumbered at any size: every
    // frame passes the checks of `run_with` (valid, boundary on the
    // motion's targets, count held), and the last one's boundary groups
    // and fields come out as in the unrenumbered run.
    let (mesh, motion) = bench("bar");
    let renumbered = PathOptions {
        renumber_from: 0,
        ..PathOptions::default()
    };
    let (ok, n, data, lowest, frames) = run_with(&mesh, &motion, 6, 0.1, &renumbered);
    assert!(ok && frames.len() == 6);
    assert!(lowest >= 0.98, "on size {lowest}");
    let (ok0, n0, data0, _, _) = run_with(&mesh, &motion, 6, 0.1, &PathOptions::default());
    assert!(ok0);
    assert!(n.abs_diff(n0) * 20 <= n0, "{n} against {n0} triangles");
    assert_eq!(data.groups, data0.groups);
    let line_tags = |d: &MeshData| {
        let mut t = d.line_tags.clone();
        t.sort_unstable();
        t.dedup();
        t
    };
    assert_eq!(line_tags(&data), line_tags(&data0));
}

#[test]
fn bar_up_and_back_in_forty_frames() {
    let (mesh, _) = bench("bar");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/motions/bar_up_and_back.json"),
    )
    .unwrap();
    let motion = Motion::from_json(&text).unwrap();
    let frames = motion.frame_count();
    assert_eq!(frames, 40);
    let (ok, n, _, on_size) = run_counted(&mesh, &motion, frames, 0.1);
    assert!(on_size >= 0.99, "{on_size}");
    assert!(ok, "the bar at 95% of its gap and back must stay untangled");
    let n0 = mesh.triangles.len() as f64;
    assert!((n as f64 - n0).abs() <= 0.1 * n0, "{n} triangles");
}

/// A random rigid path of a random polygonal body in a box: meshed, moved
/// in a few frames, every frame checked. Success means a valid mesh with
/// the boundary at its targets (asserted inside); failure must be
/// reported, never a panic.
#[test]
fn random_bodies_on_random_rigid_paths() {
    fn prop(sides: u8, radius: u8, dx: i8, dy: i8, turn: i16, frames: u8) -> TestResult {
        let sides = 3 + (sides % 6) as usize;
        let r = 0.3 + (radius % 5) as f64 * 0.1;
        let (dx, dy) = (dx as f64 / 200.0, dy as f64 / 200.0);
        let degrees = (turn % 360) as f64;
        let frames = 1 + (frames % 6) as usize;
        let body: Vec<[f64; 2]> = (0..sides)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / sides as f64 + 0.3;
                [2.0 + r * a.cos(), 2.0 + r * a.sin()]
            })
            .collect();
        let d = mesh_outlines(
            &[
                Outline {
                    name: "outer".into(),
                    corners: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]],
                    spacing: 0.4,
                },
                Outline {
                    name: "body".into(),
                    corners: body,
                    spacing: 0.12,
                },
            ],
            0.05,
        );
        let mesh = d.to_mesh_data();
        let motion = Motion::from_json(&format!(
            r#"{{"frames": {frames}, "moves": [{{"boundary": "body", "translate": [{dx}, {dy}], "rotate": {{"center": [2, 2], "degrees": {degrees}}}}}]}}"#
        ))
        .unwrap();
        let groups = halfmesh_deform::motion::boundary_groups(&mesh);
        let edges = halfmesh_deform::topology::boundary_edges(&mesh.triangles);
        if motion
            .check_path(&mesh.positions_2d(), &edges, &groups, frames)
            .is_err()
        {
            return TestResult::discard();
        }
        // Every frame (checked or not) keeps its count within the ±10 % the
        // loop promises.
        let (ok, _, out, _) = run_counted(&mesh, &motion, frames, 0.1);
        if ok {
            // Every triangle of the result is strictly counter-clockwise.
            let p = out.positions_2d();
            for t in &out.triangles {
                let [a, b, c] = t.map(|v| p[v as usize]);
                assert!(orient2d(a, b, c) > 0.0);
            }
        }
        TestResult::passed()
    }
    QuickCheck::new()
        .tests(12)
        .max_tests(60)
        .quickcheck(prop as fn(u8, u8, i8, i8, i16, u8) -> TestResult);
}

#[test]
fn a_graded_mesh_carried_into_a_corner_in_one_frame_keeps_its_count() {
    // Fine at the body, coarse at the walls: carried into the corner, the
    // body's fine zone is squeezed against the walls (collapses) while the
    // zone it leaves is stretched (splits), unevenly in one large step.
    let square = |c: [f64; 2], r: f64| {
        vec![
            [c[0] - r, c[1] - r],
            [c[0] + r, c[1] - r],
            [c[0] + r, c[1] + r],
            [c[0] - r, c[1] + r],
        ]
    };
    let mesh = mesh_outlines(
        &[
            Outline {
                name: "outer".into(),
                corners: square([0.0, 0.0], 2.0),
                spacing: 0.3,
            },
            Outline {
                name: "body".into(),
                corners: square([0.0, 0.0], 0.5),
                spacing: 0.03,
            },
        ],
        0.05,
    )
    .to_mesh_data();
    let motion =
        Motion::from_json(r#"{"moves": [{"boundary": "body", "translate": [1.3, 1.3]}]}"#).unwrap();
    let (ok, n, _, on_size) = run_counted(&mesh, &motion, 1, 0.06);
    // The gap over the body, squeezed 7.5× in one step, keeps a few short
    // edges between wall and body vertices (98.7 % on size).
    assert!(on_size >= 0.98, "{on_size}");
    assert!(ok, "carried into the corner without an inverted triangle");
    let n0 = mesh.triangles.len();
    eprintln!("corner: {n0} -> {n} triangles");
}

#[test]
fn a_piston_pushed_most_of_the_way_and_pulled_past_its_start() {
    // A 4 × 2 chamber with a hole; its right wall is its own group, so its
    // corners are shared with the unmoved top and bottom walls.
    let mut mesh = mesh_outlines(
        &[
            Outline {
                name: "walls".into(),
                corners: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]],
                spacing: 0.1,
            },
            Outline {
                name: "hole".into(),
                corners: (0..12)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 12.0;
                        [0.8 + 0.3 * a.cos(), 1.0 + 0.3 * a.sin()]
                    })
                    .collect(),
                spacing: 0.06,
            },
        ],
        0.004,
    )
    .to_mesh_data();
    let piston = mesh.groups.iter().map(|g| g.tag).max().unwrap() + 1;
    mesh.groups.push(halfmesh::io::Group {
        dim: 1,
        tag: piston,
        name: "piston".into(),
    });
    for (l, t) in mesh.lines.iter().zip(mesh.line_tags.iter_mut()) {
        if l.iter().all(|&v| mesh.positions[v as usize][0] == 4.0) {
            *t = piston;
        }
    }
    let motion = Motion::from_json(
        r#"{"frames": 24, "moves": [{"boundary": "piston", "keyframes": [
            {"time": 0, "translate": [0, 0]}, {"time": 1, "translate": [-2.6, 0]},
            {"time": 2, "translate": [0.8, 0]}]}]}"#,
    )
    .unwrap();
    let edges = halfmesh_deform::topology::boundary_edges(&mesh.triangles);
    let groups = halfmesh_deform::motion::boundary_groups(&mesh);
    assert_eq!(
        motion.slides(&mesh.positions_2d(), &edges, &groups).len(),
        2
    );
    motion
        .check_path(&mesh.positions_2d(), &edges, &groups, 24)
        .expect("the side walls slide, so the boundary never folds");
    let (ok, n, out, on_size) = run_counted(&mesh, &motion, 24, 0.1);
    assert!(ok, "the piston's path stays untangled");
    assert!(on_size >= 0.99, "{on_size}");
    // The chamber ends 4.8 wide, its walls straight: every boundary vertex
    // on the rectangle's sides or on the hole.
    let p = out.positions_2d();
    for e in halfmesh_deform::topology::boundary_edges(&out.triangles) {
        for v in e {
            let [x, y] = p[v as usize];
            let on_hole = ((x - 0.8).powi(2) + (y - 1.0).powi(2)).sqrt() < 0.31;
            assert!(
                on_hole || x == 0.0 || y == 0.0 || y == 2.0 || (x - 4.8).abs() < 1e-12,
                "boundary vertex {v} at {:?} is off the chamber's walls",
                [x, y]
            );
        }
    }
    let n0 = mesh.triangles.len();
    eprintln!("piston: {n0} -> {n} triangles");
}

/// A gear-shaped hole (12 teeth) in a box, for turns no single step survives.
fn gear() -> MeshData {
    let teeth = 12;
    let corners: Vec<[f64; 2]> = (0..4 * teeth)
        .map(|k| {
            // Each tooth: two corners out, two in.
            let a = k as f64 * std::f64::consts::TAU / (4 * teeth) as f64;
            let r = if (k / 2) % 2 == 0 { 0.6 } else { 0.45 };
            [2.0 + r * a.cos(), 2.0 + r * a.sin()]
        })
        .collect();
    mesh_outlines(
        &[
            Outline {
                name: "outer".into(),
                corners: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]],
                spacing: 0.15,
            },
            Outline {
                name: "gear".into(),
                corners,
                spacing: 0.02,
            },
        ],
        0.004,
    )
    .to_mesh_data()
}

#[test]
fn gear_half_turn_as_one_motion() {
    // One motion, one frame: the increments come from halving alone.
    let mesh = gear();
    let motion = Motion::from_json(
        r#"{"moves": [{"boundary": "gear", "rotate": {"center": [2, 2], "degrees": 180}}]}"#,
    )
    .unwrap();
    let initial = halfmesh::geom::QualityStats::of(&mesh.positions_2d(), &mesh.triangles);
    let (ok, triangles, out, _) = run_counted(&mesh, &motion, 1, 0.1);
    assert!(ok, "the half turn is followed without an inverted triangle");
    let q = halfmesh::geom::QualityStats::of(&out.positions_2d(), &out.triangles);
    let n0 = mesh.triangles.len() as f64;
    eprintln!(
        "gear: {} -> {triangles} triangles, avg {:.4} -> {:.4}, max {:.3} -> {:.3}",
        n0, initial.avg, q.avg, initial.max, q.max
    );
    assert!((triangles as f64 - n0).abs() <= 0.1 * n0);
    assert!(q.avg <= 1.05 * initial.avg);
    assert!(q.max <= 1.5 * initial.max);
}

#[test]
fn a_coarse_disc_through_a_gap_barely_wider_keeps_every_frame_shaped() {
    // A box with two notches leaving a gap of 0.6; an octagon 0.54 across
    // its flats (edges about as long as the mesh's 0.25) goes through it.
    // The size field alone kept 0.25 edges across clearances of 0.03, and
    // the triangles there flattened (worst frame 4.39 against an initial
    // maximum of 1.57, measured); the gap rule refines them on both sides
    // (2.22), and the vertices its splits add on the octagon collapse again
    // behind it.
    let outer = vec![
        [0.0, 0.0],
        [3.5, 0.0],
        [3.5, 1.2],
        [4.5, 1.2],
        [4.5, 0.0],
        [8.0, 0.0],
        [8.0, 3.0],
        [4.5, 3.0],
        [4.5, 1.8],
        [3.5, 1.8],
        [3.5, 3.0],
        [0.0, 3.0],
    ];
    let disc: Vec<[f64; 2]> = (0..8)
        .map(|k| {
            let a = std::f64::consts::PI * (0.125 + 0.25 * k as f64);
            [1.5 + 0.29 * a.cos(), 1.5 + 0.29 * a.sin()]
        })
        .collect();
    let mesh = mesh_outlines(
        &[
            Outline {
                name: "walls".into(),
                corners: outer,
                spacing: 0.25,
            },
            Outline {
                name: "disc".into(),
                corners: disc,
                spacing: 0.25,
            },
        ],
        0.03,
    )
    .to_mesh_data();
    let motion = Motion::from_json(
        r#"{"moves": [{"boundary": "disc", "translate": [5, 0]}], "frames": 50}"#,
    )
    .unwrap();
    let (ok, n, out, _, frames) = run_framed(&mesh, &motion, 50, 0.1);
    assert!(ok);
    let initial = halfmesh::geom::QualityStats::of(&mesh.positions_2d(), &mesh.triangles);
    let worst = frames.iter().map(|f| f.quality.max).fold(0.0, f64::max);
    let n0 = mesh.triangles.len();
    eprintln!(
        "gap: {n0} -> {n} triangles, worst frame max {worst:.3}, initial max {:.3}",
        initial.max
    );
    assert!(
        worst <= 1.5 * initial.max,
        "{worst} against {}",
        initial.max
    );
    let disc_edges = |m: &MeshData| m.line_tags.iter().filter(|&&t| t == 2).count();
    assert_eq!(
        disc_edges(&out),
        disc_edges(&mesh),
        "the disc's polygon back to its own vertices"
    );
}

#[test]
fn a_disc_driven_to_half_a_percent_of_its_gap_to_a_wall_is_repaired_at_the_frames_end() {
    // A disc of radius 0.4 (edge 0.04) 0.6 above a wall, driven to 0.003
    // from it in one frame (measured: the worst triangle 2.12 times the
    // initial maximum without the repair, 0.85 times after two). The
    // adaptation sees the untangled positions; the smoothing then packs
    // vertices into the gap, and without a second adaptation at the
    // frame's end the flat triangles there stay.
    let disc = (0..64)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 64.0;
            [1.5 + 0.4 * a.cos(), 1.0 + 0.4 * a.sin()]
        })
        .collect();
    let mesh = mesh_outlines(
        &[
            Outline {
                name: "outer".into(),
                corners: vec![[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]],
                spacing: 0.04,
            },
            Outline {
                name: "disc".into(),
                corners: disc,
                spacing: 0.04,
            },
        ],
        0.0008,
    )
    .to_mesh_data();
    let motion =
        Motion::from_json(r#"{"moves": [{"boundary": "disc", "translate": [0, -0.597]}]}"#)
            .unwrap();
    let initial = halfmesh::geom::QualityStats::of(&mesh.positions_2d(), &mesh.triangles).max;
    let worst = |opt: &PathOptions| {
        let (ok, _, _, _, frames) = run_with(&mesh, &motion, 1, 0.1, opt);
        assert!(ok, "the gap closes to 0.5 % without an inverted triangle");
        (frames[0].quality.max / initial, frames[0].repairs)
    };
    let (repaired, repairs) = worst(&PathOptions::default());
    let (plain, none) = worst(&PathOptions {
        repair_passes: 0,
        ..PathOptions::default()
    });
    eprintln!("gap at 0.5 %: worst {plain:.2}x without repair, {repaired:.2}x with {repairs}");
    assert_eq!(none, 0);
    assert!(repairs >= 1);
    assert!(plain > 1.5, "{plain}: the case no longer needs the repair");
    assert!(repaired <= 1.5, "{repaired}");
}

/// A structured `n × n` grid on the unit square (each cell split along the
/// same diagonal: right triangles, IMR 1.15 everywhere), its top side the
/// group "top" and the other three "walls".
fn structured_square(n: u32) -> MeshData {
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut mesh = MeshData::default();
    for j in 0..=n {
        for i in 0..=n {
            mesh.positions.push([
                f64::from(i) / f64::from(n),
                f64::from(j) / f64::from(n),
                0.0,
            ]);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            mesh.triangles.push([a, b, c]);
            mesh.triangles.push([a, c, d]);
        }
    }
    mesh.triangle_tags = vec![1; mesh.triangles.len()];
    for (tag, name) in [(1, "walls"), (2, "top")] {
        mesh.groups.push(halfmesh::io::Group {
            dim: 1,
            tag,
            name: name.into(),
        });
    }
    for k in 0..n {
        for (line, tag) in [
            ([id(k, 0), id(k + 1, 0)], 1),
            ([id(n, k), id(n, k + 1)], 1),
            ([id(k + 1, n), id(k, n)], 2),
            ([id(0, k + 1), id(0, k)], 1),
        ] {
            mesh.lines.push(line);
            mesh.line_tags.push(tag);
        }
    }
    mesh
}

#[test]
fn a_structured_square_pressed_to_under_half_keeps_its_edges_on_size() {
    // The lid goes down to 46 % of the height: the adaptation sees the
    // increments' positions, and the smoothing after it leaves 1.7 % of
    // the edges under half their targets; the frame's end repairs that.
    let mesh = structured_square(40);
    let motion = Motion::from_json(
        r#"{"frames": 9, "moves": [{"boundary": "top", "translate": [0, -0.54]}]}"#,
    )
    .unwrap();
    let run = |opt: &PathOptions| {
        let (ok, _, _, lowest, frames) = run_with(&mesh, &motion, 9, 0.1, opt);
        assert!(ok, "the square's press stays untangled");
        (lowest, frames.iter().map(|f| f.repairs).sum::<usize>())
    };
    let (repaired, repairs) = run(&PathOptions::default());
    let (plain, none) = run(&PathOptions {
        repair_on_size: 0.0,
        ..PathOptions::default()
    });
    eprintln!("pressed square: lowest share on size {plain:.4} without, {repaired:.4} with {repairs} repairs");
    assert_eq!(none, 0);
    assert!(plain < 0.99, "{plain}: the case no longer needs the repair");
    assert!(repaired >= 0.99, "{repaired}");
}
