//! Size-preserving adaptation: the mesh density of the initial mesh is held
//! along a path by collapsing short edges, splitting long ones and flipping
//! to the constrained Delaunay triangulation, all through halfmesh's
//! validated operations (exact predicates decide every inversion).
//!
//! **Targets.** Every vertex has a target edge length `h` (the frame loop
//! sets it from [`crate::sizing::SizeField`]); an edge's target is the mean
//! of its ends'. The targets, the reference positions and every column of
//! [`VertexData`] (the previous frame's position, user fields) live in the
//! half-edge mesh as interpolated vertex attributes
//! ([`halfmesh::mesh::attrs`]), so the core's split and collapse carry them:
//! a vertex made by a split gets the mean of the edge's ends, the survivor
//! of a collapse at the midpoint the mean of the two, one kept at its tip
//! its own — the P1 interpolation at the new point along the edited edge.
//!
//! **Rules, with hysteresis** (relative to the edge target `h`):
//! * an edge shorter than `collapse_below · h` (0.5) collapses, unless an
//!   edge of the result would be longer than `collapse_limit · h` (1.45) or a
//!   triangle of the result worse than `worst_imr`;
//! * an edge longer than `split_above · h` (1.5) is split at its midpoint,
//!   unless a new edge to an opposite corner would be shorter than
//!   `split_limit · h` (0.6) — which is allowed only for a boundary edge
//!   whose triangle is flat (IMR above `flat_imr`, 1.5) when the split
//!   lowers its IMR: smoothing cannot mend a flat triangle on a wall edge.
//!
//! A split edge leaves halves of at least 0.75 h and a collapse no edge
//! over 1.45 h (under the 1.5 h that splits), so neither undoes the other
//! in the next frame.
//!
//! **The boundary keeps its shape.** Boundary edges are split at their
//! midpoint (a point of the edge itself, so the polygon is unchanged) and a
//! boundary vertex is removed only when it lies on the straight segment
//! between its two boundary neighbours of the same group, in the reference
//! configuration: exactly (`orient2d` = 0), or off it by no more than the
//! rounding of its coordinates (a split's midpoint is rounded off the
//! line, and so is a mesher's point on a slanted one; measured: a disc
//! carried to a wall and back kept 3 of the vertices its splits made, and
//! the triangles they left stretched to 2.3 times the initial maximum
//! IMR, 1.38 now). Corners and group tags therefore stay, and a moving
//! group's new vertices have exact reference positions from which the
//! motion places them.

use halfmesh::geom::{imr, orient2d};
use halfmesh::improve::delaunay::{make_delaunay_with, DelaunayOptions};
use halfmesh::mesh::{AttributeError, Rule, VertexAttr};
use halfmesh::{EdgeId, HalfedgeId, Mesh2, VertexId};

use crate::swap::DelaunaySwapper;

/// Thresholds of [`adapt`], as multiples of the local target length.
#[derive(Clone, Copy, Debug)]
pub struct SizeRules {
    /// Collapse edges shorter than this.
    pub collapse_below: f64,
    /// …unless an edge of the result would be longer than this.
    pub collapse_limit: f64,
    /// Split edges longer than this.
    pub split_above: f64,
    /// …unless a new edge would be shorter than this.
    pub split_limit: f64,
    /// Refuse a collapse that leaves a triangle with a larger IMR than this
    /// (smoothing repairs milder ones).
    pub worst_imr: f64,
    /// A boundary edge whose split would make an edge shorter than
    /// `split_limit` is still split when its triangle is worse than this IMR
    /// and the split lowers it.
    pub flat_imr: f64,
    /// Split boundary edges too (along their own segment).
    pub boundary: bool,
    /// Collapse boundary edges too (with `boundary`; off for explicit
    /// targets, whose moved boundary need not stay straight where a vertex
    /// would be removed).
    pub boundary_collapse: bool,
}

