//! Between files and the frame loop: the loop's state built from a mesh
//! read from disk (boundary groups from its line elements, vertex fields),
//! targets along a motion's path, and the state written back as a mesh
//! with its groups.

use std::collections::HashMap;

use halfmesh::io::MeshData;

use crate::adapt::{AdaptMesh, BoundaryEdits, VertexData};
use crate::frames::{FrameView, TargetsAt, PREVIOUS_COLUMNS};
use crate::motion::{AlongBoundary, Motion, MotionError, Slides};
use crate::topology::boundary_edges;

/// A per-vertex field carried along the path (`components` values per
/// vertex, vertex after vertex).
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Its name.
    pub name: String,
    /// Values per vertex (1 for scalars, 3 for vectors).
    pub components: usize,
    /// The values.
    pub values: Vec<f64>,
}

/// The start of a path: the loop's state and the names of its boundary tags.
#[derive(Clone, Debug)]
pub struct Start {
    /// The state at the first frame.
    pub state: AdaptMesh,
    /// `(tag, name)` of the boundary groups.
    pub names: Vec<(u32, String)>,
    /// The fields' names and widths, in column order after the previous
    /// positions.
    pub fields: Vec<(String, usize)>,
}

/// The loop's state for a planar `mesh` (its line elements tag the
/// boundary; untagged boundary edges get tag 0) carrying `fields`.
pub fn start(mesh: &MeshData, fields: &[Field]) -> Result<Start, String> {
    let positions = mesh.positions_2d();
    let n = positions.len();
    if let Some(msg) = crate::topology::unused_vertices_error(n, &mesh.triangles) {
        return Err(msg);
    }
    let mut tag_of = HashMap::with_capacity(mesh.lines.len());
    for (l, &t) in mesh.lines.iter().zip(&mesh.line_tags) {
        tag_of.insert((l[0].min(l[1]), l[0].max(l[1])), t);
    }
    let boundary: Vec<([u32; 2], u32)> = boundary_edges(&mesh.triangles)
        .into_iter()
        .map(|e| {
            let t = tag_of.get(&(e[0].min(e[1]), e[0].max(e[1])));
            (e, t.copied().unwrap_or(0))
        })
        .collect();
    let mut tags: Vec<u32> = boundary.iter().map(|b| b.1).filter(|&t| t != 0).collect();
    tags.sort_unstable();
    tags.dedup();
    let names = tags
        .into_iter()
        .map(|t| {
            let name = mesh
                .group_name(1, t)
                .map_or_else(|| t.to_string(), str::to_owned);
            (t, name)
        })
        .collect();
    let width = PREVIOUS_COLUMNS + fields.iter().map(|f| f.components).sum::<usize>();
    let mut data = VertexData::new(width);
    data.values = vec![0.0; n * width];
    let mut col = PREVIOUS_COLUMNS;
    for f in fields {
        if f.components == 0 || f.values.len() != n * f.components {
            return Err(format!(
                "field {} has {} values for {n} vertices of {} components",
                f.name,
                f.values.len(),
                f.components
            ));
        }
        for v in 0..n {
            for c in 0..f.components {
                data.values[v * width + col + c] = f.values[v * f.components + c];
            }
        }
        col += f.components;
    }
    let triangle_tags = if mesh.triangle_tags.len() == mesh.triangles.len() {
        mesh.triangle_tags.clone()
    } else {
        vec![0; mesh.triangles.len()]
    };
    Ok(Start {
        state: AdaptMesh {
            size: vec![0.0; n],
            size_factor: Vec::new(),
            reference: positions.clone(),
            positions,
            triangles: mesh.triangles.clone(),
            triangle_tags,
            boundary,
            data,
        },
        names,
        fields: fields
            .iter()
            .map(|f| (f.name.clone(), f.components))
            .collect(),
    })
}

