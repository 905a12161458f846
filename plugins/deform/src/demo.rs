//! The built-in demo domain: the paper's moving bar, meshed from scratch.
//!
//! The box `[0, 10] × [0, 5]` with the bar `[3, 7] × [1.5, 2]` cut out is
//! meshed by a constrained Delaunay triangulation of a graded boundary
//! discretization (fine on the bar, coarse on the box), refined (Ruppert/Chew,
//! 25° minimum angle) until about 7,000 triangles, so `halfmesh-deform demo`
//! needs no input file. The motion is the bench case's: the bar moves 2.4 up,
//! closing 80% of its gap to the top wall.

use spade::handles::FixedVertexHandle;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};
use std::collections::HashSet;

/// A planar meshed domain with named boundary groups.
#[derive(Clone, Debug)]
pub struct Domain {
    /// Vertex positions.
    pub positions: Vec<[f64; 2]>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Group names; tag `k` (1-based) is `groups[k - 1]`.
    pub groups: Vec<String>,
    /// Boundary group tag of every vertex (0 for interior vertices).
    pub vertex_tags: Vec<u32>,
    /// Boundary edges with their group tag.
    pub boundary_edges: Vec<([u32; 2], u32)>,
}

/// The bar's motion in the demo: a translation by this vector.
pub const BAR_TRANSLATION: [f64; 2] = [0.0, 2.4];

/// Inserts the closed polygon `corners`, each side cut into pieces of at
/// most `h`, as constraint edges; returns the inserted vertices' handles.
fn polyline(
    cdt: &mut ConstrainedDelaunayTriangulation<Point2<f64>>,
    corners: &[[f64; 2]],
    h: f64,
) -> Vec<FixedVertexHandle> {
    let mut handles = Vec::new();
    for (k, a) in corners.iter().enumerate() {
        let b = corners[(k + 1) % corners.len()];
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let n = (len / h).ceil().max(1.0) as usize;
        for i in 0..n {
            let t = i as f64 / n as f64;
            let p = Point2::new(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            // Points come from a fixed, finite construction: insertion cannot fail.
            if let Ok(v) = cdt.insert(p) {
                handles.push(v);
            }
        }
    }
    for k in 0..handles.len() {
        cdt.add_constraint(handles[k], handles[(k + 1) % handles.len()]);
    }
    handles
}

/// A closed boundary of a domain: its group name, its corners
/// (counter-clockwise or not) and the spacing of its discretization.
pub struct Outline {
    /// Group name.
    pub name: String,
    /// Polygon corners.
    pub corners: Vec<[f64; 2]>,
    /// Longest boundary edge.
    pub spacing: f64,
}

/// Meshes the region inside the first outline and outside the others by a
/// constrained Delaunay triangulation refined (Ruppert/Chew, 25° minimum
/// angle, triangles of at most `max_area`): fine where the outlines are
/// fine, graded towards coarse. Boundary edges are tagged by outline
/// (tag `k + 1` for outline `k`).
pub fn mesh_outlines(outlines: &[Outline], max_area: f64) -> Domain {
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut group_of = std::collections::HashMap::new();
    for (k, o) in outlines.iter().enumerate() {
        for v in polyline(&mut cdt, &o.corners, o.spacing) {
            group_of.insert(v, k as u32 + 1);
        }
    }
    let result = cdt.refine(
        RefinementParameters::<f64>::new()
            .exclude_outer_faces(true)
            .keep_constraint_edges()
            .with_angle_limit(AngleLimit::from_deg(25.0))
            .with_max_allowed_area(max_area),
    );
    let excluded: HashSet<_> = result.excluded_faces.iter().copied().collect();

    let mut index = vec![u32::MAX; cdt.num_vertices()];
    let mut handle_of = Vec::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for f in cdt.inner_faces() {
        if excluded.contains(&f.fix()) {
            continue;
        }
        let mut t = [0u32; 3];
        for (k, v) in f.vertices().iter().enumerate() {
            let i = v.fix().index();
            if index[i] == u32::MAX {
                index[i] = positions.len() as u32;
                let p = v.position();
                positions.push([p.x, p.y]);
                handle_of.push(v.fix());
            }
            t[k] = index[i];
        }
        let [a, b, c] = t.map(|i| positions[i as usize]);
        if halfmesh::geom::orient2d(a, b, c) < 0.0 {
            t.swap(1, 2);
        }
        triangles.push(t);
    }

    // Boundary edges: used by exactly one triangle.
    let mut directed = HashSet::new();
    for t in &triangles {
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]));
        }
    }
    let mut vertex_tags = vec![0u32; positions.len()];
    let mut boundary_edges = Vec::new();
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if !directed.contains(&(b, a)) {
                // Constraint edges are kept whole, so both ends are
                // outline vertices of one outline.
                let tag = group_of.get(&handle_of[a as usize]).copied().unwrap_or(1);
                vertex_tags[a as usize] = tag;
                vertex_tags[b as usize] = tag;
                boundary_edges.push(([a, b], tag));
            }
        }
    }
    boundary_edges.sort_unstable();
    Domain {
        positions,
        triangles,
        groups: outlines.iter().map(|o| o.name.clone()).collect(),
        vertex_tags,
        boundary_edges,
    }
}

