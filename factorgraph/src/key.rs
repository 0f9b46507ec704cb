//! Variable keys: a `u64` with an optional GTSAM-style symbol (a character and an index).

use std::fmt;
use std::hash::{BuildHasherDefault, Hasher};

/// Identifies one variable in [`Values`](crate::Values) and in the factors that touch it.
///
/// A key made with [`Key::symbol`] (or the [`X`], [`V`], [`L`] shorthands) packs a character in the top
/// 8 bits and an index in the low 56 bits, and prints as `x3`; a plain `Key(n)` prints as `n`.
///
/// ```
/// use factorgraph::{Key, X};
/// assert_eq!(X(3), Key::symbol('x', 3));
/// assert_eq!(X(3).to_string(), "x3");
/// assert_eq!(Key(7).to_string(), "7");
/// assert_eq!(X(3).index(), 3);
/// ```
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key(pub u64);

const INDEX_BITS: u32 = 56;
const INDEX_MASK: u64 = (1 << INDEX_BITS) - 1;

impl Key {
    /// A symbol key: an ASCII character and an index below 2⁵⁶ (larger indices are masked).
    pub const fn symbol(chr: char, index: u64) -> Key {
        Key(((chr as u64 & 0xff) << INDEX_BITS) | (index & INDEX_MASK))
    }

    /// The symbol character, if this key was made by [`Key::symbol`] with a printable character.
    pub fn chr(self) -> Option<char> {
        let c = (self.0 >> INDEX_BITS) as u8;
        (c.is_ascii_graphic()).then_some(c as char)
    }

    /// The index part (the whole value for a plain key).
    pub fn index(self) -> u64 {
        if self.chr().is_some() { self.0 & INDEX_MASK } else { self.0 }
    }
}

/// Pose or state `i` (`x3`).
#[allow(non_snake_case)]
pub const fn X(i: u64) -> Key {
    Key::symbol('x', i)
}
/// Velocity `i` (`v3`).
#[allow(non_snake_case)]
pub const fn V(i: u64) -> Key {
    Key::symbol('v', i)
}
/// Landmark `i` (`l3`).
#[allow(non_snake_case)]
pub const fn L(i: u64) -> Key {
    Key::symbol('l', i)
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.chr() {
            Some(c) => write!(f, "{c}{}", self.0 & INDEX_MASK),
            None => write!(f, "{}", self.0),
        }
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl From<u64> for Key {
    fn from(v: u64) -> Key {
        Key(v)
    }
}

/// A fast hasher for keys (a multiply-xorshift mix; keys are not attacker-controlled).
#[derive(Default, Clone, Copy)]
pub struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        let mut z = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8)) ^ u64::from(b);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 ^= v;
    }
}

/// A `HashMap` keyed by [`Key`] with [`KeyHasher`].
pub type KeyMap<V> = std::collections::HashMap<Key, V, BuildHasherDefault<KeyHasher>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_round_trip_and_print() {
        let k = Key::symbol('v', 12345);
        assert_eq!(k.chr(), Some('v'));
        assert_eq!(k.index(), 12345);
        assert_eq!(format!("{k}"), "v12345");
        assert_ne!(X(1), V(1));
        assert!(X(1) < X(2));
        assert_eq!(Key(42).chr(), None);
        assert_eq!(Key(42).index(), 42);
    }
}
