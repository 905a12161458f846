//! Refinement and fairing of hole patches with the mesh's validated edits.
//!
//! After a loop is triangulated its patch has only the loop's vertices and
//! long, thin triangles. Following Liepa, the patch is refined until its
//! edges match the surrounding edge length: every patch edge longer than
//! 4/3 of the loop's mean edge length is split at its midpoint
//! ([`Mesh::split`]), then patch edges are flipped ([`Mesh::flip`]) where the
//! two opposite angles sum to more than π (the Delaunay criterion, which
//! evens the triangle shapes), and the two passes repeat until no edge is
//! long. Optional fairing then moves each interior patch vertex to the mean
//! of its neighbours (umbrella smoothing, Gauss–Seidel), which relaxes the
//! patch into a membrane spanning the hole.
//!
//! Only edges with patch faces on both sides are edited, so the faces and
//! vertices of the original mesh never change. On a planar mesh the edits
//! keep their own exact validity rules (a refused split or flip is skipped)
//! and a smoothing move that would invert a face is not made.

use crate::geom::orient2d;
use crate::mesh::{EdgeId, FaceId, Mesh, Point, VertexId};

/// Positions that can be rebuilt from three coordinates (for smoothing).
pub(crate) trait FromXyz: Point {
    fn from_xyz(p: [f64; 3]) -> Self;
}

impl FromXyz for [f64; 3] {
    fn from_xyz(p: [f64; 3]) -> Self {
        p
    }
}

impl FromXyz for [f64; 2] {
    fn from_xyz(p: [f64; 3]) -> Self {
        [p[0], p[1]]
    }
}

/// Rounds of split-then-flip; each at most halves the longest edge, so
/// this bounds a patch to loops about 2¹² times wider than their edges.
const MAX_ROUNDS: usize = 12;
/// Flip sweeps per round.
const FLIP_SWEEPS: usize = 4;
/// Umbrella smoothing sweeps.
const FAIR_SWEEPS: usize = 30;

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The angle at `c` in the triangle `(a, b, c)`.
fn angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (u, v) = (
        [a[0] - c[0], a[1] - c[1], a[2] - c[2]],
        [b[0] - c[0], b[1] - c[1], b[2] - c[2]],
    );
    let d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
        * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 {
        (d / n).clamp(-1.0, 1.0).acos()
    } else {
        0.0
    }
}

/// The patch (face tag) on both sides of `e`, if they agree and are a patch.
fn patch_of<P: Point>(mesh: &Mesh<P>, e: EdgeId) -> Option<u32> {
    let [h, t] = e.halfedges();
    let (f, g) = (mesh.face(h)?, mesh.face(t)?);
    let (a, b) = (mesh.face_tag(f)?, mesh.face_tag(g)?);
    (a != 0 && a == b).then_some(a)
}

fn pos3<P: Point>(mesh: &Mesh<P>, v: VertexId) -> [f64; 3] {
    mesh.position(v).map(|p| p.to_3d()).unwrap_or_default()
}

/// The distinct edges of `faces` with patch faces on both sides.
fn patch_edges<P: Point>(mesh: &Mesh<P>, faces: &[FaceId]) -> Vec<EdgeId> {
    let mut edges: Vec<EdgeId> = faces
        .iter()
        .filter_map(|&f| mesh.face_halfedges(f))
        .flatten()
        .map(|h| h.edge())
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges.retain(|&e| patch_of(mesh, e).is_some());
    edges
}

/// Refines (and with `fair`, smooths) the patches of `mesh`: faces tagged
/// `t > 0` form patch `t`, whose target edge length is `target[t - 1]`.
/// `faces` lists the patch faces; only their neighbourhood is visited, so
/// the cost follows the patches, not the mesh. Returns the vertices added.
pub(crate) fn refine<P: FromXyz>(
    mesh: &mut Mesh<P>,
    mut faces: Vec<FaceId>,
    target: &[f64],
    fair: bool,
) -> usize {
    let mut added: Vec<VertexId> = Vec::new();
    for _ in 0..MAX_ROUNDS {
        let long: Vec<EdgeId> = patch_edges(mesh, &faces)
            .into_iter()
            .filter(|&e| {
                let (Some(t), Some([a, b])) = (patch_of(mesh, e), mesh.edge_vertices(e)) else {
                    return false;
                };
                let l = target.get(t as usize - 1).copied().unwrap_or(f64::INFINITY);
                dist(pos3(mesh, a), pos3(mesh, b)) > 4.0 / 3.0 * l
            })
            .collect();
        if long.is_empty() {
            break;
        }
        for e in long {
            // Refused splits (planar inversion) are simply not made.
            if let Ok(v) = mesh.split(e, None) {
                added.push(v);
                faces.extend(mesh.vertex_faces(v));
            }
        }
        faces.sort_unstable();
        faces.dedup();
        for _ in 0..FLIP_SWEEPS {
            if delaunay_sweep(mesh, &faces) == 0 {
                break;
            }
        }
    }
    if fair {
        smooth(mesh, &added);
    }
    added.len()
}

/// One pass of Delaunay flips over the patch edges; returns the flips made.
fn delaunay_sweep<P: Point>(mesh: &mut Mesh<P>, faces: &[FaceId]) -> usize {
    let mut flips = 0;
    for e in patch_edges(mesh, faces) {
        let [h, t] = e.halfedges();
        let (Some(a), Some(b)) = (mesh.origin(h), mesh.origin(t)) else {
            continue;
        };
        let opposite = |x| mesh.prev(x).and_then(|p| mesh.origin(p));
        let (Some(c), Some(d)) = (opposite(h), opposite(t)) else {
            continue;
        };
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| pos3(mesh, v));
        if angle(pa, pb, pc) + angle(pa, pb, pd) > std::f64::consts::PI + 1e-9
            && mesh.flip(e).is_ok()
        {
            flips += 1;
        }
    }
    flips
}

/// Umbrella smoothing of the new vertices (all their faces are patch faces).
fn smooth<P: FromXyz>(mesh: &mut Mesh<P>, vertices: &[VertexId]) {
    let planar = vertices
        .first()
        .and_then(|&v| mesh.position(v))
        .is_some_and(|p| p.as_planar().is_some());
    let mut ring: Vec<[f64; 3]> = Vec::new();
    for _ in 0..FAIR_SWEEPS {
        for &v in vertices {
            ring.clear();
            ring.extend(mesh.neighbors(v).map(|w| pos3(mesh, w)));
            if ring.is_empty() {
                continue;
            }
            let k = ring.len() as f64;
            let mean = ring.iter().fold([0.0; 3], |s, p| {
                [s[0] + p[0] / k, s[1] + p[1] / k, s[2] + p[2] / k]
            });
            let old = mesh.position(v);
            mesh.set_position(v, P::from_xyz(mean));
            if planar && !faces_ccw(mesh, v) {
                if let Some(o) = old {
                    mesh.set_position(v, o);
                }
            }
        }
    }
}

/// Every face at `v` is strictly counter-clockwise (planar meshes).
fn faces_ccw<P: Point>(mesh: &Mesh<P>, v: VertexId) -> bool {
    let faces: Vec<FaceId> = mesh.vertex_faces(v).collect();
    faces.iter().all(|&f| {
        mesh.face_positions(f)
            .and_then(|q| {
                let [a, b, c] = q.map(|p| p.as_planar());
                Some(orient2d(a?, b?, c?) > 0.0)
            })
            .unwrap_or(false)
    })
}
