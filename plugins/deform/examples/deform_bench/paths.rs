//! `--paths [RUNS] [--mmg PYTHON]`: the path cases frame by frame, against
//! Mmg cut into the same increments (`../shared/peers/mmg_move.py`) in the
//! same run.
//!
//! Ours is the `halfmesh-deform` command beside this example (build it with
//! `cargo build --release -p halfmesh-deform --bin halfmesh-deform`), run as a
//! user runs it: once with every default output (frames as VTK, the time
//! series, the animation, the final mesh), once with `--no-pictures`. The
//! method's seconds are the sum of the frames' seconds in its report.json,
//! with the steps of a one-step attempt that fell back to the path.
//! Mmg's are the peer script's own timing of its increments. Medians of RUNS.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde_json::{json, Value};

/// One path case: a mesh, a motion, and the increments Mmg gets.
struct PathCase {
    name: &'static str,
    mesh: PathBuf,
    motion: Value,
    /// Increments to try for Mmg (the first that succeeds counts), or none
    /// when the peer cannot express the motion (keyframes).
    mmg_k: Vec<usize>,
}

fn cases(bench: &Path, examples: &Path) -> Vec<PathCase> {
    let read = |p: PathBuf| -> Value {
        std::fs::read_to_string(&p)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(Value::Null)
    };
    let stirrer = bench.join("stirrer");
    let bar = bench.join("bar").join("mesh.msh");
    vec![
        PathCase {
            name: "stirrer 360/72",
            mesh: stirrer.join("mesh.msh"),
            motion: read(stirrer.join("motion.json")),
            mmg_k: vec![72],
        },
        PathCase {
            name: "stirrer 720/144",
            mesh: stirrer.join("mesh.msh"),
            motion: json!({"frames": 144, "moves": [{"boundary": "stirrer",
                "rotate": {"center": [0.0, 0.0], "degrees": 720.0}}]}),
            mmg_k: vec![144],
        },
        PathCase {
            name: "bar 95% 1 step",
            mesh: bar.clone(),
            motion: json!({"moves": [{"boundary": "bar", "translate": [0.0, 2.85]}]}),
            mmg_k: vec![1, 2, 4, 8, 16, 32],
        },
        PathCase {
            name: "bar up+back/40",
            mesh: bar,
            motion: read(examples.join("motions").join("bar_up_and_back.json")),
            mmg_k: Vec::new(),
        },
    ]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// What one of our runs gave.
struct Ours {
    method: f64,
    wall: f64,
    wall_no_pictures: f64,
    frames: usize,
    triangles: (usize, usize),
    avg_ratio: f64,
    max_ratio: f64,
    worst_frame_ratio: f64,
    /// The lowest share of edges within [½, 2] of their target over the
    /// frames.
    on_size: f64,
    success: bool,
}

fn run_ours(exe: &Path, case: &PathCase, dir: &Path, runs: usize) -> Result<Ours, String> {
    let motion = dir.join("motion.json");
    std::fs::write(&motion, case.motion.to_string()).map_err(|e| e.to_string())?;
    let once = |extra: &[&str], k: usize| -> Result<(f64, Value), String> {
        let out = dir.join(format!("out{k}"));
        let _ = std::fs::remove_dir_all(&out);
        let t = Instant::now();
        let o = Command::new(exe)
            .arg(&case.mesh)
            .arg(&motion)
            .arg("-o")
            .arg(&out)
            .arg("--json")
            .args(extra)
            .output()
            .map_err(|e| format!("{}: {e}", exe.display()))?;
        let wall = t.elapsed().as_secs_f64();
        let report: Value = serde_json::from_slice(&o.stdout).map_err(|_| {
            format!(
                "exit {:?}: {}",
                o.status.code(),
                String::from_utf8_lossy(&o.stderr)
            )
        })?;
        let _ = std::fs::remove_dir_all(&out);
        Ok((wall, report))
    };
    let (mut method, mut wall, mut plain) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = Value::Null;
    for k in 0..runs {
        let (w, r) = once(&[], k)?;
        wall.push(w);
        let (w, r2) = once(&["--no-pictures"], k)?;
        plain.push(w);
        for r in [&r, &r2] {
            // The frames, and the one-step attempt a fallback made first.
            let secs = |k: &str| -> f64 {
                r[k].as_array()
                    .map(|a| a.iter().filter_map(|f| f["seconds"].as_f64()).sum())
                    .unwrap_or(0.0)
            };
            method.push(secs("frames") + secs("steps"));
        }
        last = r;
    }
    let frames = last["frames"].as_array().cloned().unwrap_or_default();
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let initial = &last["initial"];
    let fin = frames
        .last()
        .map(|x| x["quality"].clone())
        .unwrap_or(Value::Null);
    let initial_triangles = count_triangles(&case.mesh).unwrap_or(0);
    Ok(Ours {
        method: median(method),
        wall: median(wall),
        wall_no_pictures: median(plain),
        frames: frames.len(),
        triangles: (
            last["mesh"]["triangles"].as_u64().unwrap_or(0) as usize,
            initial_triangles,
        ),
        avg_ratio: f(&fin, "avg") / f(initial, "avg"),
        max_ratio: f(&fin, "max") / f(initial, "max"),
        worst_frame_ratio: frames
            .iter()
            .map(|x| f(&x["quality"], "max"))
            .fold(0.0, f64::max)
            / f(initial, "max"),
        on_size: frames
            .iter()
            .filter_map(|x| x["on_size"].as_f64())
            .fold(f64::NAN, f64::min),
        success: last["success"].as_bool().unwrap_or(false),
    })
}

fn count_triangles(mesh: &Path) -> Option<usize> {
    halfmesh::io::read(mesh, None)
        .ok()
        .map(|m| m.triangles.len())
}

/// Mmg's median seconds and its line for a case (the first K that
/// succeeds), or why there is none.
fn run_mmg(
    python: &Path,
    script: &Path,
    case: &PathCase,
    dir: &Path,
    runs: usize,
) -> Result<(f64, String), String> {
    if case.mmg_k.is_empty() {
        return Err("(keyframes: not expressible for the peer)".into());
    }
    let case_dir = dir.join("mmg_case");
    let _ = std::fs::create_dir_all(&case_dir);
    let mesh = case_dir.join("mesh.msh");
    if std::fs::copy(&case.mesh, &mesh).is_err()
        || std::fs::write(case_dir.join("motion.json"), case.motion.to_string()).is_err()
    {
        return Err("could not prepare the case".into());
    }
    let mut seconds = Vec::new();
    let mut last = Value::Null;
    for _ in 0..runs {
        let o = Command::new(python)
            .arg(script)
            .arg(&case_dir)
            .args(case.mmg_k.iter().map(|k| k.to_string()))
            .output();
        let Ok(o) = o else {
            return Err(format!("{}: cannot run", python.display()));
        };
        let text = String::from_utf8_lossy(&o.stdout);
        let Some(ok) = text
            .lines()
            .filter_map(|l| serde_json::from_str::<Value>(l).ok())
            .find(|v| v["ok"] == true)
        else {
            return Err(format!(
                "failed for every K ({})",
                String::from_utf8_lossy(&o.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            ));
        };
        seconds.push(ok["seconds"].as_f64().unwrap_or(f64::NAN));
        last = ok;
    }
    let s = median(seconds);
    let line = format!(
        "K {:>3}  {:>7.2} s  tris {:>6}/{:<6} avg {:.3}x  max {:.3}x  [{:.4} s per frame]",
        last["K"],
        s,
        last["final"]["triangles"],
        last["initial"]["triangles"],
        last["avg_ratio"].as_f64().unwrap_or(f64::NAN),
        last["max_ratio"].as_f64().unwrap_or(f64::NAN),
        s / last["K"].as_f64().unwrap_or(1.0),
    );
    Ok((s, line))
}

/// Runs the path cases; `args` after `--paths`: `[RUNS] [--mmg PYTHON]`.
pub fn run(args: &[String]) {
    let runs: usize = args
        .first()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    let python = args
        .iter()
        .position(|a| a == "--mmg")
        .and_then(|k| args.get(k + 1))
        .map(PathBuf::from);
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let bench = manifest.join("../../../shared/bench");
    let script = manifest.join("../../../shared/peers/mmg_move.py");
    let exe = std::env::current_exe()
        .ok()
        .and_then(|e| Some(e.parent()?.parent()?.join("halfmesh-deform")))
        .filter(|e| e.is_file());
    let Some(exe) = exe else {
        println!("build the command first: cargo build --release -p halfmesh-deform --bin halfmesh-deform");
        return;
    };
    let dir = std::env::temp_dir().join(format!("deform-bench-paths-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    println!("path cases, medians of {runs}; ours: {}", exe.display());
    println!(
        "{:<16} {:>6} {:>8} {:>8} {:>8} {:>13} {:>7} {:>7} {:>7} {:>7}  ok",
        "case",
        "frames",
        "method",
        "no-pics",
        "default",
        "tris end/ini",
        "avg",
        "max",
        "worst",
        "on size"
    );
    let mut mmg_lines = Vec::new();
    for case in cases(&bench, &manifest.join("examples")) {
        match run_ours(&exe, &case, &dir, runs) {
            Ok(o) => {
                println!(
                    "{:<16} {:>6} {:>7.3}s {:>7.3}s {:>7.3}s {:>6}/{:<6} {:>6.3}x {:>6.3}x {:>6.3}x {:>6.2}%  {}",
                    case.name,
                    o.frames,
                    o.method,
                    o.wall_no_pictures,
                    o.wall,
                    o.triangles.0,
                    o.triangles.1,
                    o.avg_ratio,
                    o.max_ratio,
                    o.worst_frame_ratio,
                    100.0 * o.on_size,
                    if o.success { "yes" } else { "NO" }
                );
                if let Some(py) = &python {
                    match run_mmg(py, &script, &case, &dir, runs) {
                        Ok((s, line)) => {
                            mmg_lines.push(format!("{:<16} {line}", case.name));
                            mmg_lines.push(format!(
                                "{:<16} Mmg / ours: {:.2}x (method), {:.2}x (whole command, default outputs)",
                                "",
                                s / o.method,
                                s / o.wall
                            ));
                        }
                        Err(why) => mmg_lines.push(format!("{:<16} {why}", case.name)),
                    }
                }
            }
            Err(e) => println!("{:<16} {e}", case.name),
        }
    }
    println!(
        "(method: sum of the frames' seconds; no-pics / default: the whole command's wall time;"
    );
    println!(
        " avg, max: final IMR over the initial; worst: the worst frame's maximum over the initial;"
    );
    println!(
        " on size: the lowest share over the frames of edges within [1/2, 2] of their target)"
    );
    if python.is_some() {
        println!("Mmg 5.8 (mmgpy), K Laplacian increments + remesh each, its own timing:");
        for l in mmg_lines {
            println!("{l}");
        }
    } else {
        println!("(--mmg PYTHON, a venv with mmgpy and meshio, runs the peer in the same run)");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
