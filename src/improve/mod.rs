//! Mesh improvement algorithms built on the validated local edits.

pub mod delaunay;
