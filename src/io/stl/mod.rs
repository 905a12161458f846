//! STL (stereolithography): ASCII and binary, read and write.
//!
//! STL stores every triangle with its own three corners. The reader welds corners whose
//! coordinates are bit-for-bit equal into one vertex (numbered in order of first
//! appearance), so an STL written from an indexed mesh reads back indexed; nothing
//! merely close is merged, which is repair's decision. Facet normals and the binary
//! attribute words are ignored.
//!
//! A file is binary when its size is exactly the 84-byte header plus 50 bytes per
//! declared triangle, ASCII when it starts with `solid` and holds no NUL byte near the
//! start (binary exporters also write `solid` into the header, but their count field
//! holds NULs), and binary otherwise: then a size that disagrees with the count is
//! [`IoError::SizeMismatch`] (whole triangles missing or extra) or
//! [`IoError::Truncated`] (cut inside a triangle). ASCII errors name the line; a NaN or
//! infinite coordinate is [`IoError::NonFinite`] numbering the corner (3 × triangle +
//! corner, as STL has no shared vertices). A file without a triangle is
//! [`IoError::Empty`].
//!
//! Write: binary by default ([`write_stl`] takes an [`StlEncoding`]) with f32
//! coordinates and the unit normal of each triangle; ASCII writes f64 coordinates in
//! shortest round-trip form. Tags and lines are not written.
//!
//! The reader is the project's own rather than `stl_io`: `stl_io` reports every
//! problem as a bare `io::Error` (no line, no triangle), accepts a binary file whose
//! size disagrees with its count (trailing bytes are ignored), and reads ASCII
//! coordinates as f32, so an ASCII file written from f64 data would not read back the
//! same. The format is small enough that reading it in place is shorter than adapting
//! its errors.

mod ascii;
mod binary;
mod write;

pub use write::{stl_to_bytes, write_stl};

use super::{read_bytes, require_triangles, IoError, MeshData};
use std::collections::HashMap;
use std::path::Path;

/// How an STL file is encoded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum StlEncoding {
    /// Text (`solid` ... `endsolid`).
    Ascii,
    /// The 80-byte header, a triangle count and 50 bytes per triangle (the common one).
    #[default]
    Binary,
}

/// Reads an STL file (ASCII or binary, told apart by content).
pub fn read_stl(path: &Path) -> Result<MeshData, IoError> {
    let bytes = read_bytes(path)?;
    parse(&bytes, path)
}

/// Parses STL from memory; `name` is used in error messages.
pub fn read_stl_bytes(bytes: &[u8], name: &str) -> Result<MeshData, IoError> {
    parse(bytes, Path::new(name))
}

/// The encoding of an STL file, from its content.
pub fn detect_encoding(bytes: &[u8]) -> StlEncoding {
    if binary::size_matches_count(bytes) {
        return StlEncoding::Binary;
    }
    let text = crate::io::text::without_bom(bytes).trim_ascii_start();
    let head = &bytes[..bytes.len().min(1024)];
    let solid = text
        .strip_prefix(b"solid")
        .is_some_and(|rest| rest.first().is_none_or(|b| b.is_ascii_whitespace()));
    if solid && !head.contains(&0) {
        StlEncoding::Ascii
    } else {
        StlEncoding::Binary
    }
}

fn parse(bytes: &[u8], path: &Path) -> Result<MeshData, IoError> {
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let mut weld = Weld::default();
    match detect_encoding(bytes) {
        StlEncoding::Ascii => ascii::read(crate::io::text::without_bom(bytes), path, &mut weld)?,
        StlEncoding::Binary => binary::read(bytes, path, &mut weld)?,
    }
    let mesh = MeshData {
        triangle_tags: vec![0; weld.triangles.len()],
        positions: weld.positions,
        triangles: weld.triangles,
        ..MeshData::default()
    };
    require_triangles(mesh, path)
}

/// Corners in, indexed triangles out: bit-equal positions become one vertex.
#[derive(Default)]
pub(crate) struct Weld {
    index: HashMap<[u64; 3], u32>,
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Weld {
    /// Room for `n` more triangles (a count the file size has already confirmed).
    pub(crate) fn reserve(&mut self, n: usize) {
        self.triangles.reserve(n);
        // Closed meshes have about half as many vertices as triangles.
        self.positions.reserve(n / 2 + 3);
        self.index.reserve(n / 2 + 3);
    }

    /// Adds a triangle by its corners, which the caller has checked are finite.
    pub(crate) fn push(&mut self, corners: [[f64; 3]; 3]) {
        let t = corners.map(|p| {
            let next = self.positions.len() as u32;
            let k = *self.index.entry(p.map(f64::to_bits)).or_insert(next);
            if k == next {
                self.positions.push(p);
            }
            k
        });
        self.triangles.push(t);
    }

    /// Triangles added so far.
    pub(crate) fn len(&self) -> usize {
        self.triangles.len()
    }
}

#[cfg(test)]
mod tests;
