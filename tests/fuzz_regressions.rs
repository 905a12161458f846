//! Inputs the fuzzers found, kept as regression tests.

use halfmesh::io::{msh::read_msh_bytes, IoError};

#[test]
fn binary_msh_that_overflows_inside_mshio_is_a_format_error() {
    // mshio subtracts past zero on this file; the reader contains that and
    // answers with a typed error naming the file.
    let bytes = include_bytes!("data/fuzz/mshio_sub_overflow.msh");
    match read_msh_bytes(bytes, "mshio_sub_overflow.msh") {
        Err(IoError::Format { path, msg }) => {
            assert!(path.ends_with("mshio_sub_overflow.msh"));
            assert!(msg.contains("binary MSH"), "{msg}");
        }
        other => panic!("expected a format error, got {other:?}"),
    }
}
