//! What every parser target asserts about a reader's answer.

use halfmesh::io::convert::{to_mesh, AnyMesh};
use halfmesh::io::{IoError, MeshData};
use std::path::Path;

/// Call first in every parser target: panics inside the third-party parsers
/// are contained by the readers (typed errors) and stay silent; every other
/// panic is still a crash.
pub fn setup() {
    halfmesh::io::silence_contained_parser_panics();
}

/// A reader's answer to arbitrary bytes: an error is fine; an accepted mesh
/// must be internally consistent, and building a half-edge mesh from it
/// either succeeds with a mesh that passes the topological checks or is a
/// typed error.
pub fn check_read(read: Result<MeshData, IoError>) {
    let Ok(mesh) = read else {
        return;
    };
    mesh.validate(Path::new("fuzz"))
        .expect("a mesh the reader accepts is consistent");
    match to_mesh(&mesh) {
        Ok(AnyMesh::Planar(m)) => m.check_topology().expect("built mesh is valid"),
        Ok(AnyMesh::Surface(m)) => m.check_topology().expect("built mesh is valid"),
        Err(_) => {}
    }
}
