//! Typed user attributes on vertices, edges and faces that follow edits.
//!
//! An attribute is a named column of values of one Rust type, one per
//! element of a kind, stored in the mesh beside its positions and tags, so
//! [`Mesh::split`], [`Mesh::collapse`] and [`Mesh::flip`] keep it up to
//! date instead of the caller mirroring every edit in arrays of its own.
//! Handles are typed ([`VertexAttr<T>`], [`EdgeAttr<T>`], [`FaceAttr<T>`]),
//! so reading a column as the wrong type cannot compile; a handle of a
//! removed column, or of another mesh's column, reads as `None`.
//!
//! # What an edit does to the values
//!
//! * **Vertices.** A split of edge `(a, b)` at the point a fraction `t` of
//!   the way from `a` to `b` gives the new vertex `rule(a, b, t)`. A collapse
//!   of `u` into `v` at the point a fraction `s` of the way from `v` to `u`
//!   gives the survivor `rule(v, u, s)`. The fraction is exact at the ends
//!   (0 and 1) and at the midpoint (0.5), and otherwise the projection of
//!   the point on the edge. [`Rule::interpolate`] is the P1 (linear)
//!   interpolation along the edge, [`Rule::inherit`] takes the nearer end's
//!   value (ties to the first), [`Rule::custom`] anything else. A flip moves
//!   no vertex and changes no value.
//! * **Edges.** Both halves of a split edge keep its value; the one or two
//!   new edges to the opposite corners get the default. Where a collapse
//!   merges two edges into one, the survivor (see [`Mesh::collapse`]) keeps
//!   its own value. A flipped edge keeps its value.
//! * **Faces.** A face cut by a split passes its value to both parts. A
//!   flip keeps both faces' values; a collapse removes faces and their
//!   values with them.
//!
//! Columns follow [`Mesh::compacted`] and clones. [`Mesh::attr_rows`] and
//! [`Mesh::set_attr_rows`] move a whole column to and from flat arrays in
//! [`Mesh::to_indexed`] row order, for numeric code.
//!
//! ```
//! use halfmesh::mesh::attrs::{Rule, VertexAttr};
//! use halfmesh::Mesh2;
//!
//! let mut m = Mesh2::from_indexed(&[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], &[[0, 1, 2]]).unwrap();
//! let h: VertexAttr<f64> = m.add_vertex_attribute("h", 0.0, Rule::interpolate()).unwrap();
//! m.set_attr_rows(h, &[1.0, 3.0, 5.0]).unwrap();
//! let e = m.find_edge(m.to_indexed().vertex_ids[0], m.to_indexed().vertex_ids[1]).unwrap();
//! let v = m.split(e, None).unwrap();
//! assert_eq!(m.attr(h, v), Some(&2.0));
//! ```

use std::any::Any;
use std::fmt;
use std::marker::PhantomData;

use thiserror::Error;

use super::{EdgeId, FaceId, Mesh, Point, VertexId};

/// Values with a linear interpolation, for [`Rule::interpolate`].
pub trait Lerp: Clone {
    /// The value a fraction `t` (in `[0, 1]`) of the way from `a` to `b`;
    /// exactly `a` at 0 and `b` at 1.
    fn lerp(a: &Self, b: &Self, t: f64) -> Self;
}

impl Lerp for f64 {
    #[inline]
    fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        // (1 − t)·a + t·b, not a + t·(b − a): exact at both ends, and at
        // t = 0.5 exactly the mean 0.5·(a + b).
        (1.0 - t) * a + t * b
    }
}

impl Lerp for f32 {
    #[inline]
    fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        let t = t as f32;
        (1.0 - t) * a + t * b
    }
}

impl<T: Lerp + Copy, const N: usize> Lerp for [T; N] {
    #[inline]
    fn lerp(a: &Self, b: &Self, t: f64) -> Self {
        std::array::from_fn(|i| T::lerp(&a[i], &b[i], t))
    }
}

