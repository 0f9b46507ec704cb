//! [`Values`]: a typed, heterogeneous map from [`Key`] to variables.
//!
//! Variables of one type live together in a `Vec<T>` (no box per variable), so copying a whole set
//! of values into another of the same structure, or retracting one set into another, never allocates:
//! the optimisers rely on this for their allocation-free iteration loop.

use std::any::{Any, TypeId};
use std::fmt;

use crate::key::KeyMap;
use crate::{Error, Key, Variable};

#[derive(Copy, Clone, Debug)]
struct Slot {
    store: u32,
    index: u32,
}

/// Type-erased storage of all variables of one type.
trait Store: Send + Sync {
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
    fn clone_box(&self) -> Box<dyn Store>;
    fn type_name(&self) -> &'static str;
    fn dim(&self, index: usize) -> usize;
    fn is_finite(&self, index: usize) -> bool;
    fn debug(&self, index: usize) -> String;
    /// `self[i] = base[i] ⊕ delta[offsets[i]..]` for every element (offset `usize::MAX`: copy).
    fn retract_from(&mut self, base: &dyn Store, delta: &[f64], offsets: &[usize]);
    fn copy_from(&mut self, other: &dyn Store);
    fn retract_one(&mut self, index: usize, delta: &[f64]);
    /// `other[io] ⊖ self[index]`.
    fn local_one(&self, index: usize, other: &dyn Store, io: usize, out: &mut [f64]);
    /// An empty store of the same type.
    fn empty_like(&self) -> Box<dyn Store>;
    /// Appends `other[index]` (a store of the same type).
    fn push_from(&mut self, other: &dyn Store, index: usize);
    /// Removes element `index`, moving the last one into its place.
    fn swap_remove(&mut self, index: usize);
}

struct TypedStore<T: Variable> {
    vals: Vec<T>,
}

impl<T: Variable> Store for TypedStore<T> {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn clone_box(&self) -> Box<dyn Store> {
        Box::new(TypedStore { vals: self.vals.clone() })
    }
    fn type_name(&self) -> &'static str {
        std::any::type_name::<T>()
    }
    fn dim(&self, index: usize) -> usize {
        self.vals[index].dim()
    }
    fn is_finite(&self, index: usize) -> bool {
        self.vals[index].is_finite()
    }
    fn debug(&self, index: usize) -> String {
        format!("{:?}", self.vals[index])
    }
    fn retract_from(&mut self, base: &dyn Store, delta: &[f64], offsets: &[usize]) {
        let base = downcast::<T>(base);
        for ((out, b), &off) in self.vals.iter_mut().zip(&base.vals).zip(offsets) {
            if off == usize::MAX {
                out.clone_from(b);
            } else {
                b.retract_into(&delta[off..off + b.dim()], out);
            }
        }
    }
    fn copy_from(&mut self, other: &dyn Store) {
        self.vals.clone_from(&downcast::<T>(other).vals);
    }
    fn retract_one(&mut self, index: usize, delta: &[f64]) {
        self.vals[index] = self.vals[index].retract(delta);
    }
    fn local_one(&self, index: usize, other: &dyn Store, io: usize, out: &mut [f64]) {
        self.vals[index].local(&downcast::<T>(other).vals[io], out);
    }
    fn empty_like(&self) -> Box<dyn Store> {
        Box::new(TypedStore::<T> { vals: Vec::new() })
    }
    fn push_from(&mut self, other: &dyn Store, index: usize) {
        self.vals.push(downcast::<T>(other).vals[index].clone());
    }
    fn swap_remove(&mut self, index: usize) {
        self.vals.swap_remove(index);
    }
}

fn downcast<T: Variable>(s: &dyn Store) -> &TypedStore<T> {
    // Stores are only ever paired with the store of the same slot of a Values of the same
    // structure (checked by `same_structure` or by comparing TypeIds), so the types agree.
    s.as_any().downcast_ref::<TypedStore<T>>().expect("store types agree") // ok: invariant above
}

/// A set of variables, each under its [`Key`], of any [`Variable`] types.
///
/// ```
/// use factorgraph::{Values, Pose2, X, V, Error};
/// use nalgebra::Vector2;
/// let mut values = Values::new();
/// values.insert(X(0), Pose2::new(0.0, 0.0, 0.0))?;
/// values.insert(V(0), Vector2::new(1.0, 0.0))?;
/// assert_eq!(values.get::<Vector2<f64>>(V(0))?.x, 1.0);
/// assert!(matches!(values.get::<Vector2<f64>>(X(0)), Err(Error::WrongType { .. })));
/// assert!(matches!(values.get::<Pose2>(X(9)), Err(Error::MissingKey(_))));
/// # Ok::<(), Error>(())
/// ```
pub struct Values {
    slots: KeyMap<Slot>,
    /// Keys in insertion order, per store (parallel to each store's `vals`).
    store_keys: Vec<Vec<Key>>,
    stores: Vec<Box<dyn Store>>,
    store_types: Vec<TypeId>,
}

impl Default for Values {
    fn default() -> Self {
        Values::new()
    }
}

