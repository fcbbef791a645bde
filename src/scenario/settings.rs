//! Scenario settings by dotted key (`game.alpha1`, `mission.avoidance`): the one place a key
//! names a value of the scenario file, used by `covey study sweep --set` and by the Python
//! package's `Scenario.with_settings`, and the scenario file written back as TOML.

use super::{parse, Scenario, ScenarioError};
use crate::scenario::Issue;

/// A dotted key that cannot be set.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SettingError {
    /// An empty part (`game..alpha1`, `.x`).
    #[error("`{key}` is not a dotted key such as game.alpha1")]
    NotDotted {
        /// The key.
        key: String,
    },
    /// A part of the key that names a value other than a table.
    #[error("`{prefix}` is not a table (a list such as [[uav]] is set by index: uav.0.count)")]
    NotATable {
        /// The key up to that part.
        prefix: String,
    },
}

/// Sets `key` (dotted) to `value` in `table`, creating tables on the way; a number after a list
/// of tables picks one of them (`uav.0.count`: the first `[[uav]]`'s count).
pub fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), SettingError> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(SettingError::NotDotted { key: key.into() });
    }
    let (last, path) = parts.split_last().expect("split gives at least one part");
    let not_a_table = |k: usize| SettingError::NotATable {
        prefix: parts[..=k].join("."),
    };
    let mut t = table;
    let mut k = 0;
    while k < path.len() {
        let entry = t
            .entry(path[k].to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => {
                k += 1;
                inner
            }
            toml::Value::Array(items) if k + 1 < path.len() => {
                let index = path[k + 1].parse::<usize>().map_err(|_| not_a_table(k))?;
                match items.get_mut(index) {
                    Some(toml::Value::Table(inner)) => {
                        k += 2;
                        inner
                    }
                    _ => return Err(not_a_table(k + 1)),
                }
            }
            _ => return Err(not_a_table(k)),
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}

impl Scenario {
    /// The scenario file as a TOML table (every key, defaults included).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(&self.file).expect("a scenario file is a TOML table")
    }

    /// The scenario file as TOML text that [`parse`] reads back into this scenario.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).expect("a scenario file serialises as TOML")
    }

    /// This scenario with each `(key, value)` set, validated and built again: an unknown key, a
    /// wrong type or a value out of range is an error naming the key.
    pub fn with_settings(
        &self,
        settings: &[(String, toml::Value)],
    ) -> Result<Scenario, ScenarioError> {
        let origin = format!("{} with settings", self.name);
        let invalid = |field: &str, message: String| ScenarioError::Invalid {
            file: origin.clone(),
            issues: vec![Issue {
                field: field.to_string(),
                message,
                location: None,
            }],
        };
        let mut table = self.to_table();
        for (key, value) in settings {
            set(&mut table, key, value.clone()).map_err(|e| invalid(key, e.to_string()))?;
        }
        let text = toml::to_string(&table).map_err(|e| invalid("", e.to_string()))?;
        // Parsed as text so that every issue names its field; the lines are of generated text,
        // so they are dropped.
        match parse(&text, &origin) {
            Ok(mut s) => {
                for w in &mut s.warnings {
                    w.issue.location = None;
                }
                Ok(s)
            }
            Err(ScenarioError::Invalid { file, mut issues }) => {
                for i in &mut issues {
                    i.location = None;
                }
                Err(ScenarioError::Invalid { file, issues })
            }
            Err(e) => Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::resolve;

    #[test]
    fn toml_reads_back_to_the_same_scenario() {
        let s = resolve("paper").unwrap();
        let back = parse(&s.to_toml(), "back").unwrap();
        assert_eq!(back.file, s.file);
        assert_eq!(back.game, s.game);
    }

    #[test]
    fn settings_set_values_and_name_bad_keys() {
        let s = resolve("paper").unwrap();
        let t = s
            .with_settings(&[("game.alpha1".into(), toml::Value::Float(0.25))])
            .unwrap();
        assert_eq!(t.game.alpha1, 0.25);
        let e = s
            .with_settings(&[("game.alpha1".into(), toml::Value::Float(-3.0))])
            .unwrap_err();
        assert_eq!(e.issues()[0].field, "game.alpha1", "{e}");
        let e = s
            .with_settings(&[("game.alpha9".into(), toml::Value::Float(1.0))])
            .unwrap_err();
        assert!(e.to_string().contains("alpha9"), "{e}");
        let e = s
            .with_settings(&[("uav.count".into(), toml::Value::Integer(3))])
            .unwrap_err();
        assert_eq!(e.issues()[0].field, "uav.count", "{e}");
    }
}
