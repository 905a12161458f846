//! Element storage: slotmap keys outside, dense `u32` slot indices inside.
//!
//! A [`SlotMap`] allocates the generational keys and recycles freed slots;
//! the records live beside it in a plain vector indexed by slot. Every record
//! carries a copy of its slot's version (odd while live, as in slotmap, and
//! made even on removal), so a handle is validated by the same cache line that
//! holds the element, and an internal slot index turns back into a handle
//! without a search. Topology code works on the `u32` slots only; versions are
//! compared where the public API takes a handle.

use slotmap::{Key, KeyData, SlotMap};

/// "No element" in a `u32` link (a boundary half-edge's face, an isolated
/// vertex's outgoing half-edge).
pub(crate) const NIL: u32 = u32::MAX;

/// A record that knows its slot's version.
pub(crate) trait Versioned: Copy {
    /// The version of the slot (odd while live).
    fn ver(&self) -> u32;
    /// Sets the version.
    fn set_ver(&mut self, v: u32);
    /// The record of a slot that was never used (version 0: not live).
    fn vacant() -> Self;
}

/// Records of type `T`, keyed by `K`.
#[derive(Clone, Debug)]
pub(crate) struct Store<K: Key, T> {
    map: SlotMap<K, ()>,
    /// Indexed by slot; slot 0 is slotmap's sentinel and never live.
    pub(crate) rec: Vec<T>,
}

/// The slot and version packed in a key.
#[inline]
pub(crate) fn split_key<K: Key>(k: K) -> (u32, u32) {
    let x = k.data().as_ffi();
    (x as u32, (x >> 32) as u32)
}

/// The key of `slot` at version `ver`.
#[inline]
pub(crate) fn make_key<K: Key>(slot: u32, ver: u32) -> K {
    KeyData::from_ffi((u64::from(ver) << 32) | u64::from(slot)).into()
}

impl<K: Key, T: Versioned> Store<K, T> {
    /// An empty store with room for `n` elements.
    pub(crate) fn with_capacity(n: usize) -> Self {
        let mut rec = Vec::with_capacity(n + 1);
        rec.push(T::vacant());
        Store {
            map: SlotMap::with_capacity_and_key(n),
            rec,
        }
    }

    /// Room for `n` more elements.
    pub(crate) fn reserve(&mut self, n: usize) {
        self.map.reserve(n);
        self.rec.reserve(n);
    }

    /// Number of live elements.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.map.len()
    }

    /// One past the largest slot ever used: the length of per-slot arrays.
    #[inline]
    pub(crate) fn slots(&self) -> usize {
        self.rec.len()
    }

    /// Heap bytes: slotmap's slots (an empty value still takes its 4-byte
    /// free-list link, plus the 4-byte version) and the record vector.
    pub(crate) fn memory_bytes(&self) -> usize {
        (self.map.capacity() + 1) * 8 + self.rec.capacity() * std::mem::size_of::<T>()
    }

    /// The slot of `k` when `k` is live.
    #[inline]
    pub(crate) fn index(&self, k: K) -> Option<u32> {
        let (s, v) = split_key(k);
        match self.rec.get(s as usize) {
            Some(r) if r.ver() == v => Some(s),
            _ => None,
        }
    }

    /// True when `slot` holds a live element.
    #[inline]
    pub(crate) fn is_live(&self, slot: u32) -> bool {
        self.rec
            .get(slot as usize)
            .is_some_and(|r| r.ver() & 1 == 1)
    }

    /// The handle of the live element in `slot`.
    #[inline]
    pub(crate) fn key(&self, slot: u32) -> K {
        make_key(slot, self.rec[slot as usize].ver())
    }

    /// Adds a record; returns its slot. Per-slot side arrays must be grown
    /// by the caller to [`Store::slots`].
    pub(crate) fn insert(&mut self, mut r: T) -> u32 {
        let (s, v) = split_key(self.map.insert(()));
        r.set_ver(v);
        if (s as usize) < self.rec.len() {
            self.rec[s as usize] = r;
        } else {
            debug_assert_eq!(s as usize, self.rec.len(), "fresh slots come in order");
            self.rec.push(r);
        }
        s
    }

    /// Removes the live element in `slot`.
    pub(crate) fn remove(&mut self, slot: u32) {
        let k = self.key(slot);
        let removed = self.map.remove(k);
        debug_assert!(removed.is_some(), "removing a dead slot");
        let r = &mut self.rec[slot as usize];
        // Even: no key matches a dead slot; slotmap bumps its copy the same way.
        r.set_ver(r.ver().wrapping_add(1));
    }

    /// The live slots, in order.
    #[inline]
    pub(crate) fn live(&self) -> Live<'_, T> {
        Live {
            rec: &self.rec,
            i: 1,
            left: self.map.len(),
        }
    }
}

/// Iterator over the live slots of a store.
#[derive(Clone)]
pub(crate) struct Live<'a, T> {
    rec: &'a [T],
    i: usize,
    left: usize,
}

impl<T: Versioned> Iterator for Live<'_, T> {
    type Item = u32;
    #[inline]
    fn next(&mut self) -> Option<u32> {
        while self.left > 0 {
            let i = self.i;
            let r = self.rec.get(i)?;
            self.i += 1;
            if r.ver() & 1 == 1 {
                self.left -= 1;
                return Some(i as u32);
            }
        }
        None
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl<T: Versioned> ExactSizeIterator for Live<'_, T> {}

/// Iterator over the keys of the live elements of a store.
pub(crate) struct Keys<'a, K, T> {
    live: Live<'a, T>,
    _k: std::marker::PhantomData<K>,
}

impl<K: Key, T: Versioned> Iterator for Keys<'_, K, T> {
    type Item = K;
    #[inline]
    fn next(&mut self) -> Option<K> {
        let s = self.live.next()?;
        Some(make_key(s, self.live.rec[s as usize].ver()))
    }
    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.live.size_hint()
    }
}

impl<K: Key, T: Versioned> Store<K, T> {
    /// The keys of the live elements, in slot order.
    #[inline]
    pub(crate) fn keys(&self) -> Keys<'_, K, T> {
        Keys {
            live: self.live(),
            _k: std::marker::PhantomData,
        }
    }
}
