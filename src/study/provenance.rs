//! A finished study folder's `run.json`: the covey version and commit, the study's settings as
//! its `study.json` holds them, its base scenario where it has one (resolved, with its SHA-256),
//! its seed and the command line that finished it. `covey rerun DIR/run.json --out NEW`
//! runs the study again from it.

use super::{StudyConfig, StudyError};
use crate::io::write_atomic;
use crate::scenario::provenance::{RunRecord, RUN_JSON};
use crate::scenario::{self, Scenario};
use std::path::{Path, PathBuf};

impl StudyConfig {
    /// The scenario the study's runs start from, where it has one: `paper`'s and `sweep`'s
    /// (the other studies build each run's scenario from their own settings).
    pub fn base_scenario(&self) -> Result<Option<Scenario>, StudyError> {
        let invalid = StudyError::Scenario;
        match self {
            StudyConfig::Paper(c) => scenario::resolve(&c.scenario).map(Some).map_err(invalid),
            StudyConfig::Sweep(c) => scenario::parse(&c.scenario, &c.scenario_name)
                .map(Some)
                .map_err(invalid),
            StudyConfig::Collisions(_)
            | StudyConfig::Optimality(_)
            | StudyConfig::Baselines(_)
            | StudyConfig::Scale(_)
            | StudyConfig::Selfish(_) => Ok(None),
        }
    }

    /// The study seed (run seeds derive from it).
    pub fn seed(&self) -> u64 {
        match self {
            StudyConfig::Paper(c) => c.seed,
            StudyConfig::Collisions(c) => c.seed,
            StudyConfig::Optimality(c) => c.seed,
            StudyConfig::Baselines(c) => c.seed,
            StudyConfig::Scale(c) => c.seed,
            StudyConfig::Selfish(c) => c.seed,
            StudyConfig::Sweep(c) => c.seed,
        }
    }

    /// The record of this study as run from command line `argv`.
    pub fn run_record(&self, argv: Vec<String>) -> Result<RunRecord, StudyError> {
        let study = serde_json::to_value(self).map_err(StudyError::SettingsJson)?;
        let base = self.base_scenario()?;
        Ok(RunRecord::study(study, base.as_ref(), self.seed(), argv))
    }
}

/// Writes `dir/run.json` for the study whose `study.json` is in `dir`, finished by command
/// line `argv`; returns its path.
pub fn write_run_json(dir: &Path, argv: Vec<String>) -> Result<PathBuf, StudyError> {
    let path = dir.join("study.json");
    let text = crate::io::read_to_string(&path)?;
    let config: StudyConfig =
        serde_json::from_str(&text).map_err(|source| StudyError::StudyJson {
            path: path.clone(),
            source,
        })?;
    let record = config.run_record(argv)?;
    let out = dir.join(RUN_JSON);
    write_atomic(&out, record.json())?;
    Ok(out)
}
