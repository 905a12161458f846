//! Repair: from a triangle soup (or any indexed triangle list) to arrays that
//! [`Mesh::from_indexed`](crate::Mesh::from_indexed) accepts.
//!
//! Everything here works on flat indexed arrays (`&[[f64; 3]]` positions,
//! `&[[u32; 3]]` triangles) and never on the half-edge structure, so a broken
//! input can be repaired before any mesh exists. The steps, in the order
//! [`repair`] runs them:
//!
//! 1. [`weld`]: merge vertices closer than a tolerance (spatial hash, linear time);
//! 2. [`degenerate`]: drop faces repeating a vertex or of exactly zero area;
//! 3. [`duplicate`]: drop faces with the vertex set of an earlier face;
//! 4. [`nonmanifold`]: remove faces so that no edge has three or more;
//! 5. [`orient`]: make neighbours agree, closed components face outward,
//!    planar meshes counter-clockwise;
//! 6. [`bowtie`]: give every separate fan around a vertex its own copy (when
//!    filling holes, first remove the faces of its smaller fans instead, so
//!    the holes that touch there merge and are filled as one);
//! 7. optionally [`sliver`]: collapse zero-area faces with the mesh's validated
//!    collapse (instead of step 2 deleting them);
//! 8. optionally [`holes`]: fill the boundary loops (Liepa's method);
//! 9. optionally [`untangle`]: delete the faces of self-intersections
//!    ([`intersect`]) and fill again, for a few rounds;
//! 10. [`compact`]: drop unreferenced vertices.
//!
//! Face removals come first because each can only simplify what the later
//! steps see; orientation runs after the non-manifold edges are gone (it needs
//! at most two faces per edge), and the bowtie split after orientation because
//! removing faces of a non-orientable strip can create new bowties. Compaction
//! is last so that it also drops vertices that lost their faces on the way.
//!
//! Nothing is dropped silently: every removed face is listed in
//! [`Repaired::removed`] with the reason, and every step's changes are counted
//! in the [`RepairReport`].
//!
//! ```
//! use halfmesh::repair::{repair, RepairOptions};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A unit square as a soup of two triangles, the second one clockwise.
//! let p = [
//!     [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0],
//!     [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0],
//! ];
//! let t = [[0, 1, 2], [3, 4, 5]];
//! let r = repair(&p, &t, &RepairOptions::default())?;
//! assert_eq!((r.positions.len(), r.triangles.len()), (4, 2));
//! assert_eq!(r.report.orientation.flipped.count, 1); // planar: made counter-clockwise
//! let mesh = halfmesh::Mesh3::from_indexed(&r.positions, &r.triangles)?;
//! assert_eq!(mesh.n_faces(), 2);
//! println!("{}", r.report); // or r.report.to_json()
//! # Ok(())
//! # }
//! ```

use serde::Serialize;
use std::fmt;
use thiserror::Error;

pub mod bowtie;
pub mod compact;
pub mod degenerate;
pub mod duplicate;
mod hash;
pub mod holes;
pub mod intersect;
mod mesh_tables;
pub mod nonmanifold;
pub mod orient;
pub mod sliver;
pub mod untangle;
pub mod validate;
pub mod weld;

pub use holes::{fill_holes, HoleOptions, HoleReport};
pub use intersect::self_intersections;
use mesh_tables::{neighbours, Incidence};
pub use nonmanifold::EdgeReport;
pub use orient::{NonOrientablePolicy, OrientReport};
pub use sliver::SliverReport;
pub use untangle::{remove_self_intersections, UntangleReport};
pub use validate::{validate, Defect};
pub use weld::WeldTolerance;

/// How many element ids a [`StepReport`] lists (the first ones found).
pub const FIRST_IDS: usize = 10;

