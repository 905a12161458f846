//! Step 5: orient faces consistently, closed components outward and planar
//! meshes counter-clockwise.
//!
//! A breadth-first search over edge-adjacent faces (in face order, so the
//! result is deterministic) flips every face that disagrees with the face it
//! was reached from; each component keeps the orientation of its first face.
//! An edge whose two faces still disagree closes a cycle of odd parity: the
//! component is non-orientable (a Möbius strip, a Klein bottle). By default
//! the later-visited face of each such edge is removed, which cuts every odd
//! cycle and leaves the rest consistent; [`NonOrientablePolicy::Error`]
//! returns an error instead.
//!
//! Then, per component: a closed one (every edge shared by two of its faces)
//! is reversed when its signed volume (divergence theorem, a compensated sum
//! of tetrahedron volumes) is negative; when every vertex has z = 0, each
//! component is instead reversed when its signed area is negative. These two
//! are sums of many terms, rounded, not single predicates: the sign is
//! decided in floating point with compensated summation, and an exactly zero
//! total leaves the component as it is.

use super::mesh_tables::{across, neighbours, Across, Incidence};
use super::{RemovalReason, RepairError, StepReport, Work};
use serde::Serialize;

/// What to do with a non-orientable component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum NonOrientablePolicy {
    /// Remove one face per conflicting edge (reported), cutting the component open.
    #[default]
    RemoveFaces,
    /// Fail with [`RepairError::NonOrientable`].
    Error,
}

/// What [`orient`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct OrientReport {
    /// Faces whose output orientation is the reverse of the input (ids: input faces).
    pub flipped: StepReport,
    /// Faces removed to cut non-orientable components (ids: input faces).
    pub non_orientable_removed: StepReport,
    /// Connected components (through shared edges) after orientation.
    pub components: usize,
    /// Components without boundary.
    pub closed_components: usize,
    /// Components reversed as a whole (inward closed, or clockwise planar).
    pub reversed_components: usize,
    /// All vertices had z = 0, so components were made counter-clockwise.
    pub planar: bool,
}

/// Neumaier's compensated sum.
#[derive(Default)]
struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    fn total(&self) -> f64 {
        self.s + self.c
    }
}

/// Orients the faces of `work`; every edge must have at most two faces
/// (edges with more are treated as boundaries).
pub fn orient(
    work: &mut Work,
    policy: NonOrientablePolicy,
    outward: bool,
) -> Result<OrientReport, RepairError> {
    let inc = Incidence::new(work.positions.len(), &work.triangles);
    let adj = neighbours(&inc, work.triangles.len());
    orient_with(work, &adj, policy, outward)
}

/// The face across entry `x` of the neighbour table, with its direction flag,
/// unless the edge is a boundary or non-manifold.
#[inline]
fn face_across(x: u32) -> Option<(usize, bool)> {
    match across(x) {
        Across::Face { face, same } => Some((face as usize, same)),
        _ => None,
    }
}

/// Breadth-first components over `adj`, skipping `dead` faces: the faces in
/// visit order, and per component its range in that order and whether it is
/// closed. With `flip`, also propagates orientation and collects conflicts.
struct Bfs {
    order: Vec<u32>,
    comp: Vec<u32>,
    comps: Vec<(usize, usize, bool)>,
    conflicts: Vec<(u32, u32)>,
}

