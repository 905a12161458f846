//! Reading and writing meshes: OBJ, glTF 2.0 / GLB, Gmsh MSH 4.1 (and 2.2, read), legacy VTK, PLY, STL,
//! SVG and PNG.
//!
//! Every reader produces the same format-neutral [`MeshData`] (an indexed triangle list
//! with tags and named groups); every writer takes one. [`read()`] and [`write()`] pick the
//! format from the file extension unless a [`Format`] is given. Readers never panic on bad
//! input and never allocate by an untrusted count before the data is seen to exist: they
//! return an [`IoError`] that names the file, the line or element, and what is wrong.
//! Each reader also has a `*_bytes` variant that parses an in-memory buffer.
//!
//! Outputs are written atomically ([`write_atomic`]): to a temporary file in the same
//! folder, renamed over the target only on success. [`convert`] moves between
//! [`MeshData`] and the half-edge [`Mesh2`](crate::Mesh2) / [`Mesh3`](crate::Mesh3).

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

pub mod animation;
pub mod convert;
pub mod gltf;
pub mod histogram;
pub mod msh;
pub mod obj;
pub mod ply;
pub mod render;
pub mod stl;
pub mod vtk;

mod atomic;
mod chart;
mod font;
mod raster;
mod text;
mod triangulate;

pub use atomic::write_atomic;
pub(crate) use atomic::PendingFile;

/// A format-neutral indexed triangle mesh with optional 1D elements and named groups.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions; `z = 0` for planar inputs.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as 0-based vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// One tag per triangle (0 = untagged): the OBJ group/object, the MSH physical 2D
    /// group, or the glTF primitive number + 1.
    pub triangle_tags: Vec<u32>,
    /// 1D elements (MSH line elements: the boundary groups).
    pub lines: Vec<[u32; 2]>,
    /// The physical tag of each line (0 = none).
    pub line_tags: Vec<u32>,
    /// Names of tags.
    pub groups: Vec<Group>,
}

/// The name of a tag of a given dimension (2 = triangles, 1 = lines).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Group {
    /// Dimension of the tagged elements: 2 for triangles, 1 for lines.
    pub dim: u8,
    /// The tag (never 0).
    pub tag: u32,
    /// Its name.
    pub name: String,
}

impl MeshData {
    /// True when every `z` is exactly 0 (the mesh lies in the xy plane).
    pub fn is_planar(&self) -> bool {
        self.positions.iter().all(|p| p[2] == 0.0)
    }

    /// The positions with `z` dropped.
    pub fn positions_2d(&self) -> Vec<[f64; 2]> {
        self.positions.iter().map(|p| [p[0], p[1]]).collect()
    }

    /// The name of tag `tag` of dimension `dim`, if it has one.
    pub fn group_name(&self, dim: u8, tag: u32) -> Option<&str> {
        self.groups
            .iter()
            .find(|g| g.dim == dim && g.tag == tag)
            .map(|g| g.name.as_str())
    }

    /// The tag of the group of dimension `dim` called `name`.
    pub fn group_tag(&self, dim: u8, name: &str) -> Option<u32> {
        self.groups
            .iter()
            .find(|g| g.dim == dim && g.name == name)
            .map(|g| g.tag)
    }

