//! The target edge length that the adaptation holds: a size field read
//! off the initial mesh as a function of the distance to each boundary
//! group, so that the grading moves with the bodies.
//!
//! Meshes for moving-body problems are graded by distance (fine near the
//! bodies, coarse far away; Gmsh's Distance + Threshold fields make exactly
//! `h(x) = min_g φ_g(d_g(x))`). A size carried by the vertices smears that
//! grading along the path (the fine vertices a turning tip leaves behind
//! stay fine, and the tip meets coarse ones: measured on the stirrer, +45 %
//! triangles in one turn); a size frozen in space leaves the fine zone
//! where the body was. So the initial mesh is read as one profile `φ_g` per
//! group: since `h ≤ φ_g(d_g)` for every group, `φ_g(d)` is an upper
//! quantile (90 %) of the local edge length over distance bins of `d_g`.
//! In every frame the target is `min_g φ_g(d_g)` at the vertices' current
//! distances, scaled once so that the initial mesh's median edge is on
//! target. A uniform mesh gives constant profiles. What the profiles miss
//! of a particular mesh, the frame loop keeps as a bounded factor carried by
//! each vertex ([`crate::frames`]), so the grading itself never smears.
//!
//! Where two groups that share no vertex come closer than a target length
//! (a body passing a wall or another body), the target across the gap is
//! lowered to the gap's width (the sum of the distances to both), down to
//! a quarter of the profiles' value, and graded away from the gap.
//!
//! Distances are found by a multi-source Dijkstra over the mesh's edges that
//! carries the nearest boundary segment from vertex to neighbour (the exact
//! distance to that segment at every vertex, an approximation of the
//! nearest one), stopped where the group's profile has levelled off (but
//! not before the largest target, for the gaps), so a group costs only its
//! graded zone.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use crate::topology::{vertex_neighbors, vertex_triangles, Csr};

/// A group's tag, its `(distance, length)` bins and where it levels off.
type Profile = (u32, Vec<(f64, f64)>, f64);

/// Edge-length profiles per boundary group, read off an initial mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct SizeField {
    /// Per group: its tag, `[(distance, length)]` with distances ascending,
    /// and the distance from which the profile stays at its far value.
    profiles: Vec<Profile>,
    /// The length where no profile applies (no tagged boundary).
    fallback: f64,
    /// Calibration factor (see the module docs).
    scale: f64,
}

/// Distance from every vertex to the boundary edges tagged `tag`
/// (infinite beyond `limit`); `nb` are the vertex neighbours.
pub fn distances_to(
    positions: &[[f64; 2]],
    nb: &Csr,
    boundary: &[([u32; 2], u32)],
    tag: u32,
    limit: f64,
) -> Vec<f64> {
    let mut d = vec![f64::INFINITY; positions.len()];
    Fronts::new(positions.len()).run(positions, nb, boundary, tag, limit, |v, dv| {
        d[v] = dv;
    });
    d
}

/// The scratch of [`distances_to`], kept between groups: a front touches
/// only its group's graded zone, so resetting what it touched (instead of
/// filling a fresh array per group) keeps a group's cost to that zone.
struct Fronts {
    best: Vec<(u32, f64)>,
    touched: Vec<u32>,
    heap: BinaryHeap<Item>,
}

impl Fronts {
    fn new(n: usize) -> Self {
        Fronts {
            best: vec![(u32::MAX, f64::INFINITY); n],
            touched: Vec::new(),
            heap: BinaryHeap::new(),
        }
    }

    /// Calls `visit(v, d)` for every vertex within `limit` of the edges
    /// tagged `tag` (in no particular order), then resets the scratch.
    fn run(
        &mut self,
        positions: &[[f64; 2]],
        nb: &Csr,
        boundary: &[([u32; 2], u32)],
        tag: u32,
        limit: f64,
        mut visit: impl FnMut(usize, f64),
    ) {
        let Fronts {
            best,
            touched,
            heap,
        } = self;
        for (e, &([a, b], t)) in boundary.iter().enumerate() {
            if t != tag {
                continue;
            }
            for v in [a, b] {
                if best[v as usize].0 == u32::MAX {
                    best[v as usize] = (e as u32, 0.0);
                    touched.push(v);
                    heap.push(Item(0.0, v));
                }
            }
        }
        while let Some(Item(d, v)) = heap.pop() {
            let (e, dv) = best[v as usize];
            if d > dv || d > limit {
                continue;
            }
            let [a, b] = boundary[e as usize].0;
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            for &w in nb.row(v as usize) {
                let dw = segment_distance(positions[w as usize], pa, pb);
                let bw = &mut best[w as usize];
                if dw < bw.1 {
                    if bw.0 == u32::MAX {
                        touched.push(w);
                    }
                    *bw = (e, dw);
                    heap.push(Item(dw, w));
                }
            }
        }
        for &v in touched.iter() {
            let d = best[v as usize].1;
            if d <= limit {
                visit(v as usize, d);
            }
            best[v as usize] = (u32::MAX, f64::INFINITY);
        }
        touched.clear();
    }
}

