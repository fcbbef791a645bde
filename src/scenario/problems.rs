//! The findings of one validation: errors, which reject a scenario, and warnings, which only
//! say so; shared by the field checks (`validate`) and the limits (`limits`), so neither imports
//! the other's internals.

use super::FieldPath;
use crate::model::SettingError;

/// The largest UAV or target id.
pub(super) const MAX_ID: u64 = u32::MAX as u64;

/// `x` as a reader writes it: `1e-12` and `4.2e15` rather than their 15 zeros.
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e15).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// One problem of a scenario: the field it is about and what was expected there.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Finding {
    /// The field, e.g. `uav[2].resources[1]`.
    pub path: FieldPath,
    /// What was expected, and what was found where that helps.
    pub message: String,
}

/// The findings of one validation, in the order they were found: errors, which reject the
/// scenario, and warnings, which only say so.
#[derive(Debug, Default)]
pub(super) struct Problems {
    /// What makes the scenario invalid.
    pub errors: Vec<Finding>,
    /// What is allowed but probably not meant (a UAV or target outside the field).
    pub warnings: Vec<Finding>,
}

impl Problems {
    pub(super) fn push(&mut self, path: FieldPath, message: String) {
        self.errors.push(Finding { path, message });
    }

    pub(super) fn warn(&mut self, path: FieldPath, message: String) {
        self.warnings.push(Finding { path, message });
    }

    /// The settings errors of section `section`, each as `expected …`.
    pub(super) fn settings(&mut self, section: &str, errors: Vec<SettingError>) {
        for e in errors {
            let key = FieldPath::key(section).k(e.key);
            let path = match e.index {
                Some(i) => key.i(i),
                None => key,
            };
            self.push(path, format!("expected {}", e.expected));
        }
    }
}
