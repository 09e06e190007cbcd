//! The key names a serde-derived struct accepts, read from its `Deserialize`
//! impl (so the allowed-keys lists in error messages never drift from the
//! structs).

use serde::de::{self, Deserialize, Visitor};

/// The field names `T` (a derived struct) accepts; empty for other types.
pub fn field_names<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    match T::deserialize(Probe) {
        Err(Found(fields)) => fields,
        Ok(_) => &[],
    }
}

/// A deserializer that only records the field list it is asked for.
struct Probe;

/// The "error" that carries the recorded field list out.
#[derive(Debug)]
struct Found(&'static [&'static str]);

impl std::fmt::Display for Found {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "fields {:?}", self.0)
    }
}

impl std::error::Error for Found {}

impl de::Error for Found {
    fn custom<M: std::fmt::Display>(_msg: M) -> Self {
        Found(&[])
    }
}

impl<'de> de::Deserializer<'de> for Probe {
    type Error = Found;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, Found> {
        Err(Found(&[]))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Found> {
        Err(Found(fields))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map enum identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Params, Wing};

    #[test]
    fn reads_struct_fields() {
        assert_eq!(
            field_names::<Params>(),
            ["wing", "hinge", "thorax", "drive", "air", "numerics"]
        );
        assert!(field_names::<Wing>().contains(&"root_offset_m"));
        assert!(field_names::<f64>().is_empty());
    }
}
