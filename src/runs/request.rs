//! What to run, resolved once (ripgrep's `HiArgs::from_low_args`): a scenario with every
//! override applied through [`Scenario::edited`] ([`Overrides::apply`]: `--method` included, so
//! `run.json` records the method that ran), the end time and the thread count checked with one
//! message each, the rounds and methods of a rounds run checked together. `covey run`,
//! `rounds`, `render`/`view`, `rerun` and the Python package all build one, each naming where a
//! value was given (`--until`, `until`, `run.json: invocation.until_s`) for its message.
//!
//! Plain data above the scenario and the mission; it opens no file.

use crate::game::Method;
use crate::mission::{RunOptions, Threads, ThreadsError};
use crate::scenario::limits::{self, LimitError};
use crate::scenario::provenance::{Invocation, RunRecord};
use crate::scenario::{Overrides, Scenario, ScenarioError};

/// Why a request was refused; each names where the value was given.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// An override the scenario's checks refuse.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An end time that is not finite and > 0 or too many physics steps.
    #[error("{given}: {source}")]
    Until {
        /// Where it was given (`--until`, `until`, `run.json: invocation.until_s`).
        given: String,
        /// What is wrong with it.
        #[source]
        source: LimitError,
    },
    /// A thread count outside the limit or threads the system would not start.
    #[error("{given}: {source}")]
    Threads {
        /// Where it was given.
        given: String,
        /// What is wrong with it.
        #[source]
        source: ThreadsError,
    },
    /// A rounds count (or rounds × fleet × methods) beyond the limits.
    #[error("{given}: {source}")]
    Rounds {
        /// Where it was given.
        given: String,
        /// What is wrong with it.
        #[source]
        source: LimitError,
    },
}

impl RequestError {
    /// Where the refused value was given (`None`: in the scenario).
    pub fn given(&self) -> Option<&str> {
        match self {
            RequestError::Scenario(_) => None,
            RequestError::Until { given, .. }
            | RequestError::Threads { given, .. }
            | RequestError::Rounds { given, .. } => Some(given),
        }
    }

    /// The message without where it was given.
    pub fn reason(&self) -> String {
        match self {
            RequestError::Scenario(e) => e.to_string(),
            RequestError::Until { source, .. } | RequestError::Rounds { source, .. } => {
                source.to_string()
            }
            RequestError::Threads { source, .. } => source.to_string(),
        }
    }
}

/// A run resolved: the scenario as it will run and the settings checked against it.
#[derive(Clone, Debug)]
pub struct Request {
    scenario: Scenario,
    until_s: Option<f64>,
    options: RunOptions,
    rounds: u32,
    compare: Vec<Method>,
}

impl Request {
    /// `scenario` with `overrides` applied (one [`Scenario::edited`]); to the scenario's
    /// duration on one thread until told otherwise.
    pub fn new(scenario: Scenario, overrides: &Overrides) -> Result<Request, RequestError> {
        Ok(Request {
            scenario: overrides.apply(scenario)?,
            until_s: None,
            options: RunOptions::default(),
            rounds: 1,
            compare: Vec::new(),
        })
    }

    /// Flies until `until_s` (`None`: `mission.duration_s`), given as `given`: finite, > 0 and
    /// within the physics-step limit at the scenario's `physics.dt_s`.
    pub fn until(mut self, until_s: Option<f64>, given: &str) -> Result<Request, RequestError> {
        if let Some(u) = until_s {
            limits::check_until(u, self.scenario.physics().dt_s).map_err(|source| {
                RequestError::Until {
                    given: given.into(),
                    source,
                }
            })?;
        }
        self.until_s = until_s;
        Ok(self)
    }

    /// Runs the controller on `n` threads, given as `given` ([`Threads::new`]).
    pub fn threads(mut self, n: usize, given: &str) -> Result<Request, RequestError> {
        self.options.threads = Threads::new(n).map_err(|source| RequestError::Threads {
            given: given.into(),
            source,
        })?;
        Ok(self)
    }

    /// Plays `rounds` operation rounds (given as `given`) with the scenario's method and then
    /// each of `compare` not already among them, the credit rows they hold within the limit.
    pub fn rounds(
        mut self,
        rounds: u32,
        compare: &[Method],
        given: &str,
    ) -> Result<Request, RequestError> {
        self.compare = compare.to_vec();
        let methods = self.methods().len();
        limits::check_round_rows(rounds, self.scenario.fleet().len(), methods).map_err(
            |source| RequestError::Rounds {
                given: given.into(),
                source,
            },
        )?;
        self.rounds = rounds;
        Ok(self)
    }

    /// The scenario as it runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The end time asked for (`None`: the scenario's duration).
    pub fn until_s(&self) -> Option<f64> {
        self.until_s
    }

    /// The end time: asked for, else `mission.duration_s`.
    pub fn end_s(&self) -> f64 {
        self.until_s.unwrap_or(self.scenario.mission().duration_s)
    }

    /// How the mission runs (its threads).
    pub fn options(&self) -> &RunOptions {
        &self.options
    }

    /// Operation rounds to play.
    pub fn rounds_count(&self) -> u32 {
        self.rounds
    }

    /// The methods compared with the scenario's, as given.
    pub fn compared(&self) -> &[Method] {
        &self.compare
    }

    /// The methods a rounds run plays: the scenario's `game.method` first, then each compared
    /// one not already among them.
    pub fn methods(&self) -> Vec<Method> {
        let mut methods = vec![self.scenario.game().method];
        for &c in &self.compare {
            if !methods.contains(&c) {
                methods.push(c);
            }
        }
        methods
    }

    /// The provenance of this request run as `invocation` from command line `argv`.
    pub fn record(&self, invocation: Invocation, argv: Vec<String>) -> RunRecord {
        RunRecord::new(&self.scenario, invocation, argv)
    }
}