    /// The sorted, deduplicated vertices of the lines tagged `tag`.
    pub fn line_vertices(&self, tag: u32) -> Vec<u32> {
        let mut v: Vec<u32> = self
            .lines
            .iter()
            .zip(&self.line_tags)
            .filter(|(_, &t)| t == tag)
            .flat_map(|(l, _)| l.iter().copied())
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Checks the internal consistency a writer relies on: tag arrays as long as their
    /// elements, every index in range, every coordinate finite.
    pub fn validate(&self, path: &Path) -> Result<(), IoError> {
        let bad = |msg: String| {
            Err(IoError::Invalid {
                path: path.to_path_buf(),
                msg,
            })
        };
        if self.triangle_tags.len() != self.triangles.len() {
            return bad(format!(
                "{} triangle tags for {} triangles",
                self.triangle_tags.len(),
                self.triangles.len()
            ));
        }
        if self.line_tags.len() != self.lines.len() {
            return bad(format!(
                "{} line tags for {} lines",
                self.line_tags.len(),
                self.lines.len()
            ));
        }
        if let Some(v) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(IoError::NonFinite {
                path: path.to_path_buf(),
                vertex: v,
                line: None,
            });
        }
        let n = self.positions.len();
        let tri = self.triangles.iter().map(|t| &t[..]);
        let lin = self.lines.iter().map(|l| &l[..]);
        for (i, e) in tri.enumerate() {
            if let Some(&k) = e.iter().find(|&&k| k as usize >= n) {
                return Err(IoError::IndexOutOfRange {
                    path: path.to_path_buf(),
                    element: format!("triangle {i}"),
                    index: i64::from(k),
                    count: n,
                });
            }
        }
        for (i, e) in lin.enumerate() {
            if let Some(&k) = e.iter().find(|&&k| k as usize >= n) {
                return Err(IoError::IndexOutOfRange {
                    path: path.to_path_buf(),
                    element: format!("line {i}"),
                    index: i64::from(k),
                    count: n,
                });
            }
        }
        Ok(())
    }
}

/// Everything that can go wrong reading or writing a mesh file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system refused (open, read, write, rename).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file holds no triangle (it is empty, or not a surface mesh at all).
    #[error("{}: no triangle in the file (empty, or not a mesh)", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// A syntax error in a text format.
    #[error("{}:{line}: {msg}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A structural error in a binary or JSON format (no meaningful line number).
    #[error("{}: {msg}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
    /// The file ends before the data it declares.
    #[error("{}: truncated: {what}", path.display())]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What was expected.
        what: String,
    },
    /// A declared count needs more bytes than the file has: refused before allocating.
    #[error("{}: {what} declares {declared} items but the file has room for at most {possible}", path.display())]
    CountTooLarge {
        /// The file.
        path: PathBuf,
        /// What is counted.
        what: String,
        /// The declared count.
        declared: u64,
        /// Upper bound given the file size.
        possible: u64,
    },
    /// A binary file whose size disagrees with the count in its header (whole records
    /// missing or extra).
    #[error("{}: {what} declares {declared} items but the file's {size} bytes hold {holds}", path.display())]
    SizeMismatch {
        /// The file.
        path: PathBuf,
        /// Where the count is.
        what: String,
        /// The declared count.
        declared: u64,
        /// The file size in bytes.
        size: u64,
        /// How many whole items the size holds.
        holds: u64,
    },
    /// A required part of the file is absent.
    #[error("{}: missing {what}", path.display())]
    Missing {
        /// The file.
        path: PathBuf,
        /// What is missing.
        what: String,
    },
    /// An element refers to a vertex that does not exist.
    #[error("{}: {element}: vertex index {index} out of range (the file has {count} vertices)", path.display())]
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// The element and where it is (line, element tag, primitive).
        element: String,
        /// The offending index as written in the file.
        index: i64,
        /// Number of vertices available.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("{}: vertex {vertex}{}: non-finite coordinate", path.display(), line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 0-based vertex index.
        vertex: usize,
        /// 1-based line number for text formats.
        line: Option<usize>,
    },
    /// An MSH element type the reader does not handle.
    #[error("{}: element {element_tag}{}: element type {element_type} is not supported (only 1 = line, 2 = triangle, 15 = point)", path.display(), line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    UnsupportedElement {
        /// The file.
        path: PathBuf,
        /// The Gmsh element tag.
        element_tag: u64,
        /// The Gmsh element type number.
        element_type: i64,
        /// 1-based line number (ASCII files).
        line: Option<usize>,
    },
    /// A glTF primitive that is not made of triangles.
    #[error("{}: mesh {mesh} ({mesh_name}) primitive {primitive}: mode {mode} is not a triangle mode", path.display())]
    NotTriangles {
        /// The file.
        path: PathBuf,
        /// Mesh index.
        mesh: usize,
        /// Mesh name (or `unnamed`).
        mesh_name: String,
        /// Primitive index within the mesh.
        primitive: usize,
        /// The primitive mode (POINTS, LINES, ...).
        mode: String,
    },
    /// A feature of the format the reader does not handle.
    #[error("{}: unsupported: {what}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is not supported.
        what: String,
    },
    /// The format cannot be chosen from the file name.
    #[error("{}: unknown file format (use one of .obj .gltf .glb .msh .vtk .ply .stl .svg .png, or give the format)", path.display())]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// Writing would overwrite an input file.
    #[error("{}: refusing to overwrite an input file", path.display())]
    WouldClobber {
        /// The file.
        path: PathBuf,
    },
    /// The mesh handed to a writer is inconsistent, or cannot be written in this format.
    #[error("{}: cannot write: {msg}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
}

