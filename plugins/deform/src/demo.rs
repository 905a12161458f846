//! The built-in demo domain: the paper's moving bar, meshed from scratch.
//!
//! The box `[0, 10] × [0, 5]` with the bar `[3, 7] × [1.5, 2]` cut out is
//! meshed by a constrained Delaunay triangulation of a graded boundary
//! discretization (fine on the bar, coarse on the box), refined (Ruppert/Chew,
//! 25° minimum angle) until about 7,000 triangles, so `halfmesh-deform demo`
//! needs no input file. The motion is the bench case's: the bar moves 2.4 up,
//! closing 80% of its gap to the top wall.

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

fn polyline(cdt: &mut ConstrainedDelaunayTriangulation<Point2<f64>>, corners: &[[f64; 2]], h: f64) {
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
}

/// Meshes the moving-bar domain.
///
/// `bar_spacing` and `box_spacing` set the boundary discretization; the
/// defaults of [`moving_bar`] give about 7,000 triangles.
pub fn moving_bar_with(bar_spacing: f64, box_spacing: f64, max_area: f64) -> Domain {
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let outer = [[0.0, 0.0], [10.0, 0.0], [10.0, 5.0], [0.0, 5.0]];
    let bar = [[3.0, 1.5], [7.0, 1.5], [7.0, 2.0], [3.0, 2.0]];
    polyline(&mut cdt, &outer, box_spacing);
    polyline(&mut cdt, &bar, bar_spacing);
    let result = cdt.refine(
        RefinementParameters::<f64>::new()
            .exclude_outer_faces(true)
            .keep_constraint_edges()
            .with_angle_limit(AngleLimit::from_deg(25.0))
            .with_max_allowed_area(max_area),
    );
    let excluded: HashSet<_> = result.excluded_faces.iter().copied().collect();

    let mut index = vec![u32::MAX; cdt.num_vertices()];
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
    let on_bar = |p: [f64; 2]| (3.0..=7.0).contains(&p[0]) && (1.5..=2.0).contains(&p[1]);
    let mut vertex_tags = vec![0u32; positions.len()];
    let mut boundary_edges = Vec::new();
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if !directed.contains(&(b, a)) {
                let tag = if on_bar(positions[a as usize]) { 2 } else { 1 };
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
        groups: vec!["outer".into(), "bar".into()],
        vertex_tags,
        boundary_edges,
    }
}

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
}
