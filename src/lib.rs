//! halfmesh: half-edge triangle meshes.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod geom;
pub mod io;
