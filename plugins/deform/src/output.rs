//! Writing a deformation's results: meshes, VTK with quality, and pictures.
//!
//! For every snapshot (the initial mesh and the mesh after each step) the
//! output folder gets `NN_label.vtk` (per-cell IMR and inverted flag,
//! per-point displacement from the initial mesh) and two pictures,
//! `NN_label.png` (whole domain) and `NN_label_zoom.png` (a window around the
//! moving boundaries), like the paper's figures, each titled with the case and
//! the step. `quality_histogram.png` charts the IMR distribution of every
//! snapshot on one log-scale chart. The final mesh is also written in the
//! input's format (`deformed.<ext>` by default), keeping its groups.
//! Every file is written atomically; no input is ever overwritten.
//!
//! The snapshots are written in parallel (each file is independent and its
//! bytes do not depend on the thread that wrote it); the list of paths keeps
//! the snapshot order. [`deform_and_write`] writes them during the run
//! instead, on a second thread as each step ends, which hides most of their
//! cost behind the later steps (the command line does this).

use halfmesh::io::histogram::{histogram_png, histogram_svg, Distribution};
use halfmesh::io::render::{png_to_bytes, svg_to_string, RenderOptions};
use halfmesh::io::vtk::{write_vtk, VtkExtras};
use halfmesh::io::{write_atomic, IoError, MeshData};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One state of the mesh to write.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot<'a> {
    /// File-name label, e.g. `"femwarp"`.
    pub label: &'a str,
    /// Vertex positions (same vertices as the input).
    pub positions: &'a [[f64; 2]],
    /// Triangles (edge swaps change them).
    pub triangles: &'a [[u32; 3]],
}

/// What to write besides the VTK files.
#[derive(Clone, Debug, Default)]
pub struct OutputOptions {
    /// Zoom window `[x0, y0, x1, y1]` for the second picture of each snapshot.
    pub zoom: Option<[f64; 4]>,
    /// Write SVG pictures too (PNG is always written).
    pub svg: bool,
    /// File name of the final mesh inside the folder (e.g. `deformed.msh`;
    /// the format follows the extension); none when `None`.
    pub final_name: Option<String>,
    /// Files that must not be overwritten (the inputs).
    pub inputs: Vec<PathBuf>,
    /// Vertex fields of the input, written with the final mesh when its
    /// format holds them (MSH `$NodeData`); a one-shot run keeps the
    /// vertices, so they are the input's values.
    pub final_fields: Vec<crate::path::Field>,
}

/// The input mesh with the positions and triangles of `s`.
///
/// Triangle tags follow the first tag of the input (edge swaps keep every
/// triangle inside the one 2D group of a planar domain).
pub fn with_snapshot(base: &MeshData, s: &Snapshot) -> MeshData {
    let tag = base.triangle_tags.first().copied().unwrap_or(0);
    MeshData {
        positions: s.positions.iter().map(|p| [p[0], p[1], 0.0]).collect(),
        triangles: s.triangles.to_vec(),
        triangle_tags: vec![tag; s.triangles.len()],
        lines: base.lines.clone(),
        line_tags: base.line_tags.clone(),
        groups: base.groups.clone(),
    }
}

/// A window around `vertices` in both the initial and the final positions,
/// padded by `pad` times its size, for zoomed pictures.
pub fn zoom_window(
    vertices: &[u32],
    initial: &[[f64; 2]],
    moved: &[[f64; 2]],
    pad: f64,
) -> Option<[f64; 4]> {
    let mut w = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for &v in vertices {
        for p in [initial.get(v as usize)?, moved.get(v as usize)?] {
            w = [
                w[0].min(p[0]),
                w[1].min(p[1]),
                w[2].max(p[0]),
                w[3].max(p[1]),
            ];
        }
    }
    if !w.iter().all(|c| c.is_finite()) {
        return None;
    }
    let (dx, dy) = ((w[2] - w[0]) * pad, (w[3] - w[1]) * pad);
    let d = dx.max(dy);
    Some([w[0] - d, w[1] - d, w[2] + d, w[3] + d])
}

