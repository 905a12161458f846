//! Hole filling: every boundary loop up to a size limit is closed with
//! Liepa's method.
//!
//! 1. [`loops`]: the boundary loops of the (oriented, manifold) arrays;
//! 2. [`triangulate`]: a minimum-weight triangulation of each loop
//!    (worst dihedral angle, then area), by dynamic programming up to
//!    [`triangulate::DP_MAX_VERTICES`] vertices and by cutting longer loops
//!    along short chords first;
//! 3. `refine`: the patches split and flipped to the surrounding edge
//!    length with the mesh's validated edits, and optionally faired.
//!
//! Which loops are filled: those with at most
//! [`HoleOptions::max_edges`] edges (default [`DEFAULT_MAX_HOLE_EDGES`]).
//! On a planar mesh an outer boundary is never filled: with faces
//! counter-clockwise, a hole's loop runs clockwise and an outer boundary
//! counter-clockwise, so the loop of largest |area| of each piece is the
//! one with positive area. A planar hole that holds another part of the
//! mesh (an island) is not filled either, as the patch would cover it.
//!
//! Every loop is reported with its length and what happened to it.

pub mod loops;
pub(crate) mod refine;
pub mod triangulate;

use super::mesh_tables::Incidence;
use super::{Work, SYNTHETIC};
use crate::mesh::Mesh;
use serde::Serialize;
use std::collections::HashSet;
use std::fmt;
use triangulate::{Polygon, Refusal};

/// Default [`HoleOptions::max_edges`]: loops longer than this are left open.
///
/// Scan holes (occlusions, the unscanned base of an object) run to a few
/// hundred edges at scan resolution; the boundary of an open surface that is
/// meant to stay open (a terrain patch, a cut-out) is usually much longer.
/// 500 edges closes the former and leaves most of the latter, and the limit
/// is an option for the rest.
pub const DEFAULT_MAX_HOLE_EDGES: usize = 500;

/// Options of [`fill_holes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoleOptions {
    /// Fill only loops of at most this many edges.
    pub max_edges: usize,
    /// Refine each patch to the edge length around its hole (default: true).
    pub refine: bool,
    /// Smooth the refined patch's interior vertices (default: false).
    pub fair: bool,
}

impl Default for HoleOptions {
    fn default() -> Self {
        HoleOptions {
            max_edges: DEFAULT_MAX_HOLE_EDGES,
            refine: true,
            fair: false,
        }
    }
}

/// What happened to one boundary loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum HoleOutcome {
    /// Closed with this many triangles (before refinement).
    Filled {
        /// Triangles of the minimum-weight triangulation.
        triangles: usize,
    },
    /// Longer than [`HoleOptions::max_edges`].
    TooLarge,
    /// The outer boundary of a planar mesh.
    OuterBoundary,
    /// A planar hole with another part of the mesh inside it.
    HoldsIsland,
    /// Every triangulation would add an edge that already exists (or a
    /// flat triangle).
    WouldDuplicateEdge,
    /// The loop passes a vertex twice (a bowtie left in place).
    Pinched,
}

/// One boundary loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Hole {
    /// Number of edges (= vertices) of the loop.
    pub edges: usize,
    /// The input vertex of the loop's first vertex (`u32::MAX` for a vertex
    /// made by an earlier fill).
    pub first_vertex: u32,
    /// What was done.
    #[serde(flatten)]
    pub outcome: HoleOutcome,
}

/// What [`fill_holes`] did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct HoleReport {
    /// Every loop found, in order of its first vertex.
    pub holes: Vec<Hole>,
    /// Loops closed.
    pub filled: usize,
    /// Triangles added (after refinement).
    pub faces_added: usize,
    /// Vertices added by refinement.
    pub vertices_added: usize,
}

impl HoleReport {
    /// Loops found but left open.
    pub fn left_open(&self) -> usize {
        self.holes.len() - self.filled
    }
}

