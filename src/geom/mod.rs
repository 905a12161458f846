//! Geometry: exact predicates, triangle measures and whole-mesh quality statistics.
//!
//! Every *validity* decision in halfmesh (orientation, inversion, flip convexity,
//! the Delaunay test, triangle intersection) goes through the exact predicates
//! of [`predicates`]; floating-point tolerances appear only in *quality*
//! measures ([`quality`]).

pub mod order;
pub mod predicates;
pub mod quality;
pub mod tri_tri;

pub use order::{hilbert_keys, hilbert_order};
pub use predicates::{incircle, orient2d, orient3d, Orientation};
pub use quality::{angle_at, imr, imr_signed, signed_area, QualityStats, IMR_CAP};
pub use tri_tri::{faces_intersect, triangles_meet};
