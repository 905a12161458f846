//! Connectivity tables on indexed triangles shared by the steps: the faces
//! around each vertex (compressed rows, built by counting in linear time) and
//! the face across each face edge.

/// `neighbours` entry of an edge with no other face.
pub(crate) const BOUNDARY: u32 = u32::MAX;
/// `neighbours` entry of an edge with two or more other faces.
pub(crate) const MULTIPLE: u32 = u32::MAX - 1;

/// The corners (`3 * face + k`) at each vertex, in face order.
pub(crate) struct Incidence {
    offsets: Vec<u32>,
    corners: Vec<u32>,
}

impl Incidence {
    /// Builds the table; every index in `tris` must be `< n_vertices`.
    pub(crate) fn new(n_vertices: usize, tris: &[[u32; 3]]) -> Self {
        let mut offsets = vec![0u32; n_vertices + 1];
        for t in tris {
            for &v in t {
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n_vertices {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut corners = vec![0u32; tris.len() * 3];
        for (f, t) in tris.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let slot = &mut fill[v as usize];
                corners[*slot as usize] = (3 * f + k) as u32;
                *slot += 1;
            }
        }
        Incidence { offsets, corners }
    }

    /// Corners at vertex `v`.
    #[inline]
    pub(crate) fn corners(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.corners[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }

    /// Appends to `out` every face containing both `a` and `b`, ascending.
    pub(crate) fn edge_faces(&self, tris: &[[u32; 3]], a: u32, b: u32, out: &mut Vec<u32>) {
        let (s, o) = if self.corners(a).len() <= self.corners(b).len() {
            (a, b)
        } else {
            (b, a)
        };
        for &c in self.corners(s) {
            let g = c / 3;
            if tris[g as usize].contains(&o) {
                out.push(g);
            }
        }
    }
}

/// `adj[3 f + e]`: the face sharing edge `e` (from corner `e` to corner
/// `e + 1`) of face `f`, or [`BOUNDARY`] / [`MULTIPLE`].
pub(crate) fn neighbours(inc: &Incidence, tris: &[[u32; 3]]) -> Vec<u32> {
    let mut adj = vec![BOUNDARY; tris.len() * 3];
    for (f, t) in tris.iter().enumerate() {
        for e in 0..3 {
            if adj[3 * f + e] != BOUNDARY {
                continue; // already set from the other side
            }
            let (a, b) = (t[e], t[(e + 1) % 3]);
            let (s, o) = if inc.corners(a).len() <= inc.corners(b).len() {
                (a, b)
            } else {
                (b, a)
            };
            let mut found = BOUNDARY;
            for &c in inc.corners(s) {
                let g = c / 3;
                if g as usize != f && tris[g as usize].contains(&o) {
                    found = if found == BOUNDARY { g } else { MULTIPLE };
                }
            }
            adj[3 * f + e] = found;
            if found < MULTIPLE {
                // Exactly two faces: record the pair on the other side too.
                if let Some(j) = edge_index(tris[found as usize], a, b) {
                    adj[3 * found as usize + j] = f as u32;
                }
            }
        }
    }
    adj
}

/// Which edge of `t` joins `a` and `b` (in either direction).
#[inline]
pub(crate) fn edge_index(t: [u32; 3], a: u32, b: u32) -> Option<usize> {
    (0..3).find(|&j| {
        let (x, y) = (t[j], t[(j + 1) % 3]);
        (x == a && y == b) || (x == b && y == a)
    })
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
        // Square 0-1-2-3 split along 0-2, plus a third face on edge 0-2.
        let tris = [[0, 1, 2], [0, 2, 3], [2, 0, 4], [1, 5, 2]];
        let inc = Incidence::new(6, &tris);
        let adj = neighbours(&inc, &tris);
        assert_eq!(&adj[0..3], &[BOUNDARY, 3, MULTIPLE]);
        assert_eq!(&adj[3..6], &[MULTIPLE, BOUNDARY, BOUNDARY]);
        assert_eq!(&adj[9..12], &[BOUNDARY, BOUNDARY, 0]);
        let mut out = Vec::new();
        inc.edge_faces(&tris, 2, 0, &mut out);
        assert_eq!(out, vec![0, 1, 2]);
    }
}
