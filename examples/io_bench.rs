//! Reading speed of the mesh readers on a generated planar grid (default about 1M
//! triangles) and on the Stanford bunny scan (PLY), as a table of medians; with `--meshio PYTHON` the same files are read by
//! Python's meshio in the same run and the ratio is printed.
//!
//! `cargo run --release --example io_bench -- [--n 1000000] [--meshio python3]`

use halfmesh::io::{self, MeshData};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn grid(n_triangles: usize) -> MeshData {
    let k = ((n_triangles as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let mut m = MeshData::default();
    for j in 0..=k {
        for i in 0..=k {
            // Irrational-looking coordinates so numbers are written at full length.
            let x = i as f64 / k as f64 + 1e-3 * ((i * 7 + j * 3) as f64).sin() / k as f64;
            let y = j as f64 / k as f64 + 1e-3 * ((i * 5 + j * 11) as f64).cos() / k as f64;
            m.positions.push([x, y, 0.0]);
        }
    }
    let v = |i: usize, j: usize| (j * (k + 1) + i) as u32;
    for j in 0..k {
        for i in 0..k {
            m.triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
            m.triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    m.triangle_tags = vec![1; m.triangles.len()];
    m
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_ours(path: &Path, reps: usize) -> f64 {
    median(
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                let m = io::read(path, None).expect("read");
                std::hint::black_box(m.triangles.len());
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn time_meshio(python: &str, path: &Path, reps: usize) -> Option<f64> {
    let script = format!(
        "import meshio, time\nts=[]\nfor _ in range({reps}):\n    t=time.perf_counter(); meshio.read(r'{}'); ts.append(time.perf_counter()-t)\nts.sort(); print(ts[len(ts)//2])",
        path.display()
    );
    let out = Command::new(python).arg("-c").arg(script).output().ok()?;
    String::from_utf8(out.stdout).ok()?.trim().parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let n: usize = arg("--n").and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let python = arg("--meshio");
    let reps = 3;
    let dir = std::env::temp_dir().join(format!("halfmesh-io-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let m = grid(n);
    println!(
        "grid: {} vertices, {} triangles; median of {reps} reads",
        m.positions.len(),
        m.triangles.len()
    );
    println!(
        "{:<6} {:>9} {:>10} {:>9} {:>11} {:>8}",
        "format", "MB", "halfmesh s", "MB/s", "meshio s", "ratio"
    );
    let row = |label: &str, path: &Path, meshio: bool| {
        let mb = std::fs::metadata(path).map(|x| x.len()).unwrap_or(0) as f64 / 1e6;
        let ours = time_ours(path, reps);
        let theirs = python
            .as_deref()
            .filter(|_| meshio)
            .and_then(|py| time_meshio(py, path, reps));
        let (ts, ratio) = match theirs {
            Some(t) => (format!("{t:.3}"), format!("{:.1}x", t / ours)),
            None => ("-".into(), "-".into()),
        };
        println!(
            "{label:<6} {mb:>9.1} {ours:>10.3} {:>9.1} {ts:>11} {ratio:>8}",
            mb / ours
        );
    };
    for ext in ["msh", "obj", "vtk", "glb", "ply", "stl"] {
        let path = dir.join(format!("grid.{ext}"));
        io::write(&path, &m, None).expect("write");
        row(ext, &path, ext != "glb");
    }
    let _ = std::fs::remove_dir_all(&dir);
    // A real scan: binary PLY with float coordinates, as range scanners write it.
    let bunny = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realworld/StanfordBunny.ply");
    if bunny.exists() {
        println!("StanfordBunny.ply (50,000 vertices, 99,785 triangles):");
        row("ply", &bunny, true);
    }
}