impl IoError {
    /// Wraps an OS error with the file name.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        IoError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0 JSON (`.gltf`).
    Gltf,
    /// glTF 2.0 binary (`.glb`).
    Glb,
    /// Gmsh MSH 4.1.
    Msh,
    /// Legacy VTK unstructured grid.
    Vtk,
    /// Stanford PLY (written binary little-endian).
    Ply,
    /// STL, ASCII or binary (written binary).
    Stl,
    /// SVG picture (write only).
    Svg,
    /// PNG picture (write only).
    Png,
}

impl Format {
    /// The format named by the extension of `path` (case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        path.extension()?.to_str()?.parse().ok()
    }

    fn resolve(path: &Path, given: Option<Format>) -> Result<Format, IoError> {
        given
            .or_else(|| Format::from_path(path))
            .ok_or_else(|| IoError::UnknownFormat {
                path: path.to_path_buf(),
            })
    }
}

/// The error of parsing a format name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown format `{0}` (expected obj, gltf, glb, msh, vtk, ply, stl, svg or png)")]
pub struct UnknownFormatName(pub String);

impl FromStr for Format {
    type Err = UnknownFormatName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "obj" => Format::Obj,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            "msh" => Format::Msh,
            "vtk" => Format::Vtk,
            "ply" => Format::Ply,
            "stl" => Format::Stl,
            "svg" => Format::Svg,
            "png" => Format::Png,
            _ => return Err(UnknownFormatName(s.to_string())),
        })
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Msh => "msh",
            Format::Vtk => "vtk",
            Format::Ply => "ply",
            Format::Stl => "stl",
            Format::Svg => "svg",
            Format::Png => "png",
        })
    }
}

/// Reads the whole file, mapping OS errors to [`IoError::Io`].
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, IoError> {
    std::fs::read(path).map_err(|e| IoError::io(path, e))
}

/// Reads a mesh, choosing the format from the extension unless `format` is given.
pub fn read(path: &Path, format: Option<Format>) -> Result<MeshData, IoError> {
    match Format::resolve(path, format)? {
        Format::Msh => msh::read_msh(path),
        Format::Vtk => vtk::read_vtk(path).map(|(m, _)| m),
        Format::Obj => obj::read_obj(path),
        Format::Ply => ply::read_ply(path),
        Format::Stl => stl::read_stl(path),
        Format::Gltf | Format::Glb => gltf::read_gltf(path),
        f @ (Format::Svg | Format::Png) => Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!("{f} is an output-only format"),
        }),
    }
}

/// Writes a mesh atomically, choosing the format from the extension unless `format` is
/// given. Pictures use [`render::RenderOptions::default`].
pub fn write(path: &Path, mesh: &MeshData, format: Option<Format>) -> Result<(), IoError> {
    write_guarded(path, mesh, format, &[])
}