/// Min-heap entry by distance (ties by vertex, so the order is fixed).
struct Item(f64, u32);

impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a[0] + t * dx, a[1] + t * dy);
    ((p[0] - qx).powi(2) + (p[1] - qy).powi(2)).sqrt()
}

/// The mean length of every vertex's edges.
pub fn vertex_lengths(positions: &[[f64; 2]], triangles: &[[u32; 3]]) -> Vec<f64> {
    let n = positions.len();
    let mut sum = vec![0.0; n];
    let mut count = vec![0u32; n];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let (p, q) = (positions[a], positions[b]);
            let l = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            // Interior edges count twice, boundary edges once: the weights
            // differ a little at the boundary, which a median absorbs.
            sum[a] += l;
            sum[b] += l;
            count[a] += 1;
            count[b] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect()
}

/// A [`SizeField`] read off a mesh, with what its profiles miss of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    /// The field.
    pub field: SizeField,
    /// Per vertex: its mean edge over the field's target there, within
    /// [½, 2] (1 where either is zero).
    pub factor: Vec<f64>,
    /// Per vertex: the field's target times `factor` (the mesh's own
    /// lengths, where the factor is not clamped).
    pub targets: Vec<f64>,
}

impl SizeField {
    /// Reads the profiles off a mesh (positions, triangles, tagged boundary
    /// edges).
    pub fn from_mesh(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        boundary: &[([u32; 2], u32)],
    ) -> Self {
        Self::fit(positions, triangles, boundary).field
    }