/// The case a run is about, for titles: the last two parts of the first input's
/// path (`particles/mesh.msh`), which name the folder and the file.
pub fn case_name(inputs: &[PathBuf]) -> String {
    let Some(first) = inputs.first() else {
        return "mesh".into();
    };
    let parts: Vec<String> = first
        .components()
        .rev()
        .take(2)
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .filter(|c| c != "." && c != "..")
        .collect();
    parts.into_iter().rev().collect::<Vec<_>>().join("/")
}

/// `02 femwarp` for snapshot 2 labelled `femwarp`.
fn step_title(k: usize, label: &str) -> String {
    format!("{k:02} {}", label.replace('_', " "))
}

/// Writes every snapshot into `dir` (created if missing) and returns the paths written.
pub fn write_snapshots(
    dir: &Path,
    base: &MeshData,
    initial: &[[f64; 2]],
    snapshots: &[Snapshot],
    opt: &OutputOptions,
) -> Result<Vec<PathBuf>, IoError> {
    std::fs::create_dir_all(dir).map_err(|e| IoError::io(dir, e))?;
    let inputs: Vec<&Path> = opt.inputs.iter().map(PathBuf::as_path).collect();
    let case = case_name(&opt.inputs);
    let jobs: Vec<(usize, usize)> = (0..snapshots.len())
        .flat_map(|k| (0..parts(opt)).map(move |part| (k, part)))
        .collect();
    let per_snapshot: Vec<Result<Vec<PathBuf>, IoError>> = jobs
        .par_iter()
        .map(|&(k, part)| {
            let s = &snapshots[k];
            write_part(dir, base, initial, k, s, opt, &inputs, &case, part)
        })
        .collect();
    let mut written = Vec::new();
    for r in per_snapshot {
        written.extend(r?);
    }
    written.extend(write_histogram(dir, snapshots, opt, &inputs, &case)?);
    if let Some(last) = snapshots.last() {
        written.extend(write_final_snapshot(dir, base, last, opt, &inputs)?);
    }
    Ok(written)
}

/// The mesh of `last` in `dir` under [`OutputOptions::final_name`] (the
/// input's format, with [`OutputOptions::final_fields`]); its path, or
/// `None` when no name is set.
pub fn write_final_snapshot(
    dir: &Path,
    base: &MeshData,
    last: &Snapshot,
    opt: &OutputOptions,
    inputs: &[&Path],
) -> Result<Option<PathBuf>, IoError> {
    let Some(name) = &opt.final_name else {
        return Ok(None);
    };
    let path = dir.join(name);
    crate::path::write_final(&path, &with_snapshot(base, last), &opt.final_fields, inputs)?;
    Ok(Some(path))
}

/// The files of one snapshot come in independent parts (the VTK file, the
/// picture, the zoomed picture), so two threads can share a snapshot's work.
fn parts(opt: &OutputOptions) -> usize {
    2 + usize::from(opt.zoom.is_some())
}

/// Part `part` of snapshot `k`'s files (see [`parts`]): 0 the VTK file,
/// 1 the picture, 2 the zoomed one (each PNG, with SVG when asked).
#[allow(clippy::too_many_arguments)]
fn write_part(
    dir: &Path,
    base: &MeshData,
    initial: &[[f64; 2]],
    k: usize,
    s: &Snapshot,
    opt: &OutputOptions,
    inputs: &[&Path],
    case: &str,
    part: usize,
) -> Result<Vec<PathBuf>, IoError> {
    let mesh = with_snapshot(base, s);
    let stem = format!("{k:02}_{}", s.label);
    if part == 0 {
        let disp: Vec<[f64; 3]> = s
            .positions
            .iter()
            .zip(initial)
            .map(|(p, q)| [p[0] - q[0], p[1] - q[1], 0.0])
            .collect();
        let extras = VtkExtras {
            point_vectors: vec![("displacement".into(), disp)],
            ..Default::default()
        };
        let vtk = dir.join(format!("{stem}.vtk"));
        write_vtk(&vtk, &mesh, &extras, inputs)?;
        return Ok(vec![vtk]);
    }
    let title = format!("{case} · step {}", step_title(k, s.label));
    let (name, window, title) = match (part, opt.zoom) {
        (1, _) => (stem, None, title),
        (_, Some(z)) => (format!("{stem}_zoom"), Some(z), format!("{title} (zoom)")),
        _ => return Ok(Vec::new()),
    };
    let ro = RenderOptions {
        window,
        title: Some(title),
        ..Default::default()
    };
    let png = dir.join(format!("{name}.png"));
    let bytes = png_to_bytes(&mesh, &ro).map_err(|msg| IoError::Invalid {
        path: png.clone(),
        msg,
    })?;
    write_atomic(&png, inputs, |w| w.write_all(&bytes))?;
    let mut written = vec![png];
    if opt.svg {
        let svg = dir.join(format!("{name}.svg"));
        let text = svg_to_string(&mesh, &ro).map_err(|msg| IoError::Invalid {
            path: svg.clone(),
            msg,
        })?;
        write_atomic(&svg, inputs, |w| w.write_all(text.as_bytes()))?;
        written.push(svg);
    }
    Ok(written)
}

