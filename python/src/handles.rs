//! Element handles as Python integers.
//!
//! A vertex, edge or face handle crosses as slotmap's own 64-bit key word
//! (`KeyData::as_ffi`): slot index low, version high, never 0. A half-edge
//! crosses as the word of its edge with bit 32 set to its side — the
//! version's lowest bit, always 1 in a live key — so it is the same packing
//! as `HalfedgeId` and every integer names at most one element. Stale or
//! made-up integers are answered by the mesh's own checks (`None` or a
//! `Stale` error), never trusted.

use halfmesh::{EdgeId, FaceId, HalfedgeId, VertexId};
use slotmap::{Key, KeyData};

const SIDE_BIT: u64 = 1 << 32;

/// The Python integer of a vertex handle.
pub(crate) fn vertex_word(v: VertexId) -> u64 {
    v.data().as_ffi()
}

/// The Python integer of an edge handle.
pub(crate) fn edge_word(e: EdgeId) -> u64 {
    e.data().as_ffi()
}

/// The Python integer of a face handle.
pub(crate) fn face_word(f: FaceId) -> u64 {
    f.data().as_ffi()
}

/// The Python integer of a half-edge handle.
pub(crate) fn halfedge_word(h: HalfedgeId) -> u64 {
    edge_word(h.edge()) & !SIDE_BIT | u64::from(h.side()) << 32
}

/// The vertex handle of a Python integer.
pub(crate) fn vertex(word: u64) -> VertexId {
    KeyData::from_ffi(word).into()
}

/// The edge handle of a Python integer.
pub(crate) fn edge(word: u64) -> EdgeId {
    KeyData::from_ffi(word).into()
}

/// The half-edge handle of a Python integer.
pub(crate) fn halfedge(word: u64) -> HalfedgeId {
    // from_ffi sets the version's low bit back, so this is the edge's key.
    HalfedgeId::new(edge(word), ((word & SIDE_BIT) >> 32) as u8)
}
