//! Arbitrary bytes as a GLTF file: the reader never panics; what it accepts
//! is internally consistent, and building a half-edge mesh from it either
//! succeeds with a mesh that passes the topological checks or is a typed error.
#![no_main]

use halfmesh::io::convert::{to_mesh, AnyMesh};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // Panics inside the third-party parsers are contained by the readers
    // (typed errors); every other panic is still a crash.
    halfmesh::io::silence_contained_parser_panics();
    let Ok(mesh) = halfmesh::io::gltf::read_gltf_bytes(data, "fuzz.glb") else {
        return;
    };
    mesh.validate(Path::new("fuzz"))
        .expect("a mesh the reader accepts is consistent");
    match to_mesh(&mesh) {
        Ok(AnyMesh::Planar(m)) => m.check_topology().expect("built mesh is valid"),
        Ok(AnyMesh::Surface(m)) => m.check_topology().expect("built mesh is valid"),
        Err(_) => {}
    }
});