/// Which boundary edges the adaptation edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryEdits {
    /// None.
    Fixed,
    /// Splits only.
    Splits,
    /// Splits and collapses.
    All,
}

impl SizeRules {
    /// These rules with boundary edits `edits`.
    pub fn with_boundary(mut self, edits: BoundaryEdits) -> Self {
        self.boundary = edits != BoundaryEdits::Fixed;
        self.boundary_collapse = edits == BoundaryEdits::All;
        self
    }
}

impl Default for SizeRules {
    fn default() -> Self {
        SizeRules {
            collapse_below: 0.5,
            collapse_limit: 1.45,
            split_above: 1.5,
            split_limit: 0.6,
            worst_imr: 20.0,
            flat_imr: 1.5,
            boundary: true,
            boundary_collapse: true,
        }
    }
}

/// Per-vertex values that follow the edits: a fixed number of `f64`
/// columns per vertex, interpolated as the module docs say.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexData {
    /// Values per vertex.
    pub width: usize,
    /// `width` values for every vertex, vertex after vertex.
    pub values: Vec<f64>,
}

impl VertexData {
    /// Empty data with `width` columns.
    pub fn new(width: usize) -> Self {
        VertexData {
            width,
            values: Vec::new(),
        }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    /// True when no vertex has data.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The values of vertex `v`.
    pub fn row(&self, v: usize) -> &[f64] {
        &self.values[v * self.width..(v + 1) * self.width]
    }
}

/// A planar mesh with boundary groups and vertex data, as flat arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AdaptMesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 2]>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
    /// A tag per triangle (its 2D group).
    pub triangle_tags: Vec<u32>,
    /// Boundary edges with their group tag (0 = none).
    pub boundary: Vec<([u32; 2], u32)>,
    /// Target edge length per vertex.
    pub size: Vec<f64>,
    /// A factor per vertex that follows the edits like `size` (the frame
    /// loop keeps there how much the initial mesh differs from the size
    /// field's profiles); empty for none.
    pub size_factor: Vec<f64>,
    /// Reference position of every vertex: where the motion's transforms
    /// apply (exact for boundary vertices; see the module docs).
    pub reference: Vec<[f64; 2]>,
    /// Other values that follow the edits.
    pub data: VertexData,
}

impl AdaptMesh {
    /// Whether each vertex is an end of a boundary edge.
    pub fn boundary_flags(&self) -> Vec<bool> {
        let mut flags = vec![false; self.positions.len()];
        for &([a, b], _) in &self.boundary {
            for v in [a, b] {
                if let Some(f) = flags.get_mut(v as usize) {
                    *f = true;
                }
            }
        }
        flags
    }

