//! Connectivity tables on indexed triangles shared by the steps.
//!
//! The corners around each vertex are stored in compressed rows together
//! with the corner's two other vertices, so every question about the edges
//! at a vertex (which faces share an edge, in which direction, which faces
//! form a fan) is answered from that vertex's row alone, without touching the
//! triangle array. Rows are built by counting in linear time and visited in
//! vertex order, which keeps memory access close to sequential even when the
//! faces come in random order (a shuffled soup). Rows are independent, so
//! the row passes run in parallel over fixed chunks of vertices and merge
//! their results in vertex order: the same output on any number of threads.

use crate::csr::Csr;
use rayon::prelude::*;

/// Neighbour entry of an edge with no other face.
pub(crate) const BOUNDARY: u32 = u32::MAX;
/// Neighbour entry of an edge with two or more other faces.
pub(crate) const MULTIPLE: u32 = u32::MAX - 1;
/// Flag bit of a neighbour entry: the neighbour runs the edge the same way.
const SAME: u32 = 1 << 31;

/// One corner of a face: `id = 3 * face + k`, and the vertices after and
/// before it in the face.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Corner {
    pub(crate) id: u32,
    pub(crate) next: u32,
    pub(crate) prev: u32,
}

impl Corner {
    #[inline]
    pub(crate) fn face(self) -> u32 {
        self.id / 3
    }
}

/// The corners at each vertex, in face order.
pub(crate) struct Incidence(Csr<Corner>);

impl Incidence {
    /// Builds the table; every index in `tris` must be `< n_vertices`, and
    /// `3 * tris.len()` must fit in 31 bits (both checked by `Work::new`).
    pub(crate) fn new(n_vertices: usize, tris: &[[u32; 3]]) -> Self {
        let rows = Csr::corners_by_vertex(n_vertices, tris, |f, k| {
            let t = tris[f];
            Corner {
                id: (3 * f + k) as u32,
                next: t[(k + 1) % 3],
                prev: t[(k + 2) % 3],
            }
        });
        debug_assert!(rows.is_some(), "indices are checked by Work::new");
        // Unreachable by the precondition; empty rows rather than a panic.
        Incidence(rows.unwrap_or_else(|| Csr::empty(n_vertices)))
    }

    /// Number of vertices.
    pub(crate) fn n_vertices(&self) -> usize {
        self.0.rows()
    }

    /// Corners at vertex `v`.
    #[inline]
    pub(crate) fn corners(&self, v: usize) -> &[Corner] {
        self.0.row(v)
    }

    /// Appends to `out` every face containing both `a` and `b`, ascending.
    pub(crate) fn edge_faces(&self, a: u32, b: u32, out: &mut Vec<u32>) {
        for c in self.corners(a as usize) {
            if c.next == b || c.prev == b {
                out.push(c.face());
            }
        }
    }
}

/// A neighbour entry, decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Across {
    /// No other face on the edge.
    Boundary,
    /// Two or more other faces.
    Multiple,
    /// Exactly one other face.
    Face {
        /// The face.
        face: u32,
        /// It runs the shared edge in the same direction (inconsistent).
        same: bool,
    },
}

/// Decodes an entry of [`neighbours`].
#[inline]
pub(crate) fn across(x: u32) -> Across {
    match x {
        BOUNDARY => Across::Boundary,
        MULTIPLE => Across::Multiple,
        _ => Across::Face {
            face: x & !SAME,
            same: x & SAME != 0,
        },
    }
}

/// The edges at vertex `v`, grouped: `keys` gets `(other vertex, 2 i + d)`
/// for each corner `i` of the row and each of its two edges (`d = 0` for
/// `v → next`, `d = 1` for `prev → v`), sorted, so that the corners sharing
/// an edge are adjacent.
#[inline]
fn edge_keys(row: &[Corner], keys: &mut Vec<(u32, u32)>) {
    keys.clear();
    for (i, c) in row.iter().enumerate() {
        keys.push((c.next, 2 * i as u32));
        keys.push((c.prev, 2 * i as u32 + 1));
    }
    keys.sort_unstable();
}

/// Vertices per chunk of the parallel row passes (fixed, so results never
/// depend on the thread count).
pub(crate) const VERTEX_CHUNK: usize = 1 << 14;

/// Rows up to this length are matched pairwise (no sorting); longer ones
/// (high-valence vertices) through sorted edge keys, to stay O(d log d).
const SMALL_ROW: usize = 16;