/// Removes the line elements of `mesh` that are not boundary edges (an
/// embedded curve of Gmsh: an interface, a crack, a probe line), and the
/// names of groups left with no line. The method keeps and moves boundary
/// groups only: such a line would neither follow the swaps, splits and
/// collapses nor constrain them. Returns, per group with lines inside, its
/// name (its tag when unnamed, `untagged` for tag 0) and how many of its
/// lines were removed, in tag order, so that the caller can say so.
pub fn drop_interior_lines(mesh: &mut MeshData) -> Vec<(String, usize)> {
    let key = |e: [u32; 2]| (e[0].min(e[1]), e[0].max(e[1]));
    let on_boundary: std::collections::HashSet<(u32, u32)> = boundary_edges(&mesh.triangles)
        .into_iter()
        .map(key)
        .collect();
    let mut removed: std::collections::BTreeMap<u32, usize> = Default::default();
    let (mut lines, mut tags) = (Vec::new(), Vec::new());
    for (&l, &t) in mesh.lines.iter().zip(&mesh.line_tags) {
        if on_boundary.contains(&key(l)) {
            lines.push(l);
            tags.push(t);
        } else {
            *removed.entry(t).or_default() += 1;
        }
    }
    if removed.is_empty() {
        return Vec::new();
    }
    let named = removed
        .iter()
        .map(|(&t, &n)| {
            let name = match (t, mesh.group_name(1, t)) {
                (_, Some(name)) => name.to_owned(),
                (0, None) => "untagged".to_owned(),
                (t, None) => t.to_string(),
            };
            (name, n)
        })
        .collect();
    mesh.groups
        .retain(|g| g.dim != 1 || !removed.contains_key(&g.tag) || tags.contains(&g.tag));
    mesh.lines = lines;
    mesh.line_tags = tags;
    named
}

/// The state as a mesh with the groups of `input`: the triangles with their
/// tags, the tagged boundary edges as line elements.
pub fn to_mesh_data(state: &AdaptMesh, input: &MeshData) -> MeshData {
    let tagged: Vec<&([u32; 2], u32)> = state.boundary.iter().filter(|b| b.1 != 0).collect();
    MeshData {
        positions: state.positions.iter().map(|p| [p[0], p[1], 0.0]).collect(),
        triangles: state.triangles.clone(),
        triangle_tags: state.triangle_tags.clone(),
        lines: tagged.iter().map(|b| b.0).collect(),
        line_tags: tagged.iter().map(|b| b.1).collect(),
        groups: input.groups.clone(),
    }
}

/// Where the boundary goes along a path: a motion file's moves, or
/// explicit targets (CSV, a target mesh) reached in a straight line.
#[derive(Clone, Debug)]
pub enum Source {
    /// A motion file, with the walls it drags along their lines
    /// ([`Motion::slides`] on the initial mesh).
    Motion(Box<Motion>, Slides),
    /// Explicit targets `(vertex, position)`.
    Targets(Vec<(u32, [f64; 2])>),
}

impl Source {
    /// Frames to follow when none are asked for: the motion's own, else 1.
    pub fn frame_count(&self) -> usize {
        match self {
            Source::Motion(m, _) => m.frame_count(),
            Source::Targets(_) => 1,
        }
    }

    /// The times of `n` frames (frame 0 first) and the targets along them;
    /// `positions` and `boundary_edges` are the initial mesh's (explicit
    /// targets find their vertices by position, and carry their
    /// displacements along the boundary edges to the vertices splits add).
    pub fn schedule(
        &self,
        positions: &[[f64; 2]],
        boundary_edges: &[[u32; 2]],
        n: usize,
    ) -> (Vec<f64>, Box<TargetsAt<'_>>) {
        match self {
            Source::Motion(m, slides) => (
                (0..=n).map(|k| m.frame_time(k, n)).collect(),
                motion_targets(m, slides.clone()),
            ),
            Source::Targets(t) => (
                (0..=n).map(|k| k as f64 / n as f64).collect(),
                explicit_targets(positions, boundary_edges, t),
            ),
        }
    }

    /// Which boundary edges the adaptation may edit: all for a motion
    /// file; for explicit targets, splits only (a collapse would take out a
    /// named vertex whose target need not lie in line with its
    /// neighbours').
    pub fn boundary_edits(&self) -> BoundaryEdits {
        match self {
            Source::Motion(..) => BoundaryEdits::All,
            Source::Targets(_) => BoundaryEdits::Splits,
        }
    }
}

