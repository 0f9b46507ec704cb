//! The variables' order and column offsets in the linear system.

use crate::key::KeyMap;
use crate::{Error, Key, Values};

/// The order of the variables in the linear system: each key's column offset and dimension.
///
/// ```
/// use factorgraph::{linear::Ordering, Values, X};
/// use nalgebra::Vector2;
/// let mut v = Values::new();
/// v.insert(X(1), Vector2::new(0.0, 0.0))?;
/// v.insert(X(0), Vector2::new(0.0, 0.0))?;
/// let o = Ordering::from_keys(&[X(0), X(1)], &v)?;
/// assert_eq!(o.offset(X(1)), Some(2));
/// assert_eq!(o.total_dim(), 4);
/// # Ok::<(), factorgraph::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Ordering {
    pub(super) keys: Vec<Key>,
    pub(super) offsets: Vec<usize>,
    pub(super) dims: Vec<usize>,
    pub(super) index: KeyMap<usize>,
    pub(super) total: usize,
}

impl Ordering {
    /// The given keys in the given order, with dimensions from `values`.
    pub fn from_keys(keys: &[Key], values: &Values) -> Result<Ordering, Error> {
        let mut index = KeyMap::default();
        let (mut offsets, mut dims) = (Vec::with_capacity(keys.len()), Vec::with_capacity(keys.len()));
        let mut total = 0;
        for (i, &k) in keys.iter().enumerate() {
            let d = values.dim(k)?;
            if index.insert(k, i).is_some() {
                return Err(Error::RepeatedKey(k));
            }
            offsets.push(total);
            dims.push(d);
            total += d;
        }
        Ok(Ordering { keys: keys.to_vec(), offsets, dims, index, total })
    }
    /// Number of variables.
    pub fn len(&self) -> usize {
        self.keys.len()
    }
    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
    /// The keys in order.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// Position of `key`.
    pub fn position(&self, key: Key) -> Option<usize> {
        self.index.get(&key).copied()
    }
    /// Scalar offset of `key`.
    pub fn offset(&self, key: Key) -> Option<usize> {
        self.position(key).map(|i| self.offsets[i])
    }
    /// Tangent dimension of the variable at position `i`.
    pub fn dim_at(&self, i: usize) -> usize {
        self.dims[i]
    }
    /// Scalar offset of the variable at position `i`.
    pub fn offset_at(&self, i: usize) -> usize {
        self.offsets[i]
    }
    /// Total scalar dimension.
    pub fn total_dim(&self) -> usize {
        self.total
    }
    /// The key owning scalar column `col`.
    pub fn key_of_column(&self, col: usize) -> Option<Key> {
        let i = self.offsets.partition_point(|&o| o <= col);
        (i > 0 && col < self.total).then(|| self.keys[i - 1])
    }
}