/// What went wrong: input that repair cannot turn into a mesh.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RepairError {
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is {value}, not a finite number")]
    NonFinite {
        /// Input vertex index.
        vertex: usize,
        /// `'x'`, `'y'` or `'z'`.
        axis: char,
        /// The offending value.
        value: f64,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face}: vertex index {index} is out of range (there are {n_vertices} vertices)")]
    IndexOutOfRange {
        /// Input face index.
        face: usize,
        /// The offending vertex index.
        index: u32,
        /// Number of input vertices.
        n_vertices: usize,
    },
    /// More elements than 32-bit indices can address.
    #[error("{count} {what} exceed the 32-bit index range")]
    TooMany {
        /// `"vertices"` or `"faces"`.
        what: &'static str,
        /// How many were given.
        count: usize,
    },
    /// The weld tolerance is negative, NaN or infinite.
    #[error("weld tolerance {0} is not a finite non-negative number")]
    InvalidTolerance(f64),
    /// A component is not orientable and [`NonOrientablePolicy::Error`] was asked for.
    #[error(
        "faces {face} and {neighbour} cannot be oriented consistently: their component is \
         non-orientable (like a Möbius strip)"
    )]
    NonOrientable {
        /// Input index of a face whose orientation conflicts.
        face: u32,
        /// Input index of the neighbour it conflicts with.
        neighbour: u32,
    },
    /// The mesh builder rejected the repaired arrays (a defect of repair itself).
    #[error("the repaired mesh was rejected by the builder: {0}")]
    Build(crate::BuildError),
    /// Per-face tags whose count does not match the faces.
    #[error("{got} face tags given for {expected} faces")]
    TagCount {
        /// Number of input faces.
        expected: usize,
        /// Number of tags given.
        got: usize,
    },
}

/// Why a face was removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RemovalReason {
    /// After welding, the face uses one vertex twice.
    RepeatedVertex,
    /// The three corners are exactly collinear (zero area).
    ZeroArea,
    /// The same vertex set as an earlier face (in either orientation).
    Duplicate {
        /// Input index of the earlier face that was kept.
        of: u32,
    },
    /// Removed so that an edge is shared by at most two faces.
    NonManifoldEdge {
        /// The edge, as input vertex indices (smaller first).
        edge: [u32; 2],
    },
    /// Removed to cut a non-orientable component open.
    NonOrientable,
    /// A zero-area face removed by collapsing one of its edges.
    ZeroAreaCollapsed,
    /// The neighbour across the edge collapsed to remove a zero-area face.
    CollapsedNeighbour,
    /// Part of a smaller fan at a bowtie vertex, removed so that hole filling
    /// can close the merged hole.
    BowtieFan {
        /// The bowtie vertex (input index; `u32::MAX` for a fill vertex).
        vertex: u32,
    },
    /// Intersected another face (or lay next to one that did) and was
    /// removed so that the hole could be filled again.
    SelfIntersection,
}

/// One face that repair removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct RemovedFace {
    /// Index of the face in the input triangles.
    pub face: u32,
    /// Why it was removed.
    pub reason: RemovalReason,
}

/// What one step changed: how many elements, and the ids of the first few.
///
/// Ids are always *input* indices (input faces, input vertices), so they can
/// be looked up in the file the data came from.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct StepReport {
    /// Number of elements changed.
    pub count: usize,
    /// Input ids of the first [`FIRST_IDS`] of them, in the order found.
    pub first: Vec<u32>,
}

impl StepReport {
    /// Counts one more element, remembering its id if it is among the first.
    pub fn push(&mut self, id: u32) {
        self.count += 1;
        if self.first.len() < FIRST_IDS {
            self.first.push(id);
        }
    }

    /// True when the step changed nothing.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Adds the elements of `other` (its first ids while there is room).
    pub fn absorb(&mut self, other: &StepReport) {
        let room = FIRST_IDS.saturating_sub(self.first.len());
        self.first.extend(other.first.iter().take(room));
        self.count += other.count;
    }
}