/// `quality_histogram.png` (and `.svg` when asked): every snapshot's IMR
/// distribution on one chart.
fn write_histogram(
    dir: &Path,
    snapshots: &[Snapshot],
    opt: &OutputOptions,
    inputs: &[&Path],
    case: &str,
) -> Result<Vec<PathBuf>, IoError> {
    let series: Vec<Distribution> = snapshots
        .par_iter()
        .enumerate()
        .map(|(k, s)| Distribution::of(step_title(k, s.label), s.positions, s.triangles))
        .collect();
    let title = format!("{case} · IMR distribution per step");
    write_chart(dir, "quality_histogram", &title, &series, opt.svg, inputs)
}

/// `NAME.png` (and `NAME.svg` when `svg`) in `dir`: the IMR distributions
/// `series` on one chart titled `title`; the paths written.
pub fn write_chart(
    dir: &Path,
    name: &str,
    title: &str,
    series: &[Distribution],
    svg: bool,
    inputs: &[&Path],
) -> Result<Vec<PathBuf>, IoError> {
    let png = dir.join(format!("{name}.png"));
    let bytes = histogram_png(title, series).map_err(|msg| IoError::Invalid {
        path: png.clone(),
        msg,
    })?;
    write_atomic(&png, inputs, |w| w.write_all(&bytes))?;
    let mut written = vec![png];
    if svg {
        let path = dir.join(format!("{name}.svg"));
        let text = histogram_svg(title, series);
        write_atomic(&path, inputs, |w| w.write_all(text.as_bytes()))?;
        written.push(path);
    }
    Ok(written)
}

/// What [`deform_and_write`] gives back: the run, and the files written
/// (or the first write that failed).
pub type Written = (crate::Deformed, Result<Vec<PathBuf>, IoError>);