    /// Renumbers the mesh for memory locality: the boundary vertices first,
    /// in their present order, then the interior vertices along a Hilbert
    /// curve, and the triangles by their smallest vertex. The adaptation
    /// puts a new vertex in whatever slot a collapse freed, so neighbours
    /// drift apart in memory frame after frame; on `particles_1m` (one
    /// frame of seven increments) renumbering before every adaptation
    /// takes the frame from 42 s to 28 s. The boundary keeps its block and
    /// order: with the boundary vertices spread along the curve among the
    /// interior ones, the same frame ended with a fan of two triangles at a
    /// boundary vertex of IMR 1.54 (the input's maximum is 1.42; 1.32–1.37
    /// with the boundary first), on Morton and Hilbert orders alike.
    pub fn renumber_for_locality(&mut self) {
        let n = self.positions.len();
        let on_boundary = self.boundary_flags();
        let keys = halfmesh::geom::hilbert_keys(&self.positions);
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.sort_unstable_by_key(|&v| {
            let v = v as usize;
            // Boundary vertices sort by index alone, before every interior one.
            (!on_boundary[v], if on_boundary[v] { 0 } else { keys[v] }, v)
        });
        let mut new_of = vec![0u32; n];
        for (k, &old) in order.iter().enumerate() {
            new_of[old as usize] = k as u32;
        }
        fn permuted<T: Copy>(values: &mut Vec<T>, order: &[u32]) {
            if values.len() == order.len() {
                *values = order.iter().map(|&o| values[o as usize]).collect();
            }
        }
        permuted(&mut self.positions, &order);
        permuted(&mut self.size, &order);
        permuted(&mut self.size_factor, &order);
        permuted(&mut self.reference, &order);
        let w = self.data.width;
        if w > 0 && self.data.values.len() == n * w {
            let old = std::mem::take(&mut self.data.values);
            self.data.values = order
                .iter()
                .flat_map(|&o| old[o as usize * w..(o as usize + 1) * w].iter().copied())
                .collect();
        }
        let map = |v: u32| new_of.get(v as usize).copied().unwrap_or(v);
        let mut tris: Vec<(u32, usize)> = self
            .triangles
            .iter()
            .enumerate()
            .map(|(i, t)| (t.iter().map(|&v| map(v)).min().unwrap_or(0), i))
            .collect();
        tris.sort_unstable();
        let tagged = self.triangle_tags.len() == self.triangles.len();
        let (old_t, old_g) = (
            std::mem::take(&mut self.triangles),
            std::mem::take(&mut self.triangle_tags),
        );
        self.triangles = tris.iter().map(|&(_, i)| old_t[i].map(map)).collect();
        self.triangle_tags = if tagged {
            tris.iter().map(|&(_, i)| old_g[i]).collect()
        } else {
            old_g
        };
        for (e, _) in &mut self.boundary {
            *e = e.map(map);
        }
    }
}

/// What [`adapt`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AdaptReport {
    /// Edges split.
    pub splits: usize,
    /// Edges collapsed.
    pub collapses: usize,
    /// Delaunay flips.
    pub flips: usize,
}

impl AdaptReport {
    /// True when the connectivity changed.
    pub fn changed(&self) -> bool {
        self.splits + self.collapses + self.flips > 0
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The working state: the half-edge mesh, which carries the per-vertex
/// values as attributes (interpolated by the core's split and collapse).
struct Work<'a> {
    mesh: Mesh2,
    size: VertexAttr<f64>,
    reference: VertexAttr<[f64; 2]>,
    rules: &'a SizeRules,
}

impl Work<'_> {
    fn pos(&self, v: VertexId) -> [f64; 2] {
        self.mesh.position(v).unwrap_or([f64::NAN; 2])
    }

    fn size(&self, v: VertexId) -> f64 {
        self.mesh.attr(self.size, v).copied().unwrap_or(f64::NAN)
    }

    fn target(&self, a: VertexId, b: VertexId) -> f64 {
        0.5 * (self.size(a) + self.size(b))
    }

    /// The length of `e` over its target, or `None` for a stale edge.
    fn ratio(&self, e: EdgeId) -> Option<f64> {
        let [a, b] = self.mesh.edge_vertices(e)?;
        Some(dist(self.pos(a), self.pos(b)) / self.target(a, b))
    }

    /// Tries to collapse `e` when it is shorter than `below` times its
    /// target; true when done.
    fn try_collapse(&mut self, e: EdgeId, below: f64) -> bool {
        let Some(r) = self.ratio(e) else {
            return false;
        };
        if r >= below {
            return false;
        }
        let Some([a, b]) = self.mesh.edge_vertices(e) else {
            return false;
        };
        let h = e.halfedge(0);
        let (ba, bb) = (
            self.mesh.is_boundary_vertex(a),
            self.mesh.is_boundary_vertex(b),
        );
        // (half-edge from the removed vertex, at the midpoint?)
        let mut options: Vec<(HalfedgeId, bool)> = Vec::with_capacity(2);
        if self.mesh.is_boundary_edge(e) {
            if !(self.rules.boundary && self.rules.boundary_collapse) {
                return false;
            }
            for (u, g) in [(a, h), (b, h.twin())] {
                if self.removable_on_boundary(u) {
                    options.push((g, false));
                }
            }
        } else {
            match (ba, bb) {
                (false, false) => options.push((h, true)),
                (false, true) => options.push((h, false)),
                (true, false) => options.push((h.twin(), false)),
                (true, true) => {}
            }
        }
        for (g, mid) in options {
            if self.collapse_if_good(g, mid) {
                return true;
            }
        }
        false
    }