/// Everything repair changed, step by step.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RepairReport {
    /// Input vertex count.
    pub input_vertices: usize,
    /// Input face count.
    pub input_faces: usize,
    /// Output vertex count.
    pub output_vertices: usize,
    /// Output face count.
    pub output_faces: usize,
    /// Absolute weld tolerance used (0 = exact equality).
    pub weld_tolerance: f64,
    /// Vertices merged into an earlier vertex (ids: the merged input vertices).
    pub welded: StepReport,
    /// Faces removed for using a vertex twice after welding.
    pub repeated_vertex: StepReport,
    /// Faces removed for exactly zero area.
    pub zero_area: StepReport,
    /// Faces removed as duplicates of an earlier face.
    pub duplicate: StepReport,
    /// Edges that had three or more faces (as input vertex pairs).
    pub non_manifold_edges: EdgeReport,
    /// Faces removed to make those edges manifold.
    pub non_manifold_faces: StepReport,
    /// Orientation: faces flipped, faces removed, components.
    pub orientation: OrientReport,
    /// Vertices split because several separate fans met there (ids: input vertices).
    pub bowtie_vertices: StepReport,
    /// Vertex copies created by those splits.
    pub bowtie_copies: usize,
    /// Vertices removed because no face uses them (ids: input vertices).
    pub unreferenced: StepReport,
    /// Zero-area faces collapsed (only with [`RepairOptions::collapse_slivers`]).
    pub slivers: Option<SliverReport>,
    /// Faces of smaller fans removed at bowties so that the holes merge
    /// (only when filling holes; ids: input faces).
    pub bowtie_fan_faces: StepReport,
    /// Every boundary loop and what was done with it (only with
    /// [`RepairOptions::fill_holes`]).
    pub holes: Option<HoleReport>,
    /// Self-intersections removed (only with
    /// [`RepairOptions::remove_self_intersections`]).
    pub self_intersections: Option<UntangleReport>,
}

impl RepairReport {
    /// Total number of faces removed by all steps.
    pub fn faces_removed(&self) -> usize {
        self.repeated_vertex.count
            + self.zero_area.count
            + self.duplicate.count
            + self.non_manifold_faces.count
            + self.orientation.non_orientable_removed.count
            + self
                .slivers
                .as_ref()
                .map_or(0, |s| s.collapsed.count + s.neighbours_removed.count)
            + self.bowtie_fan_faces.count
            + self
                .self_intersections
                .as_ref()
                .map_or(0, |s| s.removed.count)
    }

    /// True when repair changed nothing at all.
    pub fn is_clean(&self) -> bool {
        self.faces_removed() == 0
            && self.welded.is_empty()
            && self.orientation.flipped.is_empty()
            && self.bowtie_vertices.is_empty()
            && self.unreferenced.is_empty()
            && self
                .slivers
                .as_ref()
                .is_none_or(|s| s.collapsed.is_empty() && s.kept.is_empty())
            && self.holes.as_ref().is_none_or(|h| h.filled == 0)
            && self
                .self_intersections
                .as_ref()
                .is_none_or(|s| s.pairs_before == 0)
    }

