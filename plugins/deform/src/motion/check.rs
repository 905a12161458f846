//! The path checked frame by frame before any work: at every frame the
//! boundary does not self-intersect (exact segment tests), and every
//! boundary loop keeps the nesting it had in the initial mesh (a body stays
//! inside the domain's outer loop and outside every other body), tested by
//! exact ray crossing counts from one vertex of each loop. Without
//! crossings a loop lies wholly inside or outside another, so one vertex
//! decides for the whole loop.

use super::grid::{check_edges, EdgeGrid};
use super::{Motion, MotionError};

/// The boundary loops (connected components of the boundary edges).
struct Loops {
    /// Loop of every edge.
    of_edge: Vec<u32>,
    /// One vertex per loop, whose position decides its nesting.
    probe: Vec<u32>,
    /// Per loop: its group names (`bar`, `outer`) or `loop N`.
    names: Vec<String>,
}

impl Loops {
    fn new(n_vertices: usize, edges: &[[u32; 2]], groups: &[(String, Vec<u32>)]) -> Self {
        let mut parent: Vec<u32> = (0..n_vertices as u32).collect();
        fn root(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                let up = parent[parent[v as usize] as usize];
                parent[v as usize] = up;
                v = up;
            }
            v
        }
        for e in edges {
            let (a, b) = (root(&mut parent, e[0]), root(&mut parent, e[1]));
            parent[a.max(b) as usize] = a.min(b);
        }
        // Loops numbered in order of their first edge.
        let mut id_of_root: Vec<u32> = vec![u32::MAX; n_vertices];
        let (mut of_edge, mut probe) = (Vec::with_capacity(edges.len()), Vec::new());
        for e in edges {
            let r = root(&mut parent, e[0]) as usize;
            if id_of_root[r] == u32::MAX {
                id_of_root[r] = probe.len() as u32;
                probe.push(e[0]);
            }
            of_edge.push(id_of_root[r]);
        }
        let mut names: Vec<Vec<&str>> = vec![Vec::new(); probe.len()];
        for (name, verts) in groups {
            let mut loops: Vec<u32> = verts
                .iter()
                .filter(|&&v| (v as usize) < n_vertices)
                .map(|&v| id_of_root[root(&mut parent, v) as usize])
                .filter(|&l| l != u32::MAX)
                .collect();
            loops.sort_unstable();
            loops.dedup();
            for l in loops {
                names[l as usize].push(name);
            }
        }
        let names = names
            .into_iter()
            .enumerate()
            .map(|(l, n)| {
                if n.is_empty() {
                    format!("loop {l}")
                } else {
                    n.join("+")
                }
            })
            .collect();
        Loops {
            of_edge,
            probe,
            names,
        }
    }

    /// Per loop, the other loops around its probe vertex at `positions`
    /// (ascending). Valid once the boundary is known not to self-intersect.
    fn nesting(
        &self,
        grid: &mut EdgeGrid,
        positions: &[[f64; 2]],
        edges: &[[u32; 2]],
    ) -> Vec<Vec<u32>> {
        let mut parity = vec![false; self.probe.len()];
        (0..self.probe.len())
            .map(|l| {
                parity.fill(false);
                let q = positions[self.probe[l] as usize];
                grid.ray(positions, edges, q, |e| {
                    let m = self.of_edge[e] as usize;
                    parity[m] = !parity[m];
                });
                parity[l] = false;
                (0..parity.len() as u32)
                    .filter(|&m| parity[m as usize])
                    .collect()
            })
            .collect()
    }
}

impl Motion {
    /// Checks the path frame by frame, `k = 0..=n` at
    /// [`Motion::frame_time`]`(k, n)`: at the targets of every frame the
    /// boundary does not self-intersect (exact segment tests), and every
    /// boundary loop keeps the nesting of the initial mesh: a moved body (a
    /// boundary loop containing a moved vertex) stays strictly inside the
    /// domain's outer loop and outside every other body (exact
    /// point-in-polygon by `orient2d` ray crossings). `boundary_edges` are
    /// the mesh's boundary edges (vertex pairs, as
    /// [`crate::topology::boundary_edges`] gives them). The error names the
    /// frame, its time and the edges or groups involved. Near linear per
    /// frame: edges are bucketed on a grid, and only pairs with a moved
    /// edge are retested after frame 0.
    pub fn check_path(
        &self,
        positions: &[[f64; 2]],
        boundary_edges: &[[u32; 2]],
        groups: &[(String, Vec<u32>)],
        n: usize,
    ) -> Result<(), MotionError> {
        let edges = boundary_edges;
        check_edges(positions.len(), edges)?;
        let loops = Loops::new(positions.len(), edges, groups);
        let mut grid = EdgeGrid::new(positions, edges);
        grid.fill(positions, edges);
        let initial = loops.nesting(&mut grid, positions, edges);
        let mut moved_vertex = vec![false; positions.len()];
        for m in &self.moves {
            if let Some((_, verts)) = groups.iter().find(|g| g.0 == m.boundary) {
                for &v in verts {
                    if let Some(f) = moved_vertex.get_mut(v as usize) {
                        *f = true;
                    }
                }
            }
        }
        let moved_edge: Vec<bool> = edges
            .iter()
            .map(|e| moved_vertex[e[0] as usize] || moved_vertex[e[1] as usize])
            .collect();
        let mut x = positions.to_vec();
        for frame in 0..=n {
            let time = self.frame_time(frame, n);
            let at_frame = |source| MotionError::AtFrame {
                frame,
                time,
                source: Box::new(source),
            };
            let targets = self.resolve_at(positions, groups, time).map_err(at_frame)?;
            for &(v, p) in &targets {
                x[v as usize] = p;
            }
            grid.fill(&x, edges);
            // Two fixed edges keep their relation: frame 0 checks every
            // pair once, later frames only those with a moved edge.
            let skip = |i: usize, j: usize| frame > 0 && !moved_edge[i] && !moved_edge[j];
            if let Some((i, j)) = grid.find_crossing(&x, edges, skip) {
                let body = |e: usize| loops.names[loops.of_edge[e] as usize].clone();
                return Err(MotionError::Crossing {
                    frame,
                    time,
                    a: edges[i],
                    a_body: body(i),
                    b: edges[j],
                    b_body: body(j),
                });
            }
            let now = loops.nesting(&mut grid, &x, edges);
            for (l, (was, is)) in initial.iter().zip(&now).enumerate() {
                if was == is {
                    continue;
                }
                let vertex = loops.probe[l];
                let name = |m: u32| loops.names[m as usize].clone();
                if let Some(&left) = was.iter().find(|m| !is.contains(m)) {
                    return Err(MotionError::LeavesDomain {
                        frame,
                        time,
                        body: name(l as u32),
                        vertex,
                        container: name(left),
                    });
                }
                if let Some(&entered) = is.iter().find(|m| !was.contains(m)) {
                    return Err(MotionError::Overlap {
                        frame,
                        time,
                        body: name(l as u32),
                        other: name(entered),
                        vertex,
                    });
                }
            }
        }
        Ok(())
    }
}
