//! halfmesh: half-edge triangle meshes you can trust.
//!
//! * [`mesh`]: the half-edge structure ([`Mesh2`] planar, [`Mesh3`] surface)
//!   with stable generational handles, navigation, validated local edits
//!   ([`Mesh::flip`], [`Mesh::split`], [`Mesh::collapse`], each with a
//!   `can_*` dry run and a typed error), typed user attributes per vertex,
//!   edge and face that follow those edits ([`mesh::attrs`]: interpolated or
//!   inherited) and the invariant checker ([`Mesh::check`]).
//! * [`geom`]: exact predicates (every validity decision) and the
//!   inverse-mean-ratio quality (tolerances only here).
//! * [`improve`]: constrained Delaunay edge flipping.
//! * [`repair`]: from a triangle soup to a valid mesh, reporting every change.
//! * [`io`]: OBJ, glTF/GLB, Gmsh MSH 4.1, VTK, SVG and PNG.
//! * [`csr`]: compressed rows, e.g. the corners of indexed triangles by vertex.
//!
//! Numeric work runs on flat arrays: [`Mesh::to_indexed`] exports positions
//! and faces with the handle of every row, so results can be written back
//! with [`Mesh::set_position`].
//!
//! ```
//! use halfmesh::{geom::QualityStats, improve::delaunay::make_delaunay, FlipError, Mesh2};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let positions = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.4]];
//! let faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
//! let mut mesh = Mesh2::from_indexed(&positions, &faces)?; // typed error on bad input
//! mesh.check()?; // every invariant, exact orientation
//! let e = mesh.edges().find(|&e| mesh.is_boundary_edge(e)).unwrap();
//! assert_eq!(mesh.flip(e), Err(FlipError::Boundary)); // refused, mesh unchanged
//! let inner = mesh.edges().find(|&e| !mesh.is_boundary_edge(e)).unwrap();
//! let v = mesh.split(inner, None)?; // at the midpoint
//! mesh.collapse(mesh.vertex_halfedge(v).unwrap(), None)?; // and back
//! make_delaunay(&mut mesh); // exact in-circle, boundary kept
//! mesh.check()?;
//! let ix = mesh.to_indexed(); // flat arrays for numerics
//! let q = QualityStats::of(&ix.positions, &ix.faces);
//! assert_eq!(q.inverted, 0);
//! # Ok(())
//! # }
//! ```
// No unsafe code except the two unchecked reads of the vertex circulators
// (src/mesh/iter.rs: measured, and sound by a checked invariant).
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod csr;
pub mod geom;
pub mod improve;
pub mod io;
pub mod mesh;
pub mod repair;

pub use mesh::{
    BuildError, CollapseError, EdgeId, FaceId, FlipError, HalfedgeId, Indexed, InvariantError,
    Mesh, Mesh2, Mesh3, Point, SplitError, VertexId,
};