/// How a vertex attribute gets its value where an edit makes or merges a
/// vertex (see the module docs).
pub struct Rule<T>(fn(&T, &T, f64) -> T);

impl<T> Clone for Rule<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Rule<T> {}

impl<T> fmt::Debug for Rule<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Rule")
    }
}

impl<T: Lerp> Rule<T> {
    /// Linear interpolation along the edited edge.
    pub fn interpolate() -> Self {
        Rule(T::lerp)
    }
}

impl<T: Clone> Rule<T> {
    /// The value of the nearer end (ties to the first): for labels.
    pub fn inherit() -> Self {
        fn nearer<T: Clone>(a: &T, b: &T, t: f64) -> T {
            if t <= 0.5 {
                a.clone()
            } else {
                b.clone()
            }
        }
        Rule(nearer::<T>)
    }

    /// `f(a, b, t)`: the value a fraction `t` of the way from `a` to `b`.
    pub fn custom(f: fn(&T, &T, f64) -> T) -> Self {
        Rule(f)
    }
}

/// Why an attribute operation was refused.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum AttributeError {
    /// A column of that kind and name exists already.
    #[error("a {kind} attribute named {name:?} exists already")]
    Exists {
        /// `vertex`, `edge` or `face`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// The handle names no column of this mesh (removed, or another mesh's).
    #[error("no such {kind} attribute")]
    Unknown {
        /// `vertex`, `edge` or `face`.
        kind: &'static str,
    },
    /// A row array's length is not the number of elements.
    #[error("{name:?} got {got} rows for {expected} {kind}s")]
    Rows {
        /// `vertex`, `edge` or `face`.
        kind: &'static str,
        /// The column.
        name: String,
        /// Rows given.
        got: usize,
        /// Live elements.
        expected: usize,
    },
}

/// The element kinds attributes live on: [`VertexId`], [`EdgeId`],
/// [`FaceId`]. Sealed.
pub trait Element: Copy + sealed::Sealed + 'static {
    /// `vertex`, `edge` or `face`, for messages.
    const KIND: &'static str;
    #[doc(hidden)]
    fn slot<P: Point>(mesh: &Mesh<P>, k: Self) -> Option<u32>;
    #[doc(hidden)]
    fn columns<P: Point>(mesh: &Mesh<P>) -> &Columns;
    #[doc(hidden)]
    fn columns_mut<P: Point>(mesh: &mut Mesh<P>) -> &mut Columns;
    #[doc(hidden)]
    fn live_slots<P: Point>(mesh: &Mesh<P>) -> Vec<u32>;
    #[doc(hidden)]
    fn slots<P: Point>(mesh: &Mesh<P>) -> usize;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::VertexId {}
    impl Sealed for super::EdgeId {}
    impl Sealed for super::FaceId {}
}

/// `Element` for a handle type: its kind's name, slot lookup, store and columns.
macro_rules! element {
    ($k:ty, $kind:literal, $index:ident, $store:ident, $cols:ident) => {
        impl Element for $k {
            const KIND: &'static str = $kind;
            fn slot<P: Point>(mesh: &Mesh<P>, k: Self) -> Option<u32> {
                mesh.$index(k)
            }
            fn columns<P: Point>(mesh: &Mesh<P>) -> &Columns {
                &mesh.$cols
            }
            fn columns_mut<P: Point>(mesh: &mut Mesh<P>) -> &mut Columns {
                &mut mesh.$cols
            }
            fn live_slots<P: Point>(mesh: &Mesh<P>) -> Vec<u32> {
                mesh.$store.live().collect()
            }
            fn slots<P: Point>(mesh: &Mesh<P>) -> usize {
                mesh.$store.slots()
            }
        }
    };
}
element!(VertexId, "vertex", vi, vs, vattr);
element!(EdgeId, "edge", ei, es, eattr);
element!(FaceId, "face", fi, fs, fattr);

