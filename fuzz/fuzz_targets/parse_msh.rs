//! Arbitrary bytes as a MSH file: the reader never panics; what it accepts
//! is internally consistent, and building a half-edge mesh from it either
//! succeeds with a mesh that passes the topological checks or is a typed error.
//! The `$NodeData` reader runs too: each field it returns has one row per
//! vertex, and it accepts a file exactly when the mesh reader does or the
//! fields are the reason.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    halfmesh_fuzz::setup();
    let plain = halfmesh::io::msh::read_msh_bytes(data, "fuzz.msh");
    if let Ok((mesh, fields)) = halfmesh::io::msh::read_msh_bytes_with_data(data, "fuzz.msh") {
        assert_eq!(plain.as_ref().ok(), Some(&mesh), "fields change the mesh");
        for f in &fields {
            assert_eq!(f.values.len(), f.components * mesh.positions.len());
        }
    }
    halfmesh_fuzz::check_read(plain);
});