fn bfs(adj: &[u32], dead: &[bool], mut flip: Option<&mut [bool]>) -> Bfs {
    let n = adj.len() / 3;
    let mut comp = vec![u32::MAX; n];
    let mut order = Vec::with_capacity(n);
    let mut comps = Vec::new();
    let mut conflicts = Vec::new();
    for seed in 0..n {
        if comp[seed] != u32::MAX || dead[seed] {
            continue;
        }
        let id = comps.len() as u32;
        comp[seed] = id;
        let start = order.len();
        order.push(seed as u32);
        let mut head = start;
        let mut closed = true;
        while head < order.len() {
            let f = order[head] as usize;
            head += 1;
            for e in 0..3 {
                let Some((g, same)) = face_across(adj[3 * f + e]).filter(|&(g, _)| !dead[g]) else {
                    closed = false;
                    continue;
                };
                // Consistent neighbours run the shared edge in opposite
                // directions; one running the same way needs the opposite
                // flip state.
                if let Some(flip) = flip.as_deref_mut() {
                    let want = flip[f] ^ same;
                    if comp[g] == u32::MAX {
                        flip[g] = want;
                    } else if flip[g] != want && f < g {
                        conflicts.push((f as u32, g as u32));
                    }
                }
                if comp[g] == u32::MAX {
                    comp[g] = id;
                    order.push(g as u32);
                }
            }
        }
        comps.push((start, order.len(), closed));
    }
    Bfs {
        order,
        comp,
        comps,
        conflicts,
    }
}

