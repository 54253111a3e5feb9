//! Tables only. A derived serde struct also accepts an array, filling its
//! fields in order, so `spring = [100.0, 1.0, 0.0]` would load as
//! stiffness, damping and rest. [`tables_only!`] gives a struct (derived
//! with `#[serde(remote = "Self")]`) a `Deserialize` that refuses anything
//! but a table and names the table it expects.

use serde::de::{Deserializer, MapAccess, Visitor};
use std::fmt;

/// Passes `deserialize_struct` on with a visitor that takes only tables.
pub(super) struct TableOnly<D> {
    pub inner: D,
    /// e.g. "a table like `spring = { stiffness = k }`".
    pub expected: &'static str,
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for TableOnly<D> {
    type Error = D::Error;

    fn deserialize_any<V: Visitor<'de>>(self, v: V) -> Result<V::Value, D::Error> {
        self.inner.deserialize_any(v)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, D::Error> {
        let table = Table {
            inner: v,
            expected: self.expected,
        };
        self.inner.deserialize_struct(name, fields, table)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
        byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map
        enum identifier ignored_any
    }
}

/// A struct visitor without `visit_seq`: anything but a table is
/// "invalid type: …, expected <expected>".
struct Table<V> {
    inner: V,
    expected: &'static str,
}

impl<'de, V: Visitor<'de>> Visitor<'de> for Table<V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expected)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.inner.visit_map(map)
    }
}

/// `Deserialize` for structs derived with `#[serde(remote = "Self")]`,
/// each with the description of the table it expects.
macro_rules! tables_only {
    ($($t:ty => $expected:expr),* $(,)?) => {$(
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                // The inherent function derived by `remote = "Self"`.
                <$t>::deserialize($crate::schema::table::TableOnly { inner: d, expected: $expected })
            }
        }
    )*};
}
pub(super) use tables_only;
