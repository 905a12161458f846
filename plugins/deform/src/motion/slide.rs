//! Walls that slide along themselves: a piston pushed along the side walls
//! of its chamber, a lid lifted between them.
//!
//! A corner shared by a moved group and an unmoved straight wall drags the
//! wall's end. Left where they are, the wall's vertices would be passed by
//! the corner (a piston pushed by more than one edge folds the boundary)
//! or leave one long edge behind it (a lid lifted). So a *run* (a straight
//! stretch of an unmoved group's boundary edges, from a moved vertex to the
//! next corner, junction with another group, or moved vertex) has its
//! vertices spread affinely between the ends' places. While both ends stay
//! on the run's line the wall keeps it, so its shape and the domain's stay;
//! only its vertices slide. When an end leaves the line (a
//! lid turned, or sheared) the run tilts: its vertices stay on the straight
//! segment between its ends' new places, at their fractions along it. Left
//! fixed, the wall would end in one edge to the displaced corner (a lid
//! sheared by an eighth of its width on a chamber of our own: a kink that
//! left the best mesh at 9.1 times the initial maximum IMR; tilted, the
//! one step ends at 1.00 times).
//!
//! Runs are found once on the initial mesh and recognise their vertices by
//! reference position, so vertices the adaptation adds on a wall (at
//! interpolated reference positions, on the run's line) slide with it.

use super::Motion;

/// Relative tolerance of "on the line": rounding of points placed on a
/// straight segment (Gmsh's, or a move's arithmetic) is far below it, and
/// an arc of the coarsest polygon far above.
const ON_LINE: f64 = 1e-9;

/// One straight run of an unmoved group between two ends, one of them at
/// least carried by a move.
#[derive(Clone, Debug, PartialEq)]
struct Run {
    /// The unmoved group the run belongs to.
    group: String,
    /// The ends' reference positions and the moves that carry them (`None`:
    /// fixed).
    ends: [([f64; 2], Option<usize>); 2],
}

/// The runs of unmoved walls a motion drags along their lines (see the
/// module docs); [`Motion::slides`] finds them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Slides {
    runs: Vec<Run>,
}

impl Slides {
    /// Number of sliding runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Targets `(vertex, position)` at time `t` of the runs' vertices (ends
    /// excluded): `reference` positions of all vertices, `groups` the named
    /// groups with their vertices.
    pub(crate) fn targets(
        &self,
        motion: &Motion,
        reference: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
        t: f64,
    ) -> Vec<(u32, [f64; 2])> {
        let span = motion.time_span();
        let mut out = Vec::new();
        for run in &self.runs {
            let place = |(p, m): ([f64; 2], Option<usize>)| {
                m.and_then(|i| motion.moves.get(i))
                    .map_or(p, |mv| mv.path.at(t, span).apply(p))
            };
            let (a, b) = (run.ends[0].0, run.ends[1].0);
            let (pa, pb) = (place(run.ends[0]), place(run.ends[1]));
            // Ends that swapped or met (a fold the path check names) leave
            // the run fixed. Ends back at their places still place the run:
            // along a path its vertices are where the last frame slid them.
            if dot(sub(pb, pa), sub(b, a)) <= 0.0 {
                continue;
            }
            out.extend(run.members(reference, groups).map(|(v, s)| {
                (
                    v,
                    [pa[0] + s * (pb[0] - pa[0]), pa[1] + s * (pb[1] - pa[1])],
                )
            }));
        }
        out
    }

    /// Every vertex some run may slide (at any time), ascending, no repeats.
    pub(crate) fn members(
        &self,
        reference: &[[f64; 2]],
        groups: &[(String, Vec<u32>)],
    ) -> Vec<u32> {
        let mut out: Vec<u32> = self
            .runs
            .iter()
            .flat_map(|run| run.members(reference, groups).map(|(v, _)| v))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

impl Run {
    /// Where `q` is along the run: its parameter `s` (0 at the first end,
    /// 1 at the second) and whether it is off the run's line; `None` for a
    /// run of zero length.
    fn along(&self, q: [f64; 2]) -> Option<(f64, bool)> {
        let (a, b) = (self.ends[0].0, self.ends[1].0);
        let ab = sub(b, a);
        let len2 = dot(ab, ab);
        (len2 > 0.0).then(|| {
            let aq = sub(q, a);
            (dot(aq, ab) / len2, cross(ab, aq).abs() > ON_LINE * len2)
        })
    }

    /// The vertices of the run's group strictly between its ends, on its
    /// line, with their parameters.
    fn members<'a>(
        &'a self,
        reference: &'a [[f64; 2]],
        groups: &'a [(String, Vec<u32>)],
    ) -> impl Iterator<Item = (u32, f64)> + 'a {
        groups
            .iter()
            .filter(|g| g.0 == self.group)
            .flat_map(|g| g.1.iter().copied())
            .filter_map(move |v| {
                let (s, off) = self.along(*reference.get(v as usize)?)?;
                (s > 0.0 && s < 1.0 && !off).then_some((v, s))
            })
    }
}

