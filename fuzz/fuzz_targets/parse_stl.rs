//! Arbitrary bytes as a STL file: the reader never panics; what it accepts
//! is internally consistent, and building a half-edge mesh from it either
//! succeeds with a mesh that passes the topological checks or is a typed error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    halfmesh_fuzz::setup();
    halfmesh_fuzz::check_read(halfmesh::io::stl::read_stl_bytes(data, "fuzz.stl"));
});
