//! halfmesh: half-edge triangle meshes.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod geom;
pub mod improve;
pub mod io;
pub mod mesh;
pub mod repair;

pub use mesh::{
    BuildError, CollapseError, EdgeId, FaceId, FlipError, HalfedgeId, Indexed, InvariantError,
    Mesh, Mesh2, Mesh3, Point, SplitError, VertexId,
};