impl Motion {
    /// The straight runs of unmoved groups this motion drags along their
    /// lines, on a mesh with these initial `positions`, `boundary_edges`
    /// and named `groups` (see [`crate::motion`]'s sliding walls).
    pub fn slides(
        &self,
        positions: &[[f64; 2]],
        boundary_edges: &[[u32; 2]],
        groups: &[(String, Vec<u32>)],
    ) -> Slides {
        let n = positions.len();
        // The first move naming a vertex's group carries it, as in
        // `resolve_at`.
        let mut move_of: Vec<Option<usize>> = vec![None; n];
        let mut memberships = vec![0u32; n];
        for (_, verts) in groups {
            for &v in verts {
                if let Some(c) = memberships.get_mut(v as usize) {
                    *c += 1;
                }
            }
        }
        for (mi, m) in self.moves.iter().enumerate() {
            for (_, verts) in groups.iter().filter(|g| g.0 == m.boundary) {
                for &v in verts {
                    if let Some(slot) = move_of.get_mut(v as usize) {
                        slot.get_or_insert(mi);
                    }
                }
            }
        }
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
        for e in boundary_edges {
            if e.iter().all(|&v| (v as usize) < n) && e[0] != e[1] {
                neighbours[e[0] as usize].push(e[1]);
                neighbours[e[1] as usize].push(e[0]);
            }
        }
        let mut runs = Vec::new();
        for (name, verts) in groups {
            if self.moves.iter().any(|m| &m.boundary == name) {
                continue;
            }
            let in_group = |v: u32| verts.binary_search(&v).is_ok();
            for &c in verts {
                let Some(&p) = positions.get(c as usize) else {
                    continue;
                };
                if move_of[c as usize].is_none() {
                    continue;
                }
                for &first in &neighbours[c as usize] {
                    if !in_group(first) {
                        continue;
                    }
                    let d = sub(positions[first as usize], p);
                    let (mut prev, mut cur, mut inside) = (c, first, 0usize);
                    // Walk while the wall goes on straight through vertices
                    // of this group alone that nothing moves.
                    while move_of[cur as usize].is_none() && memberships[cur as usize] == 1 {
                        let here = positions[cur as usize];
                        let next = neighbours[cur as usize].iter().copied().find(|&w| {
                            let q = positions[w as usize];
                            w != prev
                                && in_group(w)
                                && cross(d, sub(q, p)).abs()
                                    <= ON_LINE * dot(d, d).sqrt() * dot(sub(q, p), sub(q, p)).sqrt()
                                && dot(d, sub(q, here)) > 0.0
                        });
                        let Some(w) = next else { break };
                        (prev, cur, inside) = (cur, w, inside + 1);
                    }
                    let b_move = move_of[cur as usize];
                    // A run between two moved ends is found from both.
                    if inside == 0 || (b_move.is_some() && cur < c) {
                        continue;
                    }
                    runs.push(Run {
                        group: name.clone(),
                        ends: [(p, move_of[c as usize]), (positions[cur as usize], b_move)],
                    });
                }
            }
        }
        Slides { runs }
    }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    type Groups = Vec<(String, Vec<u32>)>;

    /// A 4 × 2 box walled by four groups, 8 edges along x and 4 along y:
    /// (positions, boundary edges counter-clockwise, groups).
    fn chamber() -> (Vec<[f64; 2]>, Vec<[u32; 2]>, Groups) {
        let mut p = Vec::new();
        for i in 0..8 {
            p.push([i as f64 * 0.5, 0.0]);
        }
        for j in 0..4 {
            p.push([4.0, j as f64 * 0.5]);
        }
        for i in 0..8 {
            p.push([4.0 - i as f64 * 0.5, 2.0]);
        }
        for j in 0..4 {
            p.push([0.0, 2.0 - j as f64 * 0.5]);
        }
        let n = p.len() as u32;
        let edges: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        let side = |from: u32, count: u32| -> Vec<u32> {
            let mut v: Vec<u32> = (from..=from + count).map(|i| i % n).collect();
            v.sort_unstable();
            v
        };
        let groups = vec![
            ("bottom".to_string(), side(0, 8)),
            ("right".to_string(), side(8, 4)),
            ("top".to_string(), side(12, 8)),
            ("left".to_string(), side(20, 4)),
        ];
        (p, edges, groups)
    }

    fn sorted(mut t: Vec<(u32, [f64; 2])>) -> Vec<(u32, [f64; 2])> {
        t.sort_by_key(|e| e.0);
        t
    }

