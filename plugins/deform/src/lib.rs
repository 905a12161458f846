//! Topology-adaptive planar mesh deformation on halfmesh.
#![forbid(unsafe_code)]
