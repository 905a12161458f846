//! `--cases`: each case once end to end with the default outputs, with the
//! outputs' share of the time and the run's memory per triangle.

use std::path::{Path, PathBuf};
use std::time::Instant;

use halfmesh::io::render::{png_to_bytes, RenderOptions};
use halfmesh::io::vtk::{write_vtk, VtkExtras};
use halfmesh_deform::bench::BenchCase;
use halfmesh_deform::output::{
    deform_and_write, with_snapshot, zoom_window, OutputOptions, Snapshot,
};
use halfmesh_deform::Options;

/// Peak resident set of this process since the last [`reset_peak`], bytes.
fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Starts a new peak-RSS measurement (Linux: `5` into `clear_refs`), so each
/// case reports its own peak rather than the largest so far.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Runs the named cases of `../shared/bench`.
pub fn run(cases: &[String]) {
    let root = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/bench"
    ));
    let cases: Vec<String> = if cases.is_empty() {
        vec!["particles".into()]
    } else {
        cases.to_vec()
    };
    println!(
        "{:<15} {:>9} {:>7} {:>7} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>7} {:>7} {:>8} {:>8}",
        "case",
        "triangles",
        "read",
        "step1",
        "step2",
        "step3",
        "step4",
        "outputs",
        "total",
        "ns/tri",
        "out%",
        "out/st",
        "peak MB",
        "B/tri"
    );
    let mut notes = Vec::new();
    for name in &cases {
        let dir = root.join(name);
        // The scale cases have only mesh.msh and motion.json (no reference
        // FEMWARP files): they run through the command line, as a user
        // runs them, fallback to increments included.
        if !dir.join("mesh.vtk").is_file() && dir.join("mesh.msh").is_file() {
            match command_line_case(name, &dir) {
                Ok(line) => notes.push(line),
                Err(e) => println!("{name}: {e}"),
            }
            continue;
        }
        let case = match BenchCase::load(&dir) {
            Ok(c) => c,
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        };
        let targets = case.targets();
        drop(case);
        let tracked = reset_peak();
        let t0 = Instant::now();
        let mesh_path = dir.join("mesh.msh");
        let mesh = match halfmesh::io::read(&mesh_path, None) {
            Ok(m) => m,
            Err(e) => {
                println!("{name}: {e}");
                continue;
            }
        };
        let positions = mesh.positions_2d();
        let read = t0.elapsed().as_secs_f64();
        let opt = Options {
            keep_snapshots: true,
            ..Options::default()
        };
        let out = std::env::temp_dir().join(format!("deform-bench-{}-{name}", std::process::id()));
        let mut moved = positions.clone();
        for &(v, p) in &targets {
            moved[v as usize] = p;
        }
        let moving: Vec<u32> = targets
            .iter()
            .filter(|(v, p)| positions[*v as usize] != *p)
            .map(|(v, _)| *v)
            .collect();
        let oo = OutputOptions {
            zoom: zoom_window(&moving, &positions, &moved, 0.2),
            svg: false,
            final_name: Some("deformed.msh".into()),
            inputs: vec![mesh_path.clone()],
            final_fields: Vec::new(),
        };
        // The steps alone first (no snapshots, no files): the baseline the
        // outputs are measured against, so that a slower step under the
        // writer's load counts against the outputs.
        let t_base = Instant::now();
        let baseline =
            halfmesh_deform::deform(&positions, &mesh.triangles, &targets, &Options::default())
                .map(|_| t_base.elapsed().as_secs_f64())
                .unwrap_or(f64::NAN);
        // As the command line does: each step's files are written by a
        // second thread while the next steps run.
        let t_run = Instant::now();
        let (d, written) = match deform_and_write(&out, &mesh, &targets, &opt, &oo, &mut |_| {}) {
            Ok(r) => r,
            Err(e) => {
                println!(
                    "{name}: deformation failed after {:.2} s: {e}",
                    t0.elapsed().as_secs_f64()
                );
                continue;
            }
        };
        let run = t_run.elapsed().as_secs_f64();
        let mut steps = [0.0; 4];
        for s in &d.report.steps {
            steps[(s.step - 1) as usize] = s.seconds;
        }
        // What the outputs add to the steps' own time (the rest of the run).
        let outputs = run - steps.iter().sum::<f64>();
        let final_snapshot = d.snapshots.last().map(|s| Snapshot {
            label: &s.name,
            positions: &s.positions,
            triangles: &s.triangles,
        });
        let total = t0.elapsed().as_secs_f64() - baseline;
        let peak = peak_rss().filter(|_| tracked);
        let n = mesh.triangles.len() as f64;
        println!(
            "{:<15} {:>9} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.3} {:>8.0} {:>6.1}% {:>7.2} {:>8} {:>8}",
            name,
            mesh.triangles.len(),
            read,
            steps[0],
            steps[1],
            steps[2],
            steps[3],
            outputs,
            total,
            total / n * 1e9,
            100.0 * outputs / total,
            run / baseline,
            peak.map_or("?".into(), |b| format!("{:.0}", b as f64 / 1e6)),
            peak.map_or("?".into(), |b| format!("{:.0}", b as f64 / n)),
        );
        match written {
            Ok(w) => notes.push(format!(
                "{name}: {} files written; {} ({})",
                w.len(),
                d.report.message,
                if d.report.success {
                    "success"
                } else {
                    "not untangled"
                }
            )),
            Err(e) => notes.push(format!("{name}: writing the outputs failed: {e}")),
        }
        notes.push(per_file_costs(&mesh, final_snapshot.as_ref(), &out, n));
        let _ = std::fs::remove_dir_all(&out);
    }
    println!("(out/st: the run with every output over the same run without (measured first), read excluded; target <= 1.3)");
    println!("(rows run through the command line: its wall time over the seconds of the steps and frames in its report, so reading, checking the input and the path's set-up count with the outputs)");
    for n in notes {
        println!("{n}");
    }
}

