//! `covey study sweep SCENARIO --set KEY=V1,V2,... [--set ...]`: a grid over any scenario keys,
//! each point run for `seeds` replicates as a physics mission or as operation rounds, with the
//! study machinery's shards, resume and merge.
//!
//! Runs are paired: replicate `r` plays scenario seed `run_seed(study seed, r)` at every point.
//! A run's record depends only on the scenario, its point's values, its replicate and the mode,
//! never on the rest of the grid, so a folder can be **extended** (more seeds, more values of
//! the same keys): the runs already there are re-stamped with their new index and fingerprint
//! ([`extend`]) instead of being redone. A point whose scenario does not validate, and a run that
//! fails, become a `failed` record with the reason; a run in which no task was executed is
//! listed too. Both are in `report.md`, never dropped.
//!
//! Outputs (`output`): `raw.csv` (every run: its point's values, replicate, seed, status and
//! every metric), `summary.csv` (per point and metric: runs, failures, mean, sd and the 95 %
//! interval), one `METRIC.{png,svg}` per metric when the first axis is numeric, and `report.md`.
//! No wgpu, winit or egui here.

pub mod grid;
mod output;

pub use grid::Axis;

use super::{runs, Study, StudyConfig, StudyError};
use crate::game::FormBy;
pub use crate::runs::measure::{measure, replicate_seed, Outcome, SweepMode};
use crate::scenario;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Sweep settings that do not fit its scenario; each message names the flag, key or value.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario's text is not TOML.
    #[error("{scenario}: {}", .error.message().trim())]
    Scenario {
        /// Where the scenario came from.
        scenario: String,
        /// toml's error (its message only: the position is in the text named), boxed: it is
        /// large, and every study returns this enum.
        error: Box<toml::de::Error>,
    },
    /// `--seeds 0`.
    #[error("--seeds: at least 1")]
    NoSeeds,
    /// `--rounds 0` in rounds mode.
    #[error("--rounds: at least 1")]
    NoRounds,
    /// One key on two axes.
    #[error("--set {key}: the key is set twice")]
    KeyTwice {
        /// The key.
        key: String,
    },
    /// `--set scenario.seed`.
    #[error("--set scenario.seed: the seeds are the replicates (--seeds, --seed)")]
    SeedKey,
    /// A value that does not apply (an unknown key, a wrong type).
    #[error("--set {key}={value}: {source}")]
    Value {
        /// The key.
        key: String,
        /// The value, as written.
        value: String,
        /// Why.
        source: grid::ApplyError,
    },
    /// A metric the mode does not have.
    #[error("--metric {metric}: not a {} metric (one of: {})", .mode.name(), .mode.metrics().join(", "))]
    Metric {
        /// The metric asked for.
        metric: String,
        /// The mode.
        mode: SweepMode,
    },
}

/// Settings of a sweep, as written to `study.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Where the scenario came from (`paper` or its path), for the report.
    pub scenario_name: String,
    /// The scenario's TOML text, as read.
    pub scenario: String,
    /// The axes, first slowest.
    pub axes: Vec<Axis>,
    /// Replicates (scenario seeds) per point.
    pub seeds: usize,
    /// Mission or rounds.
    pub mode: SweepMode,
    /// Operation rounds per run (rounds mode).
    pub rounds: u32,
    /// The metrics written (empty: every one of the mode).
    pub metrics: Vec<String>,
    /// Study seed (the replicates' scenario seeds derive from it).
    pub seed: u64,
}

/// One run: one point, one replicate. Nothing in it depends on the rest of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRecord {
    /// Replicate number.
    pub replicate: usize,
    /// The scenario seed it played.
    pub scenario_seed: u64,
    /// What happened.
    pub outcome: Outcome,
}

/// The sweep as a [`Study`].
pub struct SweepStudy {
    config: SweepConfig,
    base: toml::Table,
    points: Vec<Vec<usize>>,
    metrics: Vec<&'static str>,
}