    /// The report as pretty-printed JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers, strings and vectors cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

fn ids(s: &StepReport) -> String {
    if s.first.is_empty() {
        return String::new();
    }
    let list: Vec<String> = s.first.iter().map(|i| i.to_string()).collect();
    let more = if s.count > s.first.len() { ", …" } else { "" };
    format!(" [{}{}]", list.join(", "), more)
}

impl fmt::Display for RepairReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "repair: {} vertices, {} faces -> {} vertices, {} faces",
            self.input_vertices, self.input_faces, self.output_vertices, self.output_faces
        )?;
        let tol = if self.weld_tolerance == 0.0 {
            "exact".to_string()
        } else {
            format!("tolerance {:e}", self.weld_tolerance)
        };
        let o = &self.orientation;
        let lines: [(&str, &StepReport); 8] = [
            ("vertices welded", &self.welded),
            (
                "faces with a repeated vertex removed",
                &self.repeated_vertex,
            ),
            ("zero-area faces removed", &self.zero_area),
            ("duplicate faces removed", &self.duplicate),
            (
                "faces removed at non-manifold edges",
                &self.non_manifold_faces,
            ),
            (
                "faces removed from non-orientable components",
                &o.non_orientable_removed,
            ),
            ("faces flipped", &o.flipped),
            ("bowtie vertices split", &self.bowtie_vertices),
        ];
        for (i, (what, s)) in lines.iter().enumerate() {
            if i == 0 {
                writeln!(f, "  {:>8}  {what} ({tol}){}", s.count, ids(s))?;
            } else {
                writeln!(f, "  {:>8}  {what}{}", s.count, ids(s))?;
            }
        }
        writeln!(
            f,
            "  {:>8}  vertex copies made at bowties",
            self.bowtie_copies
        )?;
        if let Some(s) = &self.slivers {
            let lines = [
                ("zero-area faces collapsed", &s.collapsed),
                (
                    "neighbours removed by those collapses",
                    &s.neighbours_removed,
                ),
                ("vertices merged by those collapses", &s.vertices_merged),
                ("zero-area faces kept (every collapse refused)", &s.kept),
            ];
            for (what, s) in lines {
                writeln!(f, "  {:>8}  {what}{}", s.count, ids(s))?;
            }
        }
        if self.holes.is_some() {
            writeln!(
                f,
                "  {:>8}  faces of smaller bowtie fans removed{}",
                self.bowtie_fan_faces.count,
                ids(&self.bowtie_fan_faces)
            )?;
        }
        writeln!(
            f,
            "  {:>8}  unreferenced vertices removed{}",
            self.unreferenced.count,
            ids(&self.unreferenced)
        )?;
        if let Some(h) = &self.holes {
            writeln!(f, "  {h}")?;
        }
        if let Some(s) = &self.self_intersections {
            writeln!(
                f,
                "  self-intersections: {} pairs before, {} after, {} rounds, {} input faces removed",
                s.pairs_before,
                s.pairs_after,
                s.rounds.len(),
                s.removed.count
            )?;
            for (i, r) in s.rounds.iter().enumerate() {
                writeln!(
                    f,
                    "    round {}: {} pairs, {} faces removed, {} holes refilled, {} left open",
                    i + 1,
                    r.pairs,
                    r.faces_removed,
                    r.holes_filled,
                    r.holes_left_open
                )?;
            }
        }
        write!(
            f,
            "  components: {} ({} closed, {} reversed to face outward{})",
            o.components,
            o.closed_components,
            o.reversed_components,
            if o.planar {
                ", planar: counter-clockwise"
            } else {
                ""
            }
        )
    }
}

/// Options of [`repair`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepairOptions {
    /// Weld tolerance (default: exact equality).
    pub weld: WeldTolerance,
    /// What to do with a non-orientable component (default: remove faces).
    pub non_orientable: NonOrientablePolicy,
    /// Turn closed components outward and planar meshes counter-clockwise
    /// (default: true). When false, each component keeps the orientation of
    /// its first face.
    pub orient_outward: bool,
    /// Collapse zero-area faces with the validated edge collapse instead of
    /// deleting them (default: false). Keeps closed surfaces closed.
    pub collapse_slivers: bool,
    /// Fill boundary loops (default: `None`, no filling). When set, the
    /// smaller fans at bowtie vertices are removed rather than split, so the
    /// holes touching there are filled as one.
    pub fill_holes: Option<HoleOptions>,
    /// Remove self-intersections by deleting and refilling, for at most this
    /// many rounds (default: `None`). Fills holes with
    /// [`RepairOptions::fill_holes`], or the default [`HoleOptions`].
    pub remove_self_intersections: Option<usize>,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            weld: WeldTolerance::Exact,
            non_orientable: NonOrientablePolicy::RemoveFaces,
            orient_outward: true,
            collapse_slivers: false,
            fill_holes: None,
            remove_self_intersections: None,
        }
    }
}