/// The typed handle of an attribute column on elements `K` with values `T`.
pub struct Attr<K, T> {
    index: u32,
    /// Which mesh lineage made the column (clones and compacted copies
    /// share it), so another mesh's handle is refused.
    owner: u64,
    _t: PhantomData<fn() -> (K, T)>,
}

/// A vertex attribute handle.
pub type VertexAttr<T> = Attr<VertexId, T>;
/// An edge attribute handle.
pub type EdgeAttr<T> = Attr<EdgeId, T>;
/// A face attribute handle.
pub type FaceAttr<T> = Attr<FaceId, T>;

impl<K, T> Clone for Attr<K, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<K, T> Copy for Attr<K, T> {}

impl<K, T> PartialEq for Attr<K, T> {
    fn eq(&self, o: &Self) -> bool {
        self.index == o.index && self.owner == o.owner
    }
}

impl<K, T> Eq for Attr<K, T> {}

impl<K, T> fmt::Debug for Attr<K, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Attr").field("index", &self.index).finish()
    }
}

/// A column behind its type.
trait Column: Send + Sync {
    fn name(&self) -> &str;
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
    fn clone_box(&self) -> Box<dyn Column>;
    /// Grows the column to cover `slots` slots (new ones at the default).
    fn cover(&mut self, slots: usize);
    fn reserve(&mut self, n: usize);
    fn reset(&mut self, to: u32);
    fn copy(&mut self, from: u32, to: u32);
    /// `to = rule(a, b, t)`.
    fn mix(&mut self, to: u32, a: u32, b: u32, t: f64);
    /// A column of the same kind whose slot `i + 1` holds slot `slots[i]`.
    fn gather(&self, slots: &[u32]) -> Box<dyn Column>;
    fn memory_bytes(&self) -> usize;
}

struct Typed<T> {
    name: String,
    default: T,
    rule: fn(&T, &T, f64) -> T,
    /// By slot.
    values: Vec<T>,
}

impl<T: Clone + Send + Sync + 'static> Typed<T> {
    #[inline]
    fn at(&mut self, s: u32) -> &mut T {
        let s = s as usize;
        if s >= self.values.len() {
            self.values.resize(s + 1, self.default.clone());
        }
        &mut self.values[s]
    }

    fn get(&self, s: u32) -> &T {
        self.values.get(s as usize).unwrap_or(&self.default)
    }
}

impl<T: Clone + Send + Sync + 'static> Column for Typed<T> {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn clone_box(&self) -> Box<dyn Column> {
        Box::new(Typed {
            name: self.name.clone(),
            default: self.default.clone(),
            rule: self.rule,
            values: self.values.clone(),
        })
    }
    fn cover(&mut self, slots: usize) {
        if self.values.len() < slots {
            self.values.resize(slots, self.default.clone());
        }
    }
    fn reserve(&mut self, n: usize) {
        self.values.reserve(n);
    }
    fn reset(&mut self, to: u32) {
        *self.at(to) = self.default.clone();
    }
    fn copy(&mut self, from: u32, to: u32) {
        let x = self.get(from).clone();
        *self.at(to) = x;
    }
    fn mix(&mut self, to: u32, a: u32, b: u32, t: f64) {
        let x = (self.rule)(self.get(a), self.get(b), t);
        *self.at(to) = x;
    }
    fn gather(&self, slots: &[u32]) -> Box<dyn Column> {
        let mut values = Vec::with_capacity(slots.len() + 1);
        values.push(self.default.clone());
        values.extend(slots.iter().map(|&s| self.get(s).clone()));
        Box::new(Typed {
            name: self.name.clone(),
            default: self.default.clone(),
            rule: self.rule,
            values,
        })
    }
    fn memory_bytes(&self) -> usize {
        self.values.capacity() * std::mem::size_of::<T>()
    }
}