/// Like [`write()`], but refuses to write onto any of `inputs` (the files the mesh was read
/// from), so an input is never clobbered by mistake.
pub fn write_guarded(
    path: &Path,
    mesh: &MeshData,
    format: Option<Format>,
    inputs: &[&Path],
) -> Result<(), IoError> {
    write_with(path, mesh, format, inputs, WriteOptions::default())
}

/// Choices a writer takes beyond the format.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// Write PLY and STL as text rather than binary (the other formats have one
    /// encoding each, and ignore it).
    pub ascii: bool,
}

/// Like [`write_guarded`], with [`WriteOptions`].
pub fn write_with(
    path: &Path,
    mesh: &MeshData,
    format: Option<Format>,
    inputs: &[&Path],
    options: WriteOptions,
) -> Result<(), IoError> {
    let format = Format::resolve(path, format)?;
    mesh.validate(path)?;
    let bytes = match format {
        Format::Msh => msh::msh_to_string(mesh).into_bytes(),
        Format::Obj => obj::obj_to_string(mesh).into_bytes(),
        Format::Glb => gltf::glb_to_bytes(mesh),
        Format::Gltf => gltf::gltf_embedded_to_string(mesh).into_bytes(),
        Format::Vtk => vtk::vtk_to_string(mesh, &vtk::VtkExtras::default(), true).into_bytes(),
        Format::Ply if options.ascii => ply::ply_to_bytes(mesh, ply::PlyEncoding::Ascii),
        Format::Ply => ply::ply_to_bytes(mesh, ply::PlyEncoding::default()),
        Format::Stl => {
            stl::stl_to_bytes(mesh, stl_encoding(options)).map_err(|msg| IoError::Invalid {
                path: path.to_path_buf(),
                msg,
            })?
        }
        Format::Svg => render::svg_to_string(mesh, &render::RenderOptions::default())
            .map_err(|msg| IoError::Invalid {
                path: path.to_path_buf(),
                msg,
            })?
            .into_bytes(),
        Format::Png => {
            render::png_to_bytes(mesh, &render::RenderOptions::default()).map_err(|msg| {
                IoError::Invalid {
                    path: path.to_path_buf(),
                    msg,
                }
            })?
        }
    };
    write_atomic(path, inputs, |w| w.write_all(&bytes))
}

/// `mesh`, or [`IoError::Empty`] when it has no triangle: every reader ends with this,
/// so a text file or a Git LFS pointer saved under a mesh extension is refused.
pub(crate) fn require_triangles(mesh: MeshData, path: &Path) -> Result<MeshData, IoError> {
    if mesh.triangles.is_empty() {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(mesh)
}

fn stl_encoding(options: WriteOptions) -> stl::StlEncoding {
    if options.ascii {
        stl::StlEncoding::Ascii
    } else {
        stl::StlEncoding::Binary
    }
}

/// 1-based line number of byte offset `pos` in `text`.
pub(crate) fn line_of(text: &[u8], pos: usize) -> usize {
    1 + text
        .get(..pos.min(text.len()))
        .unwrap_or_default()
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// Installs (once) a panic hook that stays silent for panics raised inside the
/// third-party parsers the readers call (`mshio`, `gltf`), and hands every
/// other panic to the previous hook.
///
/// The readers already contain such panics (`catch_unwind`) and answer with a
/// typed [`IoError`]; this only keeps the default hook from printing a panic
/// message first. Programs call it at start-up; the fuzz targets call it so
/// that a contained parser panic is not mistaken for a crash, while a panic
/// anywhere in halfmesh still is.
pub fn silence_contained_parser_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let contained = info.location().is_some_and(|l| {
                let f = l.file();
                f.contains("/mshio-") || f.contains("/gltf-")
            });
            if !contained {
                previous(info);
            }
        }));
    });
}