/// Runs the one-shot deformation of `base` with `targets` while a second
/// thread writes every snapshot as it comes: the initial and moved meshes
/// during step 1, each step's mesh during the next steps. The histogram,
/// a differing final mesh and `deformed.<ext>` (not for a run that the
/// increments will follow, [`crate::Options::increments_follow`]) follow
/// the run; once it is done, its thread helps write the queued snapshots.
/// The files are those of [`write_snapshots`], byte for byte (each depends
/// on its snapshot alone); `progress` is called after every step.
pub fn deform_and_write(
    dir: &Path,
    base: &MeshData,
    targets: &[(u32, [f64; 2])],
    opt: &crate::Options,
    out: &OutputOptions,
    progress: &mut dyn FnMut(&crate::report::StepReport),
) -> Result<Written, crate::DeformError> {
    use crate::pipeline::{deform_observed, StepSnapshot};
    let initial = base.positions_2d();
    let mut moved = initial.clone();
    for &(v, p) in targets {
        if let Some(q) = moved.get_mut(v as usize) {
            *q = p;
        }
    }
    let inputs: Vec<&Path> = out.inputs.iter().map(PathBuf::as_path).collect();
    let case = case_name(&out.inputs);
    let mut opt = opt.clone();
    opt.keep_snapshots = true;
    if let Err(e) = std::fs::create_dir_all(dir) {
        let d = deform_observed(
            initial.as_slice(),
            &base.triangles,
            targets,
            &opt,
            progress,
            &mut |_| {},
        )?;
        return Ok((d, Err(IoError::io(dir, e))));
    }
    // Snapshot `k`, part of its files.
    type Job = (usize, usize, std::sync::Arc<StepSnapshot>);
    let (tx, rx) = std::sync::mpsc::channel::<Job>();
    // Both threads take parts of snapshots off this queue: the writer from
    // the start, the run's thread once the run is done, so what is still
    // queued then is written two at a time.
    let queue = std::sync::Mutex::new(rx);
    let failed = std::sync::atomic::AtomicBool::new(false);
    let drain = || {
        let mut done = Vec::new();
        loop {
            let next = queue.lock().ok().and_then(|rx| rx.recv().ok());
            let Some((k, part, s)) = next else { break };
            if failed.load(std::sync::atomic::Ordering::Relaxed) {
                continue; // drain, so the run never blocks on a full queue
            }
            let snap = Snapshot {
                label: &s.name,
                positions: &s.positions,
                triangles: &s.triangles,
            };
            let r = write_part(dir, base, &initial, k, &snap, out, &inputs, &case, part);
            if r.is_err() {
                failed.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            done.push(((k, part), r));
        }
        done
    };
    std::thread::scope(|scope| {
        let writer = scope.spawn(drain);
        let send = |k: usize, name: &str, p: &[[f64; 2]], t: &[[u32; 3]]| {
            let snap = std::sync::Arc::new(StepSnapshot {
                name: name.into(),
                positions: p.to_vec(),
                triangles: t.to_vec(),
            });
            for part in 0..parts(out) {
                // A writer that stopped early has its error; the run goes on.
                let _ = tx.send((k, part, snap.clone()));
            }
        };
        send(0, "initial", &initial, &base.triangles);
        send(1, "boundary_moved", &moved, &base.triangles);
        let mut k = 2;
        let run = deform_observed(
            &initial,
            &base.triangles,
            targets,
            &opt,
            progress,
            &mut |s| {
                send(k, &s.name, &s.positions, &s.triangles);
                k += 1;
            },
        );
        let d = match run {
            Ok(d) => d,
            Err(e) => {
                drop(tx);
                let _ = writer.join();
                return Err(e);
            }
        };
        let differs = d
            .snapshots
            .last()
            .is_none_or(|s| s.positions != d.positions || s.triangles != d.triangles);
        if differs {
            send(k, "final", &d.positions, &d.triangles);
        }
        drop(tx);
        // The histogram and the final mesh while the writer works on.
        let mut all = vec![
            Snapshot {
                label: "initial",
                positions: &initial,
                triangles: &base.triangles,
            },
            Snapshot {
                label: "boundary_moved",
                positions: &moved,
                triangles: &base.triangles,
            },
        ];
        for s in &d.snapshots {
            all.push(Snapshot {
                label: &s.name,
                positions: &s.positions,
                triangles: &s.triangles,
            });
        }
        let last = Snapshot {
            label: "final",
            positions: &d.positions,
            triangles: &d.triangles,
        };
        if differs {
            all.push(last);
        }
        // A run that the increments will follow gets its final mesh from
        // them: this one's would only be written over.
        let followed = opt.increments_follow && d.report.needs_increments();
        let tail = (|| {
            let mut w = write_histogram(dir, &all, out, &inputs, &case)?;
            if !followed {
                w.extend(write_final_snapshot(dir, base, &last, out, &inputs)?);
            }
            Ok(w)
        })();
        let mut steps = drain();
        match writer.join() {
            Ok(w) => steps.extend(w),
            Err(_) => {
                let e = IoError::io(dir, std::io::Error::other("writer panicked"));
                steps.push(((usize::MAX, 0), Err(e)));
            }
        }
        // Files in snapshot order, whichever thread wrote them; the first
        // snapshot that failed is the error.
        steps.sort_by_key(|s| s.0);
        let files = steps
            .into_iter()
            .try_fold(Vec::new(), |mut all, (_, w)| {
                all.extend(w?);
                Ok(all)
            })
            .and_then(|mut w| {
                w.extend(tail?);
                Ok(w)
            });
        Ok((d, files))
    })
}
