//! The grid of a sweep: `--set KEY=V1,V2,...` axes over scenario keys (MODEL.md §10 names,
//! `physics.*`, `mission.*`, …), their points, and a point applied to the scenario's TOML.

use crate::scenario::settings::{set, SettingError};
use crate::scenario::ScenarioFile;
use serde::{Deserialize, Serialize};

/// One axis: a scenario key and the values it takes, as written (TOML literals; a bare word that
/// is not one, e.g. `off`, is a string).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted key, e.g. `game.alpha1` or `mission.duration_s`.
    pub key: String,
    /// Its values, in order.
    pub values: Vec<String>,
}

/// A `--set` that is not `KEY=V1,V2,...`; each names what was given.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AxisError {
    /// No `=`.
    #[error("--set: expected KEY=V1,V2,..., got `{given}`")]
    NoEquals {
        /// What was given.
        given: String,
    },
    /// A key that is not dotted words.
    #[error("--set `{given}`: the key must be a dotted scenario key such as game.alpha1")]
    BadKey {
        /// What was given.
        given: String,
    },
    /// `1,,2`.
    #[error("--set `{given}`: an empty value")]
    EmptyValue {
        /// What was given.
        given: String,
    },
    /// `1,1`.
    #[error("--set `{given}`: the value `{value}` is listed twice")]
    Twice {
        /// What was given.
        given: String,
        /// The value.
        value: String,
    },
}

/// A point that cannot be applied to the scenario's TOML.
#[derive(Debug, thiserror::Error)]
pub enum ApplyError {
    /// A key that cannot be set.
    #[error("--set {key}: {source}")]
    Set {
        /// The key.
        key: String,
        /// Why.
        source: SettingError,
    },
    /// The seed's key cannot be set (a scenario whose `scenario` is not a table).
    #[error(transparent)]
    Seed(SettingError),
    /// The table is not a scenario file (an unknown key, a wrong type); the message is toml's
    /// own, without its position in the generated text (boxed: it is large).
    #[error("{}", .0.message().trim())]
    NotAScenario(Box<toml::de::Error>),
}

impl std::str::FromStr for Axis {
    type Err = AxisError;

    /// `KEY=V1,V2,...`; commas inside `[...]`, `{...}` or quotes do not split.
    fn from_str(s: &str) -> Result<Axis, AxisError> {
        let given = || s.to_string();
        let (key, values) = s
            .split_once('=')
            .ok_or_else(|| AxisError::NoEquals { given: given() })?;
        let key = key.trim();
        let valid = !key.is_empty()
            && key.split('.').all(|part| {
                !part.is_empty()
                    && part
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            });
        if !valid {
            return Err(AxisError::BadKey { given: given() });
        }
        let values = split_values(values);
        if values.iter().any(|v| v.is_empty()) {
            return Err(AxisError::EmptyValue { given: given() });
        }
        let mut seen = std::collections::BTreeSet::new();
        if let Some(v) = values.iter().find(|v| !seen.insert(v.as_str())) {
            return Err(AxisError::Twice {
                given: given(),
                value: v.clone(),
            });
        }
        Ok(Axis {
            key: key.to_string(),
            values,
        })
    }
}

/// Splits at top-level commas.
fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in s.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

/// A value as TOML: a literal (`0.5`, `true`, `[1, 2]`, `"x"`), else the text as a string.
pub fn toml_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Every point of the grid: one value index per axis, the first axis slowest.
pub fn points(axes: &[Axis]) -> Vec<Vec<usize>> {
    let lens: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
    (0..size(&lens)).map(|i| point(&lens, i)).collect()
}

/// How many points a grid whose axes have `lens` values has (1 for no axis; saturating).
pub fn size(lens: &[usize]) -> usize {
    lens.iter().fold(1, |n, &k| n.saturating_mul(k))
}

/// Point `index` (below [`size`]) of a grid whose axes have `lens` values: one value index per
/// axis, the first axis slowest, the last fastest (the order of [`points`]).
pub fn point(lens: &[usize], index: usize) -> Vec<usize> {
    let mut p = vec![0; lens.len()];
    point_into(lens, index, &mut p);
    p
}

