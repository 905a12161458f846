//! Repair benchmark: a ~1M-triangle soup of a closed sphere, each step timed,
//! then a real range scan made watertight.
//!
//! Run with `cargo run --release --example repair_bench [-- N] [--scan FILE]
//! [--meshfix PYTHON]`, where the
//! sphere is a cube with `N × N` quads per side projected outward
//! (12 N² triangles; default N = 289, 1,002,252 triangles). The soup has
//! every triangle with its own three vertices, faces shuffled, about half of
//! them flipped. Each step runs on the output of the previous ones; the table
//! shows the median of 3 runs, wall-clock and CPU seconds (all threads; the
//! parallel passes use rayon's pool). The baseline row is the textbook alternative
//! to hashing for exact welding: sorting the vertex keys (same run, same data).
//!
//! The scan (`--scan`, default `../shared/realworld/StanfordBunny.ply`) is
//! repaired with hole filling and self-intersection removal, median of 5
//! runs. With `--meshfix PYTHON` (a Python with `pymeshfix` installed) MeshFix
//! repairs the same triangles in the same run (median of 3, file reading not
//! timed), and the table shows holes, non-manifold edges and
//! self-intersections before and after for both.

use halfmesh::repair::{
    bowtie, compact, degenerate, duplicate, nonmanifold, orient, repair, weld, NonOrientablePolicy,
    RepairOptions, WeldTolerance, Work,
};
use std::time::Instant;

/// Cube-sphere: the surface of the integer cube [0, n]³, normalised onto the
/// unit sphere. Shared cube edges produce bit-identical positions, since a
/// position depends only on its integer coordinates.
fn sphere_soup(n: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let pos = |q: [u32; 3]| {
        let c = q.map(|x| 2.0 * x as f64 / n as f64 - 1.0);
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        [c[0] / l, c[1] / l, c[2] / l]
    };
    let mut p = Vec::with_capacity(36 * (n * n) as usize);
    // Each cube side: fixed axis `a` at 0 or n, running over the other two.
    for a in 0..3 {
        for side in [0, n] {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let at = |di: u32, dj: u32| {
                        let mut q = [0u32; 3];
                        q[a] = side;
                        q[b] = i + di;
                        q[c] = j + dj;
                        pos(q)
                    };
                    let (p00, p10, p11, p01) = (at(0, 0), at(1, 0), at(1, 1), at(0, 1));
                    p.extend([p00, p10, p11, p00, p11, p01]);
                }
            }
        }
    }
    // Shuffle whole triangles and flip about half (a fixed LCG: reproducible).
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut rnd = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        s >> 33
    };
    let nt = p.len() / 3;
    let mut order: Vec<usize> = (0..nt).collect();
    for i in (1..nt).rev() {
        order.swap(i, (rnd() % (i as u64 + 1)) as usize);
    }
    let mut sp = Vec::with_capacity(p.len());
    for &f in &order {
        let t = [p[3 * f], p[3 * f + 1], p[3 * f + 2]];
        if rnd() & 1 == 1 {
            sp.extend([t[0], t[2], t[1]]);
        } else {
            sp.extend(t);
        }
    }
    let tris = (0..nt as u32)
        .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
        .collect();
    (sp, tris)
}

/// CPU time of all threads of this process in seconds (Linux schedstat,
/// nanoseconds; the worker threads live as long as the process), so the
/// figures mean something on a machine shared with other work; 0 where
/// unavailable.
fn cpu_now() -> f64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| {
            s.split_whitespace()
                .next()
                .and_then(|x| x.parse::<f64>().ok())
        })
        .sum::<f64>()
        * 1e-9
}

/// Median wall and CPU seconds of 3 runs of `run`.
fn median3(mut run: impl FnMut()) -> (f64, f64) {
    let mut wall = [0.0; 3];
    let mut cpu = [0.0; 3];
    for k in 0..3 {
        let (t0, c0) = (Instant::now(), cpu_now());
        run();
        wall[k] = t0.elapsed().as_secs_f64();
        cpu[k] = cpu_now() - c0;
    }
    wall.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (wall[1], cpu[1])
}

