//! Binary STL: an 80-byte header, a little-endian u32 triangle count, then per triangle
//! 12 f32 (normal, three corners) and a 16-bit attribute word.

use super::Weld;
use crate::io::{IoError, MeshData};
use std::path::Path;

pub(crate) const HEADER: usize = 84;
pub(crate) const TRIANGLE: usize = 50;

fn declared(bytes: &[u8]) -> Option<u64> {
    let c: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u64::from(u32::from_le_bytes(c)))
}

/// True when the file is exactly as long as its header's count says.
pub(crate) fn size_matches_count(bytes: &[u8]) -> bool {
    declared(bytes).is_some_and(|n| HEADER as u64 + TRIANGLE as u64 * n == bytes.len() as u64)
}

/// Reads the triangles of a binary STL into `weld`.
pub(crate) fn read(bytes: &[u8], path: &Path, weld: &mut Weld) -> Result<(), IoError> {
    let size = bytes.len() as u64;
    let Some(n) = declared(bytes) else {
        return Err(IoError::Truncated {
            path: path.to_path_buf(),
            what: format!(
                "a binary STL starts with an {HEADER}-byte header, the file has {size} bytes \
                 (an ASCII STL starts with `solid`)"
            ),
        });
    };
    let body = size - HEADER as u64;
    let whole = body / TRIANGLE as u64;
    if whole != n || body % TRIANGLE as u64 != 0 {
        if whole < n && body % TRIANGLE as u64 != 0 {
            return Err(IoError::Truncated {
                path: path.to_path_buf(),
                what: format!("triangle {whole} of {n}: the file ends at byte {size}"),
            });
        }
        return Err(IoError::SizeMismatch {
            path: path.to_path_buf(),
            what: "the binary STL header".into(),
            declared: n,
            size,
            holds: whole,
        });
    }
    weld.reserve(n as usize);
    for (t, rec) in bytes[HEADER..].chunks_exact(TRIANGLE).enumerate() {
        let f = |k: usize| {
            let b = [rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]];
            f64::from(f32::from_le_bytes(b))
        };
        let corners = [0, 1, 2].map(|c| [f(3 + 3 * c), f(4 + 3 * c), f(5 + 3 * c)]);
        if let Some(c) = corners
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(IoError::NonFinite {
                path: path.to_path_buf(),
                vertex: 3 * t + c,
                line: None,
            });
        }
        weld.push(corners);
    }
    Ok(())
}

/// Appends the binary STL of `mesh`; fails when a coordinate does not fit in an f32.
pub(crate) fn write(mesh: &MeshData, out: &mut Vec<u8>) -> Result<(), String> {
    let mut header = [b' '; 80];
    let tag = b"halfmesh binary STL";
    header[..tag.len()].copy_from_slice(tag);
    let n = u32::try_from(mesh.triangles.len())
        .map_err(|_| "more triangles than a binary STL can count".to_string())?;
    out.reserve(HEADER + TRIANGLE * mesh.triangles.len());
    out.extend_from_slice(&header);
    out.extend_from_slice(&n.to_le_bytes());
    for (i, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|v| mesh.positions[v as usize]);
        let mut put = |x: f64| -> Result<(), String> {
            let y = x as f32;
            if !y.is_finite() {
                return Err(format!(
                    "triangle {i}: coordinate {x} does not fit in a binary STL's f32 \
                     (write ASCII STL instead)"
                ));
            }
            out.extend_from_slice(&y.to_le_bytes());
            Ok(())
        };
        for c in super::write::unit_normal(p) {
            put(c)?;
        }
        for c in p.iter().flatten() {
            put(*c)?;
        }
        out.extend_from_slice(&[0, 0]);
    }
    Ok(())
}
