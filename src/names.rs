//! The names of closed sets, spelled once.
//!
//! A closed set (a method, a trust mode, an approach…) is an enum whose variants each have one
//! name, used in scenario files, JSON, CSV and on the command line. [`closed_set!`] declares the
//! enum and its names together: each variant is written once, with its name beside it, and the
//! macro gives the enum serde's `Serialize` and `Deserialize` by those names, `ALL`, `name()`,
//! `from_name()`, `Display` and under the `cli` feature `clap::ValueEnum` with the same names,
//! so the command line, the files and the outputs cannot drift apart. An enum whose variants
//! carry data (a sensor, a study's settings) is named by a serde tag; the macro declares beside
//! it the closed set of its kinds, the variants without their data, and a `kind()` method.
//! Nothing here depends on any other covey module.

/// What [`closed_set!`] gives every closed set, for code generic over them (the test of every
/// set's names).
pub trait ClosedSet: Copy + 'static {
    /// Every value, in the order declared.
    const ALL: &'static [Self];

    /// Its name in scenario files, JSON, CSV and on the command line.
    fn name(self) -> &'static str;

    /// The value named `name`, as [`ClosedSet::name`] writes it.
    fn from_name(name: &str) -> Option<Self>;
}

/// Declares an enum and the name of each variant together.
///
/// Unit variants, each `Variant = "name"`:
///
/// ```ignore
/// closed_set! {
///     /// How free UAVs sweep the field.
///     #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
///     pub enum SearchPattern {
///         /// Arcs in angular sectors.
///         #[default]
///         Lawnmower = "lawnmower",
///         /// Uniform random points.
///         RandomWaypoint = "random_waypoint",
///     }
/// }
/// ```
///
/// gives the enum (with `#[serde(rename = "name")]` on each variant and `Serialize` and
/// `Deserialize` derived: leave them out of the `derive`), `ALL` in the order written, `name`,
/// `from_name`, `Display`, [`ClosedSet`] and, with the `cli` feature, `clap::ValueEnum` (each
/// value's help its doc comment, so `--help` lists and explains every value). Under
/// `cfg(test)` it adds a test named after the enum that checks its names
/// ([`check_closed_set`]).
///
/// Variants with data, each `Variant(..) = "name"` or `Variant { .. } = "name"`, after
/// `pub enum Name with kind NameKind`: the enum is named by the serde tag its attributes give
/// (`#[serde(tag = "kind")]`), and `NameKind` is declared beside it as the closed set of its
/// variants without their data, with the same names, and `Name::kind()`.
macro_rules! closed_set {
    (
        $(#[$m:meta])*
        $vis:vis enum $t:ident {
            $( $(#[$($vm:tt)*])* $v:ident = $name:literal ),+ $(,)?
        }
    ) => {
        #[derive(serde::Serialize, serde::Deserialize)]
        $(#[$m])*
        $vis enum $t {
            $( $(#[$($vm)*])* #[serde(rename = $name)] $v, )+
        }

        impl $t {
            /// Every value, in a fixed order.
            pub const ALL: [$t; [$($name),+].len()] = [$($t::$v),+];

            /// Its name in scenario files, JSON, CSV and on the command line.
            pub const fn name(self) -> &'static str {
                match self {
                    $($t::$v => $name,)+
                }
            }

            /// The value named `name`, as [`Self::name`] writes it.
            pub fn from_name(name: &str) -> Option<$t> {
                match name {
                    $($name => Some($t::$v),)+
                    _ => None,
                }
            }
        }

        impl $crate::names::ClosedSet for $t {
            const ALL: &'static [$t] = &$t::ALL;

            fn name(self) -> &'static str {
                $t::name(self)
            }

            fn from_name(name: &str) -> Option<$t> {
                $t::from_name(name)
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
                let doc: &[Option<&str>] = match self {
                    $($t::$v => &[$($crate::names::doc_line!($($vm)*)),*],)+
                };
                let value = clap::builder::PossibleValue::new(self.name());
                Some(match $crate::names::help(doc) {
                    Some(help) => value.help(help),
                    None => value,
                })
            }
        }

        /// The names of this closed set: one each, distinct, read back by `from_name` and serde.
        #[cfg(test)]
        #[test]
        #[allow(non_snake_case)]
        fn $t() {
            $crate::names::check_closed_set::<$t>();
        }
    };
    (
        $(#[$m:meta])*
        $vis:vis enum $t:ident with kind $kind:ident {
            $( $(#[$vm:meta])* $v:ident $data:tt = $name:literal ),+ $(,)?
        }
    ) => {
        #[derive(serde::Serialize, serde::Deserialize)]
        $(#[$m])*
        $vis enum $t {
            $( $(#[$vm])* #[serde(rename = $name)] $v $data, )+
        }

        $crate::names::closed_set! {
            #[doc = concat!(
                "The kind of a [`", stringify!($t), "`]: its variant without its data."
            )]
            #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
            $vis enum $kind {
                $(
                    #[doc = concat!("[`", stringify!($t), "::", stringify!($v), "`].")]
                    $v = $name,
                )+
            }
        }

        impl $t {
            /// Its kind: which variant it is, named as its tag.
            pub fn kind(&self) -> $kind {
                match self {
                    $($t::$v { .. } => $kind::$v,)+
                }
            }
        }
    };
}

pub(crate) use closed_set;

/// The text of a doc-comment attribute's tokens (`doc = "…"`), `None` for any other attribute.
#[cfg(feature = "cli")]
macro_rules! doc_line {
    (doc = $line:literal) => {
        Some($line)
    };
    ($($other:tt)*) => {
        None
    };
}

#[cfg(feature = "cli")]
pub(crate) use doc_line;

/// A variant's doc comment as one line of command-line help: its lines joined, intra-doc link
/// brackets dropped (`` [`X`] `` reads `` `X` ``); `None` when it has none.
#[cfg(feature = "cli")]
pub fn help(doc: &[Option<&str>]) -> Option<String> {
    let words: Vec<&str> = doc
        .iter()
        .flatten()
        .flat_map(|l| l.split_whitespace())
        .collect();
    (!words.is_empty()).then(|| words.join(" ").replace("[`", "`").replace("`]", "`"))
}

/// Checks the names of closed set `T`: every value has a non-empty name, no two share one, and
/// `from_name`, `Display` and serde (JSON) each give back the value its name came from.
///
/// # Panics
///
/// On the first check that fails, naming the set and the value.
#[cfg(test)]
pub(crate) fn check_closed_set<T>()
where
    T: ClosedSet
        + PartialEq
        + std::fmt::Debug
        + std::fmt::Display
        + serde::Serialize
        + serde::de::DeserializeOwned,
{
    let set = std::any::type_name::<T>();
    assert!(!T::ALL.is_empty(), "{set} has no values");
    let mut seen = std::collections::BTreeSet::new();
    for &v in T::ALL {
        let name = v.name();
        assert!(!name.is_empty(), "{set}::{v:?} has no name");
        assert!(seen.insert(name), "{set}: two values are named `{name}`");
        assert_eq!(T::from_name(name), Some(v), "{set}: from_name(`{name}`)");
        assert_eq!(v.to_string(), name, "{set}::{v:?}: Display");
        let json = serde_json::to_string(&v).expect("a closed set serialises");
        assert_eq!(json, format!("\"{name}\""), "{set}::{v:?}: serde's name");
        let back: T = serde_json::from_str(&json).expect("a closed set reads its names back");
        assert_eq!(back, v, "{set}: serde reading `{name}`");
    }
    assert_eq!(T::from_name(""), None, "{set}: the empty name");
}

#[cfg(test)]
mod tests {
    crate::names::closed_set! {
        /// Two values.
        #[derive(Clone, Copy, Debug, PartialEq)]
        enum Two {
            /// The first.
            FirstOne = "first-one",
            Second = "second",
        }
    }

    crate::names::closed_set! {
        /// Values with data.
        #[derive(Clone, Debug, PartialEq)]
        #[serde(tag = "kind")]
        enum Shape with kind ShapeKind {
            /// A circle.
            Circle { radius_m: f64 } = "circle",
            Square(Side) = "square-ish",
        }
    }

    #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Side {
        side_m: f64,
    }

    #[test]
    fn names_are_written_and_read_back() {
        assert_eq!(Two::FirstOne.name(), "first-one");
        assert_eq!(Two::from_name("second"), Some(Two::Second));
        assert_eq!(Two::from_name("Second"), None);
        assert_eq!(format!("[{:>8}]", Two::Second), "[  second]");
        assert_eq!(Two::ALL, [Two::FirstOne, Two::Second]);
    }

    #[test]
    fn a_set_with_data_is_tagged_by_its_kinds_names() {
        let c = Shape::Circle { radius_m: 2.0 };
        let s = Shape::Square(Side { side_m: 1.0 });
        assert_eq!(c.kind(), ShapeKind::Circle);
        assert_eq!(s.kind().name(), "square-ish");
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            r#"{"kind":"circle","radius_m":2.0}"#
        );
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(json, r#"{"kind":"square-ish","side_m":1.0}"#);
        assert_eq!(serde_json::from_str::<Shape>(&json).unwrap(), s);
    }
}
