//! Fixed-length arrays that refuse extra entries.
//!
//! serde's `[T; N]` reads the first N entries of a TOML array and ignores
//! the rest, so `gravity = [0, 0, -9.81, "x"]` would load; [`Fixed`] counts
//! every entry and reports a wrong count.

use serde::de::{Deserialize, Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// Exactly `N` entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed<T, const N: usize>(pub [T; N]);

/// `[x, y, z]`.
pub type Vec3 = Fixed<f64, 3>;
/// A 3×3 matrix as three rows `[x, y, z]`.
pub type Mat3 = Fixed<Vec3, 3>;

impl<T, const N: usize> std::ops::Deref for Fixed<T, N> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<'a, T, const N: usize> IntoIterator for &'a Fixed<T, N> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl From<Vec3> for nalgebra::Vector3<f64> {
    fn from(v: Vec3) -> Self {
        v.0.into()
    }
}

impl Mat3 {
    /// The rows as plain arrays.
    pub fn rows(&self) -> [[f64; 3]; 3] {
        self.0.map(|r| r.0)
    }
}

/// What an entry is, for "expected 3 numbers".
pub trait Entry {
    const NOUN: &'static str;
}

impl Entry for f64 {
    const NOUN: &'static str = "numbers";
}

impl<T, const N: usize> Entry for Fixed<T, N> {
    const NOUN: &'static str = "rows";
}

impl<'de, T: Deserialize<'de> + Entry, const N: usize> Deserialize<'de> for Fixed<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(FixedVisitor::<T, N>(PhantomData))
    }
}

struct FixedVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de> + Entry, const N: usize> Visitor<'de> for FixedVisitor<T, N> {
    type Value = Fixed<T, N>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of {N} {}", T::NOUN)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut items = Vec::with_capacity(N);
        while items.len() < N {
            match seq.next_element()? {
                Some(x) => items.push(x),
                None => break,
            }
        }
        let mut found = items.len();
        while seq.next_element::<IgnoredAny>()?.is_some() {
            found += 1;
        }
        let array = <[T; N]>::try_from(items)
            .ok()
            .filter(|_| found == N)
            .ok_or_else(|| A::Error::custom(format!("expected {N} {}, found {found}", T::NOUN)))?;
        Ok(Fixed(array))
    }
}