/// [`orient`] with the neighbour table of the current faces already built.
pub(crate) fn orient_with(
    work: &mut Work,
    adj: &[u32],
    policy: NonOrientablePolicy,
    outward: bool,
) -> Result<OrientReport, RepairError> {
    let n = work.triangles.len();
    let mut flip = vec![false; n];
    let mut dead = vec![false; n];
    let mut walk = bfs(adj, &dead, Some(&mut flip));
    let mut report = OrientReport::default();
    if let Some(&(f, g)) = walk.conflicts.first() {
        if policy == NonOrientablePolicy::Error {
            return Err(RepairError::NonOrientable {
                face: work.face_source[f as usize],
                neighbour: work.face_source[g as usize],
            });
        }
        let mut visit = vec![0u32; n];
        for (i, &f) in walk.order.iter().enumerate() {
            visit[f as usize] = i as u32;
        }
        for &(f, g) in &walk.conflicts {
            let (f, g) = (f as usize, g as usize);
            if !dead[f] && !dead[g] {
                dead[if visit[f] > visit[g] { f } else { g }] = true;
            }
        }
        // Removing faces changes components and closedness.
        walk = bfs(adj, &dead, None);
    }
    report.components = walk.comps.len();
    report.closed_components = walk.comps.iter().filter(|c| c.2).count();

    if outward {
        // Sums per component, accumulated in face order (sequential access).
        let tris = &work.triangles;
        let pos = &work.positions;
        let live = |f: &usize| !dead[*f];
        let planar = (0..n)
            .filter(live)
            .all(|f| tris[f].iter().all(|&v| pos[v as usize][2] == 0.0));
        report.planar = planar && (0..n).any(|f| live(&f));
        let origin: Vec<[f64; 3]> = walk
            .comps
            .iter()
            .map(|&(start, _, _)| pos[tris[walk.order[start] as usize][0] as usize])
            .collect();
        let mut sums: Vec<Sum> = walk.comps.iter().map(|_| Sum::default()).collect();
        for f in (0..n).filter(live) {
            let c = walk.comp[f] as usize;
            if !(planar || walk.comps[c].2) {
                continue;
            }
            let t = tris[f];
            let (b, c2) = if flip[f] { (t[2], t[1]) } else { (t[1], t[2]) };
            let o = origin[c];
            let d = |i: u32| {
                let p = pos[i as usize];
                [p[0] - o[0], p[1] - o[1], p[2] - o[2]]
            };
            let (a, b, c2) = (d(t[0]), d(b), d(c2));
            sums[c].add(if planar {
                (b[0] - a[0]) * (c2[1] - a[1]) - (b[1] - a[1]) * (c2[0] - a[0])
            } else {
                // a · (b × c): six times the signed volume of the tetrahedron (o, a, b, c).
                a[0] * (b[1] * c2[2] - b[2] * c2[1])
                    + a[1] * (b[2] * c2[0] - b[0] * c2[2])
                    + a[2] * (b[0] * c2[1] - b[1] * c2[0])
            });
        }
        let reverse: Vec<bool> = sums.iter().map(|s| s.total() < 0.0).collect();
        report.reversed_components = reverse.iter().filter(|&&r| r).count();
        for f in (0..n).filter(live) {
            flip[f] ^= reverse[walk.comp[f] as usize];
        }
    }

    for (f, t) in work.triangles.iter_mut().enumerate() {
        if flip[f] && !dead[f] {
            t.swap(1, 2);
            report.flipped.push(work.face_source[f]);
        }
    }
    if dead.contains(&true) {
        let reasons: Vec<Option<RemovalReason>> = dead
            .iter()
            .map(|&d| d.then_some(RemovalReason::NonOrientable))
            .collect();
        let mut removed = StepReport::default();
        work.remove_faces(&reasons, |_, f| removed.push(f));
        report.non_orientable_removed = removed;
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        // Outward (counter-clockwise seen from outside).
        let t = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        (p, t)
    }

    #[test]
    fn closed_inward_tetrahedron_is_reversed_and_mixed_one_fixed() {
        let (p, t) = tetra();
        let inward: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
        let mut w = Work::new(&p, &inward).unwrap();
        let r = orient(&mut w, NonOrientablePolicy::Error, true).unwrap();
        assert_eq!(w.triangles, t);
        assert_eq!(
            (r.flipped.count, r.reversed_components, r.closed_components),
            (4, 1, 1)
        );
        let mut mixed = t.clone();
        mixed[2] = [1, 3, 2];
        let mut w = Work::new(&p, &mixed).unwrap();
        let r = orient(&mut w, NonOrientablePolicy::Error, true).unwrap();
        assert_eq!(w.triangles, t);
        assert_eq!(r.flipped.first, vec![2]);
        assert_eq!(r.reversed_components, 0);
    }

    fn mobius(n: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        // A strip of n quads whose ends are glued with a half twist.
        let mut p = Vec::new();
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            let w = a / 2.0;
            for s in [-1.0, 1.0] {
                let r = 2.0 + 0.5 * s * w.cos();
                p.push([r * a.cos(), r * a.sin(), 0.5 * s * w.sin()]);
            }
        }
        let mut t = Vec::new();
        for i in 0..n {
            let (a, b) = (2 * i, 2 * i + 1);
            let (c, d) = if i + 1 < n {
                (2 * i + 2, 2 * i + 3)
            } else {
                (1, 0)
            };
            t.push([a, c, b]);
            t.push([b, c, d]);
        }
        (p, t)
    }

    #[test]
    fn mobius_strip_is_an_error_or_loses_one_face() {
        let (p, t) = mobius(12);
        let mut w = Work::new(&p, &t).unwrap();
        assert!(matches!(
            orient(&mut w, NonOrientablePolicy::Error, true),
            Err(RepairError::NonOrientable { .. })
        ));
        let mut w = Work::new(&p, &t).unwrap();
        let r = orient(&mut w, NonOrientablePolicy::RemoveFaces, true).unwrap();
        assert_eq!(r.non_orientable_removed.count, 1);
        assert_eq!(w.triangles.len(), t.len() - 1);
        assert_eq!(r.components, 1);
        // Every remaining interior edge is now traversed once each way.
        let mut directed = std::collections::HashSet::new();
        for t in &w.triangles {
            for e in 0..3 {
                assert!(
                    directed.insert((t[e], t[(e + 1) % 3])),
                    "edge used twice in one direction"
                );
            }
        }
    }

    #[test]
    fn planar_components_become_counter_clockwise() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let t = [[0, 2, 1], [0, 3, 2]]; // both clockwise
        let mut w = Work::new(&p, &t).unwrap();
        let r = orient(&mut w, NonOrientablePolicy::Error, true).unwrap();
        assert!(r.planar);
        assert_eq!(w.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        let mut w = Work::new(&p, &t).unwrap();
        let r = orient(&mut w, NonOrientablePolicy::Error, false).unwrap();
        assert_eq!((r.flipped.count, w.triangles), (0, t.to_vec()));
    }
}
