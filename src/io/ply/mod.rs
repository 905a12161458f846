//! Stanford PLY: ASCII and binary (both byte orders), read and write.
//!
//! Read: the `vertex` element's `x`, `y`, `z` (any numeric type, kept as f64) and the
//! `face` element's `vertex_indices` (or `vertex_index`) list, of any integer types.
//! Every other property (normals, colours, confidence, intensity, ...) and every other
//! element is skipped. Polygons are triangulated as in OBJ (fanned when strictly convex in
//! their best-fit plane, ear-clipped otherwise). Each element's declared count is checked
//! against the bytes left before anything is allocated by it; a truncated body, an index
//! out of range, a NaN or infinite coordinate, or a malformed row is an error naming the
//! element, the row and, in ASCII, the line. A file without a triangle is
//! [`IoError::Empty`].
//!
//! Write: binary little-endian by default ([`write_ply`] takes a [`PlyEncoding`]),
//! coordinates as `double` so every f64 reads back the same, indices as `uint` lists.
//! Tags and lines are not written (PLY has no standard place for them).
//!
//! The reader is the project's own rather than `ply-rs` or its maintained fork
//! `ply-rs-bw`: both build every row as a map from property name to a value (one heap
//! map per vertex and per face; on `StanfordBunny.ply`, `ply-rs-bw` 4.0.1 built for
//! release took 0.34–1.2 s where this reader, unoptimised, took 0.025–0.07 s on the
//! same busy machine), the fork needs Rust 1.87 where this crate supports 1.85, and
//! `ply-rs` (last released in 2020) reports errors as bare `io::Error` strings without
//! the element or row.

mod body;
mod header;
mod source;
mod write;

pub use write::{ply_to_bytes, write_ply};

use super::triangulate::triangulate;
use super::{read_bytes, require_triangles, IoError, MeshData};
use body::{read_body, roles};
use header::parse_header;
use source::{Ascii, Binary};
use std::path::Path;

/// How a PLY body is encoded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Text, one row per line.
    Ascii,
    /// Packed binary, least significant byte first (the common one).
    #[default]
    BinaryLittleEndian,
    /// Packed binary, most significant byte first.
    BinaryBigEndian,
}

/// Reads a PLY file.
pub fn read_ply(path: &Path) -> Result<MeshData, IoError> {
    let bytes = read_bytes(path)?;
    parse(&bytes, path)
}

/// Parses PLY from memory; `name` is used in error messages.
pub fn read_ply_bytes(bytes: &[u8], name: &str) -> Result<MeshData, IoError> {
    parse(bytes, Path::new(name))
}

fn parse(bytes: &[u8], path: &Path) -> Result<MeshData, IoError> {
    let bytes = crate::io::text::without_bom(bytes);
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    let h = parse_header(bytes, path)?;
    let roles = roles(&h, path)?;
    let body = match h.encoding {
        PlyEncoding::Ascii => {
            let mut src = Ascii::new(bytes, h.body_start, h.body_line);
            read_body(&mut src, &h, &roles, path)?
        }
        enc => {
            let mut src = Binary {
                bytes,
                pos: h.body_start,
                big_endian: enc == PlyEncoding::BinaryBigEndian,
            };
            read_body(&mut src, &h, &roles, path)?
        }
    };
    let mut mesh = MeshData {
        positions: body.positions,
        ..MeshData::default()
    };
    mesh.triangles.reserve(body.faces.len());
    let mut pts = Vec::new();
    for (row, f) in body.faces.iter().enumerate() {
        let v = &body.corners[f.start..f.start + f.len];
        if let &[a, b, c] = v {
            mesh.triangles.push([a, b, c]);
            continue;
        }
        pts.clear();
        pts.extend(v.iter().map(|&k| mesh.positions[k as usize]));
        let tris = triangulate(&pts).map_err(|m| {
            let msg = format!("face {row} of {} vertices: {m}", v.len());
            if f.line > 0 {
                IoError::Parse {
                    path: path.to_path_buf(),
                    line: f.line,
                    msg,
                }
            } else {
                IoError::Format {
                    path: path.to_path_buf(),
                    msg,
                }
            }
        })?;
        mesh.triangles.extend(tris.iter().map(|t| t.map(|k| v[k])));
    }
    mesh.triangle_tags = vec![0; mesh.triangles.len()];
    require_triangles(mesh, path)
}

#[cfg(test)]
mod tests;