impl SweepStudy {
    /// Checks `config`: the scenario parses, every key of every axis exists with a value of its
    /// type (a value out of range is a failed run, not an error), the metrics are the mode's.
    pub fn new(config: SweepConfig) -> Result<Self, StudyError> {
        let base: toml::Table =
            toml::from_str(&config.scenario).map_err(|error| SweepError::Scenario {
                scenario: config.scenario_name.clone(),
                error: Box::new(error),
            })?;
        if config.seeds == 0 {
            return Err(SweepError::NoSeeds.into());
        }
        // The grid is the product of the axes: count it before building it.
        let points: f64 = config.axes.iter().map(|a| a.values.len() as f64).product();
        super::check_runs(points * config.seeds as f64)?;
        if config.mode == SweepMode::Rounds && config.rounds == 0 {
            return Err(SweepError::NoRounds.into());
        }
        let mut keys = std::collections::BTreeSet::new();
        for axis in &config.axes {
            if !keys.insert(axis.key.as_str()) {
                return Err(SweepError::KeyTwice {
                    key: axis.key.clone(),
                }
                .into());
            }
            if axis.key == "scenario.seed" {
                return Err(SweepError::SeedKey.into());
            }
            for v in &axis.values {
                grid::apply(&base, &[(&axis.key, v)], 0).map_err(|source| SweepError::Value {
                    key: axis.key.clone(),
                    value: v.clone(),
                    source,
                })?;
            }
        }
        let all = config.mode.metrics();
        let metrics = if config.metrics.is_empty() {
            all.to_vec()
        } else {
            let mut picked = Vec::new();
            for m in &config.metrics {
                let known =
                    all.iter()
                        .find(|a| **a == m.as_str())
                        .ok_or_else(|| SweepError::Metric {
                            metric: m.clone(),
                            mode: config.mode,
                        })?;
                picked.push(*known);
            }
            picked
        };
        Ok(SweepStudy {
            points: grid::points(&config.axes),
            base,
            metrics,
            config,
        })
    }

    /// The point of run `index` and its replicate.
    fn place(&self, index: usize) -> (usize, usize) {
        (index / self.config.seeds, index % self.config.seeds)
    }

    /// `(key, value)` of point `p`.
    fn assignments(&self, p: usize) -> Vec<(&str, &str)> {
        self.config
            .axes
            .iter()
            .zip(&self.points[p])
            .map(|(a, &v)| (a.key.as_str(), a.values[v].as_str()))
            .collect()
    }

    fn play(&self, p: usize, seed: u64) -> Outcome {
        let failed = |reason: String| Outcome::Failed { reason };
        let file = match grid::apply(&self.base, &self.assignments(p), seed) {
            Ok(f) => f,
            Err(e) => return failed(e.to_string()),
        };
        let s = match scenario::from_file(file, &self.config.scenario_name) {
            Ok(s) => s,
            Err(e) => return failed(e.to_string().replace('\n', "; ")),
        };
        let by = FormBy::from(s.game().method);
        measure(&s, self.config.mode, self.config.rounds, &by).unwrap_or_else(|e| Outcome::Failed {
            reason: e.to_string(),
        })
    }
}

impl Study for SweepStudy {
    type Record = SweepRecord;
    type Timing = ();

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.points.len().saturating_mul(self.config.seeds)
    }

    fn run(&self, index: usize, _seed: u64) -> Result<(SweepRecord, Option<()>), StudyError> {
        // Paired: the seed is the replicate's, the same at every point (and in every grid).
        let (p, r) = self.place(index);
        let seed = replicate_seed(self.config.seed, r);
        let outcome = self.play(p, seed);
        Ok((
            SweepRecord {
                replicate: r,
                scenario_seed: seed,
                outcome,
            },
            None,
        ))
    }

    fn finish(&self, records: &[SweepRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        output::write(self, records, dir)
    }
}

/// A grid as the command line gives it: `--set KEY=V1,V2 … --seeds N`.
fn grid_flags(c: &SweepConfig) -> String {
    let mut s = String::new();
    for a in &c.axes {
        s += &format!("--set {}={} ", a.key, a.values.join(","));
    }
    s + &format!("--seeds {}", c.seeds)
}

