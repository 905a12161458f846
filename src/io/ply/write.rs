//! The PLY writer: `double` coordinates, `uint` index lists, in any of the encodings.

use super::PlyEncoding;
use crate::io::text::fmt_point;
use crate::io::{write_atomic, IoError, MeshData};
use std::fmt::Write as _;
use std::path::Path;

/// The PLY file of `mesh` (positions and triangles) in `encoding`.
pub fn ply_to_bytes(mesh: &MeshData, encoding: PlyEncoding) -> Vec<u8> {
    let name = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut head = String::new();
    let _ = write!(
        head,
        "ply\nformat {name} 1.0\ncomment halfmesh\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list uchar uint vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    if encoding == PlyEncoding::Ascii {
        let mut s = head;
        s.reserve(mesh.positions.len() * 48 + mesh.triangles.len() * 24);
        for p in &mesh.positions {
            fmt_point(&mut s, p);
        }
        for t in &mesh.triangles {
            let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
        }
        return s.into_bytes();
    }
    let big = encoding == PlyEncoding::BinaryBigEndian;
    let mut out = head.into_bytes();
    out.reserve(mesh.positions.len() * 24 + mesh.triangles.len() * 13);
    for p in &mesh.positions {
        for c in p {
            out.extend_from_slice(&if big {
                c.to_be_bytes()
            } else {
                c.to_le_bytes()
            });
        }
    }
    for t in &mesh.triangles {
        out.push(3);
        for i in t {
            out.extend_from_slice(&if big {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
    }
    out
}

/// Writes `mesh` as PLY in `encoding`, atomically, refusing to overwrite any of `inputs`.
pub fn write_ply(
    path: &Path,
    mesh: &MeshData,
    encoding: PlyEncoding,
    inputs: &[&Path],
) -> Result<(), IoError> {
    mesh.validate(path)?;
    let bytes = ply_to_bytes(mesh, encoding);
    write_atomic(path, inputs, |w| w.write_all(&bytes))
}
