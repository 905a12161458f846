//! Topology-adaptive planar mesh deformation on halfmesh.
//!
//! The boundary of a planar triangle mesh is moved and the interior follows
//! in four steps (Kim, McLaurin and Shontz):
//!
//! 1. [`femwarp`]: anisotropic FEMWARP, a linear elliptic solve on the
//!    initial mesh that carries the boundary motion into the interior;
//! 2. [`untangle`]: removal of inverted triangles (untangle-beta and TMP
//!    shape objectives);
//! 3. [`swap`]: Delaunay edge swaps;
//! 4. [`smooth`]: inverse-mean-ratio smoothing.
//!
//! [`pipeline::deform`] runs them and returns a [`report::Report`] with the
//! quality after every step. Numeric kernels work on flat arrays
//! (`&[[f64; 2]]` positions, `&[[u32; 3]]` counter-clockwise triangles);
//! every validity decision uses the exact `orient2d` predicate.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// Small fixed-size matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod adapt;
pub mod bench;
pub mod demo;
pub mod femwarp;
pub mod frames;
pub mod kernels;
pub mod motion;
pub mod nlcg;
mod ordering;
pub mod output;
pub mod path;
pub mod pipeline;
pub mod report;
pub mod sizing;
pub mod smooth;
pub mod swap;
pub mod topology;
pub mod untangle;

pub use pipeline::{deform, DeformError, Deformed, Optimizer, Options};
pub use report::Report;