impl Clone for Values {
    fn clone(&self) -> Self {
        Values {
            slots: self.slots.clone(),
            store_keys: self.store_keys.clone(),
            stores: self.stores.iter().map(|s| s.clone_box()).collect(),
            store_types: self.store_types.clone(),
        }
    }
}

impl Values {
    /// An empty set.
    pub fn new() -> Values {
        Values { slots: KeyMap::default(), store_keys: Vec::new(), stores: Vec::new(), store_types: Vec::new() }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Adds a variable; an error if the key is taken or the value is not finite.
    pub fn insert<T: Variable>(&mut self, key: Key, value: T) -> Result<(), Error> {
        if self.slots.contains_key(&key) {
            return Err(Error::DuplicateKey(key));
        }
        if !value.is_finite() {
            return Err(Error::NonFinite(format!("the value inserted for {key}")));
        }
        let tid = TypeId::of::<T>();
        let store = match self.store_types.iter().position(|t| *t == tid) {
            Some(s) => s,
            None => {
                self.stores.push(Box::new(TypedStore::<T> { vals: Vec::new() }));
                self.store_types.push(tid);
                self.store_keys.push(Vec::new());
                self.stores.len() - 1
            }
        };
        let ts = self.stores[store]
            .as_any_mut()
            .downcast_mut::<TypedStore<T>>()
            .ok_or_else(|| Error::InvalidProblem("internal: store type".into()))?;
        let index = ts.vals.len();
        ts.vals.push(value);
        self.store_keys[store].push(key);
        self.slots.insert(key, Slot { store: store as u32, index: index as u32 });
        Ok(())
    }

    /// Replaces the value of an existing key with one of the same type.
    pub fn update<T: Variable>(&mut self, key: Key, value: T) -> Result<(), Error> {
        if !value.is_finite() {
            return Err(Error::NonFinite(format!("the value given for {key}")));
        }
        *self.get_mut::<T>(key)? = value;
        Ok(())
    }

    /// Adds `other`'s variable under `key` (of whatever type) under the same key; an error if
    /// `other` lacks it or `self` has it.
    ///
    /// ```
    /// use factorgraph::{Pose2, Values, X};
    /// let mut a = Values::new();
    /// a.insert(X(0), Pose2::new(1.0, 2.0, 0.5))?;
    /// let mut b = Values::new();
    /// b.insert_from(&a, X(0))?;
    /// assert_eq!(b.get::<Pose2>(X(0))?.x(), 1.0);
    /// assert!(b.insert_from(&a, X(0)).is_err());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn insert_from(&mut self, other: &Values, key: Key) -> Result<(), Error> {
        let from = other.slot(key)?;
        if self.slots.contains_key(&key) {
            return Err(Error::DuplicateKey(key));
        }
        let tid = other.store_types[from.store as usize];
        let source = other.stores[from.store as usize].as_ref();
        let store = match self.store_types.iter().position(|t| *t == tid) {
            Some(s) => s,
            None => {
                self.stores.push(source.empty_like());
                self.store_types.push(tid);
                self.store_keys.push(Vec::new());
                self.stores.len() - 1
            }
        };
        let index = self.store_keys[store].len();
        self.stores[store].push_from(source, from.index as usize);
        self.store_keys[store].push(key);
        self.slots.insert(key, Slot { store: store as u32, index: index as u32 });
        Ok(())
    }

    /// Removes the variable under `key` (GTSAM's `Values::erase`); an error if it is absent.
    ///
    /// ```
    /// use factorgraph::{Pose2, Values, X};
    /// let mut v = Values::new();
    /// v.insert(X(0), Pose2::identity())?;
    /// v.insert(X(1), Pose2::new(1.0, 0.0, 0.0))?;
    /// v.remove(X(0))?;
    /// assert_eq!(v.keys(), vec![X(1)]);
    /// assert_eq!(v.get::<Pose2>(X(1))?.x(), 1.0);
    /// assert!(v.remove(X(0)).is_err());
    /// # Ok::<(), factorgraph::Error>(())
    /// ```
    pub fn remove(&mut self, key: Key) -> Result<(), Error> {
        let slot = self.slot(key)?;
        let (store, index) = (slot.store as usize, slot.index as usize);
        self.stores[store].swap_remove(index);
        self.store_keys[store].swap_remove(index);
        self.slots.remove(&key);
        if let Some(&moved) = self.store_keys[store].get(index) {
            self.slots.insert(moved, slot);
        }
        Ok(())
    }

    /// Whether `key` is present.
    pub fn contains(&self, key: Key) -> bool {
        self.slots.contains_key(&key)
    }

    fn slot(&self, key: Key) -> Result<Slot, Error> {
        self.slots.get(&key).copied().ok_or(Error::MissingKey(key))
    }

    /// The variable under `key`, as a `T`.
    pub fn get<T: Variable>(&self, key: Key) -> Result<&T, Error> {
        let slot = self.slot(key)?;
        let store = &self.stores[slot.store as usize];
        match store.as_any().downcast_ref::<TypedStore<T>>() {
            Some(ts) => Ok(&ts.vals[slot.index as usize]),
            None => Err(Error::WrongType { key, expected: std::any::type_name::<T>(), found: store.type_name() }),
        }
    }

