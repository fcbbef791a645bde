//! Identifiers: a UAV's and a task's are distinct types, so that neither can stand for the other
//! or for a position in a list (a fleet index is a `usize`, never an id). Both serialise as the
//! bare integer (files, JSON, CSV, shards) and compare with one (a literal in a test, a number
//! read from a file).

use serde::{Deserialize, Serialize};
use std::fmt;

/// Declares an identifier newtype over `u32`.
macro_rules! id {
    ($(#[$m:meta])* $t:ident) => {
        $(#[$m])*
        #[derive(
            Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
        )]
        #[serde(transparent)]
        pub struct $t(pub u32);

        impl $t {
            /// The number as written in files and outputs.
            pub fn get(self) -> u32 {
                self.0
            }
        }

        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Display::fmt(&self.0, f)
            }
        }

        // The number as read from a file or written in a test: an id compares with it and a
        // map keyed by ids is looked up with it (hash, order and equality are the number's).
        // Neither lets a UAV id stand for a task id or for an index.
        impl PartialEq<u32> for $t {
            fn eq(&self, n: &u32) -> bool {
                self.0 == *n
            }
        }

        impl std::borrow::Borrow<u32> for $t {
            fn borrow(&self) -> &u32 {
                &self.0
            }
        }

        impl std::str::FromStr for $t {
            type Err = std::num::ParseIntError;
            fn from_str(s: &str) -> Result<$t, Self::Err> {
                s.parse().map($t)
            }
        }

        impl From<$t> for u64 {
            fn from(id: $t) -> u64 {
                u64::from(id.0)
            }
        }
    };
}

id!(
    /// Identifier of a UAV (`U_i` in the paper). Unique within a scenario.
    UavId
);
id!(
    /// Identifier of a task, which is the same as the identifier of its target.
    TaskId
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_write_as_their_number() {
        assert_eq!(format!("U{}|{:>3}", UavId(7), TaskId(2)), "U7|  2");
        assert_eq!(serde_json::to_string(&[UavId(3)]).unwrap(), "[3]");
        assert_eq!(serde_json::from_str::<TaskId>("12").unwrap(), TaskId(12));
    }
}
