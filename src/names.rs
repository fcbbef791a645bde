//! The names of closed sets, spelled once.
//!
//! A closed set (a method, a trust mode, an approach…) is an enum of unit variants whose names
//! are written in one place: its serde `rename_all` (scenario files, JSON, CSV). `closed_set!`
//! gives such an enum `ALL`, `name()` (the name serde writes, read back through [`serde_name`]),
//! `from_name()`, `Display`, and under the `cli` feature `clap::ValueEnum` with the same names,
//! so the command line, the files and the outputs cannot drift apart.

use serde::ser::{self, Impossible, Serialize, Serializer};

/// The name serde writes for `value`, a unit variant of a `rename_all` enum.
///
/// # Panics
///
/// When `value` does not serialise as a unit variant: `closed_set!` is only for enums of unit
/// variants, which the unit tests of every closed set exercise.
pub fn serde_name<T: Serialize>(value: &T) -> &'static str {
    value
        .serialize(NameOf)
        .expect("a closed set serialises as a unit variant")
}

/// Declares `$t` (an enum of unit variants deriving `Serialize`) a closed set: `ALL` in the
/// order given, `name`, `from_name`, `Display` and, with the `cli` feature, `clap::ValueEnum`.
macro_rules! closed_set {
    ($t:ident { $($v:ident),+ $(,)? }) => {
        impl $t {
            /// Every value, in a fixed order.
            pub const ALL: [$t; [$($t::$v),+].len()] = [$($t::$v),+];

            /// Its name in scenario files, JSON, CSV and on the command line (serde's).
            pub fn name(self) -> &'static str {
                $crate::names::serde_name(&self)
            }

            /// The value named `name`, as [`Self::name`] writes it.
            pub fn from_name(name: &str) -> Option<$t> {
                $t::ALL.into_iter().find(|v| v.name() == name)
            }
        }

        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.pad(self.name())
            }
        }

        #[cfg(feature = "cli")]
        impl clap::ValueEnum for $t {
            fn value_variants<'a>() -> &'a [Self] {
                &$t::ALL
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                Some(clap::builder::PossibleValue::new(self.name()))
            }
        }
    };
}

pub(crate) use closed_set;

/// What [`NameOf`] refuses: anything but a unit variant.
#[derive(Debug)]
pub struct NotUnitVariant;

impl std::fmt::Display for NotUnitVariant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not a unit variant")
    }
}

impl std::error::Error for NotUnitVariant {}

impl ser::Error for NotUnitVariant {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        NotUnitVariant
    }
}

/// A serializer that returns the variant name of a unit variant and refuses everything else.
struct NameOf;

/// The methods of [`NameOf`] that refuse a value.
macro_rules! refuse {
    ($($f:ident($($a:ty),*) -> $r:ty;)*) => {
        $(fn $f(self $(, _: $a)*) -> Result<$r, NotUnitVariant> {
            Err(NotUnitVariant)
        })*
    };
}

impl Serializer for NameOf {
    type Ok = &'static str;
    type Error = NotUnitVariant;
    type SerializeSeq = Impossible<&'static str, NotUnitVariant>;
    type SerializeTuple = Impossible<&'static str, NotUnitVariant>;
    type SerializeTupleStruct = Impossible<&'static str, NotUnitVariant>;
    type SerializeTupleVariant = Impossible<&'static str, NotUnitVariant>;
    type SerializeMap = Impossible<&'static str, NotUnitVariant>;
    type SerializeStruct = Impossible<&'static str, NotUnitVariant>;
    type SerializeStructVariant = Impossible<&'static str, NotUnitVariant>;

    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<&'static str, NotUnitVariant> {
        Ok(variant)
    }

    refuse! {
        serialize_bool(bool) -> &'static str;
        serialize_i8(i8) -> &'static str;
        serialize_i16(i16) -> &'static str;
        serialize_i32(i32) -> &'static str;
        serialize_i64(i64) -> &'static str;
        serialize_u8(u8) -> &'static str;
        serialize_u16(u16) -> &'static str;
        serialize_u32(u32) -> &'static str;
        serialize_u64(u64) -> &'static str;
        serialize_f32(f32) -> &'static str;
        serialize_f64(f64) -> &'static str;
        serialize_char(char) -> &'static str;
        serialize_str(&str) -> &'static str;
        serialize_bytes(&[u8]) -> &'static str;
        serialize_none() -> &'static str;
        serialize_unit() -> &'static str;
        serialize_unit_struct(&'static str) -> &'static str;
        serialize_seq(Option<usize>) -> Self::SerializeSeq;
        serialize_tuple(usize) -> Self::SerializeTuple;
        serialize_tuple_struct(&'static str, usize) -> Self::SerializeTupleStruct;
        serialize_tuple_variant(&'static str, u32, &'static str, usize) -> Self::SerializeTupleVariant;
        serialize_map(Option<usize>) -> Self::SerializeMap;
        serialize_struct(&'static str, usize) -> Self::SerializeStruct;
        serialize_struct_variant(&'static str, u32, &'static str, usize) -> Self::SerializeStructVariant;
    }

    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<&'static str, NotUnitVariant> {
        Err(NotUnitVariant)
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<&'static str, NotUnitVariant> {
        Err(NotUnitVariant)
    }

    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<&'static str, NotUnitVariant> {
        Err(NotUnitVariant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "kebab-case")]
    enum Two {
        FirstOne,
        Second,
    }
    crate::names::closed_set!(Two { FirstOne, Second });

    #[test]
    fn names_are_serdes_and_read_back() {
        assert_eq!(Two::FirstOne.name(), "first-one");
        assert_eq!(Two::from_name("second"), Some(Two::Second));
        assert_eq!(Two::from_name("Second"), None);
        assert_eq!(format!("[{:>8}]", Two::Second), "[  second]");
        for v in Two::ALL {
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json, format!("\"{}\"", v.name()));
            assert_eq!(serde_json::from_str::<Two>(&json).unwrap(), v);
        }
    }

    #[test]
    fn a_value_that_is_no_unit_variant_is_refused() {
        assert!(Some(1u8).serialize(NameOf).is_err());
        assert!("text".serialize(NameOf).is_err());
    }
}