/// The attribute columns of one element kind. Removed columns leave a hole,
/// so handles of the others stay valid.
#[derive(Default)]
pub struct Columns {
    cols: Vec<Option<Box<dyn Column>>>,
    /// Mesh lineage of the handles (0 until the first column is added).
    owner: u64,
}

impl Clone for Columns {
    fn clone(&self) -> Self {
        Columns {
            cols: self
                .cols
                .iter()
                .map(|c| c.as_ref().map(|c| c.clone_box()))
                .collect(),
            owner: self.owner,
        }
    }
}

impl fmt::Debug for Columns {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list()
            .entries(self.cols.iter().flatten().map(|c| c.name()))
            .finish()
    }
}

/// A lineage number for a mesh's first attribute column.
fn fresh_owner() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

impl Columns {
    /// True when no column exists: edits skip all attribute work.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.cols.is_empty()
    }

    fn live(&mut self) -> impl Iterator<Item = &mut Box<dyn Column>> {
        self.cols.iter_mut().flatten()
    }

    pub(crate) fn reserve(&mut self, n: usize) {
        self.live().for_each(|c| c.reserve(n));
    }

    pub(crate) fn reset(&mut self, to: u32) {
        self.live().for_each(|c| c.reset(to));
    }

    pub(crate) fn copy(&mut self, from: u32, to: u32) {
        self.live().for_each(|c| c.copy(from, to));
    }

    pub(crate) fn mix(&mut self, to: u32, a: u32, b: u32, t: f64) {
        self.live().for_each(|c| c.mix(to, a, b, t));
    }

    /// The columns re-laid for a copy whose slot `i + 1` is slot `slots[i]`.
    pub(crate) fn gather(&self, slots: &[u32]) -> Columns {
        Columns {
            cols: self
                .cols
                .iter()
                .map(|c| c.as_ref().map(|c| c.gather(slots)))
                .collect(),
            owner: self.owner,
        }
    }

    pub(crate) fn memory_bytes(&self) -> usize {
        self.cols
            .iter()
            .flatten()
            .map(|c| c.memory_bytes())
            .sum::<usize>()
            + self.cols.capacity() * std::mem::size_of::<Option<Box<dyn Column>>>()
    }

    fn typed<K, T: 'static>(&self, a: Attr<K, T>) -> Option<&Typed<T>> {
        if a.owner != self.owner {
            return None;
        }
        self.cols
            .get(a.index as usize)?
            .as_ref()?
            .as_any()
            .downcast_ref()
    }

    fn typed_mut<K, T: 'static>(&mut self, a: Attr<K, T>) -> Option<&mut Typed<T>> {
        if a.owner != self.owner {
            return None;
        }
        self.cols
            .get_mut(a.index as usize)?
            .as_mut()?
            .as_any_mut()
            .downcast_mut()
    }
}

impl<P: Point> Mesh<P> {
    /// The fraction of the way from vertex slot `a` to `b` at which `p`
    /// lies: exact at the ends and the midpoint, else the clamped projection.
    pub(crate) fn edge_fraction(&self, a: u32, b: u32, p: P) -> f64 {
        let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
        if p == pa {
            return 0.0;
        }
        if p == pb {
            return 1.0;
        }
        if p == P::midpoint(pa, pb) {
            return 0.5;
        }
        let (x, y, q) = (pa.to_3d(), pb.to_3d(), p.to_3d());
        let d: [f64; 3] = std::array::from_fn(|i| y[i] - x[i]);
        let dd: f64 = d.iter().map(|c| c * c).sum();
        if dd <= 0.0 || !dd.is_finite() {
            return 0.5;
        }
        let t = (0..3).map(|i| (q[i] - x[i]) * d[i]).sum::<f64>() / dd;
        t.clamp(0.0, 1.0)
    }

