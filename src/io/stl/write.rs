//! The STL writers: binary (f32) and ASCII (shortest round-trip f64).

use super::{binary, StlEncoding};
use crate::io::text::fmt_point;
use crate::io::{write_atomic, IoError, MeshData};
use std::path::Path;

/// The unit normal of triangle `p` by the right-hand rule, or zero when it has no area.
pub(crate) fn unit_normal(p: [[f64; 3]; 3]) -> [f64; 3] {
    let (a, b, c) = (p[0], p[1], p[2]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        n.map(|x| x / len)
    } else {
        [0.0; 3]
    }
}

/// The STL file of `mesh` in `encoding`; binary fails when a coordinate does not fit in
/// an f32.
pub fn stl_to_bytes(mesh: &MeshData, encoding: StlEncoding) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    match encoding {
        StlEncoding::Binary => binary::write(mesh, &mut out)?,
        StlEncoding::Ascii => {
            let mut s = String::with_capacity(24 + mesh.triangles.len() * 200);
            s.push_str("solid halfmesh\n");
            for t in &mesh.triangles {
                let p = t.map(|v| mesh.positions[v as usize]);
                put_xyz(&mut s, "facet normal", unit_normal(p));
                s.push_str(" outer loop\n");
                for q in p {
                    put_xyz(&mut s, "  vertex", q);
                }
                s.push_str(" endloop\nendfacet\n");
            }
            s.push_str("endsolid halfmesh\n");
            out = s.into_bytes();
        }
    }
    Ok(out)
}

/// One ASCII line: `key x y z`.
fn put_xyz(s: &mut String, key: &str, q: [f64; 3]) {
    s.push_str(key);
    s.push(' ');
    fmt_point(s, &q);
}

/// Writes `mesh` as STL in `encoding`, atomically, refusing to overwrite any of `inputs`.
pub fn write_stl(
    path: &Path,
    mesh: &MeshData,
    encoding: StlEncoding,
    inputs: &[&Path],
) -> Result<(), IoError> {
    mesh.validate(path)?;
    let bytes = stl_to_bytes(mesh, encoding).map_err(|msg| IoError::Invalid {
        path: path.to_path_buf(),
        msg,
    })?;
    write_atomic(path, inputs, |w| w.write_all(&bytes))
}