    /// [`SizeField::from_mesh`], with the factor per vertex that makes the
    /// field's targets the mesh's own edge lengths (bounded).
    pub fn fit(
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        boundary: &[([u32; 2], u32)],
    ) -> Fitted {
        let n = positions.len();
        let len = vertex_lengths(positions, triangles);
        let vt = vertex_triangles(n, triangles);
        let nb = vertex_neighbors(n, triangles, &vt);
        let mut tags: Vec<u32> = boundary.iter().map(|e| e.1).collect();
        tags.sort_unstable();
        tags.dedup();
        let mut all = len.clone();
        let fallback = quantile(&mut all, 0.5);
        // One front over the whole mesh per group, independent: in
        // parallel (the collected order is the tags' order).
        let profiles = tags
            .into_par_iter()
            .map(|tag| {
                let d = distances_to(positions, &nb, boundary, tag, f64::INFINITY);
                let mut s: Vec<(f64, f64)> = d
                    .iter()
                    .zip(&len)
                    .filter(|(d, _)| d.is_finite())
                    .map(|(&d, &l)| (d, l))
                    .collect();
                s.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
                // Bins of at least 16 samples, at most 64 bins.
                let per = (s.len() / 64).max(16);
                let bins: Vec<(f64, f64)> = s
                    .chunks(per)
                    .map(|c| {
                        let mut d: Vec<f64> = c.iter().map(|x| x.0).collect();
                        let mut l: Vec<f64> = c.iter().map(|x| x.1).collect();
                        (quantile(&mut d, 0.5), quantile(&mut l, 0.9))
                    })
                    .collect();
                let far = bins.iter().map(|b| b.1).fold(0.0, f64::max);
                // Beyond the first bin at 95 % of the far value the profile
                // is taken as level: no distance is needed there.
                let level = bins
                    .iter()
                    .find(|b| b.1 >= 0.95 * far)
                    .map_or(f64::INFINITY, |b| b.0);
                (tag, bins, level)
            })
            .collect();
        let mut f = SizeField {
            profiles,
            fallback,
            scale: 1.0,
        };
        let h = f.evaluate(positions, triangles, boundary);
        let mut ratios: Vec<f64> = Vec::with_capacity(3 * triangles.len());
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                let (p, q) = (positions[a], positions[b]);
                let l = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                ratios.push(l / (0.5 * (h[a] + h[b])));
            }
        }
        let c = quantile(&mut ratios, 0.5);
        if c.is_finite() && c > 0.0 {
            f.scale = c;
        }
        let mut targets: Vec<f64> = h.iter().map(|&h| h * f.scale).collect();
        let factor: Vec<f64> = len
            .iter()
            .zip(&targets)
            .map(|(&l, &h)| {
                if l > 0.0 && h > 0.0 {
                    (l / h).clamp(0.5, 2.0)
                } else {
                    1.0
                }
            })
            .collect();
        for (h, k) in targets.iter_mut().zip(&factor) {
            *h *= k;
        }
        Fitted {
            field: f,
            factor,
            targets,
        }
    }

    /// The profile of group `tag` at distance `d` (unscaled).
    fn profile(&self, g: usize, d: f64) -> f64 {
        let (_, p, level) = &self.profiles[g];
        if d >= *level {
            let far = p.iter().map(|b| b.1).fold(0.0, f64::max);
            return if far > 0.0 { far } else { self.fallback };
        }
        match p.iter().position(|&(x, _)| x >= d) {
            None => p.last().map_or(self.fallback, |b| b.1),
            Some(0) => p[0].1,
            Some(i) => {
                let ((d0, l0), (d1, l1)) = (p[i - 1], p[i]);
                if d1 > d0 {
                    l0 + (l1 - l0) * (d - d0) / (d1 - d0)
                } else {
                    l1
                }
            }
        }
    }

    /// The target length of every vertex of a mesh.
    pub fn evaluate(
        &self,
        positions: &[[f64; 2]],
        triangles: &[[u32; 3]],
        boundary: &[([u32; 2], u32)],
    ) -> Vec<f64> {
        let n = positions.len();
        if self.profiles.is_empty() {
            return vec![self.fallback * self.scale; n];
        }
        let vt = vertex_triangles(n, triangles);
        let nb = vertex_neighbors(n, triangles, &vt);
        // Beyond a group's level its profile is its far value, never below
        // its value nearer in (the far value is the largest bin): every
        // vertex starts at the least far value, and each group's front
        // lowers the vertices within its level.
        let far = (0..self.profiles.len())
            .map(|g| self.profile(g, f64::INFINITY))
            .fold(f64::INFINITY, f64::min);
        // Gaps: every front also runs to `reach`, so that where two groups
        // come within a target length of each other both distances are known.
        let reach = (0..self.profiles.len())
            .map(|g| self.profile(g, f64::INFINITY))
            .fold(0.0, f64::max)
            * self.scale
            / GAP_SHARE;
        let apart = Apart::new(&self.profiles, boundary);
        // The groups' fronts are independent: one chunk of groups per
        // thread, each with its own scratch, and the chunks' minima taken
        // at the end (exact, so the result does not depend on the split).
        // With the profiles' minimum each chunk keeps the nearest groups.
        let groups: Vec<usize> = (0..self.profiles.len()).collect();
        let chunk = groups.len().div_ceil(rayon::current_num_threads().max(1));
        let (mut h, nearest) = groups
            .par_chunks(chunk.max(1))
            .map(|gs| {
                let mut h = vec![far; n];
                let mut nearest = vec![Nearest::default(); n];
                let mut fronts = Fronts::new(n);
                for &g in gs {
                    let (tag, _, level) = &self.profiles[g];
                    fronts.run(positions, &nb, boundary, *tag, level.max(reach), |v, d| {
                        if d <= *level {
                            h[v] = h[v].min(self.profile(g, d));
                        }
                        nearest[v].add(d as f32, g as u32);
                    });
                }
                (h, nearest)
            })
            .reduce_with(|(mut a, mut na), (b, nb)| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x = x.min(y);
                }
                for (x, y) in na.iter_mut().zip(nb) {
                    for (d, g) in y.0 {
                        x.add(d, g);
                    }
                }
                (a, na)
            })
            .unwrap_or_else(|| (vec![far; n], vec![Nearest::default(); n]));
        let mut lowered = Vec::new();
        for (v, (hv, near)) in h.iter_mut().zip(&nearest).enumerate() {
            let profile = if hv.is_finite() {
                *hv * self.scale
            } else {
                self.fallback * self.scale
            };
            let gap = GAP_SHARE * near.gap(&apart);
            *hv = profile.min(gap.max(GAP_FLOOR * profile));
            if *hv < profile {
                lowered.push(v as u32);
            }
        }
        grade(&mut h, positions, &nb, &lowered);
        h
    }
}

