//! The four steps on the bench cases: acceptance figures of the deformation
//! issue (zero inverted after steps 2 and 4, final IMR average ≤ 1.05× and
//! maximum ≤ 1.5× the initial ones).

mod common;

use halfmesh_deform::bench::BenchCase;
use halfmesh_deform::{deform, Options};

/// A bench case and its default run.
fn run_case(name: &str) -> (BenchCase, halfmesh_deform::Deformed) {
    let case = common::load(name);
    let d = deform(
        &case.mesh.positions,
        &case.mesh.triangles,
        &case.targets(),
        &Options::default(),
    )
    .unwrap();
    (case, d)
}

/// The bar case with its motion scaled by `factor` (its 2.4 up becomes
/// `2.4 factor`): the case and the scaled targets.
fn bar_moved(factor: f64) -> (BenchCase, Vec<(u32, [f64; 2])>) {
    let case = common::load("bar");
    let targets = case
        .targets()
        .iter()
        .map(|&(v, p)| {
            let o = case.mesh.positions[v as usize];
            (
                v,
                [o[0] + factor * (p[0] - o[0]), o[1] + factor * (p[1] - o[1])],
            )
        })
        .collect();
    (case, targets)
}

fn check_case(name: &str) {
    let (case, d) = run_case(name);
    let r = &d.report;
    assert_eq!(r.steps.len(), 4, "{name}");
    assert!(
        r.steps[0].quality.inverted > 0,
        "{name}: FEMWARP alone leaves inversions"
    );
    assert_eq!(
        r.steps[1].quality.inverted,
        0,
        "{name}: after step 2\n{}",
        r.table()
    );
    assert_eq!(
        r.steps[3].quality.inverted,
        0,
        "{name}: after step 4\n{}",
        r.table()
    );
    assert!(r.success);
    assert_eq!(
        halfmesh_deform::topology::count_inverted(&d.positions, &d.triangles),
        0
    );
    // Boundary vertices are at their targets.
    for (v, p) in case.targets() {
        assert_eq!(d.positions[v as usize], p, "{name}: vertex {v}");
    }
    let fin = r.steps[3].quality;
    assert!(
        fin.avg <= 1.05 * r.initial.avg,
        "{name}: avg {} vs initial {}\n{}",
        fin.avg,
        r.initial.avg,
        r.table()
    );
    assert!(
        fin.max <= 1.5 * r.initial.max,
        "{name}: max {} vs initial {}\n{}",
        fin.max,
        r.initial.max,
        r.table()
    );
}

#[test]
fn cylinder_meets_the_acceptance_figures() {
    check_case("cylinder");
}

#[test]
fn bar_meets_the_acceptance_figures() {
    check_case("bar");
}

#[test]
fn the_first_untangled_sub_step_is_reported() {
    // The bar does not untangle in one piece; halves do. The cylinder does.
    for (name, share) in [("bar", 0.5), ("cylinder", 1.0)] {
        let (_, d) = run_case(name);
        assert_eq!(d.report.first_substep(), Some(share), "{name}");
    }
}

#[test]
fn particles_meets_the_acceptance_figures() {
    check_case("particles");
}

#[test]
fn a_motion_too_large_to_untangle_fails_honestly_at_the_targets() {
    // The bar moved 2.88 of its 3.0 gap: neither optimizer untangles it.
    let (case, targets) = bar_moved(1.2);
    let mut paper = Options::paper();
    paper.max_substeps = 8;
    paper.untangle.max_iterations = 200;
    let default = Options {
        max_substeps: 8,
        ..Options::default()
    };
    for opt in [default, paper] {
        let d = deform(&case.mesh.positions, &case.mesh.triangles, &targets, &opt).unwrap();
        let left = halfmesh_deform::topology::count_inverted(&d.positions, &d.triangles);
        assert!(left > 0, "{:?}: untangled after all", opt.optimizer);
        assert!(!d.report.success);
        assert_eq!(d.report.steps[1].quality.inverted, left);
        for &(v, p) in &targets {
            assert_eq!(
                d.positions[v as usize], p,
                "{:?}: vertex {v}",
                opt.optimizer
            );
        }
    }
}

#[test]
fn a_failed_one_step_hands_on_its_furthest_untangled_sub_step() {
    // The bar moved 2.88 of its 3.0 gap: sub-steps untangle part of it.
    let (case, targets) = bar_moved(1.2);
    let init = &case.mesh.positions;
    let opt = Options {
        max_substeps: 8,
        ..Options::default()
    };
    let d = deform(init, &case.mesh.triangles, &targets, &opt).unwrap();
    assert!(!d.report.success);
    let h = d.head_start.expect("a partial state");
    assert!(h.share > 0.0 && h.share < 1.0, "share {}", h.share);
    assert_eq!(
        (h.share * 8.0).fract(),
        0.0,
        "a multiple of the finest sub-step"
    );
    assert_eq!(
        halfmesh_deform::topology::count_inverted(&h.positions, &case.mesh.triangles),
        0
    );
    let fixed = halfmesh_deform::topology::boundary_vertices(init.len(), &case.mesh.triangles);
    let mut want: Vec<Option<[f64; 2]>> = (0..init.len())
        .map(|v| fixed[v].then_some(init[v]))
        .collect();
    for &(v, p) in &targets {
        let o = init[v as usize];
        want[v as usize] = Some([
            o[0] + h.share * (p[0] - o[0]),
            o[1] + h.share * (p[1] - o[1]),
        ]);
    }
    for (v, w) in want.iter().enumerate() {
        if let Some(w) = w {
            assert_eq!(h.positions[v], *w, "boundary vertex {v}");
        }
    }
    // A run that succeeds, or the paper optimizer's, hands on nothing.
    let (_, ok) = run_case("bar");
    assert!(ok.report.success && ok.head_start.is_none());
    let mut paper = Options::paper();
    paper.max_substeps = 8;
    paper.untangle.max_iterations = 50;
    let p = deform(init, &case.mesh.triangles, &targets, &paper).unwrap();
    assert!(p.head_start.is_none());
}

#[test]
fn with_increments_to_follow_sub_steps_stop_at_half_the_first() {
    // The bar 2.85 up (95 % of its gap): its first sub-step is half the
    // motion; alone, the attempt halves on to 1/16 and still fails.
    let (case, targets) = bar_moved(2.85 / 2.4);
    let init = &case.mesh.positions;
    let run = |follow: bool| {
        let opt = Options {
            increments_follow: follow,
            ..Options::default()
        };
        let d = deform(init, &case.mesh.triangles, &targets, &opt).unwrap();
        let details = &d.report.steps[1].details;
        let count = |k: &str| details[k].as_u64().unwrap();
        (
            d.report.success,
            count("substeps"),
            count("failed_substeps"),
            d.head_start,
            d.report.steps[1].iterations,
        )
    };
    let (ok, accepted, failed, _, _) = run(false);
    assert!(
        !ok && failed > 3,
        "alone: {accepted} accepted, {failed} failed"
    );
    let (ok, accepted, failed, head, iterations) = run(true);
    assert!(!ok);
    // The whole (fails), half (accepted), the rest (fails), a quarter
    // (accepted), the rest (fails): no eighth is tried.
    assert_eq!((accepted, failed), (2, 3));
    assert_eq!(head.expect("a partial state").share, 0.75);
    // The last attempt has the increments behind it too, so it stops when
    // two rounds have not halved its count (400 iterations) instead of
    // running to the limit of 1000: 200 + 252 + 400 + 639 + 400 in all.
    let limit = Options::default().untangle.max_iterations;
    assert!(iterations < 2 * limit, "{iterations} iterations");
}