    fn add_column<K: Element, T: Clone + Send + Sync + 'static>(
        &mut self,
        name: &str,
        default: T,
        rule: fn(&T, &T, f64) -> T,
    ) -> Result<Attr<K, T>, AttributeError> {
        let slots = K::slots(self);
        let cols = K::columns_mut(self);
        if cols.cols.iter().flatten().any(|c| c.name() == name) {
            return Err(AttributeError::Exists {
                kind: K::KIND,
                name: name.to_owned(),
            });
        }
        if cols.owner == 0 {
            cols.owner = fresh_owner();
        }
        let mut c = Typed {
            name: name.to_owned(),
            default,
            rule,
            values: Vec::new(),
        };
        c.cover(slots);
        cols.cols.push(Some(Box::new(c)));
        Ok(Attr {
            index: (cols.cols.len() - 1) as u32,
            owner: cols.owner,
            _t: PhantomData,
        })
    }

    /// Adds a vertex attribute named `name`, every vertex at `default`, with
    /// `rule` for the vertices edits make (see the module docs).
    pub fn add_vertex_attribute<T: Clone + Send + Sync + 'static>(
        &mut self,
        name: &str,
        default: T,
        rule: Rule<T>,
    ) -> Result<VertexAttr<T>, AttributeError> {
        self.add_column(name, default, rule.0)
    }

    /// Adds an edge attribute named `name`, every edge at `default`.
    pub fn add_edge_attribute<T: Clone + Send + Sync + 'static>(
        &mut self,
        name: &str,
        default: T,
    ) -> Result<EdgeAttr<T>, AttributeError> {
        self.add_column(name, default, Rule::inherit().0)
    }

    /// Adds a face attribute named `name`, every face at `default`.
    pub fn add_face_attribute<T: Clone + Send + Sync + 'static>(
        &mut self,
        name: &str,
        default: T,
    ) -> Result<FaceAttr<T>, AttributeError> {
        self.add_column(name, default, Rule::inherit().0)
    }

    /// The handle of the attribute of kind `K` named `name` with values of
    /// type `T`; `None` when there is none of that name and type.
    pub fn find_attribute<K: Element, T: 'static>(&self, name: &str) -> Option<Attr<K, T>> {
        let cols = K::columns(self);
        cols.cols.iter().enumerate().find_map(|(i, c)| {
            let c = c.as_ref()?;
            (c.name() == name && c.as_any().is::<Typed<T>>()).then_some(Attr {
                index: i as u32,
                owner: cols.owner,
                _t: PhantomData,
            })
        })
    }

    /// The names of the attributes of kind `K`, in the order they were added.
    pub fn attribute_names<K: Element>(&self) -> Vec<&str> {
        K::columns(self)
            .cols
            .iter()
            .flatten()
            .map(|c| c.name())
            .collect()
    }

    /// Removes the column; false when `a` names none.
    pub fn remove_attribute<K: Element, T: 'static>(&mut self, a: Attr<K, T>) -> bool {
        let cols = K::columns_mut(self);
        if cols.typed::<K, T>(a).is_none() {
            return false;
        }
        cols.cols[a.index as usize] = None;
        // Trailing holes go, so a mesh whose columns are all removed edits
        // at full speed again.
        while matches!(cols.cols.last(), Some(None)) {
            cols.cols.pop();
        }
        true
    }

    /// The value of `a` at element `k`; `None` for a stale element or handle.
    pub fn attr<K: Element, T: Clone + Send + Sync + 'static>(
        &self,
        a: Attr<K, T>,
        k: K,
    ) -> Option<&T> {
        let s = K::slot(self, k)?;
        Some(K::columns(self).typed(a)?.get(s))
    }

    /// Sets the value of `a` at `k`; false for a stale element or handle.
    pub fn set_attr<K: Element, T: Clone + Send + Sync + 'static>(
        &mut self,
        a: Attr<K, T>,
        k: K,
        value: T,
    ) -> bool {
        let Some(s) = K::slot(self, k) else {
            return false;
        };
        match K::columns_mut(self).typed_mut(a) {
            Some(c) => {
                *c.at(s) = value;
                true
            }
            None => false,
        }
    }

    /// The column as one value per live element, in slot order: the rows of
    /// [`Mesh::to_indexed`] for vertices and faces, the order of
    /// [`Mesh::edges`] for edges.
    pub fn attr_rows<K: Element, T: Clone + Send + Sync + 'static>(
        &self,
        a: Attr<K, T>,
    ) -> Result<Vec<T>, AttributeError> {
        let c = K::columns(self)
            .typed(a)
            .ok_or(AttributeError::Unknown { kind: K::KIND })?;
        Ok(K::live_slots(self)
            .into_iter()
            .map(|s| c.get(s).clone())
            .collect())
    }

    /// Sets the column from one value per live element, in the order of
    /// [`Mesh::attr_rows`].
    pub fn set_attr_rows<K: Element, T: Clone + Send + Sync + 'static>(
        &mut self,
        a: Attr<K, T>,
        values: &[T],
    ) -> Result<(), AttributeError> {
        let slots = K::live_slots(self);
        let c = K::columns_mut(self)
            .typed_mut(a)
            .ok_or(AttributeError::Unknown { kind: K::KIND })?;
        if values.len() != slots.len() {
            return Err(AttributeError::Rows {
                kind: K::KIND,
                name: c.name.clone(),
                got: values.len(),
                expected: slots.len(),
            });
        }
        for (&s, x) in slots.iter().zip(values) {
            *c.at(s) = x.clone();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh2;

    /// A 3×3 grid of unit squares (vertex `j·4 + i` at `(i, j)`).
    fn grid() -> Mesh2 {
        crate::mesh::check::tests::grid(4)
    }

    fn linear(p: [f64; 2]) -> f64 {
        3.0 * p[0] - 2.0 * p[1] + 0.5
    }

    #[test]
    fn interpolated_linear_field_stays_linear_under_edits() {
        let mut m = grid();
        let a: VertexAttr<f64> = m
            .add_vertex_attribute("f", 0.0, Rule::interpolate())
            .unwrap();
        let rows: Vec<f64> = m
            .to_indexed()
            .positions
            .iter()
            .map(|&p| linear(p))
            .collect();
        m.set_attr_rows(a, &rows).unwrap();
        let edges: Vec<EdgeId> = m.edges().collect();
        for (i, &e) in edges.iter().enumerate() {
            let Some([u, w]) = m.edge_vertices(e) else {
                continue;
            };
            let (pu, pw) = (m.position(u).unwrap(), m.position(w).unwrap());
            let at = [0.3 * pu[0] + 0.7 * pw[0], 0.3 * pu[1] + 0.7 * pw[1]];
            if i % 3 == 0 {
                let _ = m.split(e, Some(at));
            } else if i % 3 == 1 && !m.is_boundary_edge(e) {
                let _ = m.collapse(e.halfedge(0), None);
            } else {
                let _ = m.flip(e);
            }
        }
        m.check().unwrap();
        for v in m.vertices() {
            let want = linear(m.position(v).unwrap());
            let got = *m.attr(a, v).unwrap();
            assert!((got - want).abs() < 1e-9, "{got} != {want}");
        }
    }

    #[test]
    fn edges_and_faces_follow_splits() {
        let mut m = grid();
        let ea: EdgeAttr<u32> = m.add_edge_attribute("wall", 0).unwrap();
        let fa: FaceAttr<u32> = m.add_face_attribute("part", 0).unwrap();
        let ix = m.to_indexed();
        // The interior diagonal from (1, 1) to (2, 2).
        let (a, b) = (ix.vertex_ids[5], ix.vertex_ids[10]);
        let e = m.find_edge(a, b).unwrap();
        assert!(m.set_attr(ea, e, 7));
        let h = m.find_halfedge(a, b).unwrap();
        let (f0, f1) = (m.face(h).unwrap(), m.face(h.twin()).unwrap());
        assert!(m.set_attr(fa, f0, 100) && m.set_attr(fa, f1, 200));
        let v = m.split(e, None).unwrap();
        m.check().unwrap();
        assert_eq!(m.attr(ea, m.find_edge(a, v).unwrap()), Some(&7));
        assert_eq!(m.attr(ea, m.find_edge(v, b).unwrap()), Some(&7));
        let mut parts: Vec<u32> = m.vertex_faces(v).map(|f| *m.attr(fa, f).unwrap()).collect();
        parts.sort_unstable();
        assert_eq!(parts, vec![100, 100, 200, 200]);
        for w in m.neighbors(v).collect::<Vec<_>>() {
            if w != a && w != b {
                assert_eq!(m.attr(ea, m.find_edge(v, w).unwrap()), Some(&0));
            }
        }
        // A flip keeps the edge's value.
        let g = m.find_edge(a, v).unwrap();
        if m.flip(g).is_ok() {
            assert_eq!(m.attr(ea, g), Some(&7));
        }
    }

    #[test]
    fn inherit_takes_the_nearer_end_and_collapse_keeps_the_survivor() {
        let mut m = grid();
        let id: VertexAttr<u32> = m.add_vertex_attribute("id", 0, Rule::inherit()).unwrap();
        let rows: Vec<u32> = (0..m.n_vertices() as u32).collect();
        m.set_attr_rows(id, &rows).unwrap();
        let ix = m.to_indexed();
        // Interior vertex 5 at (1, 1) collapses into 6 at (2, 1).
        let h = m.find_halfedge(ix.vertex_ids[5], ix.vertex_ids[6]).unwrap();
        let v = m.collapse(h, None).unwrap();
        assert_eq!(m.attr(id, v), Some(&6));
        let e = m.find_edge(ix.vertex_ids[0], ix.vertex_ids[1]).unwrap();
        let w = m.split(e, Some([0.25, 0.0])).unwrap();
        assert_eq!(m.attr(id, w), Some(&0));
        let e = m.find_edge(ix.vertex_ids[2], ix.vertex_ids[3]).unwrap();
        let w = m.split(e, Some([2.75, 0.0])).unwrap();
        assert_eq!(m.attr(id, w), Some(&3));
    }

    #[test]
    fn handles_are_checked_and_columns_survive_compaction() {
        let mut m = grid();
        let a: VertexAttr<f64> = m
            .add_vertex_attribute("f", 1.0, Rule::interpolate())
            .unwrap();
        assert!(matches!(
            m.add_vertex_attribute("f", 1.0, Rule::<f64>::interpolate()),
            Err(AttributeError::Exists { .. })
        ));
        assert_eq!(m.find_attribute::<VertexId, f64>("f"), Some(a));
        assert_eq!(m.find_attribute::<VertexId, f32>("f"), None);
        assert!(matches!(
            m.set_attr_rows(a, &[1.0]),
            Err(AttributeError::Rows {
                got: 1,
                expected: 16,
                ..
            })
        ));
        let other = grid().add_vertex_attribute("f", 0.0, Rule::interpolate());
        let other: VertexAttr<f64> = other.unwrap();
        let v = m.vertices().next().unwrap();
        assert_eq!(m.attr(other, v), None);
        let rows: Vec<f64> = (0..16).map(f64::from).collect();
        m.set_attr_rows(a, &rows).unwrap();
        let ix = m.to_indexed();
        let h = m.find_halfedge(ix.vertex_ids[5], ix.vertex_ids[6]).unwrap();
        m.collapse(h, None).unwrap();
        let before = m.attr_rows(a).unwrap();
        let c = m.compacted().unwrap();
        assert_eq!(c.attr_rows(a).unwrap(), before);
        assert_eq!(c.attribute_names::<VertexId>(), vec!["f"]);
        assert!(m.remove_attribute(a));
        assert_eq!(m.attr(a, v), None);
        assert!(!m.remove_attribute(a));
    }
}
