//! The paper's Table 5 on the three bench cases: per-step seconds (median of
//! several runs) of the paper's optimizers and of the default, the quality
//! table of each, and speed-ups over the paper's and the peers' times.
//!
//! `cargo run --release -p halfmesh-deform --example deform_bench [RUNS] [CASE...]`
//!
//! Environment overrides for experiments: `ONLY=default|paper`, `ROUNDS`,
//! `TOL`, `SWEEPS` (smoothing), `UIT`, `BETA`, `RINGS` (untangling),
//! `JSON=1` (step details), `WORST=1` (the five worst final triangles).
//!
//! `... --example deform_bench -- --cases particles particles_200k particles_1m`
//! runs each case once end to end as `halfmesh-deform` does (read the mesh,
//! all steps, every default output: VTK, pictures, histogram, final mesh) and
//! prints seconds per step, the outputs' seconds and share of the wall time,
//! nanoseconds per triangle, the cost of one picture and one VTK file per
//! triangle, and the peak RSS in MB and bytes per triangle.
//!
//! `... --example deform_bench -- --paths [RUNS] [--mmg PYTHON]` runs the
//! path cases (the stirrer's 360° in 72 frames and 720° in 144, the bar at
//! 95 % in one step and 2.85 up and back in 40 frames) with the command
//! line, and with `--mmg` (a venv with `mmgpy meshio`) the Mmg peer in the
//! same increments, side by side.

#[path = "deform_bench/end_to_end.rs"]
mod end_to_end;
#[path = "deform_bench/paths.rs"]
mod paths;

use std::path::PathBuf;

use halfmesh_deform::bench::BenchCase;
use halfmesh_deform::{deform, Options, Report};

/// The paper's total times (Mesquite on a 2.2 GHz Opteron), seconds.
fn paper_total(case: &str) -> f64 {
    match case {
        "bar" => 160.0,
        "cylinder" => 27.0,
        _ => 599.0,
    }
}

/// Best peer pipeline measured on this machine (untangle, flips, IMR NLCG):
/// seconds, final IMR average and maximum (bench README).
fn peer(case: &str) -> (f64, f64, f64) {
    match case {
        "bar" => (2.0, 1.072, 3.21),
        "cylinder" => (0.61, 1.061, 1.95),
        _ => (34.8, 1.061, 4.68),
    }
}