    /// A boundary vertex lying exactly on the straight segment between its
    /// two boundary neighbours, all three of one group (reference
    /// positions, exact).
    fn removable_on_boundary(&self, u: VertexId) -> bool {
        let m = &self.mesh;
        let Some(out) = m.vertex_halfedge(u) else {
            return false;
        };
        // A boundary vertex's stored half-edge is its outgoing boundary one.
        if !m.is_boundary_halfedge(out) {
            return false;
        }
        let Some(inc) = m.prev(out) else {
            return false;
        };
        let (Some(next), Some(prev)) = (m.tip(out), m.origin(inc)) else {
            return false;
        };
        let (te, ti) = (m.edge_tag(out.edge()), m.edge_tag(inc.edge()));
        if te != ti {
            return false;
        }
        let p = |v: VertexId| {
            self.mesh
                .attr(self.reference, v)
                .copied()
                .unwrap_or([f64::NAN; 2])
        };
        let (a, b, c) = (p(prev), p(u), p(next));
        let o = orient2d(a, b, c);
        if o == 0.0 {
            return true;
        }
        // On the segment up to the rounding of its coordinates: a split's
        // midpoint is rounded off the line by up to half a unit in the last
        // place, and so is a mesher's point on a slanted line. Such a point
        // is within a few units of the largest coordinate of the line
        // (|o| is the distance times |c − a|); a polygon's corner is far
        // off it. Whether the collapse is valid is still decided exactly.
        let scale = [a, b, c]
            .iter()
            .flatten()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        o.abs() <= 4.0 * f64::EPSILON * scale * dist(a, c)
    }

    /// Collapses `g` (removed vertex = its origin) at its tip, or at the
    /// midpoint, when the result passes the size and quality rules.
    fn collapse_if_good(&mut self, g: HalfedgeId, mid: bool) -> bool {
        let m = &self.mesh;
        let (Some(u), Some(v)) = (m.origin(g), m.tip(g)) else {
            return false;
        };
        let (pu, pv) = (self.pos(u), self.pos(v));
        let at = if mid {
            [0.5 * (pu[0] + pv[0]), 0.5 * (pu[1] + pv[1])]
        } else {
            pv
        };
        if m.can_collapse(g, Some(at)).is_err() {
            return false;
        }
        // The merged vertex's target (its attributes after the collapse).
        let h_new = if mid {
            0.5 * (self.size(u) + self.size(v))
        } else {
            self.size(v)
        };
        // New edges from the merged vertex, and the triangles that change.
        for w in m.neighbors(u).chain(m.neighbors(v)) {
            if w == u || w == v {
                continue;
            }
            let lim = self.rules.collapse_limit * 0.5 * (h_new + self.size(w));
            if dist(at, self.pos(w)) > lim {
                return false;
            }
        }
        for f in m.vertex_faces(u).chain(m.vertex_faces(v)) {
            let Some(vs) = m.face_vertices(f) else {
                continue;
            };
            if vs.contains(&u) && vs.contains(&v) {
                continue; // disappears
            }
            let p = vs.map(|x| if x == u || x == v { at } else { self.pos(x) });
            if imr(p[0], p[1], p[2]) > self.rules.worst_imr {
                return false;
            }
        }
        // The core gives the survivor the mean of every attribute at the
        // midpoint and keeps its own at its tip.
        self.mesh.collapse(g, Some(at)).is_ok()
    }