/// `adj[3 f + e]`: the face across edge `e` (from corner `e` to corner
/// `e + 1`) of face `f`; decode with [`across`].
pub(crate) fn neighbours(inc: &Incidence, n_faces: usize) -> Vec<u32> {
    // Rows are independent: chunks of vertices run in parallel, each
    // listing (corner, entry); every corner is listed by exactly one row.
    let n = inc.n_vertices();
    let parts: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(VERTEX_CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            neighbours_of(
                inc,
                c * VERTEX_CHUNK..n.min((c + 1) * VERTEX_CHUNK),
                &mut out,
            );
            out
        })
        .collect();
    let mut adj = vec![BOUNDARY; n_faces * 3];
    for (id, x) in parts.into_iter().flatten() {
        adj[id as usize] = x;
    }
    adj
}

/// The [`neighbours`] entries of the corners of the vertices in `range`.
fn neighbours_of(inc: &Incidence, range: std::ops::Range<usize>, out: &mut Vec<(u32, u32)>) {
    let mut keys = Vec::new();
    // The outgoing edge v → next of each corner is recorded at its tail v.
    let entry = |found: usize, other: Corner, same: bool| match found {
        0 => BOUNDARY,
        1 => other.face() | if same { SAME } else { 0 },
        _ => MULTIPLE,
    };
    for v in range {
        let row = inc.corners(v);
        if row.len() <= SMALL_ROW {
            for (i, c) in row.iter().enumerate() {
                let (mut found, mut other, mut same) = (0, *c, false);
                for (j, d) in row.iter().enumerate() {
                    if j != i && (d.next == c.next || d.prev == c.next) {
                        found += 1;
                        other = *d;
                        same = d.next == c.next;
                    }
                }
                out.push((c.id, entry(found, other, same)));
            }
            continue;
        }
        edge_keys(row, &mut keys);
        let mut s = 0;
        while s < keys.len() {
            let mut e = s + 1;
            while e < keys.len() && keys[e].0 == keys[s].0 {
                e += 1;
            }
            let group = &keys[s..e];
            for &(_, m) in group.iter().filter(|k| k.1 & 1 == 0) {
                let o = group.iter().map(|k| k.1).find(|&x| x != m).unwrap_or(m);
                let c = row[(m / 2) as usize];
                out.push((
                    c.id,
                    entry(group.len() - 1, row[(o / 2) as usize], o & 1 == 0),
                ));
            }
            s = e;
        }
    }
}

/// Groups the corners of every vertex into fans (sets connected through
/// shared edges at the vertex) and, for each vertex with more than one fan,
/// in vertex order, calls `fan(v, row, labels, n_fans)`, where `labels[i]`
/// is the fan of `row[i]`, numbered in order of first corner (so fan 0
/// holds the lowest face). Edges with more than two faces connect all of
/// them. The rows are examined in parallel; the calls are sequential.
pub(crate) fn for_each_bowtie(inc: &Incidence, mut fan: impl FnMut(u32, &[Corner], &[u32], u32)) {
    let n = inc.n_vertices();
    let found: Vec<Vec<(u32, Vec<u32>, u32)>> = (0..n.div_ceil(VERTEX_CHUNK))
        .into_par_iter()
        .map(|c| bowties_of(inc, c * VERTEX_CHUNK..n.min((c + 1) * VERTEX_CHUNK)))
        .collect();
    for (v, labels, n_fans) in found.into_iter().flatten() {
        fan(v, inc.corners(v as usize), &labels, n_fans);
    }
}

/// The vertices of `range` with several fans, with their fan labels.
fn bowties_of(inc: &Incidence, range: std::ops::Range<usize>) -> Vec<(u32, Vec<u32>, u32)> {
    let mut out = Vec::new();
    let mut keys = Vec::new();
    let mut parent: Vec<u32> = Vec::new();
    let mut labels: Vec<u32> = Vec::new();
    fn root(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[x as usize];
            parent[x as usize] = parent[p as usize];
            x = p;
        }
        x
    }
    fn union(parent: &mut [u32], a: u32, b: u32) {
        let (a, b) = (root(parent, a), root(parent, b));
        // The smaller index as root: fan order follows first corners.
        parent[a.max(b) as usize] = a.min(b);
    }
    for v in range {
        let row = inc.corners(v);
        if row.len() < 2 {
            continue;
        }
        parent.clear();
        parent.extend(0..row.len() as u32);
        if row.len() <= SMALL_ROW {
            for (i, c) in row.iter().enumerate() {
                for (j, d) in row.iter().enumerate().skip(i + 1) {
                    if c.next == d.next || c.next == d.prev || c.prev == d.next || c.prev == d.prev
                    {
                        union(&mut parent, i as u32, j as u32);
                    }
                }
            }
        } else {
            edge_keys(row, &mut keys);
            for w in keys.windows(2) {
                if w[0].0 == w[1].0 {
                    union(&mut parent, w[0].1 / 2, w[1].1 / 2);
                }
            }
        }
        labels.clear();
        let mut n_fans = 0;
        for i in 0..row.len() as u32 {
            let r = root(&mut parent, i);
            if r == i {
                labels.push(n_fans);
                n_fans += 1;
            } else {
                // r < i, so its label is already known.
                let l = labels[r as usize];
                labels.push(l);
            }
        }
        if n_fans > 1 {
            out.push((v as u32, labels.clone(), n_fans));
        }
    }
    out
}

