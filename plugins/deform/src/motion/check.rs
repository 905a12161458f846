//! The path checked frame by frame before any work: at every frame the
//! boundary does not self-intersect (exact segment tests), and every
//! boundary loop keeps the nesting it had in the initial mesh (a body stays
//! inside the domain's outer loop and outside every other body), tested by
//! exact ray crossing counts from one vertex of each loop. Without
//! crossings a loop lies wholly inside or outside another, so one vertex
//! decides for the whole loop.

use super::grid::{check_edges, edges_meet, ray_crosses, EdgeGrid, SparseCells};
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
}

/// The path checker's state: after frame 0 the fixed edges are bucketed
/// once in `grid` and the moving ones every frame in `moving`, on the same
/// layout (at frame 0, `grid` holds every edge).
struct PathCheck<'a> {
    edges: &'a [[u32; 2]],
    loops: Loops,
    grid: EdgeGrid,
    moving: SparseCells,
    moving_edges: Vec<u32>,
    /// Per edge: the ray that saw it last (an edge spans several cells).
    seen: Vec<u32>,
    ray: u32,
}

impl PathCheck<'_> {
    /// The first crossing of a moving edge with any other edge at `x`,
    /// cell by cell: each moving edge against the fixed edges and the later
    /// moving edges of its cells.
    fn moving_crossing(&self, x: &[[f64; 2]]) -> Option<(usize, usize)> {
        for run in self.moving.cells() {
            let fixed = self.grid.cell(run[0].0 as usize);
            for (k, &(_, i)) in run.iter().enumerate() {
                let e = self.edges[i as usize];
                let later = run[k + 1..].iter().map(|m| m.1);
                for j in fixed.iter().copied().chain(later) {
                    if edges_meet(x, e, self.edges[j as usize]) {
                        return Some((i.min(j) as usize, i.max(j) as usize));
                    }
                }
            }
        }
        None
    }

    /// Per loop, the other loops around its probe vertex at `x`
    /// (ascending), counting exact ray crossings of every edge. Valid once
    /// the boundary is known not to self-intersect.
    fn nesting(&mut self, x: &[[f64; 2]]) -> Vec<Vec<u32>> {
        let mut hits = Vec::new();
        (0..self.loops.probe.len())
            .map(|l| {
                self.ray = self.ray.wrapping_add(1);
                if self.ray == 0 {
                    self.seen.fill(0);
                    self.ray = 1;
                }
                let q = x[self.loops.probe[l] as usize];
                let cells = self.grid.ray_cells(q);
                let fixed = cells
                    .clone()
                    .flat_map(|c| self.grid.cell(c).iter().copied());
                let moving = self.moving.range(cells).iter().map(|m| m.1);
                hits.clear();
                for i in fixed.chain(moving) {
                    let i = i as usize;
                    if self.seen[i] == self.ray {
                        continue;
                    }
                    self.seen[i] = self.ray;
                    let e = self.edges[i];
                    let m = self.loops.of_edge[i];
                    if m as usize != l && ray_crosses(x[e[0] as usize], x[e[1] as usize], q) {
                        hits.push(m);
                    }
                }
                // Inside the loops crossed an odd number of times.
                hits.sort_unstable();
                let mut inside = Vec::new();
                for run in hits.chunk_by(|a, b| a == b) {
                    if run.len() % 2 == 1 {
                        inside.push(run[0]);
                    }
                }
                inside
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
    /// frame, its time and the edges or groups involved.
    ///
    /// Near linear: edges are bucketed on a grid; frame 0 tests every pair
    /// of neighbouring edges, later frames only those with a moving edge
    /// (two fixed edges keep their relation), rebucketing only the moving
    /// edges.
    pub fn check_path(
        &self,
        positions: &[[f64; 2]],
        boundary_edges: &[[u32; 2]],
        groups: &[(String, Vec<u32>)],
        n: usize,
    ) -> Result<(), MotionError> {
        let edges = boundary_edges;
        check_edges(positions.len(), edges)?;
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
        let slides = self.slides(positions, edges, groups);
        for v in slides.members(positions, groups) {
            moved_vertex[v as usize] = true;
        }
        let is_moving = |e: &[u32; 2]| moved_vertex[e[0] as usize] || moved_vertex[e[1] as usize];
        let (moving_edges, fixed_edges): (Vec<u32>, Vec<u32>) =
            (0..edges.len() as u32).partition(|&i| is_moving(&edges[i as usize]));
        let all: Vec<u32> = (0..edges.len() as u32).collect();
        let mut grid = EdgeGrid::new(positions, edges);
        grid.fill(positions, edges, &all);
        let mut check = PathCheck {
            edges,
            loops: Loops::new(positions.len(), edges, groups),
            grid,
            moving: SparseCells::default(),
            moving_edges,
            seen: vec![0; edges.len()],
            ray: 0,
        };
        let initial = check.nesting(positions);
        let mut x = positions.to_vec();
        for frame in 0..=n {
            let time = self.frame_time(frame, n);
            let targets = self
                .resolve_sliding(positions, groups, time, &slides)
                .map_err(|source| match source {
                    // The same at every frame: no frame to name.
                    MotionError::UnknownGroup { .. } => source,
                    _ => MotionError::AtFrame {
                        frame,
                        time,
                        source: Box::new(source),
                    },
                })?;
            for &(v, p) in &targets {
                x[v as usize] = p;
            }
            let crossing = if frame == 0 {
                // Every pair once: frame 0 may differ from the mesh anywhere.
                check.grid.fill(&x, edges, &all);
                let crossing = check.grid.find_crossing(&x, edges);
                check.grid.fill(positions, edges, &fixed_edges);
                check
                    .moving
                    .fill(&check.grid, &x, edges, &check.moving_edges);
                crossing
            } else {
                check
                    .moving
                    .fill(&check.grid, &x, edges, &check.moving_edges);
                check.moving_crossing(&x)
            };
            let now = check.nesting(&x);
            let mut nesting = None;
            for (l, (was, is)) in initial.iter().zip(&now).enumerate() {
                if was == is {
                    continue;
                }
                let vertex = check.loops.probe[l];
                let name = |m: u32| check.loops.names[m as usize].clone();
                if let Some(&left) = was.iter().find(|m| !is.contains(m)) {
                    nesting = Some(MotionError::LeavesDomain {
                        frame,
                        time,
                        body: name(l as u32),
                        vertex,
                        container: name(left),
                    });
                } else if let Some(&entered) = is.iter().find(|m| !was.contains(m)) {
                    nesting = Some(MotionError::Overlap {
                        frame,
                        time,
                        body: name(l as u32),
                        other: name(entered),
                        vertex,
                    });
                }
                if nesting.is_some() {
                    break;
                }
            }
            if let Some((i, j)) = crossing {
                // A loop of several groups (walls) also names the edge's own.
                let body = |e: usize| {
                    let whole = &check.loops.names[check.loops.of_edge[e] as usize];
                    let own = groups
                        .iter()
                        .find(|(_, v)| edges[e].iter().all(|u| v.binary_search(u).is_ok()));
                    match own {
                        Some((name, _)) if name != whole => format!("{name} (on the loop {whole})"),
                        _ => whole.clone(),
                    }
                };
                let (a_body, b_body) = (body(i), body(j));
                // A group moved as a whole folds onto itself only where its
                // coordinates round together (a body carried 1e20 away):
                // where it has also left its place, that is the news.
                if a_body != b_body || nesting.is_none() {
                    return Err(MotionError::Crossing {
                        frame,
                        time,
                        a: edges[i],
                        a_body,
                        b: edges[j],
                        b_body,
                    });
                }
            }
            if let Some(e) = nesting {
                return Err(e);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20 × 10 box ("outer") with a 4 × 4 body ("body") at [2, 6] × [3, 7]
    /// and a unit square ("small") at [12, 13] × [4.5, 5.5].
    type Groups = Vec<(String, Vec<u32>)>;

    fn domain() -> (Vec<[f64; 2]>, Vec<[u32; 2]>, Groups) {
        let mut p = Vec::new();
        let mut edges = Vec::new();
        let mut groups = Vec::new();
        for (name, lo, hi) in [
            ("outer", [0.0, 0.0], [20.0, 10.0]),
            ("body", [2.0, 3.0], [6.0, 7.0]),
            ("small", [12.0, 4.5], [13.0, 5.5]),
        ] {
            let base = p.len() as u32;
            p.extend([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]]);
            edges.extend((0..4).map(|k| [base + k, base + (k + 1) % 4]));
            groups.push((name.to_string(), (base..base + 4).collect()));
        }
        (p, edges, groups)
    }

    fn check(json: &str, n: Option<usize>) -> Result<(), MotionError> {
        let m = Motion::from_json(json).unwrap();
        let (p, e, g) = domain();
        m.check_path(&p, &e, &g, n.unwrap_or(m.frame_count()))
    }

    #[test]
    fn a_motion_inside_the_domain_passes() {
        let ok = [
            r#"{"moves": [{"boundary": "body", "translate": [0, 2.5]}]}"#,
            r#"{"moves": [{"boundary": "body", "translate": [4, 0]},
                          {"boundary": "small", "rotate": {"center": [12.5, 5], "degrees": 720}}],
                "frames": 16}"#,
        ];
        for json in ok {
            assert_eq!(check(json, None), Ok(()), "{json}");
        }
    }

    #[test]
    fn a_body_carried_so_far_that_it_rounds_flat_is_named_as_leaving() {
        // At 1e20 the body's x coordinates round to one value: its edges
        // overlap, but that it has left the domain is what to say.
        let e = check(
            r#"{"moves": [{"boundary": "body", "translate": [1e20, 0]}]}"#,
            None,
        );
        assert!(
            matches!(e, Err(MotionError::LeavesDomain { ref body, .. }) if body == "body"),
            "{e:?}"
        );
    }

    #[test]
    fn a_body_jumping_out_of_the_domain_is_refused() {
        // Frame 1 has the body at y 13..17, wholly outside: no edge crosses.
        let e = check(
            r#"{"moves": [{"boundary": "body", "translate": [0, 10]}]}"#,
            None,
        );
        match e {
            Err(MotionError::LeavesDomain {
                frame,
                time,
                body,
                container,
                ..
            }) => {
                assert_eq!((frame, time), (1, 1.0));
                assert_eq!((body.as_str(), container.as_str()), ("body", "outer"));
            }
            e => panic!("{e:?}"),
        }
        // In ten frames it touches the top wall first, at frame 3 (y 6..10).
        match check(
            r#"{"moves": [{"boundary": "body", "translate": [0, 10]}]}"#,
            Some(10),
        ) {
            Err(e @ MotionError::Crossing { frame: 3, .. }) => {
                let text = e.to_string();
                assert!(
                    text.contains("frame 3") && text.contains("time 0.3"),
                    "{text}"
                );
                assert!(text.contains("body") && text.contains("outer"), "{text}");
            }
            e => panic!("{e:?}"),
        }
    }

    #[test]
    fn a_body_swallowing_another_is_refused() {
        // In one frame the body lands around the small square.
        let json = r#"{"moves": [{"boundary": "body", "translate": [8.5, -0.5]}]}"#;
        match check(json, None) {
            Err(MotionError::Overlap {
                frame: 1,
                body,
                other,
                ..
            }) => assert_eq!((body.as_str(), other.as_str()), ("small", "body")),
            e => panic!("{e:?}"),
        }
        // Frame by frame it touches the small square on the way.
        assert!(matches!(
            check(json, Some(17)),
            Err(MotionError::Crossing { .. })
        ));
    }

    #[test]
    fn the_path_is_checked_not_only_its_end() {
        // Out through the top wall and back: the end is the start.
        let json = r#"{"moves": [{"boundary": "body", "keyframes": [
            {"time": 0, "translate": [0, 0]},
            {"time": 1, "translate": [0, 10]},
            {"time": 2, "translate": [0, 0]}]}]}"#;
        match check(json, None) {
            Err(MotionError::LeavesDomain { frame: 1, time, .. }) => assert_eq!(time, 1.0),
            e => panic!("{e:?}"),
        }
        // A full turn of a 12-long bar in the 10-high box: the end is the
        // start, but upright (frame 1 of 4) it crosses both long walls.
        let (mut p, e, g) = domain();
        p[4..8].copy_from_slice(&[[4.0, 4.5], [16.0, 4.5], [16.0, 5.5], [4.0, 5.5]]);
        p[8..12].copy_from_slice(&[[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]);
        let m = Motion::from_json(
            r#"{"moves": [{"boundary": "body", "rotate": {"center": [10, 5], "degrees": 360}}]}"#,
        )
        .unwrap();
        assert_eq!(m.check_path(&p, &e, &g, 1), Ok(()));
        match m.check_path(&p, &e, &g, 4) {
            Err(MotionError::Crossing {
                frame: 1,
                a_body,
                b_body,
                ..
            }) => {
                let mut bodies = [a_body, b_body];
                bodies.sort();
                assert_eq!(bodies, ["body".to_string(), "outer".to_string()]);
            }
            r => panic!("{r:?}"),
        }
    }

    #[test]
    fn bad_groups_and_edges_are_errors_not_panics() {
        let (p, mut e, g) = domain();
        let m =
            Motion::from_json(r#"{"moves": [{"boundary": "nope", "translate": [0, 1]}]}"#).unwrap();
        let e0 = m.check_path(&p, &e, &g, 3).unwrap_err();
        assert!(matches!(e0, MotionError::UnknownGroup { .. }), "{e0:?}");
        assert!(e0.to_string().contains("known: body, outer, small"), "{e0}");
        let e1 = m.check_path(&p, &e, &[], 3).unwrap_err();
        assert!(
            e1.to_string().contains("the mesh names no boundary group"),
            "{e1}"
        );
        e.push([0, 99]);
        assert!(matches!(
            m.check_path(&p, &e, &g, 3),
            Err(MotionError::EdgeOutOfRange { edge: [0, 99], .. })
        ));
    }
}