/// Best peer per step measured on this machine (bench README), seconds:
/// FEMWARP with scipy + CHOLMOD (isotropic, one solve), Gmsh's Winslow
/// untangler (step 2), Mesquite's IMR CG, 300 iterations (step 4; on
/// particles its step 2 failed, so the figure is on the initial mesh).
fn peer_steps(case: &str) -> (f64, f64, f64) {
    match case {
        "bar" => (0.006, 0.89, 0.99),
        "cylinder" => (0.002, 0.20, 0.22),
        _ => (0.066, 35.6, 5.5),
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(k) = args.iter().position(|a| a == "--cases") {
        end_to_end::run(&args[k + 1..]);
        return;
    }
    if let Some(k) = args.iter().position(|a| a == "--paths") {
        paths::run(&args[k + 1..]);
        return;
    }
    let runs: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(5);
    let mut cases: Vec<String> = args.iter().skip(1).cloned().collect();
    if cases.is_empty() {
        cases = vec!["cylinder".into(), "bar".into(), "particles".into()];
    }
    let root = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/bench"
    ));
    let mut summary = Vec::new();
    let mut one_solve = Vec::new();
    for name in &cases {
        let case = match BenchCase::load(&root.join(name)) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        let targets = case.targets();
        {
            // FEMWARP alone: phases, medians (scipy + SuperLU in the bench README).
            use halfmesh_deform::femwarp::{femwarp, Coefficients};
            let m = &case.mesh;
            let fixed =
                halfmesh_deform::topology::boundary_vertices(m.positions.len(), &m.triangles);
            let coef = Coefficients::from_displacements(&m.positions, &targets, 0.0);
            let (mut a, mut f, mut s) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..runs.max(3) {
                if let Ok(r) = femwarp(&m.positions, &m.triangles, &fixed, &case.moved, coef) {
                    a.push(r.timings.assemble);
                    f.push(r.timings.factor);
                    s.push(r.timings.solve);
                }
            }
            if !a.is_empty() {
                one_solve.push((
                    name.clone(),
                    median(a.clone()) + median(f.clone()) + median(s.clone()),
                ));
                println!(
                    "{name}: FEMWARP assemble / factor / solve (median): {:.4} / {:.4} / {:.4} s",
                    median(a),
                    median(f),
                    median(s)
                );
            }
        }
        let which = std::env::var("ONLY").unwrap_or_default();
        for (label, opt) in [("default", Options::default()), ("paper", Options::paper())] {
            if !which.is_empty() && which != label {
                continue;
            }
            let mut opt = opt;
            let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
            if let Some(v) = env("ROUNDS") {
                opt.max_rounds = v as usize;
            }
            if let Some(v) = env("TOL") {
                opt.smooth.tolerance = v;
            }
            if let Some(v) = env("SWEEPS") {
                opt.smooth.max_iterations = v as usize;
            }
            if let Some(v) = env("UIT") {
                opt.untangle.max_iterations = v as usize;
            }
            if let Some(v) = env("BETA") {
                opt.untangle.beta = v;
            }
            if let Some(v) = env("RINGS") {
                opt.untangle.rings = v as usize;
            }
            // The paper's optimizer is slow on particles: fewer runs there.
            let n_runs = if label == "paper" && name == "particles" {
                1
            } else {
                runs
            };
            let mut per_step: Vec<Vec<f64>> = vec![Vec::new(); 4];
            let mut totals = Vec::new();
            let mut last: Option<Report> = None;
            for _ in 0..n_runs {
                let d = match deform(&case.mesh.positions, &case.mesh.triangles, &targets, &opt) {
                    Ok(d) => d,
                    Err(e) => {
                        eprintln!("{name} {label}: {e}");
                        break;
                    }
                };
                let mut total = 0.0;
                for s in &d.report.steps {
                    per_step[(s.step - 1) as usize].push(s.seconds);
                    total += s.seconds;
                }
                totals.push(total);
                if std::env::var("WORST").is_ok() {
                    let (x, t) = (&d.positions, &d.triangles);
                    let fixed = halfmesh_deform::topology::boundary_vertices(x.len(), t);
                    let mut w: Vec<(f64, usize)> = t
                        .iter()
                        .enumerate()
                        .map(|(i, f)| {
                            (
                                halfmesh::geom::imr(
                                    x[f[0] as usize],
                                    x[f[1] as usize],
                                    x[f[2] as usize],
                                ),
                                i,
                            )
                        })
                        .collect();
                    w.sort_by(|a, b| b.0.total_cmp(&a.0));
                    for &(q, i) in w.iter().take(5) {
                        let f = t[i];
                        let nf = f.iter().filter(|&&v| fixed[v as usize]).count();
                        println!(
                            "  worst {q:.3} fixed {nf} {:?} {:?} {:?}",
                            x[f[0] as usize], x[f[1] as usize], x[f[2] as usize]
                        );
                    }
                }
                last = Some(d.report);
            }
            let Some(rep) = last else { continue };
            println!("== {name}, {label} optimizer ({n_runs} runs; last run's table)");
            print!("{}", rep.table());
            println!("success: {} ({})", rep.success, rep.message);
            if std::env::var("JSON").is_ok() {
                for s in &rep.steps {
                    println!(
                        "  step {} details {}",
                        s.step,
                        serde_json::Value::Object(s.details.clone())
                    );
                }
            }
            let fin = rep.steps.last().map(|s| s.quality).unwrap_or(rep.initial);
            let med: Vec<f64> = per_step
                .into_iter()
                .map(|v| if v.is_empty() { 0.0 } else { median(v) })
                .collect();
            let total = median(totals);
            summary.push((
                name.clone(),
                label,
                med,
                total,
                fin.avg / rep.initial.avg,
                fin.max / rep.initial.max,
                fin.inverted,
                fin.avg,
                fin.max,
            ));
            println!();
        }
    }
    println!("Table 5: seconds per step (median), totals and ratios");
    println!(
        "{:<10} {:<8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>10} {:>9} {:>7} {:>7} {:>4}",
        "case",
        "method",
        "step1",
        "step2",
        "step3",
        "step4",
        "total",
        "vs paper",
        "vs peer",
        "avg/in",
        "max/in",
        "inv"
    );
    for (name, label, med, total, ra, rm, inv, avg, max) in &summary {
        let (pt, pavg, pmax) = peer(name);
        println!(
            "{:<10} {:<8} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>8.4} {:>9.0}x {:>8.1}x {:>7.4} {:>7.4} {:>4}",
            name, label, med[0], med[1], med[2], med[3], total,
            paper_total(name) / total, pt / total, ra, rm, inv
        );
        println!(
            "{:<10} {:<8} final avg {avg:.4} max {max:.3} (best peer {pavg} / {pmax}); target avg <= 1.02x: {}, max <= 1.25x: {}",
            "", "",
            if *ra <= 1.02 { "met" } else { "not met" },
            if *rm <= 1.25 { "met" } else { "not met" }
        );
    }
    println!();
    println!("Per step against the best peer (seconds, default optimizer medians)");
    println!(
        "{:<10} {:>12} {:>9} {:>12} {:>9} {:>9} {:>9} {:>9}",
        "case", "FEMWARP 1x", "peer", "step 1 all", "step 2", "peer", "step 4", "peer"
    );
    for (name, label, med, ..) in &summary {
        if *label != "default" {
            continue;
        }
        let (p1, p2, p4) = peer_steps(name);
        let one = one_solve
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |e| e.1);
        println!(
            "{:<10} {:>12.4} {:>9.3} {:>12.4} {:>9.4} {:>9.2} {:>9.4} {:>9.2}",
            name, one, p1, med[0], med[1], p2, med[3], p4
        );
    }
    println!("(step 1 all: every FEMWARP solve of the sub-step fallback; FEMWARP 1x: one solve from the initial mesh)");
}