    /// Tries to split `e` at its midpoint when it is longer than `above`
    /// times its target; true when done.
    fn try_split(&mut self, e: EdgeId, above: f64) -> bool {
        let Some(r) = self.ratio(e) else {
            return false;
        };
        if r <= above {
            return false;
        }
        let m = &self.mesh;
        if !self.rules.boundary && m.is_boundary_edge(e) {
            return false;
        }
        let Some([a, b]) = m.edge_vertices(e) else {
            return false;
        };
        let (pa, pb) = (self.pos(a), self.pos(b));
        let mid = [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])];
        let h_new = self.target(a, b);
        // The corners opposite the edge get an edge to the new vertex. A
        // short one is refused (hysteresis), unless the edge is a boundary
        // edge whose triangle is flat and the split makes it better: a long
        // wall edge with a near corner is what a squeezed gap leaves, and
        // no smoothing can fix it (both wall vertices are fixed).
        let h = e.halfedge(0);
        let mut short = false;
        let (mut before, mut after) = (0.0f64, 0.0f64);
        for g in [h, h.twin()] {
            if m.is_boundary_halfedge(g) {
                continue;
            }
            let Some(c) = m.next(g).and_then(|n| m.tip(n)) else {
                continue;
            };
            let pc = self.pos(c);
            let lim = self.rules.split_limit * 0.5 * (h_new + self.size(c));
            short |= dist(mid, pc) < lim;
            let (Some(ta), Some(tb)) = (m.tip(g.twin()), m.tip(g)) else {
                continue;
            };
            let (qa, qb) = (self.pos(ta), self.pos(tb));
            before = before.max(imr(qa, qb, pc));
            after = after.max(imr(qa, mid, pc)).max(imr(mid, qb, pc));
        }
        let flat_wall = m.is_boundary_edge(e) && before > self.rules.flat_imr && after < before;
        if short && !flat_wall {
            return false;
        }
        // The new vertex's attributes are the means of the edge's ends.
        self.mesh.split(e, Some(mid)).is_ok()
    }
}

/// The triangle counts an adaptation must end within, and how far from its
/// targets an edge may be to be edited for it.
///
/// The threshold passes leave a count that hysteresis skews: in one large
/// increment the stretched side splits at 1.5 h while the squeezed side
/// collapses only below 0.5 h (measured: an L-shaped body carried into a
/// corner in one frame ended at −10.5 %, a coarse disc carried across its
/// box at +11.3 %). Past the band, the edges furthest from their targets on
/// the side that restores the count are edited too — collapses of edges
/// shorter than `collapse_below` times their target, shortest first, or
/// splits of edges longer than `split_above` times it, longest first — under
/// the same validity, length and quality rules, until the count is back
/// within the band. Such edits move lengths toward their targets, never
/// away.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountBand {
    /// Fewest triangles.
    pub lo: usize,
    /// Most triangles.
    pub hi: usize,
    /// Edges shorter than this times their target may collapse to lower the
    /// count.
    pub collapse_below: f64,
    /// Edges longer than this times their target may split to raise it.
    pub split_above: f64,
}

