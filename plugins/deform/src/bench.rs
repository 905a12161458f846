//! Reader of the benchmark folders (`shared/bench/<case>/`): the legacy VTK
//! meshes (`POINTS` / `CELLS` of triangles), `boundary_vertices.txt` and the
//! coefficients of `motion.json`. It is what the tests and the benchmark
//! example load; meshes from users come through halfmesh's readers.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// What went wrong reading a bench file.
#[derive(Debug, Error)]
pub enum BenchError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The content is not what the format says.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// File.
        path: PathBuf,
        /// 1-based line (0 when the file ended early).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Two files of one case disagree (vertex or triangle counts).
    #[error("{path}: {message}")]
    Mismatch {
        /// File.
        path: PathBuf,
        /// What differs.
        message: String,
    },
}

/// A planar triangle mesh as flat arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatMesh {
    /// Vertex positions (z dropped).
    pub positions: Vec<[f64; 2]>,
    /// Triangles, 0-based vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

fn read(path: &Path) -> Result<String, BenchError> {
    std::fs::read_to_string(path).map_err(|source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn parse_err(path: &Path, line: usize, message: impl Into<String>) -> BenchError {
    BenchError::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Reads the points and triangle cells of a legacy ASCII VTK unstructured grid.
pub fn read_vtk(path: &Path) -> Result<FlatMesh, BenchError> {
    let text = read(path)?;
    // Tokens with their line numbers, so errors can point at a line.
    let mut tokens = text
        .lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t)));
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut n_points: Option<usize> = None;
    while let Some((line, tok)) = tokens.next() {
        match tok {
            "POINTS" => {
                let n = next_usize(path, &mut tokens, line)?;
                let _type = tokens.next();
                for k in 0..n {
                    let mut p = [0.0; 3];
                    for c in &mut p {
                        let (l, t) = tokens.next().ok_or_else(|| {
                            parse_err(path, 0, format!("file ends inside POINTS (point {k})"))
                        })?;
                        *c = t
                            .parse::<f64>()
                            .ok()
                            .filter(|x| x.is_finite())
                            .ok_or_else(|| {
                                parse_err(path, l, format!("bad coordinate {t:?} of point {k}"))
                            })?;
                    }
                    positions.push([p[0], p[1]]);
                }
                n_points = Some(n);
            }
            "CELLS" => {
                let np = n_points.ok_or_else(|| parse_err(path, line, "CELLS before POINTS"))?;
                let m = next_usize(path, &mut tokens, line)?;
                let _size = next_usize(path, &mut tokens, line)?;
                for k in 0..m {
                    let (l, cnt) = tokens.next().ok_or_else(|| {
                        parse_err(path, 0, format!("file ends inside CELLS (cell {k})"))
                    })?;
                    if cnt != "3" {
                        return Err(parse_err(path, l, format!("cell {k} is not a triangle")));
                    }
                    let mut t = [0u32; 3];
                    for v in &mut t {
                        let (l, s) = tokens.next().ok_or_else(|| {
                            parse_err(path, 0, format!("file ends inside cell {k}"))
                        })?;
                        let idx = s.parse::<usize>().ok().filter(|&i| i < np).ok_or_else(|| {
                            parse_err(path, l, format!("bad vertex index {s:?} in cell {k}"))
                        })?;
                        *v = idx as u32;
                    }
                    triangles.push(t);
                }
                break;
            }
            _ => {}
        }
    }
    if n_points.is_none() || triangles.is_empty() {
        return Err(parse_err(path, 0, "no POINTS or no CELLS section"));
    }
    Ok(FlatMesh {
        positions,
        triangles,
    })
}

fn next_usize<'a>(
    path: &Path,
    tokens: &mut impl Iterator<Item = (usize, &'a str)>,
    line: usize,
) -> Result<usize, BenchError> {
    let (l, t) = tokens
        .next()
        .ok_or_else(|| parse_err(path, line, "missing count"))?;
    t.parse()
        .map_err(|_| parse_err(path, l, format!("bad count {t:?}")))
}

/// Reads a list of 0-based vertex indices, one per line.
pub fn read_index_list(path: &Path, n_vertices: usize) -> Result<Vec<u32>, BenchError> {
    let text = read(path)?;
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let v = l
            .parse::<usize>()
            .ok()
            .filter(|&v| v < n_vertices)
            .ok_or_else(|| parse_err(path, i + 1, format!("bad vertex index {l:?}")))?;
        out.push(v as u32);
    }
    Ok(out)
}

/// One bench case with its reference results.
#[derive(Clone, Debug)]
pub struct BenchCase {
    /// Folder name (`bar`, `cylinder`, `particles`).
    pub name: String,
    /// Initial mesh.
    pub mesh: FlatMesh,
    /// Boundary vertices, ascending.
    pub boundary: Vec<u32>,
    /// Positions with only the boundary moved (`moved_boundary.vtk`).
    pub moved: Vec<[f64; 2]>,
    /// Reference anisotropic FEMWARP positions.
    pub femwarp_aniso: Vec<[f64; 2]>,
    /// Reference isotropic FEMWARP positions.
    pub femwarp_iso: Vec<[f64; 2]>,
    /// The paper's (α, β) from `motion.json`.
    pub paper_coefficients: (f64, f64),
    /// The text of `motion.json`.
    pub motion_json: String,
}

impl BenchCase {
    /// Loads `dir` (a folder of the bench).
    pub fn load(dir: &Path) -> Result<Self, BenchError> {
        let name = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mesh = read_vtk(&dir.join("mesh.vtk"))?;
        let n = mesh.positions.len();
        let same = |file: &str| -> Result<Vec<[f64; 2]>, BenchError> {
            let path = dir.join(file);
            let m = read_vtk(&path)?;
            if m.triangles != mesh.triangles {
                return Err(BenchError::Mismatch {
                    path,
                    message: "triangle list differs from mesh.vtk".into(),
                });
            }
            Ok(m.positions)
        };
        let moved = same("moved_boundary.vtk")?;
        let femwarp_aniso = same("femwarp_aniso.vtk")?;
        let femwarp_iso = same("femwarp_iso.vtk")?;
        let boundary = read_index_list(&dir.join("boundary_vertices.txt"), n)?;
        let motion_path = dir.join("motion.json");
        let motion_json = read(&motion_path)?;
        let v: serde_json::Value =
            serde_json::from_str(&motion_json).map_err(|e| BenchError::Parse {
                path: motion_path.clone(),
                line: e.line(),
                message: e.to_string(),
            })?;
        let coef = |k: &str| v["paper_coefficients"][k].as_f64();
        let paper_coefficients = match (coef("alpha"), coef("beta")) {
            (Some(a), Some(b)) => (a, b),
            _ => {
                return Err(parse_err(
                    &motion_path,
                    0,
                    "missing paper_coefficients.alpha / beta",
                ))
            }
        };
        Ok(BenchCase {
            name,
            mesh,
            boundary,
            moved,
            femwarp_aniso,
            femwarp_iso,
            paper_coefficients,
            motion_json,
        })
    }

    /// Boundary targets `(vertex, moved position)` for every boundary vertex.
    pub fn targets(&self) -> Vec<(u32, [f64; 2])> {
        self.boundary
            .iter()
            .map(|&v| (v, self.moved[v as usize]))
            .collect()
    }
}