/// A gap between two groups (the sum of a vertex's distances to them)
/// holds edges no longer than this share of its width. The profiles alone
/// keep a coarse mesh's edges where a body passes a wall or another body
/// closer than one edge, and the triangles across the gap flatten.
/// Measured (worst frame's maximum IMR over the initial maximum, without →
/// with the gap rule, its grading and the boundary collapses of rounded
/// midpoints, [`crate::adapt`]): a disc of diameter 0.5 carried through a
/// gap of 0.6 in 50 frames, at edge 0.5: 2.13 → 1.34; 0.35: 2.83 → 1.38;
/// 0.25: 2.31 → 1.45; 0.18: 1.70 → 1.25; 0.12: 1.20 → 1.21. Two discs
/// passing 0.04 apart at edge 0.3: 3.57 → 1.27; a disc taken to 3 % of its
/// gap to a wall and back: 2.84 → 1.32. Eleven paths of finer meshes give
/// the same results as without.
const GAP_SHARE: f64 = 1.0;

/// No gap takes the target below this share of the profiles' (a gap that
/// nearly closes would otherwise refine without bound). An eighth gave the
/// same figures on the cases above.
const GAP_FLOOR: f64 = 0.25;

/// How fast a lowered target may grow away from a gap: by this many
/// times the distance. A gap's vertices on the wall's side are nearer the
/// gap's narrowest point than a coarse body's vertices across it; without
/// the grading the wall alone refined, the triangles between were needles
/// (the disc through the gap at edge 0.35: 2.33, 1.38 with it).
const GAP_GRADING: f64 = 0.3;

/// Lowers the targets around the `seeds` so that no target exceeds a
/// neighbour's by more than [`GAP_GRADING`] times their distance (a
/// Dijkstra from the seeds, smallest target first; it stops where the
/// targets are already that graded).
fn grade(h: &mut [f64], positions: &[[f64; 2]], nb: &Csr, seeds: &[u32]) {
    let mut heap: BinaryHeap<Item> = seeds.iter().map(|&v| Item(h[v as usize], v)).collect();
    while let Some(Item(hv, v)) = heap.pop() {
        if hv > h[v as usize] {
            continue;
        }
        let p = positions[v as usize];
        for &w in nb.row(v as usize) {
            let q = positions[w as usize];
            let c = hv + GAP_GRADING * ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            if c < h[w as usize] {
                h[w as usize] = c;
                heap.push(Item(c, w));
            }
        }
    }
}

/// Which pairs of groups can form a gap: those that share no vertex.
/// Groups that meet (the walls of one loop, a corner between two named
/// sides) are that close by construction, and their junction is no gap.
struct Apart {
    groups: usize,
    touching: Vec<bool>,
}

impl Apart {
    fn new(profiles: &[Profile], boundary: &[([u32; 2], u32)]) -> Self {
        let groups = profiles.len();
        let index: std::collections::HashMap<u32, usize> =
            profiles.iter().enumerate().map(|(g, p)| (p.0, g)).collect();
        let mut at: Vec<(u32, usize)> = boundary
            .iter()
            .filter_map(|(e, t)| index.get(t).map(|&g| [(e[0], g), (e[1], g)]))
            .flatten()
            .collect();
        at.sort_unstable();
        at.dedup();
        let mut touching = vec![false; groups * groups];
        for run in at.chunk_by(|a, b| a.0 == b.0) {
            for a in run {
                for b in run {
                    touching[a.1 * groups + b.1] = true;
                }
            }
        }
        Apart { groups, touching }
    }

    fn apart(&self, a: u32, b: u32) -> bool {
        !self.touching[a as usize * self.groups + b as usize]
    }
}

/// The nearest groups of a vertex: up to three `(distance, group)`,
/// ascending (infinite distances are empty slots). Distances are kept in
/// single precision: a gap only sets a target length, and one of these per
/// vertex and thread is 24 bytes instead of 48 (24 MB less at 1M
/// triangles, on two threads).
#[derive(Clone, Copy, Debug)]
struct Nearest([(f32, u32); 3]);