    /// The variable under `key`, mutably.
    pub fn get_mut<T: Variable>(&mut self, key: Key) -> Result<&mut T, Error> {
        let slot = self.slot(key)?;
        let store = &mut self.stores[slot.store as usize];
        let found = store.type_name();
        match store.as_any_mut().downcast_mut::<TypedStore<T>>() {
            Some(ts) => Ok(&mut ts.vals[slot.index as usize]),
            None => Err(Error::WrongType { key, expected: std::any::type_name::<T>(), found }),
        }
    }

    /// Tangent dimension of the variable under `key`.
    pub fn dim(&self, key: Key) -> Result<usize, Error> {
        let slot = self.slot(key)?;
        Ok(self.stores[slot.store as usize].dim(slot.index as usize))
    }

    /// All keys, in ascending order.
    pub fn keys(&self) -> Vec<Key> {
        let mut k: Vec<Key> = self.slots.keys().copied().collect();
        k.sort_unstable();
        k
    }

    /// All values of type `T` with their keys, in insertion order.
    pub fn iter_type<T: Variable>(&self) -> impl Iterator<Item = (Key, &T)> {
        let tid = TypeId::of::<T>();
        self.store_types.iter().position(|t| *t == tid).into_iter().flat_map(move |s| {
            let ts = self.stores[s].as_any().downcast_ref::<TypedStore<T>>();
            self.store_keys[s].iter().copied().zip(ts.into_iter().flat_map(|ts| ts.vals.iter()))
        })
    }

    /// Moves the variable under `key` along `delta` in its tangent space.
    pub fn retract_key(&mut self, key: Key, delta: &[f64]) -> Result<(), Error> {
        let slot = self.slot(key)?;
        let store = &mut self.stores[slot.store as usize];
        let dim = store.dim(slot.index as usize);
        if dim != delta.len() {
            return Err(Error::DimensionMismatch {
                what: format!("tangent vector for {key}"),
                expected: dim,
                found: delta.len(),
            });
        }
        store.retract_one(slot.index as usize, delta);
        Ok(())
    }

    /// `other[key] ⊖ self[key]` for one key present in both with the same type.
    pub fn local_key(&self, other: &Values, key: Key, out: &mut [f64]) -> Result<(), Error> {
        let a = self.slot(key)?;
        let b = other.slot(key)?;
        let (sa, sb) = (&self.stores[a.store as usize], &other.stores[b.store as usize]);
        if self.store_types[a.store as usize] != other.store_types[b.store as usize] {
            return Err(Error::WrongType { key, expected: sa.type_name(), found: sb.type_name() });
        }
        let dim = sa.dim(a.index as usize);
        if out.len() != dim || sb.dim(b.index as usize) != dim {
            return Err(Error::DimensionMismatch {
                what: format!("local coordinates of {key}"),
                expected: dim,
                found: out.len(),
            });
        }
        sa.local_one(a.index as usize, sb.as_ref(), b.index as usize, out);
        Ok(())
    }

    /// Whether `other` holds the same keys in the same layout (so retracting between them is a copy).
    pub fn same_structure(&self, other: &Values) -> bool {
        self.store_types == other.store_types && self.store_keys == other.store_keys
    }

    /// Copies every value of `other` (of the same structure) into `self` without allocating.
    pub fn copy_from(&mut self, other: &Values) -> Result<(), Error> {
        if !self.same_structure(other) {
            return Err(Error::InvalidProblem("copy between values of different structure".into()));
        }
        for (d, s) in self.stores.iter_mut().zip(&other.stores) {
            d.copy_from(s.as_ref());
        }
        Ok(())
    }

    /// Per store, the offset of each variable in a tangent vector laid out by `offset_of`
    /// (`usize::MAX` for variables it does not contain).
    pub(crate) fn offsets(&self, offset_of: impl Fn(Key) -> Option<usize>) -> Vec<Vec<usize>> {
        self.store_keys.iter().map(|ks| ks.iter().map(|k| offset_of(*k).unwrap_or(usize::MAX)).collect()).collect()
    }

    /// `self = base ⊕ delta`, with per-variable `offsets` from [`Values::offsets`]; no allocation.
    pub(crate) fn retract_from(&mut self, base: &Values, delta: &[f64], offsets: &[Vec<usize>]) {
        for ((d, s), o) in self.stores.iter_mut().zip(&base.stores).zip(offsets) {
            d.retract_from(s.as_ref(), delta, o);
        }
    }

    /// Whether every stored number is finite.
    pub fn is_finite(&self) -> bool {
        self.slots.values().all(|s| self.stores[s.store as usize].is_finite(s.index as usize))
    }
}

impl fmt::Debug for Values {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut m = f.debug_map();
        for k in self.keys() {
            let s = self.slots[&k];
            m.entry(&k, &format_args!("{}", self.stores[s.store as usize].debug(s.index as usize)));
        }
        m.finish()
    }
}
