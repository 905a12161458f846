//! Counts, components, boundary loops and genus of a half-edge mesh.

use halfmesh::io::MeshData;
use halfmesh::{FaceId, Mesh, Point};
use serde::Serialize;
use slotmap::SecondaryMap;

/// One connected component (faces joined across edges).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct Component {
    /// Vertices used by the component's faces.
    pub vertices: usize,
    /// Edges of the component.
    pub edges: usize,
    /// Faces of the component.
    pub faces: usize,
    /// Boundary loops of the component.
    pub boundary_loops: usize,
    /// True when the component has no boundary.
    pub closed: bool,
    /// `V − E + F` of the component.
    pub euler_characteristic: i64,
    /// `(2 − χ − b) / 2`: every component of a built mesh is an orientable manifold,
    /// so this is its genus (`None` only if the counts are inconsistent).
    pub genus: Option<i64>,
}

/// One boundary loop.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct BoundaryLoop {
    /// Number of edges (= vertices) of the loop.
    pub edges: usize,
    /// Index of the component it bounds.
    pub component: usize,
    /// Names of the groups of its edges, in order of first appearance (`#T` for a
    /// tag without a name).
    pub groups: Vec<String>,
    /// Edges of the loop that belong to no group.
    pub untagged_edges: usize,
}

/// Topology of a whole mesh.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Topology {
    /// Vertices, isolated ones included.
    pub vertices: usize,
    /// Edges.
    pub edges: usize,
    /// Faces (triangles).
    pub faces: usize,
    /// Vertices without any edge (not part of a component).
    pub isolated_vertices: usize,
    /// `V − E + F` of the whole mesh (isolated vertices included).
    pub euler_characteristic: i64,
    /// The connected components, largest first.
    pub components: Vec<Component>,
    /// The boundary loops, in the order of their components.
    pub boundary_loops: Vec<BoundaryLoop>,
}

/// The name of line tag `t` for reports.
pub fn line_group_name(data: &MeshData, t: u32) -> String {
    data.group_name(1, t)
        .map(str::to_string)
        .unwrap_or_else(|| format!("#{t}"))
}

/// Labels every face with its component number, returning the number of components.
fn label_components<P: Point>(mesh: &Mesh<P>) -> (SecondaryMap<FaceId, usize>, usize) {
    let mut label = SecondaryMap::with_capacity(mesh.n_faces());
    let mut n = 0;
    let mut stack = Vec::new();
    for f in mesh.faces() {
        if label.contains_key(f) {
            continue;
        }
        label.insert(f, n);
        stack.push(f);
        while let Some(g) = stack.pop() {
            for h in mesh.face_halfedges(g).into_iter().flatten() {
                if let Some(k) = mesh.face(h.twin()) {
                    if !label.contains_key(k) {
                        label.insert(k, n);
                        stack.push(k);
                    }
                }
            }
        }
        n += 1;
    }
    (label, n)
}

/// Computes the topology of `mesh`; group names come from `data`.
pub fn topology<P: Point>(mesh: &Mesh<P>, data: &MeshData) -> Topology {
    let (label, n) = label_components(mesh);
    let mut comps = vec![Component::default(); n];
    let mut isolated = 0;
    for v in mesh.vertices() {
        match mesh.vertex_faces(v).next().and_then(|f| label.get(f)) {
            Some(&c) => comps[c].vertices += 1,
            None => isolated += 1,
        }
    }
    for e in mesh.edges() {
        let [h0, h1] = e.halfedges();
        if let Some(&c) = mesh.face(h0).or(mesh.face(h1)).and_then(|f| label.get(f)) {
            comps[c].edges += 1;
        }
    }
    for (_, &c) in &label {
        comps[c].faces += 1;
    }
    let mut loops = Vec::new();
    for lp in mesh.boundary_loops() {
        let component = lp
            .first()
            .and_then(|h| mesh.face(h.twin()))
            .and_then(|f| label.get(f).copied())
            .unwrap_or(0);
        if let Some(c) = comps.get_mut(component) {
            c.boundary_loops += 1;
        }
        let mut tags: Vec<u32> = Vec::new();
        let mut untagged_edges = 0;
        for h in &lp {
            match mesh.edge_tag(h.edge()).unwrap_or(0) {
                0 => untagged_edges += 1,
                t if !tags.contains(&t) => tags.push(t),
                _ => {}
            }
        }
        loops.push((
            component,
            BoundaryLoop {
                edges: lp.len(),
                component,
                groups: tags.iter().map(|&t| line_group_name(data, t)).collect(),
                untagged_edges,
            },
        ));
    }
    for c in &mut comps {
        c.closed = c.boundary_loops == 0;
        c.euler_characteristic = c.vertices as i64 - c.edges as i64 + c.faces as i64;
        let twice = 2 - c.euler_characteristic - c.boundary_loops as i64;
        c.genus = (twice >= 0 && twice % 2 == 0).then_some(twice / 2);
    }
    // Largest first; a stable sort keeps the mesh order among equals.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&c| std::cmp::Reverse(comps[c].faces));
    let mut new_index = vec![0; n];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    let components = order.iter().map(|&c| comps[c].clone()).collect();
    for (c, l) in &mut loops {
        l.component = new_index.get(*c).copied().unwrap_or(0);
    }
    loops.sort_by_key(|(_, l)| l.component);
    Topology {
        vertices: mesh.n_vertices(),
        edges: mesh.n_edges(),
        faces: mesh.n_faces(),
        isolated_vertices: isolated,
        euler_characteristic: mesh.euler_characteristic(),
        components,
        boundary_loops: loops.into_iter().map(|(_, l)| l).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfmesh::Mesh3;

    /// A closed octahedron and an open single triangle, far apart.
    #[test]
    fn components_genus_and_loops() {
        let mut p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let mut t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        p.extend([
            [5.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [5.0, 1.0, 0.0],
            [9.0, 9.0, 9.0],
        ]);
        t.insert(0, [6, 7, 8]);
        let m = Mesh3::from_indexed(&p, &t).unwrap();
        let top = topology(&m, &MeshData::default());
        assert_eq!((top.vertices, top.edges, top.faces), (10, 15, 9));
        assert_eq!(top.isolated_vertices, 1);
        assert_eq!(top.euler_characteristic, 10 - 15 + 9);
        assert_eq!(top.components.len(), 2);
        let oct = &top.components[0];
        assert_eq!((oct.vertices, oct.edges, oct.faces), (6, 12, 8));
        assert!(oct.closed);
        assert_eq!((oct.euler_characteristic, oct.genus), (2, Some(0)));
        let tri = &top.components[1];
        assert_eq!(
            (tri.boundary_loops, tri.euler_characteristic, tri.genus),
            (1, 1, Some(0))
        );
        assert_eq!(top.boundary_loops.len(), 1);
        assert_eq!(top.boundary_loops[0].component, 1);
        assert_eq!(top.boundary_loops[0].edges, 3);
        assert_eq!(top.boundary_loops[0].untagged_edges, 3);
    }
}
