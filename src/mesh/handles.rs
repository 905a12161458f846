//! Stable, generational element handles.
//!
//! Vertices, edges and faces live in `slotmap`s: a handle is an index plus a
//! generation, so a handle to a deleted element is *detected* (every accessor
//! answers `None` or an error) instead of silently naming a new element that
//! reused the slot.
//!
//! Half-edges are not stored on their own: an edge owns its two half-edges,
//! and a [`HalfedgeId`] is an [`EdgeId`] plus a side bit. So the twin of a
//! half-edge is free (flip the bit), the edge of a half-edge is free, and an
//! edge handle is a real handle with its own attributes.

use slotmap::{new_key_type, Key};

new_key_type! {
    /// Handle of a vertex.
    pub struct VertexId;
    /// Handle of an (undirected) edge; it owns the two half-edges of its sides.
    pub struct EdgeId;
    /// Handle of a triangular face.
    pub struct FaceId;
}

/// Handle of a half-edge: one side of an edge.
///
/// Side 0 and side 1 of an edge are twins. A half-edge handle is valid exactly
/// as long as its edge is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct HalfedgeId {
    edge: EdgeId,
    side: u8,
}

impl HalfedgeId {
    /// The half-edge on `side` (0 or 1; other values are taken modulo 2) of `edge`.
    #[inline]
    pub fn new(edge: EdgeId, side: u8) -> Self {
        HalfedgeId {
            edge,
            side: side & 1,
        }
    }

    /// The edge this half-edge belongs to.
    #[inline]
    pub fn edge(self) -> EdgeId {
        self.edge
    }

    /// Which side of its edge this half-edge is (0 or 1).
    #[inline]
    pub fn side(self) -> u8 {
        self.side
    }

    /// The opposite half-edge of the same edge.
    #[inline]
    pub fn twin(self) -> Self {
        HalfedgeId {
            edge: self.edge,
            side: self.side ^ 1,
        }
    }

    /// True for the null handle (`HalfedgeId::default()`), which names nothing.
    #[inline]
    pub fn is_null(self) -> bool {
        self.edge.is_null()
    }
}

impl EdgeId {
    /// The half-edge on `side` (0 or 1) of this edge.
    #[inline]
    pub fn halfedge(self, side: u8) -> HalfedgeId {
        HalfedgeId::new(self, side)
    }

    /// Both half-edges of this edge, side 0 first.
    #[inline]
    pub fn halfedges(self) -> [HalfedgeId; 2] {
        [HalfedgeId::new(self, 0), HalfedgeId::new(self, 1)]
    }
}

/// The slot index of a key: dense per map, used for flat scratch arrays.
#[inline]
pub(crate) fn slot<K: Key>(k: K) -> usize {
    // KeyData::as_ffi packs the version in the high and the index in the low 32 bits.
    (k.data().as_ffi() & 0xffff_ffff) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use slotmap::SlotMap;

    #[test]
    fn twin_and_edge() {
        let mut m: SlotMap<EdgeId, ()> = SlotMap::with_key();
        let e = m.insert(());
        let [a, b] = e.halfedges();
        assert_eq!(a.twin(), b);
        assert_eq!(b.twin(), a);
        assert_eq!(a.edge(), e);
        assert_ne!(a, b);
        assert!(HalfedgeId::default().is_null());
        assert!(!a.is_null());
    }
}
