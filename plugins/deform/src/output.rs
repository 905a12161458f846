//! Writing a deformation's results: meshes, VTK with quality, and pictures.
//!
//! For every snapshot (the initial mesh and the mesh after each step) the
//! output folder gets `NN_label.vtk` (per-cell IMR and inverted flag,
//! per-point displacement from the initial mesh) and two pictures,
//! `NN_label.png` (whole domain) and `NN_label_zoom.png` (a window around the
//! moving boundaries), like the paper's figures. The final mesh is also
//! written in the input's format (`deformed.<ext>` by default), keeping its groups.
//! Every file is written atomically; no input is ever overwritten.

use halfmesh::io::render::{png_to_bytes, svg_to_string, RenderOptions};
use halfmesh::io::vtk::{write_vtk, VtkExtras};
use halfmesh::io::{write_atomic, write_guarded, IoError, MeshData};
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
    let mut written = Vec::new();
    for (k, s) in snapshots.iter().enumerate() {
        let mesh = with_snapshot(base, s);
        let stem = format!("{k:02}_{}", s.label);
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
        write_vtk(&vtk, &mesh, &extras, &inputs)?;
        written.push(vtk);
        let mut views = vec![(stem.clone(), None)];
        if let Some(z) = opt.zoom {
            views.push((format!("{stem}_zoom"), Some(z)));
        }
        for (name, window) in views {
            let ro = RenderOptions {
                window,
                title: Some(format!("{} ({})", s.label, name)),
                ..Default::default()
            };
            let png = dir.join(format!("{name}.png"));
            let bytes = png_to_bytes(&mesh, &ro).map_err(|msg| IoError::Invalid {
                path: png.clone(),
                msg,
            })?;
            write_atomic(&png, &inputs, |w| w.write_all(&bytes))?;
            written.push(png);
            if opt.svg {
                let svg = dir.join(format!("{name}.svg"));
                let text = svg_to_string(&mesh, &ro).map_err(|msg| IoError::Invalid {
                    path: svg.clone(),
                    msg,
                })?;
                write_atomic(&svg, &inputs, |w| w.write_all(text.as_bytes()))?;
                written.push(svg);
            }
        }
    }
    if let (Some(name), Some(last)) = (&opt.final_name, snapshots.last()) {
        let path = dir.join(name);
        write_guarded(&path, &with_snapshot(base, last), None, &inputs)?;
        written.push(path);
    }
    Ok(written)
}
