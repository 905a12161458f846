//! Topology-adaptive planar mesh deformation on halfmesh.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod demo;
pub mod output;