/// Runs `exe args`, returning its wall seconds, standard output and peak
/// resident set in bytes (the child's own, from `wait4`).
fn run_measured(exe: &Path, args: &[&std::ffi::OsStr]) -> Result<(f64, Vec<u8>, u64), String> {
    use std::io::Read;
    let t = Instant::now();
    let mut child = std::process::Command::new(exe)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    let mut stdout = Vec::new();
    if let Some(mut o) = child.stdout.take() {
        o.read_to_end(&mut stdout).map_err(|e| e.to_string())?;
    }
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value, and wait4 reaps exactly
    // this child, which std has not waited for.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = child.id() as libc::pid_t;
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = t.elapsed().as_secs_f64();
    if r != pid {
        return Err(format!(
            "waiting for {}: {}",
            exe.display(),
            std::io::Error::last_os_error()
        ));
    }
    // Linux gives ru_maxrss in kilobytes.
    Ok((wall, stdout, usage.ru_maxrss.max(0) as u64 * 1024))
}

/// One scale case through `halfmesh-deform` beside this example: once with
/// every default output, once with `--no-pictures`. Prints the table row
/// (steps of a one-step attempt, the increments' seconds as step "path")
/// and returns a note.
fn command_line_case(name: &str, dir: &Path) -> Result<String, String> {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|e| Some(e.parent()?.parent()?.join("halfmesh-deform")))
        .filter(|e| e.is_file())
        .ok_or("build the command first: cargo build --release -p halfmesh-deform --bin halfmesh-deform")?;
    let out = std::env::temp_dir().join(format!("deform-bench-{}-{name}", std::process::id()));
    let (mesh, motion) = (dir.join("mesh.msh"), dir.join("motion.json"));
    let base: Vec<&std::ffi::OsStr> = vec![
        mesh.as_os_str(),
        motion.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--json".as_ref(),
    ];
    let (wall, stdout, peak) = run_measured(&exe, &base)?;
    let _ = std::fs::remove_dir_all(&out);
    let report: serde_json::Value = serde_json::from_slice(&stdout)
        .map_err(|_| format!("{}: no report (the run failed)", exe.display()))?;
    let mut plain_args = base.clone();
    plain_args.push("--no-pictures".as_ref());
    let (plain, _, _) = run_measured(&exe, &plain_args)?;
    let _ = std::fs::remove_dir_all(&out);
    let secs = |a: &serde_json::Value| -> f64 {
        a.as_array()
            .map(|a| a.iter().filter_map(|f| f["seconds"].as_f64()).sum())
            .unwrap_or(0.0)
    };
    let mut steps = [0.0; 4];
    for s in report["steps"].as_array().into_iter().flatten() {
        if let (Some(k), Some(t)) = (s["step"].as_u64(), s["seconds"].as_f64()) {
            if (1..=4).contains(&k) {
                steps[k as usize - 1] += t;
            }
        }
    }
    let frames = &report["frames"];
    let path = secs(frames);
    let method = steps.iter().sum::<f64>() + path;
    // Per input triangle, like the other rows (read outside the timing).
    let n = halfmesh::io::read(&mesh, None)
        .map(|m| m.triangles.len() as f64)
        .map_err(|e| e.to_string())?;
    let outputs = wall - method;
    println!(
        "{:<15} {:>9} {:>7} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.3} {:>8.0} {:>6.1}% {:>7.2} {:>8.0} {:>8.0}",
        name,
        n,
        "-",
        steps[0],
        steps[1],
        steps[2],
        steps[3] + path,
        outputs,
        wall,
        wall / n * 1e9,
        100.0 * outputs / wall,
        wall / method,
        peak as f64 / 1e6,
        peak as f64 / n,
    );
    let substeps: u64 = frames
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|f| f["substeps"].as_u64())
        .sum();
    Ok(format!(
        "{name}: through the command line ({}); steps 1-2 are the one-step attempt, step4 column adds the {:.3} s of {} increments (path fallback); --no-pictures {:.3} s; {}",
        exe.display(),
        path,
        substeps,
        plain,
        report["message"].as_str().unwrap_or("")
    ))
}

/// One picture and one VTK file of `last`, timed alone (median of three), per triangle.
fn per_file_costs(
    base: &halfmesh::io::MeshData,
    last: Option<&Snapshot>,
    dir: &Path,
    n: f64,
) -> String {
    let Some(s) = last else {
        return String::new();
    };
    let mesh = with_snapshot(base, s);
    let median = |f: &mut dyn FnMut()| {
        let mut t: Vec<f64> = (0..3)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[1]
    };
    let png = median(&mut || {
        let _ = png_to_bytes(&mesh, &RenderOptions::default());
    });
    let path = dir.join("timing.vtk");
    let vtk = median(&mut || {
        let _ = write_vtk(&path, &mesh, &VtkExtras::default(), &[]);
    });
    format!(
        "  one 1200-px picture {:.1} ms ({:.0} ns/triangle), one VTK file {:.1} ms ({:.0} ns/triangle)",
        png * 1e3,
        png / n * 1e9,
        vtk * 1e3,
        vtk / n * 1e9
    )
}