impl Default for Nearest {
    fn default() -> Self {
        Nearest([(f32::INFINITY, u32::MAX); 3])
    }
}

impl Nearest {
    fn add(&mut self, d: f32, g: u32) {
        // NaN never enters (a distance is finite or infinite).
        if d.is_nan() || d >= self.0[2].0 {
            return;
        }
        self.0[2] = (d, g);
        self.0
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    }

    /// The smallest sum of distances to two groups apart (infinite when
    /// there are none).
    fn gap(&self, apart: &Apart) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..3 {
            for j in i + 1..3 {
                let ((di, gi), (dj, gj)) = (self.0[i], self.0[j]);
                if dj.is_finite() && apart.apart(gi, gj) {
                    best = best.min(f64::from(di) + f64::from(dj));
                }
            }
        }
        best
    }
}

/// The value of rank `round((len − 1) · q)` in `v` (reordered), by
/// selection: the value a full sort gives, in linear time (the fit takes
/// the median of every edge's ratio).
fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A graded strip: columns at x = 0, 1, 3, 7 (spacing doubling away
    /// from the left side) — the profile of the left group grows with the
    /// distance, and evaluating it on the mesh itself gives back lengths
    /// close to the mesh's.
    #[test]
    fn profile_follows_grading() {
        let xs = [0.0, 1.0, 3.0, 7.0, 15.0];
        let mut p = Vec::new();
        for &x in &xs {
            for j in 0..=16 {
                p.push([x, j as f64]);
            }
        }
        let id = |i: usize, j: usize| (i * 17 + j) as u32;
        let mut t = Vec::new();
        for i in 0..xs.len() - 1 {
            for j in 0..16 {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let b: Vec<([u32; 2], u32)> = (0..16).map(|j| ([id(0, j + 1), id(0, j)], 1)).collect();
        let f = SizeField::from_mesh(&p, &t, &b);
        let h = f.evaluate(&p, &t, &b);
        assert!(h[id(0, 8) as usize] < h[id(2, 8) as usize]);
        assert!(h[id(2, 8) as usize] < h[id(4, 8) as usize]);
        let vt = vertex_triangles(p.len(), &t);
        let nb = vertex_neighbors(p.len(), &t, &vt);
        let d = distances_to(&p, &nb, &b, 1, f64::INFINITY);
        assert_eq!(d[id(3, 5) as usize], 7.0);
        assert_eq!(
            distances_to(&p, &nb, &b, 1, 2.0)[id(3, 5) as usize],
            f64::INFINITY
        );
    }

    /// A uniform band between two groups (bottom 1, top 2; the sides 3
    /// and 4 meet both): on the band itself no target is lowered, not even
    /// at the corners where the sides meet; squeezed to 0.7 of an edge, the
    /// targets across it are the gap's width.
    #[test]
    fn a_gap_narrower_than_an_edge_lowers_the_targets_across_it() {
        let (nx, ny) = (10usize, 2usize);
        let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
        let mut p = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                p.push([i as f64, j as f64]);
            }
        }
        let mut t = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let mut b = Vec::new();
        for i in 0..nx {
            b.push(([id(i, 0), id(i + 1, 0)], 1));
            b.push(([id(i + 1, ny), id(i, ny)], 2));
        }
        for j in 0..ny {
            b.push(([id(0, j + 1), id(0, j)], 3));
            b.push(([id(nx, j), id(nx, j + 1)], 4));
        }
        let f = SizeField::from_mesh(&p, &t, &b);
        let h0 = f.evaluate(&p, &t, &b);
        let (lo, hi) = h0
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, c), &h| (a.min(h), c.max(h)));
        assert!(lo > 0.9 && hi / lo < 1.0 + 1e-9, "{lo} {hi}");
        let squeezed: Vec<[f64; 2]> = p.iter().map(|q| [q[0], q[1] * 0.35]).collect();
        let h1 = f.evaluate(&squeezed, &t, &b);
        for j in 0..=ny {
            for i in 2..nx - 1 {
                let h = h1[id(i, j) as usize];
                // Single-precision distances (see `Nearest`).
                assert!((h - 0.7).abs() < 1e-6, "vertex ({i}, {j}): {h}");
            }
        }
    }
}