/// Times `step` on fresh copies of `input` (copying is not timed) and
/// returns the output of the last run.
fn time_step(input: &Work, mut step: impl FnMut(&mut Work)) -> ((f64, f64), Work) {
    let mut copies: Vec<Work> = (0..3).map(|_| input.clone()).collect();
    let mut k = 0;
    let t = median3(|| {
        step(&mut copies[k]);
        k += 1;
    });
    (t, copies.pop().unwrap_or_else(|| input.clone()))
}

/// Exact weld by sorting (key, index) pairs: the O(n log n) reference.
fn sort_weld(p: &[[f64; 3]]) -> usize {
    let mut keys: Vec<([u64; 3], u32)> = p
        .iter()
        .enumerate()
        .map(|(i, q)| (q.map(|x| (x + 0.0).to_bits()), i as u32))
        .collect();
    keys.sort_unstable();
    let mut map = vec![0u32; p.len()];
    let mut distinct = 0;
    for (k, w) in keys.iter().enumerate() {
        if k == 0 || keys[k - 1].0 != w.0 {
            distinct += 1;
        }
        map[w.1 as usize] = distinct as u32 - 1;
    }
    std::hint::black_box(&map);
    distinct
}

/// Boundary edges, boundary loops (when every vertex starts at most one
/// boundary edge), edges with three or more faces, and self-intersecting pairs.
fn defects(p: &[[f64; 3]], t: &[[u32; 3]]) -> (usize, String, usize, usize) {
    let mut count: std::collections::HashMap<(u32, u32), usize> = Default::default();
    for f in t {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let boundary = count.values().filter(|&&c| c == 1).count();
    let nonmanifold = count.values().filter(|&&c| c >= 3).count();
    let loops = if nonmanifold == 0 {
        halfmesh::repair::holes::loops::boundary_loops(p.len(), t)
            .len()
            .to_string()
    } else {
        "-".into()
    };
    let pairs = halfmesh::repair::self_intersections(p, t).len();
    (boundary, loops, nonmanifold, pairs)
}

/// Median wall and CPU seconds of MeshFix, with its result.
type MeshfixRun = ((f64, f64), Vec<[f64; 3]>, Vec<[u32; 3]>);

/// The MeshFix run: writes the scan as OBJ, lets pymeshfix repair it three
/// times, and reads back its median times and its result.
fn meshfix(python: &str, p: &[[f64; 3]], t: &[[u32; 3]]) -> Option<MeshfixRun> {
    let dir = std::env::temp_dir().join(format!("repair-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let (input, output) = (dir.join("in.obj"), dir.join("out.obj"));
    let data = halfmesh::io::MeshData {
        positions: p.to_vec(),
        triangles: t.to_vec(),
        triangle_tags: vec![0; t.len()],
        ..Default::default()
    };
    halfmesh::io::write(&input, &data, None).ok()?;
    let script = r#"
import sys, time, numpy as np, pymeshfix
v, f = [], []
for line in open(sys.argv[1]):
    w = line.split()
    if w and w[0] == 'v': v.append([float(x) for x in w[1:4]])
    elif w and w[0] == 'f': f.append([int(x.split('/')[0]) - 1 for x in w[1:4]])
v, f = np.array(v, dtype=float), np.array(f, dtype=np.int32)
times, cpu = [], []
for _ in range(3):
    mf = pymeshfix.MeshFix(v, f)
    t0, c0 = time.perf_counter(), time.process_time()
    mf.repair()
    times.append(time.perf_counter() - t0); cpu.append(time.process_time() - c0)
with open(sys.argv[2], 'w') as o:
    o.write(''.join('v %r %r %r\n' % tuple(x) for x in mf.points.tolist()))
    o.write(''.join('f %d %d %d\n' % (a + 1, b + 1, c + 1) for a, b, c in mf.faces.tolist()))
print(sorted(times)[1], sorted(cpu)[1])
"#;
    let run = std::process::Command::new(python)
        .args(["-c", script])
        .arg(&input)
        .arg(&output)
        .output()
        .ok()?;
    if !run.status.success() {
        eprintln!("meshfix failed: {}", String::from_utf8_lossy(&run.stderr));
        return None;
    }
    let text = String::from_utf8_lossy(&run.stdout);
    let mut last = text.lines().last()?.split_whitespace();
    let mut next = || last.next().and_then(|x| x.parse::<f64>().ok());
    let secs = (next()?, next()?);
    let out = halfmesh::io::read(&output, None).ok()?;
    let _ = std::fs::remove_dir_all(&dir);
    Some((secs, out.positions, out.triangles))
}

/// The scan: our full repair against MeshFix, with the defects before and after.
fn scan(path: &str, python: Option<&str>) {
    let data = match halfmesh::io::read(std::path::Path::new(path), None) {
        Ok(d) => d,
        Err(e) => {
            println!("\nscan: cannot read {path}: {e}");
            return;
        }
    };
    let (p, t) = (&data.positions, &data.triangles);
    let options = RepairOptions {
        fill_holes: Some(halfmesh::repair::HoleOptions::default()),
        remove_self_intersections: Some(halfmesh::repair::untangle::DEFAULT_ROUNDS),
        ..RepairOptions::default()
    };
    let mut times = Vec::new();
    let mut cpu = Vec::new();
    let mut out = None;
    for _ in 0..5 {
        let (t0, c0) = (Instant::now(), cpu_now());
        out = Some(repair(p, t, &options).expect("the scan is repairable"));
        times.push(t0.elapsed().as_secs_f64());
        cpu.push(cpu_now() - c0);
    }
    times.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    let Some(r) = out else { return };
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "\nscan {path}: {} vertices, {} triangles; load average {}",
        p.len(),
        t.len(),
        load.split_whitespace().next().unwrap_or("?")
    );
    println!("\n| mesh | wall s (median) | CPU s | vertices | triangles | boundary edges | boundary loops | edges with 3+ faces | self-intersecting pairs |");
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    let row = |name: &str, secs: Option<(f64, f64)>, p: &[[f64; 3]], t: &[[u32; 3]]| {
        let (b, l, nm, si) = defects(p, t);
        let s = secs.map_or(" | ".into(), |s| format!("{:.3} | {:.3}", s.0, s.1));
        println!(
            "| {name} | {s} | {} | {} | {b} | {l} | {nm} | {si} |",
            p.len(),
            t.len()
        );
    };
    row("input", None, p, t);
    let ours = (times[2], cpu[2]);
    row(
        "**halfmesh repair**",
        Some(ours),
        &r.positions,
        &r.triangles,
    );
    if let Some(py) = python {
        match meshfix(py, p, t) {
            Some((secs, mp, mt)) => {
                row("MeshFix (pymeshfix)", Some(secs), &mp, &mt);
                println!(
                    "MeshFix / halfmesh: wall {:.2}, CPU {:.2}",
                    secs.0 / ours.0,
                    secs.1 / ours.1
                );
            }
            None => println!("MeshFix could not be run with {py}"),
        }
    }
    let m =
        halfmesh::Mesh3::from_indexed(&r.positions, &r.triangles).expect("repair output builds");
    println!(
        "halfmesh result: Euler characteristic {}, {} boundary loops, invariants {}",
        m.euler_characteristic(),
        m.boundary_loops().len(),
        if m.check().is_ok() { "ok" } else { "VIOLATED" }
    );
    println!("\n{}", r.report);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let n: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(289);
    let scan_path = value("--scan").unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../shared/realworld/StanfordBunny.ply"
        )
        .to_string()
    });
    let python = value("--meshfix");
    if args.iter().any(|a| a == "--scan-only") {
        scan(&scan_path, python.as_deref());
        return;
    }
    println!("rayon threads: {}", rayon::current_num_threads());
    let t0 = Instant::now();
    let (p, t) = sphere_soup(n);
    let nt = t.len();
    println!(
        "soup: {} triangles, {} vertices (cube-sphere N = {n}), built in {:.2} s",
        nt,
        p.len(),
        t0.elapsed().as_secs_f64()
    );

    let mut rows: Vec<(&str, (f64, f64))> = Vec::new();
    let t_new = median3(|| {
        std::hint::black_box(Work::new(&p, &t).expect("valid soup"));
    });
    let mut welded = None;
    let t_welded = median3(|| {
        welded = Some(
            Work::welded(&p, &t, WeldTolerance::Exact)
                .expect("valid soup")
                .0,
        );
    });
    rows.push(("1 check input + exact weld (as in repair)", t_welded));
    let Some(w) = welded else { return };
    let (s, w) = time_step(&w, |w| {
        degenerate::drop_degenerate(w, true);
    });
    rows.push(("2 degenerate faces", s));
    let (s, w) = time_step(&w, |w| {
        duplicate::drop_duplicates(w);
    });
    rows.push(("3 duplicate faces *", s));
    let (s, w) = time_step(&w, |w| {
        nonmanifold::resolve_edges(w);
    });
    rows.push(("4 non-manifold edges *", s));
    let (s, w) = time_step(&w, |w| {
        orient::orient(w, NonOrientablePolicy::RemoveFaces, true).expect("orientable");
    });
    rows.push(("5 orient *", s));
    let (s, w) = time_step(&w, |w| {
        bowtie::split_bowties(w);
    });
    rows.push(("6 bowtie split *", s));
    let (s, _) = time_step(&w, |w| {
        compact::remove_unreferenced(w);
    });
    rows.push(("8 unreferenced vertices", s));
    let steps = rows
        .iter()
        .fold((0.0, 0.0), |a, r| (a.0 + r.1 .0, a.1 + r.1 .1));

    let mut result = None;
    let total = median3(|| {
        result = Some(repair(&p, &t, &RepairOptions::default()).expect("repairable"));
    });
    let tol = RepairOptions {
        weld: WeldTolerance::Relative(1e-9),
        ..RepairOptions::default()
    };
    let total_tol = median3(|| {
        std::hint::black_box(repair(&p, &t, &tol).expect("repairable"));
    });
    let input = Work::new(&p, &t).expect("valid soup");
    let (t_weld_step, _) = time_step(&input, |w| {
        weld::weld(w, WeldTolerance::Exact).expect("exact weld");
    });
    let base = median3(|| {
        std::hint::black_box(sort_weld(&p));
    });

    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average at the end: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!();
    println!("| step | wall s (median of 3) | CPU s | triangles/s (wall) |");
    println!("| --- | ---: | ---: | ---: |");
    let row = |name: &str, (w, c): (f64, f64)| {
        println!("| {name} | {w:.3} | {c:.3} | {:.2e} |", nt as f64 / w)
    };
    for (name, s) in &rows {
        row(name, *s);
    }
    row("sum of the steps above", steps);
    row("**repair(), exact weld**", total);
    row("repair(), weld tolerance 1e-9 × diagonal", total_tol);
    row("weld step alone on a copied Work", t_weld_step);
    row("Work::new (check + copy input)", t_new);
    row("baseline: exact weld by sorting keys", base);
    println!(
        "\n* run alone, the step builds its own connectivity tables; repair() builds them once."
    );
    println!("hash weld / sort weld (wall): {:.2}", t_welded.0 / base.0);

    if let Some(r) = result {
        let expect_v = 6 * (n as usize) * (n as usize) + 2;
        println!(
            "result: {} vertices (expected {expect_v}), {} triangles, {} flipped, {} removed, {} closed component(s) -> {}",
            r.positions.len(),
            r.triangles.len(),
            r.report.orientation.flipped.count,
            r.report.faces_removed(),
            r.report.orientation.closed_components,
            if r.positions.len() == expect_v && r.triangles.len() == nt { "ok" } else { "MISMATCH" }
        );
        println!("\n{}", r.report);
    }
    scan(&scan_path, python.as_deref());
}