impl Work<'_> {
    /// Edges whose length over target passes `keep`, in that ratio's
    /// order (longest first when `longest_first`); ties by handle keep the
    /// run deterministic.
    fn ranked(&self, keep: impl Fn(f64) -> bool, longest_first: bool) -> Vec<EdgeId> {
        let mut edges: Vec<(f64, EdgeId)> = self
            .mesh
            .edges()
            .filter_map(|e| self.ratio(e).map(|r| (r, e)))
            .filter(|&(r, _)| keep(r))
            .collect();
        edges.sort_unstable_by(|x, y| {
            let by = if longest_first {
                y.0.total_cmp(&x.0)
            } else {
                x.0.total_cmp(&y.0)
            };
            by.then(x.1.cmp(&y.1))
        });
        edges.into_iter().map(|(_, e)| e).collect()
    }

    /// Collapses edges shorter than `below` times their target, shortest
    /// first, until at most `stop_at` triangles are left; the collapses.
    fn collapse_pass(&mut self, below: f64, stop_at: usize) -> usize {
        let mut done = 0;
        for e in self.ranked(|r| r < below, false) {
            if self.mesh.n_faces() <= stop_at {
                break;
            }
            done += usize::from(self.try_collapse(e, below));
        }
        done
    }

    /// Splits edges longer than `above` times their target, longest
    /// first, until at least `stop_at` triangles are there; the splits.
    fn split_pass(&mut self, above: f64, stop_at: usize) -> usize {
        let mut done = 0;
        for e in self.ranked(|r| r > above, true) {
            if self.mesh.n_faces() >= stop_at {
                break;
            }
            done += usize::from(self.try_split(e, above));
        }
        done
    }
}