/// Working state of a repair: current arrays plus where each element came from.
///
/// The steps mutate it in place; [`repair`] chains them, and each step can
/// also be run alone (as the benchmark does). The fields are private so that
/// the arrays stay consistent (every index in range) between steps; read
/// them through the accessors.
#[derive(Debug, Clone, PartialEq)]
pub struct Work {
    /// Current vertex positions.
    positions: Vec<[f64; 3]>,
    /// For each current vertex, the input vertex it stands for.
    vertex_source: Vec<u32>,
    /// For each input vertex, the current vertex it became (`u32::MAX`: removed).
    vertex_map: Vec<u32>,
    /// Current triangles (indices into `positions`).
    triangles: Vec<[u32; 3]>,
    /// For each current triangle, the input face it came from.
    face_source: Vec<u32>,
    /// Faces removed so far.
    removed: Vec<RemovedFace>,
}

/// Finite coordinates, indices in range, counts within 32 bits.
fn check_input(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<(), RepairError> {
    // u32::MAX is reserved as a marker, so the last index is MAX - 1.
    if positions.len() >= u32::MAX as usize {
        return Err(RepairError::TooMany {
            what: "vertices",
            count: positions.len(),
        });
    }
    // Corners (3 per face) are numbered in 31 bits (one bit flags direction).
    if triangles.len() > (u32::MAX as usize / 2 - 2) / 3 {
        return Err(RepairError::TooMany {
            what: "faces",
            count: triangles.len(),
        });
    }
    for (vertex, p) in positions.iter().enumerate() {
        for (axis, &value) in ['x', 'y', 'z'].into_iter().zip(p) {
            if !value.is_finite() {
                return Err(RepairError::NonFinite {
                    vertex,
                    axis,
                    value,
                });
            }
        }
    }
    let n = positions.len();
    for (face, t) in triangles.iter().enumerate() {
        for &index in t {
            if index as usize >= n {
                return Err(RepairError::IndexOutOfRange {
                    face,
                    index,
                    n_vertices: n,
                });
            }
        }
    }
    Ok(())
}

/// Marks a removed vertex in [`Work::vertex_map`].
pub const REMOVED: u32 = u32::MAX;

/// The source of a vertex or face that repair made (hole filling): it has
/// no input counterpart.
pub const SYNTHETIC: u32 = u32::MAX;

impl Work {
    /// Checks the input (finite coordinates, indices in range, counts within
    /// 32 bits) and copies it into a working state.
    pub fn new(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<Work, RepairError> {
        check_input(positions, triangles)?;
        let n = positions.len();
        Ok(Work {
            positions: positions.to_vec(),
            vertex_source: (0..n as u32).collect(),
            vertex_map: (0..n as u32).collect(),
            triangles: triangles.to_vec(),
            face_source: (0..triangles.len() as u32).collect(),
            removed: Vec::new(),
        })
    }

    /// Checks the input like [`Work::new`] and welds it on the way in, which
    /// saves copying the unwelded positions (step 1 of [`repair`]).
    pub fn welded(
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        tol: WeldTolerance,
    ) -> Result<(Work, weld::WeldOutcome), RepairError> {
        check_input(positions, triangles)?;
        let tolerance = weld::absolute_tolerance(positions, tol)?;
        let (map, reps) = weld::weld_map(positions, tolerance);
        let merged = weld::merged_report(&map, &reps, |v| v as u32);
        let work = Work {
            positions: reps.iter().map(|&r| positions[r as usize]).collect(),
            triangles: triangles
                .iter()
                .map(|t| t.map(|v| map[v as usize]))
                .collect(),
            vertex_source: reps,
            vertex_map: map,
            face_source: (0..triangles.len() as u32).collect(),
            removed: Vec::new(),
        };
        Ok((work, weld::WeldOutcome { tolerance, merged }))
    }

    /// Current vertex positions.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Current triangles.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// For each current vertex, the input vertex it stands for.
    pub fn vertex_source(&self) -> &[u32] {
        &self.vertex_source
    }

    /// For each input vertex, the current vertex it became ([`REMOVED`]: removed).
    pub fn vertex_map(&self) -> &[u32] {
        &self.vertex_map
    }

    /// For each current triangle, the input face it came from.
    pub fn face_source(&self) -> &[u32] {
        &self.face_source
    }

    /// Faces removed so far, with the reasons.
    pub fn removed(&self) -> &[RemovedFace] {
        &self.removed
    }

    /// Removes the faces whose `dead` flag is set, recording each with its
    /// reason in [`Work::removed`] and its input id in `report`.
    pub(crate) fn remove_faces(
        &mut self,
        dead: &[Option<RemovalReason>],
        mut report: impl FnMut(&RemovalReason, u32),
    ) {
        let mut w = 0;
        for (r, d) in dead.iter().enumerate().take(self.triangles.len()) {
            let src = self.face_source[r];
            if let Some(reason) = *d {
                // A face that repair made itself is not an input face to list.
                if src != SYNTHETIC {
                    report(&reason, src);
                    self.removed.push(RemovedFace { face: src, reason });
                }
            } else {
                self.triangles[w] = self.triangles[r];
                self.face_source[w] = src;
                w += 1;
            }
        }
        self.triangles.truncate(w);
        self.face_source.truncate(w);
    }
}

/// The result of [`repair`].
#[derive(Debug, Clone, PartialEq)]
pub struct Repaired {
    /// Output vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Output triangles; [`Mesh::from_indexed`](crate::Mesh::from_indexed) accepts them with `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// For each input vertex, the output vertex it became, or `None` if it was
    /// dropped (unreferenced). A split bowtie vertex maps to the copy kept by
    /// its first fan; the other copies are found through `vertex_source`.
    pub vertex_map: Vec<Option<u32>>,
    /// For each output vertex, the input vertex it came from ([`SYNTHETIC`]
    /// for a vertex made by hole filling).
    pub vertex_source: Vec<u32>,
    /// For each output triangle, the input face it came from, so tags follow
    /// ([`SYNTHETIC`] for a fill triangle).
    pub face_source: Vec<u32>,
    /// Every removed input face with the reason, in the order removed.
    pub removed: Vec<RemovedFace>,
    /// What each step changed.
    pub report: RepairReport,
}

impl Repaired {
    /// Carries per-face input tags over to the output faces.
    pub fn face_tags(&self, input_tags: &[u32]) -> Result<Vec<u32>, RepairError> {
        let expected = self.report.input_faces;
        if input_tags.len() != expected {
            return Err(RepairError::TagCount {
                expected,
                got: input_tags.len(),
            });
        }
        // face_source holds input face indices, all < input_faces, or
        // SYNTHETIC for fill faces, which take tag 0.
        Ok(self
            .face_source
            .iter()
            .map(|&f| input_tags.get(f as usize).copied().unwrap_or(0))
            .collect())
    }

    /// The removed faces as a small indexed mesh in input coordinates (for
    /// writing them out, e.g. with `--keep-removed`). Vertices are the input
    /// vertices they use, in first-use order.
    pub fn removed_mesh(
        &self,
        input_positions: &[[f64; 3]],
        input_triangles: &[[u32; 3]],
    ) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut map: std::collections::HashMap<u32, u32> = Default::default();
        let mut pos = Vec::new();
        let mut tris = Vec::with_capacity(self.removed.len());
        for r in &self.removed {
            let Some(t) = input_triangles.get(r.face as usize) else {
                continue;
            };
            let mut out = [0u32; 3];
            for (o, &v) in out.iter_mut().zip(t) {
                *o = *map.entry(v).or_insert_with(|| {
                    pos.push(input_positions.get(v as usize).copied().unwrap_or([0.0; 3]));
                    (pos.len() - 1) as u32
                });
            }
            tris.push(out);
        }
        (pos, tris)
    }
}

/// Repairs an indexed triangle list (a soup or a damaged mesh) into arrays
/// that [`Mesh::from_indexed`](crate::Mesh::from_indexed) accepts.
///
/// Errors only on input no repair can fix: non-finite coordinates, indices
/// out of range, more elements than 32-bit indices address (2³²−1 vertices,
/// about 715 million faces), a bad tolerance, or a
/// non-orientable component under [`NonOrientablePolicy::Error`].
pub fn repair(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    options: &RepairOptions,
) -> Result<Repaired, RepairError> {
    let (mut work, w) = Work::welded(positions, triangles, options.weld)?;
    let mut report = RepairReport {
        input_vertices: positions.len(),
        input_faces: triangles.len(),
        ..Default::default()
    };
    report.weld_tolerance = w.tolerance;
    report.welded = w.merged;
    let d = degenerate::drop_degenerate(&mut work, !options.collapse_slivers);
    report.repeated_vertex = d.repeated_vertex;
    report.zero_area = d.zero_area;
    // The connectivity tables are shared by steps 3 to 6 and rebuilt only
    // when a step removed faces.
    let tables = |w: &Work| {
        let inc = Incidence::new(w.positions.len(), &w.triangles);
        let adj = neighbours(&inc, w.triangles.len());
        (inc, adj)
    };
    let mut inc = Incidence::new(work.positions.len(), &work.triangles);
    report.duplicate = duplicate::drop_with(&mut work, &inc);
    if !report.duplicate.is_empty() {
        inc = Incidence::new(work.positions.len(), &work.triangles);
    }
    let mut adj = neighbours(&inc, work.triangles.len());
    let nm = nonmanifold::resolve_with(&mut work, &inc, &adj);
    if !nm.faces_removed.is_empty() {
        (inc, adj) = tables(&work);
    }
    report.non_manifold_edges = nm.edges;
    report.non_manifold_faces = nm.faces_removed;
    let o = orient::orient_with(
        &mut work,
        &adj,
        options.non_orientable,
        options.orient_outward,
    )?;
    drop(adj);
    if !o.non_orientable_removed.is_empty() {
        inc = Incidence::new(work.positions.len(), &work.triangles);
    }
    report.orientation = o;
    let hole_options = options.fill_holes.or(options
        .remove_self_intersections
        .map(|_| HoleOptions::default()));
    let b = if hole_options.is_some() {
        drop(inc);
        report.bowtie_fan_faces = bowtie::remove_small_fans(&mut work);
        bowtie::split_bowties(&mut work)
    } else {
        let b = bowtie::split_with(&mut work, &inc);
        drop(inc);
        b
    };
    if options.collapse_slivers {
        report.slivers = Some(sliver::collapse_slivers(&mut work)?);
    }
    if let Some(h) = &hole_options {
        report.holes = Some(holes::fill_holes(&mut work, h));
    }
    if let (Some(rounds), Some(h)) = (options.remove_self_intersections, &hole_options) {
        let u = untangle::remove_self_intersections(&mut work, h, rounds);
        report.self_intersections = Some(u);
    }
    report.bowtie_vertices = b.vertices;
    report.bowtie_copies = b.copies;
    report.unreferenced = compact::remove_unreferenced(&mut work);
    report.output_vertices = work.positions.len();
    report.output_faces = work.triangles.len();
    debug_assert_eq!(validate(&work.positions, &work.triangles), Ok(()));
    let vertex_map = work
        .vertex_map
        .iter()
        .map(|&v| (v != REMOVED).then_some(v))
        .collect();
    Ok(Repaired {
        positions: work.positions,
        triangles: work.triangles,
        vertex_map,
        vertex_source: work.vertex_source,
        face_source: work.face_source,
        removed: work.removed,
        report,
    })
}