    #[test]
    fn a_piston_spreads_the_side_walls_along_their_lines() {
        let (p, e, g) = chamber();
        let m = Motion::from_json(r#"{"moves": [{"boundary": "right", "translate": [-2, 0]}]}"#)
            .unwrap();
        let s = m.slides(&p, &e, &g);
        assert_eq!(s.len(), 2, "{s:?}");
        let t = m.resolve_sliding(&p, &g, 1.0, &s).unwrap();
        // The right wall's 5 vertices move, the top and bottom walls' 7
        // inner vertices each slide; the left wall stays.
        assert_eq!(t.len(), 5 + 14);
        for &(v, q) in &t {
            let r = p[v as usize];
            if (1..8).contains(&v) || (13..20).contains(&v) {
                assert_eq!(q[1], r[1], "vertex {v} left its wall");
                assert!((q[0] - r[0] * 0.5).abs() < 1e-12, "vertex {v}: {q:?}");
            } else {
                assert!((8..=12).contains(&v), "vertex {v} should stay");
                assert_eq!(q, [r[0] - 2.0, r[1]]);
            }
        }
        // Halfway, halfway.
        let half = sorted(m.resolve_sliding(&p, &g, 0.5, &s).unwrap());
        let v4 = half.iter().find(|e| e.0 == 4).unwrap().1;
        assert!((v4[0] - 1.5).abs() < 1e-12, "{v4:?}");
    }

    #[test]
    fn a_lid_lifted_spreads_the_side_walls_and_a_turned_one_tilts_them() {
        let (p, e, g) = chamber();
        let lift =
            Motion::from_json(r#"{"moves": [{"boundary": "top", "translate": [0, 2]}]}"#).unwrap();
        let s = lift.slides(&p, &e, &g);
        let t = lift.resolve_sliding(&p, &g, 1.0, &s).unwrap();
        let left_mid = t.iter().find(|x| x.0 == 22).expect("left wall slides").1;
        assert!((left_mid[0]).abs() < 1e-15 && (left_mid[1] - 2.0).abs() < 1e-12);
        let turn = Motion::from_json(
            r#"{"moves": [{"boundary": "top", "rotate": {"center": [2, 2], "degrees": 5}}]}"#,
        )
        .unwrap();
        let s = turn.slides(&p, &e, &g);
        assert_eq!(s.len(), 2);
        let t = turn.resolve_sliding(&p, &g, 1.0, &s).unwrap();
        // The lid's 9 vertices and the side walls' 3 + 3, which stay on the
        // straight line from their fixed foot to the turned corner.
        assert_eq!(t.len(), 15, "{t:?}");
        let (sin, cos) = 5f64.to_radians().sin_cos();
        let corner = [2.0 - 2.0 * cos, 2.0 - 2.0 * sin];
        let left_mid = t.iter().find(|x| x.0 == 22).expect("left wall tilts").1;
        assert!(
            (left_mid[0] - 0.5 * corner[0]).abs() < 1e-12
                && (left_mid[1] - 0.5 * corner[1]).abs() < 1e-12,
            "{left_mid:?} against {corner:?}"
        );
    }

    #[test]
    fn a_lid_back_at_its_place_puts_the_side_walls_back_too() {
        // Along a path the walls' vertices are where the last frame slid
        // them: a lid back at its start must place them at theirs.
        let (p, e, g) = chamber();
        let m = Motion::from_json(
            r#"{"moves": [{"boundary": "top", "keyframes": [
                {"time": 0, "translate": [0, 0]},
                {"time": 1, "translate": [0.5, 1]},
                {"time": 2, "translate": [0, 0]}]}]}"#,
        )
        .unwrap();
        let s = m.slides(&p, &e, &g);
        let back = m.resolve_sliding(&p, &g, 2.0, &s).unwrap();
        for v in [9, 10, 11, 21, 22, 23] {
            let q = back
                .iter()
                .find(|x| x.0 == v)
                .expect("a wall vertex is placed")
                .1;
            assert_eq!(q, p[v as usize], "vertex {v}");
        }
    }

    #[test]
    fn curved_walls_and_separate_bodies_do_not_slide() {
        // A body not touching any wall: nothing to slide.
        let (p, e, g) = chamber();
        let m = Motion::from_json(r#"{"moves": [{"boundary": "left", "translate": [0.1, 0]}]}"#)
            .unwrap();
        // The left wall's ends are corners of top and bottom: both slide.
        assert_eq!(m.slides(&p, &e, &g).len(), 2);
        // A polygon of a circle moved at one vertex: its neighbours are not
        // in line, so no run.
        let k = 12;
        let circle: Vec<[f64; 2]> = (0..k)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / k as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        let edges: Vec<[u32; 2]> = (0..k as u32).map(|i| [i, (i + 1) % k as u32]).collect();
        let groups = vec![
            ("tip".to_string(), vec![0]),
            ("arc".to_string(), (0..k as u32).collect()),
        ];
        let m = Motion::from_json(r#"{"moves": [{"boundary": "tip", "translate": [0.1, 0]}]}"#)
            .unwrap();
        assert!(m.slides(&circle, &edges, &groups).is_empty());
    }
}
