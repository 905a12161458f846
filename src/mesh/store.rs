//! Element storage: a slotmap as allocator and liveness oracle, the records in
//! a dense `Vec` indexed by slot.
//!
//! The slotmap hands out generational keys (so stale handles are detected) and
//! tracks which slots are live; its values are empty. The records live beside
//! it in a plain vector, so internal code that already knows a key is live
//! reaches its record with one bounds-checked index — no version compare, no
//! occupancy test — and linear passes sweep tightly packed records.

use super::handles::slot;
use slotmap::{Key, SlotMap};

/// Records of type `T` keyed by `K`.
#[derive(Clone, Debug)]
pub(crate) struct Store<K: Key, T> {
    map: SlotMap<K, ()>,
    /// Indexed by slot; entries of free slots hold stale records.
    data: Vec<T>,
}

impl<K: Key, T: Copy> Store<K, T> {
    /// An empty store.
    pub(crate) fn with_key() -> Self {
        Store {
            map: SlotMap::with_key(),
            data: Vec::new(),
        }
    }

    /// An empty store with room for `n` elements.
    pub(crate) fn with_capacity_and_key(n: usize) -> Self {
        Store {
            map: SlotMap::with_capacity_and_key(n),
            // Slot 0 is slotmap's sentinel, so slots run up to n.
            data: Vec::with_capacity(n + 1),
        }
    }

    /// Number of live elements.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.map.len()
    }

    /// Slots allocated by the slotmap (excluding its sentinel).
    #[inline]
    pub(crate) fn capacity(&self) -> usize {
        self.map.capacity()
    }

    /// Heap bytes: slotmap slots (an empty value still takes its 4-byte
    /// free-list link, plus the 4-byte version) and the record vector.
    pub(crate) fn memory_bytes(&self) -> usize {
        (self.map.capacity() + 1) * 8 + self.data.capacity() * std::mem::size_of::<T>()
    }

    /// True when `k` is live.
    #[inline]
    pub(crate) fn contains_key(&self, k: K) -> bool {
        self.map.contains_key(k)
    }

    /// The record of `k` when live.
    #[inline]
    pub(crate) fn get(&self, k: K) -> Option<&T> {
        if self.map.contains_key(k) {
            self.data.get(slot(k))
        } else {
            None
        }
    }

    /// The record of `k` when live, mutably.
    #[inline]
    pub(crate) fn get_mut(&mut self, k: K) -> Option<&mut T> {
        if self.map.contains_key(k) {
            self.data.get_mut(slot(k))
        } else {
            None
        }
    }

    /// Adds a record and returns its key.
    pub(crate) fn insert(&mut self, value: T) -> K {
        let k = self.map.insert(());
        let s = slot(k);
        if s < self.data.len() {
            self.data[s] = value;
        } else {
            // Fresh slots come in order; fill any gap (the sentinel) with copies.
            self.data.resize(s + 1, value);
        }
        k
    }

    /// Removes `k`; its record is returned when it was live.
    pub(crate) fn remove(&mut self, k: K) -> Option<T> {
        self.map.remove(k)?;
        self.data.get(slot(k)).copied()
    }

    /// The live keys, in slot order.
    #[inline]
    pub(crate) fn keys(&self) -> slotmap::basic::Keys<'_, K, ()> {
        self.map.keys()
    }

    /// The live records, in slot order.
    #[inline]
    pub(crate) fn values(&self) -> impl Iterator<Item = &T> + '_ {
        self.map.keys().map(move |k| &self.data[slot(k)])
    }

    /// The live keys with their records, in slot order.
    #[inline]
    pub(crate) fn iter(&self) -> impl Iterator<Item = (K, &T)> + '_ {
        self.map.keys().map(move |k| (k, &self.data[slot(k)]))
    }
}

impl<K: Key, T> std::ops::Index<K> for Store<K, T> {
    type Output = T;
    /// The record of a key the caller knows to be live.
    #[inline]
    fn index(&self, k: K) -> &T {
        &self.data[slot(k)]
    }
}

impl<K: Key, T> std::ops::IndexMut<K> for Store<K, T> {
    #[inline]
    fn index_mut(&mut self, k: K) -> &mut T {
        &mut self.data[slot(k)]
    }
}