/// Which corner of `t` is `v`.
#[inline]
pub(crate) fn corner_of(t: [u32; 3], v: u32) -> Option<usize> {
    t.iter().position(|&x| x == v)
}

/// True when `t` contains the directed edge `a → b`.
#[inline]
pub(crate) fn has_directed(t: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|j| t[j] == a && t[(j + 1) % 3] == b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_of_a_fan_with_a_fin() {
        // Square 0-1-2-3 split along 0-2, plus a third face on edge 0-2, and
        // face 3 on edge 1-2 running it the same way as face 0.
        let tris = [[0, 1, 2], [0, 2, 3], [2, 0, 4], [1, 2, 5]];
        let inc = Incidence::new(6, &tris);
        let adj: Vec<Across> = neighbours(&inc, tris.len())
            .into_iter()
            .map(across)
            .collect();
        use Across::*;
        assert_eq!(
            &adj[0..3],
            &[
                Boundary,
                Face {
                    face: 3,
                    same: true
                },
                Multiple
            ]
        );
        assert_eq!(&adj[3..6], &[Multiple, Boundary, Boundary]);
        assert_eq!(
            &adj[9..12],
            &[
                Face {
                    face: 0,
                    same: true
                },
                Boundary,
                Boundary
            ]
        );
        let mut out = Vec::new();
        inc.edge_faces(2, 0, &mut out);
        assert_eq!(out, vec![0, 1, 2]);
        let tris = [[0, 1, 2], [2, 1, 3]];
        let inc = Incidence::new(4, &tris);
        let adj = neighbours(&inc, 2);
        assert_eq!(
            across(adj[1]),
            Face {
                face: 1,
                same: false
            }
        );
        assert_eq!(
            across(adj[3]),
            Face {
                face: 0,
                same: false
            }
        );
    }

    #[test]
    fn high_valence_rows_give_the_same_answers() {
        // A closed fan of 40 faces around vertex 0 (rim 1..=40) plus, at
        // vertex 0, a second fan of one face and a fin on edge 0-1.
        let m = 40u32;
        let mut tris: Vec<[u32; 3]> = (0..m).map(|i| [0, 1 + i, 1 + (i + 1) % m]).collect();
        tris.push([0, 50, 51]);
        tris.push([0, 1, 52]);
        let inc = Incidence::new(53, &tris);
        assert!(inc.corners(0).len() > SMALL_ROW);
        let adj: Vec<Across> = neighbours(&inc, tris.len())
            .into_iter()
            .map(across)
            .collect();
        assert_eq!(adj[0], Across::Multiple);
        assert_eq!(
            adj[3],
            Across::Face {
                face: 0,
                same: false
            }
        );
        assert_eq!(adj[3 * m as usize], Across::Boundary);
        let mut fans = Vec::new();
        for_each_bowtie(&inc, |v, _, labels, n| {
            if v == 0 {
                fans = labels.to_vec();
                assert_eq!(n, 2);
            }
        });
        let mut expect = vec![0; m as usize];
        expect.extend([1, 0]);
        assert_eq!(fans, expect);
    }

    #[test]
    fn fans_are_labelled_in_face_order() {
        // Vertex 0: faces 0 and 2 share edge 0-2; face 1 is separate.
        let tris = [[0, 1, 2], [0, 3, 4], [0, 2, 5]];
        let inc = Incidence::new(6, &tris);
        let mut seen = Vec::new();
        for_each_bowtie(&inc, |v, row, labels, n| {
            if v == 0 {
                seen.push((
                    row.iter().map(|c| c.face()).collect::<Vec<_>>(),
                    labels.to_vec(),
                    n,
                ));
            }
        });
        assert_eq!(seen, vec![(vec![0, 1, 2], vec![0, 1, 0], 2)]);
    }
}