/// Meshes the moving-bar domain.
///
/// `bar_spacing` and `box_spacing` set the boundary discretization; the
/// defaults of [`moving_bar`] give about 7,000 triangles.
pub fn moving_bar_with(bar_spacing: f64, box_spacing: f64, max_area: f64) -> Domain {
    mesh_outlines(
        &[
            Outline {
                name: "outer".into(),
                corners: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 5.0], [0.0, 5.0]],
                spacing: box_spacing,
            },
            Outline {
                name: "bar".into(),
                corners: vec![[3.0, 1.5], [7.0, 1.5], [7.0, 2.0], [3.0, 2.0]],
                spacing: bar_spacing,
            },
        ],
        max_area,
    )
}

/// The stirrer: an ellipse with semi-axes 1 and 0.25 (a 96-gon) centred in
/// the box `[-1.5, 1.5]²`, about 8,000 triangles. [`STIRRER_TURN`] turns it.
pub fn stirrer() -> Domain {
    let ellipse = (0..96)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 96.0;
            [a.cos(), 0.25 * a.sin()]
        })
        .collect();
    mesh_outlines(
        &[
            Outline {
                name: "outer".into(),
                corners: vec![[-1.5, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]],
                spacing: 0.1,
            },
            Outline {
                name: "stirrer".into(),
                corners: ellipse,
                spacing: 1.0,
            },
        ],
        STIRRER_MAX_AREA,
    )
}

/// Largest triangle of the stirrer demo's mesh.
const STIRRER_MAX_AREA: f64 = 0.0025;

/// The stirrer demo's motion: degrees and frames (two full turns).
pub const STIRRER_TURN: (f64, usize) = (720.0, 144);

impl Domain {
    /// The domain as a format-neutral mesh: boundary edges become line
    /// elements of named 1D groups (as in a Gmsh file), the triangles one 2D
    /// group `domain`.
    pub fn to_mesh_data(&self) -> halfmesh::io::MeshData {
        use halfmesh::io::{Group, MeshData};
        let mut groups: Vec<Group> = self
            .groups
            .iter()
            .enumerate()
            .map(|(i, n)| Group {
                dim: 1,
                tag: i as u32 + 1,
                name: n.clone(),
            })
            .collect();
        let domain_tag = groups.len() as u32 + 1;
        groups.push(Group {
            dim: 2,
            tag: domain_tag,
            name: "domain".into(),
        });
        MeshData {
            positions: self.positions.iter().map(|p| [p[0], p[1], 0.0]).collect(),
            triangles: self.triangles.clone(),
            triangle_tags: vec![domain_tag; self.triangles.len()],
            lines: self.boundary_edges.iter().map(|(e, _)| *e).collect(),
            line_tags: self.boundary_edges.iter().map(|(_, t)| *t).collect(),
            groups,
        }
    }
}

/// The moving-bar domain at the demo's resolution (about 7,000 triangles).
pub fn moving_bar() -> Domain {
    moving_bar_with(0.037, 0.25, 0.011)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_domain_is_a_valid_annulus() {
        let d = moving_bar();
        let m = halfmesh::Mesh2::from_indexed(&d.positions, &d.triangles).unwrap();
        m.check().unwrap();
        assert_eq!(m.boundary_loops().len(), 2);
        assert_eq!(m.euler_characteristic(), 0);
        assert!(
            (5_000..=9_000).contains(&d.triangles.len()),
            "{} triangles",
            d.triangles.len()
        );
        let bar = d.vertex_tags.iter().filter(|&&t| t == 2).count();
        let outer = d.vertex_tags.iter().filter(|&&t| t == 1).count();
        assert!(
            bar > outer,
            "bar {bar} outer {outer}: the bar is meshed finer"
        );
        let area: f64 = d
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| d.positions[i as usize]);
                halfmesh::geom::signed_area(a, b, c)
            })
            .sum();
        assert!((area - 48.0).abs() < 1e-9, "area {area}");
    }

    #[test]
    fn stirrer_domain_has_its_two_groups() {
        let d = stirrer();
        let m = halfmesh::Mesh2::from_indexed(&d.positions, &d.triangles).unwrap();
        m.check().unwrap();
        assert_eq!(m.boundary_loops().len(), 2);
        let on_ellipse = d.vertex_tags.iter().filter(|&&t| t == 2).count();
        assert_eq!(on_ellipse, 96);
        assert!(
            (4_000..=12_000).contains(&d.triangles.len()),
            "{} triangles",
            d.triangles.len()
        );
    }
}
