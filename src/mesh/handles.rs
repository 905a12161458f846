//! Stable, generational element handles.
//!
//! Vertices, edges and faces get their keys from `slotmap`s: a handle is a
//! slot index plus a generation, so a handle to a deleted element is
//! *detected* (every accessor answers `None` or an error) instead of silently
//! naming a new element that reused the slot.
//!
//! Half-edges are not stored on their own: an edge owns its two half-edges,
//! and a [`HalfedgeId`] is an [`EdgeId`] plus a side bit. So the twin of a
//! half-edge is free (flip the bit), the edge of a half-edge is free, and an
//! edge handle is a real handle with its own attributes.

use slotmap::{new_key_type, Key, KeyData};
use std::num::{NonZeroU32, NonZeroU64};

new_key_type! {
    /// Handle of a vertex.
    pub struct VertexId;
    /// Handle of an (undirected) edge; it owns the two half-edges of its sides.
    pub struct EdgeId;
    /// Handle of a triangular face.
    pub struct FaceId;
}

/// Handles display as their slot counted from 0 (`face 12`): for a mesh
/// built from indexed arrays and not edited since, the element's index in
/// those arrays (its place in the file), which is what an error message
/// about an input should name.
macro_rules! display_slot {
    ($($t:ty),*) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let slot = self.data().as_ffi() as u32;
                write!(f, "{}", slot.wrapping_sub(1))
            }
        }
    )*};
}
display_slot!(VertexId, EdgeId, FaceId);

impl std::fmt::Display for HalfedgeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "side {} of edge {}", self.side(), self.edge())
    }
}

/// Handle of a half-edge: one side of an edge.
///
/// Side 0 and side 1 of an edge are twins. A half-edge handle is valid exactly
/// as long as its edge is.
///
/// It packs into one 64-bit word, like the other handles: the edge key's
/// index in the low 32 bits and its version above,
/// except that the version's lowest bit — always 1 for a slotmap key — holds
/// the side. The word is never zero (slot 0 is slotmap's sentinel), so
/// `Option<HalfedgeId>` is 8 bytes too.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct HalfedgeId(NonZeroU64);

const SIDE_BIT: u64 = 1 << 32;

impl Default for HalfedgeId {
    /// The null half-edge: side 0 of the null edge.
    fn default() -> Self {
        HalfedgeId::new(EdgeId::null(), 0)
    }
}

impl std::fmt::Debug for HalfedgeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HalfedgeId")
            .field("edge", &self.edge())
            .field("side", &self.side())
            .finish()
    }
}

impl HalfedgeId {
    /// The half-edge on `side` (0 or 1; other values are taken modulo 2) of `edge`.
    #[inline]
    pub fn new(edge: EdgeId, side: u8) -> Self {
        let x = (edge.data().as_ffi() & !SIDE_BIT) | (u64::from(side & 1) << 32);
        // The index half is at least 1 (slot 0 is reserved), so x != 0.
        HalfedgeId(NonZeroU64::new(x).unwrap_or(NonZeroU64::MAX))
    }

    /// The edge this half-edge belongs to.
    #[inline]
    pub fn edge(self) -> EdgeId {
        // from_ffi sets the version's low bit again.
        KeyData::from_ffi(self.0.get()).into()
    }

    /// Which side of its edge this half-edge is (0 or 1).
    #[inline]
    pub fn side(self) -> u8 {
        ((self.0.get() >> 32) & 1) as u8
    }

    /// The opposite half-edge of the same edge.
    #[inline]
    pub fn twin(self) -> Self {
        HalfedgeId(NonZeroU64::new(self.0.get() ^ SIDE_BIT).unwrap_or(self.0))
    }

    /// True for the null handle (`HalfedgeId::default()`), which names nothing.
    #[inline]
    pub fn is_null(self) -> bool {
        self.edge().is_null()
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

impl HalfedgeId {
    /// The half-edge on `side` of the edge in `slot` at version `ver` (odd).
    #[inline]
    pub(crate) fn from_parts(slot: u32, ver: u32, side: u32) -> Self {
        // Nonzero from the slot alone, then the version OR-ed above it: no
        // select on the whole word, so once inlined the slot bits stay the
        // caller's slot and do not wait for the version's (often cold) load.
        let low = NonZeroU64::from(NonZeroU32::new(slot).unwrap_or(NonZeroU32::MAX));
        let high = (u64::from(ver) & !1 | u64::from(side & 1)) << 32;
        HalfedgeId(low | high)
    }

    /// The edge's slot, the edge's version (odd) and the side.
    #[inline]
    pub(crate) fn parts(self) -> (u32, u32, u32) {
        let x = self.0.get();
        (x as u32, (x >> 32) as u32 | 1, ((x >> 32) & 1) as u32)
    }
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

    #[test]
    fn packing_round_trips() {
        let mut m: SlotMap<EdgeId, ()> = SlotMap::with_key();
        let mut keys = Vec::new();
        // Reuse slots so versions above 1 appear too.
        for round in 0..5 {
            for _ in 0..50 {
                keys.push(m.insert(()));
            }
            if round < 4 {
                for k in keys.drain(..).step_by(2) {
                    m.remove(k);
                }
            }
        }
        for &e in m.keys().collect::<Vec<_>>().iter() {
            assert_eq!(e.data().as_ffi() & SIDE_BIT, SIDE_BIT, "versions are odd");
            for side in 0..2u8 {
                let h = HalfedgeId::new(e, side);
                assert_eq!(h.edge(), e);
                assert_eq!(h.side(), side);
                assert_eq!(h.twin().edge(), e);
                assert_eq!(h.twin().side(), 1 - side);
                assert_eq!(h.twin().twin(), h);
                // The internal constructor packs the same word.
                let (slot, ver) = crate::mesh::store::split_key(e);
                let p = HalfedgeId::from_parts(slot, ver, u32::from(side));
                assert_eq!(p, h);
                assert_eq!(p.parts(), (slot, ver, u32::from(side)));
            }
        }
        assert!(
            m.keys().any(|e| (e.data().as_ffi() >> 33) > 0),
            "a reused slot"
        );
        assert_eq!(std::mem::size_of::<Option<HalfedgeId>>(), 8);
    }
}