/// [`point`] written into `out` (as long as `lens`).
pub fn point_into(lens: &[usize], index: usize, out: &mut [usize]) {
    let mut rest = index;
    for (k, &len) in lens.iter().enumerate().rev() {
        if k == 0 {
            out[0] = rest;
        } else {
            out[k] = rest % len.max(1);
            rest /= len.max(1);
        }
    }
}

/// The scenario file of `base` with `assignments` (key, value text) applied and the seed set,
/// deserialised (unknown keys and wrong types are errors here; ranges are checked when it is
/// built).
pub fn apply(
    base: &toml::Table,
    assignments: &[(&str, &str)],
    seed: u64,
) -> Result<ScenarioFile, ApplyError> {
    let mut table = base.clone();
    for &(key, value) in assignments {
        set(&mut table, key, toml_value(value)).map_err(|source| ApplyError::Set {
            key: key.into(),
            source,
        })?;
    }
    set(
        &mut table,
        "scenario.seed",
        toml::Value::Integer(seed as i64 & i64::MAX),
    )
    .map_err(ApplyError::Seed)?;
    toml::Value::Table(table)
        .try_into::<ScenarioFile>()
        .map_err(|e| ApplyError::NotAScenario(Box::new(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_split_at_top_level_commas_only() {
        let a: Axis = "game.alpha1=0.1, 0.2,0.4".parse().unwrap();
        assert_eq!(a.key, "game.alpha1");
        assert_eq!(a.values, ["0.1", "0.2", "0.4"]);
        let b: Axis = "base.position=[0,0,0],[10, 0, 0]".parse().unwrap();
        assert_eq!(b.values, ["[0,0,0]", "[10, 0, 0]"]);
        assert!("alpha1".parse::<Axis>().is_err());
        assert!("=1".parse::<Axis>().is_err());
        assert!("game.alpha1=1,,2".parse::<Axis>().is_err());
        assert!("game.alpha1=1,1".parse::<Axis>().is_err());
        assert!("game..alpha1=1".parse::<Axis>().is_err());
    }

    #[test]
    fn values_are_toml_literals_or_strings() {
        assert_eq!(toml_value("0.5"), toml::Value::Float(0.5));
        assert_eq!(toml_value("3"), toml::Value::Integer(3));
        assert_eq!(toml_value("true"), toml::Value::Boolean(true));
        assert_eq!(toml_value("off"), toml::Value::String("off".into()));
        assert_eq!(toml_value("\"off\""), toml::Value::String("off".into()));
    }

    #[test]
    fn points_run_the_first_axis_slowest() {
        let axes = [
            Axis {
                key: "a".into(),
                values: vec!["1".into(), "2".into()],
            },
            Axis {
                key: "b".into(),
                values: vec!["x".into(), "y".into(), "z".into()],
            },
        ];
        let p = points(&axes);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], [0, 0]);
        assert_eq!(p[1], [0, 1]);
        assert_eq!(p[5], [1, 2]);
        assert_eq!(points(&[]), vec![Vec::<usize>::new()]);
    }

    #[test]
    fn a_point_is_its_index_in_mixed_radix_the_last_axis_fastest() {
        let lens = [2, 1, 3, 4];
        assert_eq!(size(&lens), 24);
        assert_eq!(size(&[]), 1);
        for i in 0..24 {
            let p = point(&lens, i);
            assert_eq!(((p[0] * 1 + p[1]) * 3 + p[2]) * 4 + p[3], i, "{p:?}");
        }
        assert_eq!(point(&lens, 23), [1, 0, 2, 3]);
    }

    #[test]
    fn set_creates_tables_and_refuses_lists() {
        let mut t: toml::Table = toml::from_str("[[uav]]\nid = 1\n").unwrap();
        set(&mut t, "mission.duration_s", toml::Value::Float(60.0)).unwrap();
        assert_eq!(t["mission"]["duration_s"], toml::Value::Float(60.0));
        assert!(set(&mut t, "uav.id", toml::Value::Integer(2)).is_err());
        // A list of tables takes an index: the fleet size of the first [[uav]].
        set(&mut t, "uav.0.count", toml::Value::Integer(50)).unwrap();
        assert_eq!(t["uav"][0]["count"], toml::Value::Integer(50));
        assert!(set(&mut t, "uav.1.count", toml::Value::Integer(2)).is_err());
        assert!(set(&mut t, "uav.0", toml::Value::Integer(2)).is_err());
    }
}