/// Whether a folder's sweep `old` can be extended to `new`: the same scenario, mode, rounds,
/// seed and keys in the same order (values and seeds may be added; metrics may change).
fn extensible(old: &SweepConfig, new: &SweepConfig) -> bool {
    old.scenario == new.scenario
        && old.mode == new.mode
        && old.rounds == new.rounds
        && old.seed == new.seed
        && old
            .axes
            .iter()
            .map(|a| &a.key)
            .eq(new.axes.iter().map(|a| &a.key))
}

/// Extends the sweep in `dir` (if it holds another, extensible one) to `new_study`: every run of
/// the old grid that is also in the new one and whose file passes every check is re-stamped with
/// its new index and fingerprint, and `study.json` becomes the new one. Returns how many runs
/// were carried over. A folder with no study, or with this very one, is left as it is. A grid
/// that lacks the point or the replicate of a finished run of the folder (fewer seeds, other
/// values) is refused with [`StudyError::Narrowed`] before any file is touched: finished runs
/// are never deleted or replaced (issue 44, case 6).
pub fn extend(new_study: &SweepStudy, dir: &Path) -> Result<usize, StudyError> {
    let config = &new_study.config;
    let path = dir.join("study.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(0);
    };
    let new_config = StudyConfig::Sweep(config.clone());
    if text == super::config_json(&new_config) {
        return Ok(0);
    }
    let Ok(StudyConfig::Sweep(old)) = serde_json::from_str::<StudyConfig>(&text) else {
        return Ok(0); // another study: claiming the folder reports it
    };
    if !extensible(&old, config) {
        return Ok(0);
    }
    let old_fp = runs::fingerprint(&StudyConfig::Sweep(old.clone()));
    let new_fp = runs::fingerprint(&new_config);
    let old_study = SweepStudy::new(old.clone())?;
    let value_of = |s: &SweepStudy, p: usize| -> Vec<String> {
        s.assignments(p)
            .iter()
            .map(|(_, v)| v.to_string())
            .collect()
    };
    let new_index: BTreeMap<(Vec<String>, usize), usize> = (0..new_study.runs())
        .map(|i| {
            let (p, r) = new_study.place(i);
            ((value_of(new_study, p), r), i)
        })
        .collect();
    // Read every reusable record first: old and new indices overlap. A finished run the new
    // grid has no place for would be lost: the whole rerun is refused before anything changes.
    let mut carried = Vec::new();
    let mut dropped = 0usize;
    for i in 0..old_study.runs() {
        let (p, r) = old_study.place(i);
        let Ok(record) = runs::load::<SweepRecord>(&runs::run_path(dir, i), i, &old_fp) else {
            continue;
        };
        match new_index.get(&(value_of(&old_study, p), r)) {
            Some(&j) => carried.push((j, record)),
            None => dropped += 1,
        }
    }
    if dropped > 0 {
        return Err(StudyError::Narrowed {
            dir: dir.to_path_buf(),
            held: grid_flags(&old),
            asked: grid_flags(config),
            dropped,
        });
    }
    // Old files that no carried run overwrites hold other runs of the old grid: removed, so
    // that they are simply run rather than reported as foreign.
    let kept: std::collections::BTreeSet<usize> = carried.iter().map(|(j, _)| *j).collect();
    for i in (0..old_study.runs()).filter(|i| !kept.contains(i)) {
        let p = runs::run_path(dir, i);
        match std::fs::remove_file(&p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(crate::io::write_err(&p)(e).into())
            }
            _ => {}
        }
    }
    for (j, record) in &carried {
        let file = runs::RunFile::new(*j, &new_fp, record).map_err(StudyError::run(*j))?;
        let p = runs::run_path(dir, *j);
        crate::io::write_atomic(&p, file.to_line())?;
    }
    crate::io::write_atomic(&path, super::config_json(&new_config))?;
    Ok(carried.len())
}