/// Errors of [`adapt`].
#[derive(Debug, thiserror::Error)]
pub enum AdaptError {
    /// The arrays do not make a valid half-edge mesh.
    #[error("cannot build the half-edge mesh: {0}")]
    Build(#[from] halfmesh::BuildError),
    /// The mesh refused an attribute column.
    #[error("vertex attributes: {0}")]
    Attribute(#[from] AttributeError),
    /// Attribute arrays and positions disagree in length.
    #[error("{what} has {got} rows, expected {expected}")]
    Length {
        /// Which array.
        what: &'static str,
        /// Its rows.
        got: usize,
        /// Vertices.
        expected: usize,
    },
}

/// Delaunay flips, one pass of collapses (shortest first), one of splits
/// (longest first), then Delaunay flips again, on `m` (see the module
/// docs). Every operation is
/// validated by the core, so the result is a valid mesh whenever `m` was.
/// Vertices keep their order; removed ones drop out and new ones follow.
pub fn adapt(m: &AdaptMesh, rules: &SizeRules) -> Result<(AdaptMesh, AdaptReport), AdaptError> {
    adapt_keeping_mesh(m, rules, None).map(|(out, rep, _)| (out, rep))
}

/// [`adapt`], then the count brought within `band` as [`CountBand`] says.
pub fn adapt_within(
    m: &AdaptMesh,
    rules: &SizeRules,
    band: CountBand,
) -> Result<(AdaptMesh, AdaptReport), AdaptError> {
    adapt_keeping_mesh(m, rules, Some(band)).map(|(out, rep, _)| (out, rep))
}

/// [`adapt`], also handing back its half-edge mesh (constrained Delaunay
/// at the returned positions) as a swapper for the smoothing rounds that
/// follow, so they need not build it again. With a `band` `[lo, hi]` of
/// triangle counts, a count the threshold passes leave outside it is
/// brought back by [`CountBand`]'s rules.
pub(crate) fn adapt_keeping_mesh(
    m: &AdaptMesh,
    rules: &SizeRules,
    band: Option<CountBand>,
) -> Result<(AdaptMesh, AdaptReport, DelaunaySwapper), AdaptError> {
    let n = m.positions.len();
    for (what, got) in [
        ("size", m.size.len()),
        ("reference", m.reference.len()),
        ("size_factor", m.size_factor.len()),
        ("data", m.data.len()),
    ] {
        let optional = (what == "data" && m.data.width == 0) || (what == "size_factor" && got == 0);
        if got != n && !optional {
            return Err(AdaptError::Length {
                what,
                got,
                expected: n,
            });
        }
    }
    let mut mesh = Mesh2::from_indexed(&m.positions, &m.triangles)?;
    let ix = mesh.to_indexed();
    // Rows come back in handle order, which from_indexed makes the input order.
    for (row, &f) in ix.face_ids.iter().enumerate() {
        mesh.set_face_tag(f, m.triangle_tags.get(row).copied().unwrap_or(0));
    }
    for &([a, b], tag) in &m.boundary {
        if let Some(e) = mesh.find_edge(ix.vertex_ids[a as usize], ix.vertex_ids[b as usize]) {
            mesh.set_edge_tag(e, tag);
        }
    }
    // Interpolation at an edge's midpoint is the mean of its ends, exactly.
    let attr = |mesh: &mut Mesh2, name: &str, rows: &[f64]| {
        let a = mesh.add_vertex_attribute(name, f64::NAN, Rule::interpolate())?;
        mesh.set_attr_rows(a, rows)?;
        Ok::<_, AttributeError>(a)
    };
    let size = attr(&mut mesh, "size", &m.size)?;
    let reference = mesh.add_vertex_attribute("reference", [f64::NAN; 2], Rule::interpolate())?;
    mesh.set_attr_rows(reference, &m.reference)?;
    let factor = if m.size_factor.is_empty() {
        None
    } else {
        Some(attr(&mut mesh, "size factor", &m.size_factor)?)
    };
    let width = m.data.width;
    let mut column = Vec::with_capacity(n);
    let mut fields = Vec::with_capacity(width);
    for k in 0..width {
        column.clear();
        column.extend((0..n).map(|v| m.data.values[v * width + k]));
        fields.push(attr(&mut mesh, &format!("data {k}"), &column)?);
    }
    let mut w = Work {
        mesh,
        size,
        reference,
        rules,
    };
    // Flip first: a flip often fixes a stretched triangle that a split
    // would only refine.
    let mut rep = AdaptReport {
        flips: make_delaunay_with(&mut w.mesh, &DelaunayOptions::default()).flips,
        ..AdaptReport::default()
    };
    rep.collapses += w.collapse_pass(rules.collapse_below, 0);
    rep.splits += w.split_pass(rules.split_above, usize::MAX);
    if let Some(band) = band {
        let count = w.mesh.n_faces();
        if count > band.hi {
            rep.collapses += w.collapse_pass(band.collapse_below, band.hi);
        } else if count < band.lo {
            rep.splits += w.split_pass(band.split_above, band.lo);
        }
    }
    rep.flips += make_delaunay_with(&mut w.mesh, &DelaunayOptions::default()).flips;

    let ix = w.mesh.to_indexed();
    let boundary = boundary_of(&w.mesh, &ix.vertex_ids);
    let nv = ix.positions.len();
    let mut data = VertexData {
        width,
        values: vec![0.0; nv * width],
    };
    for (k, &f) in fields.iter().enumerate() {
        for (v, x) in w.mesh.attr_rows(f)?.into_iter().enumerate() {
            data.values[v * width + k] = x;
        }
    }
    let out = AdaptMesh {
        positions: ix.positions,
        triangles: ix.faces,
        triangle_tags: ix.face_tags,
        boundary,
        size: w.mesh.attr_rows(w.size)?,
        size_factor: match factor {
            Some(f) => w.mesh.attr_rows(f)?,
            None => Vec::new(),
        },
        reference: w.mesh.attr_rows(w.reference)?,
        data,
    };
    Ok((out, rep, DelaunaySwapper::from_mesh(w.mesh, ix.vertex_ids)))
}

/// Boundary edges (as vertex rows, in the direction of the boundary loop)
/// with their tags.
fn boundary_of(mesh: &Mesh2, rows: &[VertexId]) -> Vec<([u32; 2], u32)> {
    let mut row_of = std::collections::HashMap::with_capacity(rows.len());
    for (i, &v) in rows.iter().enumerate() {
        row_of.insert(v, i as u32);
    }
    let mut out = Vec::new();
    for lp in mesh.boundary_loops() {
        for h in lp {
            let (Some(a), Some(b)) = (mesh.origin(h), mesh.tip(h)) else {
                continue;
            };
            let tag = mesh.edge_tag(h.edge()).unwrap_or(0);
            out.push(([row_of[&a], row_of[&b]], tag));
        }
    }
    out
}