impl fmt::Display for HoleReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "holes: {} found, {} filled ({} triangles, {} vertices added), {} left open",
            self.holes.len(),
            self.filled,
            self.faces_added,
            self.vertices_added,
            self.left_open()
        )?;
        for h in &self.holes {
            let what = match h.outcome {
                HoleOutcome::Filled { triangles } => format!("filled ({triangles} triangles)"),
                HoleOutcome::TooLarge => "left open: longer than the limit".into(),
                HoleOutcome::OuterBoundary => "left open: outer boundary".into(),
                HoleOutcome::HoldsIsland => "left open: another part of the mesh is inside".into(),
                HoleOutcome::WouldDuplicateEdge => {
                    "left open: a fill would create a duplicate edge".into()
                }
                HoleOutcome::Pinched => "left open: the loop passes a vertex twice".into(),
            };
            let at = if h.first_vertex == SYNTHETIC {
                String::new()
            } else {
                format!(" at input vertex {}", h.first_vertex)
            };
            write!(f, "\n    loop of {} edges{at}: {what}", h.edges)?;
        }
        Ok(())
    }
}

/// Signed area of a loop in the xy-plane (positive: counter-clockwise).
fn signed_area_xy(positions: &[[f64; 3]], verts: &[u32]) -> f64 {
    let n = verts.len();
    (0..n)
        .map(|i| {
            let (a, b) = (
                positions[verts[i] as usize],
                positions[verts[(i + 1) % n] as usize],
            );
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0
}

/// True when a vertex of `others` lies inside or on the xy polygon `verts`
/// (crossing count with exact orientation tests).
fn holds_vertex(positions: &[[f64; 3]], verts: &[u32], others: &[u32]) -> bool {
    use crate::geom::orient2d;
    let xy = |v: u32| [positions[v as usize][0], positions[v as usize][1]];
    let n = verts.len();
    others.iter().any(|&v| {
        let p = xy(v);
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (xy(verts[i]), xy(verts[(i + 1) % n]));
            if (a[1] > p[1]) != (b[1] > p[1]) {
                // Does the edge pass to the right of p? Exact by orientation.
                let o = orient2d(a, b, p);
                if (o > 0.0) == (b[1] > a[1]) {
                    inside = !inside;
                }
            }
        }
        inside
    })
}

/// Fills the boundary loops of `work` that `options` allows, appending the
/// patches (and refinement vertices) to it. The arrays must be an oriented
/// manifold (as after repair's steps 1–6); faces and vertices that a fill
/// makes have no input counterpart and get the source [`SYNTHETIC`].
pub fn fill_holes(work: &mut Work, options: &HoleOptions) -> HoleReport {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    let loops = loops::boundary_loops_with(&inc);
    let mut report = HoleReport::default();
    if loops.is_empty() {
        return report;
    }
    let planar = work
        .triangles
        .iter()
        .flatten()
        .all(|&v| work.positions[v as usize][2] == 0.0);
    let on_loop: HashSet<u32> = loops
        .iter()
        .flat_map(|l| l.vertices.iter().copied())
        .collect();
    // An island inside a planar hole has a boundary of its own, so testing
    // the vertices of the other loops finds it.
    let island_vertices: Vec<u32> = if planar {
        on_loop.iter().copied().collect()
    } else {
        Vec::new()
    };
    // New chords of earlier patches, so two patches never add the same edge.
    let mut added: HashSet<(u32, u32)> = HashSet::new();
    let key = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut patches: Vec<Vec<[u32; 3]>> = Vec::new();
    let mut targets: Vec<f64> = Vec::new();
    for l in &loops {
        let n = l.vertices.len();
        let mut hole = Hole {
            edges: n,
            first_vertex: work.vertex_source[l.vertices[0] as usize],
            outcome: HoleOutcome::TooLarge,
        };
        let area = if planar {
            signed_area_xy(&work.positions, &l.vertices)
        } else {
            0.0
        };
        hole.outcome = if l.pinched {
            HoleOutcome::Pinched
        } else if planar && area > 0.0 {
            HoleOutcome::OuterBoundary
        } else if n > options.max_edges {
            HoleOutcome::TooLarge
        } else if planar && {
            let own: HashSet<u32> = l.vertices.iter().copied().collect();
            let others: Vec<u32> = island_vertices
                .iter()
                .copied()
                .filter(|v| !own.contains(v))
                .collect();
            holds_vertex(&work.positions, &l.vertices, &others)
        } {
            HoleOutcome::HoldsIsland
        } else {
            let poly = Polygon {
                positions: &work.positions,
                vertices: l.vertices.clone(),
                opposite: l.opposite.iter().map(|&o| Some(o)).collect(),
                planar,
            };
            let mut exists = |a: u32, b: u32| {
                added.contains(&key(a, b))
                    || inc
                        .corners(a as usize)
                        .iter()
                        .any(|c| c.next == b || c.prev == b)
            };
            match triangulate::triangulate(&poly, &mut exists) {
                Ok(tris) if n == 3 && face_exists(&inc, tris[0]) => HoleOutcome::WouldDuplicateEdge,
                Ok(tris) => {
                    for t in &tris {
                        for k in 0..3 {
                            added.insert(key(t[k], t[(k + 1) % 3]));
                        }
                    }
                    let mean = (0..n)
                        .map(|i| {
                            let (a, b) = (l.vertices[i], l.vertices[(i + 1) % n]);
                            let (p, q) = (work.positions[a as usize], work.positions[b as usize]);
                            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                                .sqrt()
                        })
                        .sum::<f64>()
                        / n as f64;
                    let outcome = HoleOutcome::Filled {
                        triangles: tris.len(),
                    };
                    patches.push(tris);
                    targets.push(mean);
                    outcome
                }
                Err(Refusal::NoValidTriangulation) => HoleOutcome::WouldDuplicateEdge,
            }
        };
        report.holes.push(hole);
    }
    drop(inc);
    report.filled = patches.len();
    if patches.is_empty() {
        return report;
    }
    let old_faces = work.triangles.len();
    let old_vertices = work.positions.len();
    let mut tags = vec![0u32; old_faces];
    for (i, p) in patches.iter().enumerate() {
        work.triangles.extend_from_slice(p);
        tags.extend(std::iter::repeat_n(i as u32 + 1, p.len()));
    }
    work.face_source.resize(work.triangles.len(), SYNTHETIC);
    if options.refine || options.fair {
        let targets = if options.refine {
            targets
        } else {
            vec![f64::INFINITY; targets.len()]
        };
        if planar {
            let p: Vec<[f64; 2]> = work.positions.iter().map(|q| [q[0], q[1]]).collect();
            refine_into(work, &p, &tags, &targets, options.fair, |q: [f64; 2]| {
                [q[0], q[1], 0.0]
            });
        } else {
            let p = work.positions.clone();
            refine_into(work, &p, &tags, &targets, options.fair, |q: [f64; 3]| q);
        }
    }
    report.faces_added = work.triangles.len() - old_faces;
    report.vertices_added = work.positions.len() - old_vertices;
    report
}

/// `t` (or its reverse) is already a face at its first vertex.
fn face_exists(inc: &Incidence, t: [u32; 3]) -> bool {
    inc.corners(t[0] as usize)
        .iter()
        .any(|c| (c.next == t[1] && c.prev == t[2]) || (c.next == t[2] && c.prev == t[1]))
}

/// Builds the half-edge mesh of `work` (patch faces tagged), refines and
/// fairs it, and writes it back. The original rows keep their places: the
/// edits touch only patch faces and append new vertices and faces.
fn refine_into<P: refine::FromXyz>(
    work: &mut Work,
    positions: &[P],
    tags: &[u32],
    targets: &[f64],
    fair: bool,
    to3: impl Fn(P) -> [f64; 3],
) {
    let Ok(mut mesh) = Mesh::from_indexed(positions, &work.triangles) else {
        // The patches are left unrefined if the builder refuses the arrays
        // (it accepts every oriented manifold, so this is a defect guard).
        return;
    };
    let all: Vec<_> = mesh.faces().collect();
    let mut patch = Vec::new();
    for (f, &t) in all.into_iter().zip(tags) {
        mesh.set_face_tag(f, t);
        if t != 0 {
            patch.push(f);
        }
    }
    refine::refine(&mut mesh, patch, targets, fair);
    let ix = mesh.to_indexed();
    let n_old = work.positions.len();
    // Rows of untouched vertices and faces are unchanged (no deletion,
    // slots in row order); only new rows follow, and patch vertices never move
    // unless they are new.
    work.positions = ix.positions.into_iter().map(to3).collect();
    work.vertex_source.resize(work.positions.len(), SYNTHETIC);
    debug_assert!(work.positions.len() >= n_old);
    let mut sources = work.face_source.iter().copied().filter(|&s| s != SYNTHETIC);
    work.face_source = ix
        .face_tags
        .iter()
        .map(|&t| {
            if t == 0 {
                sources.next().unwrap_or(SYNTHETIC)
            } else {
                SYNTHETIC
            }
        })
        .collect();
    work.triangles = ix.faces;
}
