//! Compressed rows: one flat array of entries with row offsets, and the
//! counting sort that groups the corners of indexed triangles by vertex.
//!
//! Mesh construction, repair and the numeric kernels of plugins all ask
//! "what is at this vertex?" of an indexed triangle list; this is the one
//! linear-time answer they share.

use std::ops::Range;

/// Rows of entries: row `i` is `items[start[i]..start[i + 1]]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Csr<T> {
    /// Row offsets, `rows + 1` entries, starting at 0.
    pub start: Vec<u32>,
    /// Concatenated rows.
    pub items: Vec<T>,
}

impl<T> Csr<T> {
    /// `rows` empty rows.
    pub fn empty(rows: usize) -> Self {
        Csr {
            start: vec![0; rows + 1],
            items: Vec::new(),
        }
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[T] {
        &self.items[self.range(i)]
    }

    /// The positions of row `i` in [`Csr::items`].
    #[inline]
    pub fn range(&self, i: usize) -> Range<usize> {
        self.start[i] as usize..self.start[i + 1] as usize
    }

    /// Number of rows.
    #[inline]
    pub fn rows(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
}

impl<T: Copy + Default> Csr<T> {
    /// Groups the corners of `triangles` by vertex: row `v` holds
    /// `entry(face, k)` for every corner `k` of a face at vertex `v`, in face
    /// order. Linear time (a counting sort).
    ///
    /// `None` when a triangle names a vertex `>= n_vertices`, or when there
    /// are more corners than 32-bit offsets can count.
    pub fn corners_by_vertex(
        n_vertices: usize,
        triangles: &[[u32; 3]],
        mut entry: impl FnMut(usize, usize) -> T,
    ) -> Option<Self> {
        if 3 * triangles.len() >= u32::MAX as usize {
            return None;
        }
        let mut start = vec![0u32; n_vertices + 1];
        for t in triangles {
            for &v in t {
                *start.get_mut(v as usize + 1)? += 1;
            }
        }
        for i in 0..n_vertices {
            start[i + 1] += start[i];
        }
        let mut fill = start[..n_vertices].to_vec();
        let mut items = vec![T::default(); 3 * triangles.len()];
        for (f, t) in triangles.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let slot = &mut fill[v as usize];
                items[*slot as usize] = entry(f, k);
                *slot += 1;
            }
        }
        Some(Csr { start, items })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_corners_in_face_order() {
        let tris = [[0, 1, 2], [2, 1, 3]];
        let c = Csr::corners_by_vertex(5, &tris, |f, k| (f as u32, k as u32)).unwrap();
        assert_eq!(c.rows(), 5);
        assert_eq!(c.row(0), &[(0, 0)]);
        assert_eq!(c.row(1), &[(0, 1), (1, 1)]);
        assert_eq!(c.row(2), &[(0, 2), (1, 0)]);
        assert_eq!(c.row(3), &[(1, 2)]);
        assert!(c.row(4).is_empty());
        assert_eq!(c.items.len(), 6);
        let e = Csr::<u32>::empty(3);
        assert_eq!(e.rows(), 3);
        assert!((0..3).all(|i| e.row(i).is_empty()));
    }

    #[test]
    fn out_of_range_index_is_refused() {
        assert!(Csr::corners_by_vertex(3, &[[0, 1, 3]], |_, _| 0u32).is_none());
    }
}