/// Targets along `motion`'s path (see [`TargetsAt`]), with the walls it
/// drags along their lines.
pub fn motion_targets(motion: &Motion, slides: Slides) -> Box<TargetsAt<'_>> {
    Box::new(move |reference, groups, t| motion.resolve_sliding(reference, groups, t, &slides))
}

/// Targets that move straight from each vertex's position to an explicit
/// target (CSV or target-mesh motions), over times `0..1`. Vertices are
/// recognised by their exact reference position, which an input vertex
/// keeps through the adaptation; a vertex a split adds on a moved boundary
/// edge moves by the linear interpolation of the edge's end displacements
/// ([`AlongBoundary`]).
pub fn explicit_targets(
    positions: &[[f64; 2]],
    boundary_edges: &[[u32; 2]],
    targets: &[(u32, [f64; 2])],
) -> Box<TargetsAt<'static>> {
    let mut by_place: HashMap<[u64; 2], [f64; 2]> = HashMap::with_capacity(targets.len());
    for &(v, p) in targets {
        if let Some(x) = positions.get(v as usize) {
            by_place.insert([x[0].to_bits(), x[1].to_bits()], p);
        }
    }
    let along = AlongBoundary::new(positions, boundary_edges, targets);
    Box::new(move |reference, _groups, t| {
        let mut out = Vec::new();
        for (v, x) in reference.iter().enumerate() {
            if let Some(p) = by_place.get(&[x[0].to_bits(), x[1].to_bits()]) {
                out.push((
                    v as u32,
                    [x[0] + t * (p[0] - x[0]), x[1] + t * (p[1] - x[1])],
                ));
            } else if let Some(d) = along.displacement(*x) {
                out.push((v as u32, [x[0] + t * d[0], x[1] + t * d[1]]));
            }
        }
        Ok::<_, MotionError>(out)
    })
}

/// The mesh velocity `(x_k − x_{k−1}) / Δt` of every vertex of a frame.
pub fn velocity(f: &FrameView) -> Vec<[f64; 3]> {
    let w = f.mesh.data.width;
    let dt = if f.dt > 0.0 { f.dt } else { 1.0 };
    f.mesh
        .positions
        .iter()
        .enumerate()
        .map(|(v, p)| {
            let q = &f.mesh.data.values[v * w..v * w + 2];
            [(p[0] - q[0]) / dt, (p[1] - q[1]) / dt, 0.0]
        })
        .collect()
}

/// Every vertex's displacement from its reference (initial) position.
pub fn displacement(m: &AdaptMesh) -> Vec<[f64; 3]> {
    m.positions
        .iter()
        .zip(&m.reference)
        .map(|(p, r)| [p[0] - r[0], p[1] - r[1], 0.0])
        .collect()
}

/// The carried fields of a state, by name, as flat arrays.
pub fn fields_of(m: &AdaptMesh, fields: &[(String, usize)]) -> Vec<Field> {
    let w = m.data.width;
    let n = m.positions.len();
    let mut col = PREVIOUS_COLUMNS;
    let mut out = Vec::new();
    for (name, c) in fields {
        let mut values = Vec::with_capacity(n * c);
        for v in 0..n {
            values.extend_from_slice(&m.data.values[v * w + col..v * w + col + c]);
        }
        out.push(Field {
            name: name.clone(),
            components: *c,
            values,
        });
        col += c;
    }
    out
}

/// Writes `mesh` to `path` in the format its extension names, with the
/// `fields` as `$NodeData` when that is MSH (other formats have no place
/// for them; the VTK frames carry them as point data).
pub fn write_final(
    path: &std::path::Path,
    mesh: &MeshData,
    fields: &[Field],
    inputs: &[&std::path::Path],
) -> Result<(), halfmesh::io::IoError> {
    let is_msh = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("msh"));
    if !is_msh || fields.is_empty() {
        return halfmesh::io::write_guarded(path, mesh, None, inputs);
    }
    let data: Vec<halfmesh::io::msh::NodeData> = fields
        .iter()
        .map(|f| halfmesh::io::msh::NodeData {
            name: f.name.clone(),
            components: f.components,
            values: f.values.clone(),
        })
        .collect();
    halfmesh::io::msh::write_msh_with_data(path, mesh, &data, inputs)
}
