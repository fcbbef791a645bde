//! `run.json`: what every output folder records about the run that wrote it, enough to repeat
//! it from that file alone (`covey rerun DIR/run.json`): the covey version and git commit, the
//! resolved scenario (every default filled in, every command-line override applied) with its
//! SHA-256, the seed, the method, what was asked of the command, and the command line.
//!
//! Plain data and serde; it depends on the scenario types and the game's [`Method`], never on
//! the runners that call it (mission, rounds, studies).

use super::{ScenarioError, ScenarioFile};
use crate::game::Method;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The provenance file's name in every output folder.
pub const RUN_JSON: &str = "run.json";

/// The covey version this library was built as (`Cargo.toml`'s).
pub const COVEY_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit this library was built from, when it was built from a checkout (`build.rs`).
pub const GIT_COMMIT: Option<&str> = option_env!("COVEY_GIT_COMMIT");

/// The methods `covey rounds --compare` ran beside `--method`, in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Compared(pub Vec<Method>);

impl Serialize for Compared {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.as_slice() {
            [] => s.serialize_none(),
            [one] => one.serialize(s),
            many => many.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Compared {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Form {
            One(Method),
            Many(Vec<Method>),
        }
        Ok(Compared(match Option::<Form>::deserialize(d)? {
            None => Vec::new(),
            Some(Form::One(m)) => vec![m],
            Some(Form::Many(v)) => v,
        }))
    }
}

crate::names::closed_set! {
    /// What the command was asked to do beyond the scenario and method: one variant per command
    /// that writes an output folder, tagged with the command's name ([`CommandName`]).
    #[derive(Clone, Debug, PartialEq)]
    #[serde(tag = "command", deny_unknown_fields)]
    pub enum Invocation with kind CommandName {
        /// `covey run`: the physics mission.
        Run {
            /// Where it was stopped, s (`null`: the scenario's `mission.duration_s`).
            until_s: Option<f64>,
            /// Whether `trajectories.csv` was written (`--trajectories`, resolved).
            trajectories: bool,
        } = "run",
        /// `covey rounds`: the operation rounds without physics.
        Rounds {
            /// Operation rounds asked for.
            rounds: u32,
            /// The methods compared on the same draws (`null` for none, a name for one, a list for
            /// more: one method is written as before there could be several).
            compare: Compared,
        } = "rounds",
        /// `covey render --every SECS --out-dir DIR`: a frame sequence. The frames' other settings
        /// (mode, camera, size, …) are those of `render_argv`, which a rerun parses again.
        Render {
            /// Seconds of sim time (rounds mode: rounds) between frames.
            every_s: f64,
            /// Frames written.
            frames: usize,
            /// The `covey render` command line that drew them (`argv` itself, or for a rerun the
            /// one it repeated).
            render_argv: Vec<String>,
        } = "render",
        /// `covey study …`: the study's settings exactly as its folder's `study.json` holds them
        /// (kept as JSON here: the study types live above the scenario layer).
        Study {
            /// `study.json`'s contents.
            study: serde_json::Value,
        } = "study",
    }
}

/// The contents of `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// [`COVEY_VERSION`] of the binary that ran.
    pub covey_version: String,
    /// [`GIT_COMMIT`] of the binary that ran; left out when it was not built from a checkout.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_commit: Option<String>,
    /// The resolved scenario: the file as parsed, every default filled in, every override
    /// applied; `null` for a study that builds its own scenarios (collisions, optimality,
    /// scale, selfish: its `study` says how).
    pub scenario: Option<ScenarioFile>,
    /// SHA-256 of `scenario` as compact JSON, lowercase hex (`null` with it).
    pub scenario_sha256: Option<String>,
    /// The scenario's seed (also in `scenario`); a study's own seed for a study.
    pub seed: u64,
    /// The formation method; `null` for a study (which compares the methods its `study` names).
    pub method: Option<Method>,
    /// What the command was asked to do.
    pub invocation: Invocation,
    /// A study's: SHA-256 of its `invocation.study` settings as compact JSON, so that a
    /// scenario text or any setting edited there fails the rerun as an edited `scenario` does
    /// (issue 28, case 5: `scenario_sha256` does not cover them). Absent for other commands.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub study_sha256: Option<String>,
    /// The command line, program name first.
    pub argv: Vec<String>,
    /// Set when a signal stopped the command before it finished (`covey rounds`: which signal
    /// and how many rounds each method played, each complete); absent for a complete run.
    /// A mission says so in `summary.json`'s `"ended": "interrupted"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<String>,
}

/// Why a `run.json` could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ProvenanceError {
    /// Not a `run.json` of this form.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// serde's message, with the line and column.
        message: String,
    },
    /// The scenario does not hash to the recorded `scenario_sha256` (the file was edited).
    #[error(
        "{file}: scenario_sha256 is {recorded} but the scenario in the file hashes to {actual} \
         (edit the scenario and set scenario_sha256 to null to rerun it anyway)"
    )]
    Hash {
        /// The file.
        file: String,
        /// What the file says.
        recorded: String,
        /// What the scenario hashes to.
        actual: String,
    },
    /// A study's settings do not hash to the recorded `study_sha256` (`invocation.study`, a
    /// scenario text in it included, was edited).
    #[error(
        "{file}: study_sha256 is {recorded} but invocation.study in the file hashes to {actual} \
         (edit the study's settings and set study_sha256 to null to rerun them anyway)"
    )]
    StudyHash {
        /// The file.
        file: String,
        /// What the file says.
        recorded: String,
        /// What `invocation.study` hashes to.
        actual: String,
    },
    /// `seed` differs from the scenario's `[scenario].seed`.
    #[error("{file}: seed is {seed} but scenario.scenario.seed is {scenario_seed}")]
    Seed {
        /// The file.
        file: String,
        /// `seed`.
        seed: u64,
        /// `scenario.scenario.seed`.
        scenario_seed: u64,
    },
    /// The recorded scenario does not validate.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A field this kind of run needs is `null` (a study's record has no single scenario or
    /// method).
    #[error("{file}: {field} is null, which a `{command}` record cannot be")]
    Missing {
        /// The file.
        file: String,
        /// The field.
        field: &'static str,
        /// The recorded command.
        command: &'static str,
    },
}

/// SHA-256 of `file` as compact JSON, lowercase hex.
pub fn scenario_sha256(file: &ScenarioFile) -> String {
    sha256_json(file)
}

/// SHA-256 of `value` as compact JSON, lowercase hex.
fn sha256_json(value: &impl Serialize) -> String {
    let json = serde_json::to_vec(value).unwrap_or_default();
    Sha256::digest(&json)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl RunRecord {
    /// The record of running `scenario` (its `game.method` the method) as `invocation`, from
    /// command line `argv`.
    pub fn new(scenario: &super::Scenario, invocation: Invocation, argv: Vec<String>) -> RunRecord {
        RunRecord {
            covey_version: COVEY_VERSION.to_string(),
            git_commit: GIT_COMMIT.map(str::to_string),
            scenario_sha256: Some(scenario_sha256(&scenario.file)),
            scenario: Some(scenario.file.clone()),
            seed: scenario.seed,
            method: Some(scenario.game().method),
            invocation,
            study_sha256: None,
            argv,
            interrupted: None,
        }
    }

    /// The record of a study: its settings as `study.json` holds them, its base scenario
    /// where it has one, its seed.
    pub fn study(
        study: serde_json::Value,
        scenario: Option<&super::Scenario>,
        seed: u64,
        argv: Vec<String>,
    ) -> RunRecord {
        RunRecord {
            covey_version: COVEY_VERSION.to_string(),
            git_commit: GIT_COMMIT.map(str::to_string),
            scenario_sha256: scenario.map(|s| scenario_sha256(&s.file)),
            scenario: scenario.map(|s| s.file.clone()),
            seed,
            method: None,
            study_sha256: Some(sha256_json(&study)),
            invocation: Invocation::Study { study },
            argv,
            interrupted: None,
        }
    }

    /// The name of the recorded command.
    pub fn command(&self) -> &'static str {
        self.invocation.kind().name()
    }

    /// The recorded method, which a `run`, `rounds` or `render` record must have.
    pub fn method(&self, file: &str) -> Result<Method, ProvenanceError> {
        self.method.ok_or(ProvenanceError::Missing {
            file: file.to_string(),
            field: "method",
            command: self.command(),
        })
    }

    /// `run.json`'s text: pretty JSON and a final newline.
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// Reads `text`, the contents of `file`, and checks its scenario against its hash and seed.
    /// An empty `scenario_sha256` skips the hash check (a scenario edited on purpose).
    pub fn from_json(text: &str, file: &str) -> Result<RunRecord, ProvenanceError> {
        let r: RunRecord = serde_json::from_str(text).map_err(|e| ProvenanceError::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        if let (Invocation::Study { study }, Some(recorded)) = (&r.invocation, &r.study_sha256) {
            let actual = sha256_json(study);
            if !recorded.is_empty() && *recorded != actual {
                return Err(ProvenanceError::StudyHash {
                    file: file.to_string(),
                    recorded: recorded.clone(),
                    actual,
                });
            }
        }
        let Some(scenario) = &r.scenario else {
            return Ok(r);
        };
        let actual = scenario_sha256(scenario);
        let recorded = r.scenario_sha256.clone().unwrap_or_default();
        if !recorded.is_empty() && recorded != actual {
            return Err(ProvenanceError::Hash {
                file: file.to_string(),
                recorded,
                actual,
            });
        }
        let study = matches!(r.invocation, Invocation::Study { .. });
        if !study && r.seed != scenario.scenario.seed {
            return Err(ProvenanceError::Seed {
                file: file.to_string(),
                seed: r.seed,
                scenario_seed: scenario.scenario.seed,
            });
        }
        Ok(r)
    }

    /// The recorded scenario, validated and built as [`super::from_file`] does; `file` names
    /// `run.json` in errors.
    pub fn scenario(&self, file: &str) -> Result<super::Scenario, ProvenanceError> {
        let recorded = self.scenario.clone().ok_or(ProvenanceError::Missing {
            file: file.to_string(),
            field: "scenario",
            command: self.command(),
        })?;
        Ok(super::from_file(recorded, &format!("{file}: scenario"))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_scenario_survives_run_json() {
        for name in [
            "paper.toml",
            "small-mixed.toml",
            "swarm-1k.toml",
            "swarm-10k.toml",
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios")
                .join(name);
            let s = super::super::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let r = RunRecord::new(
                &s,
                Invocation::Run {
                    until_s: Some(5.0),
                    trajectories: true,
                },
                vec!["covey".into(), "run".into()],
            );
            let back =
                RunRecord::from_json(&r.json(), "run.json").unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(back, r, "{name}");
            let rebuilt = back.scenario("run.json").unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(rebuilt.fleet, s.fleet, "{name}");
            assert_eq!(rebuilt.targets, s.targets, "{name}");
            assert_eq!(rebuilt.file, s.file, "{name}");
        }
    }

    /// `compare` is written as before there could be several (null, a name) and as a list for
    /// more; each form reads back.
    #[test]
    fn compared_methods_round_trip_in_every_form() {
        for (methods, json) in [
            (vec![], "null"),
            (vec![Method::Closest], "\"closest\""),
            (
                vec![Method::Switch, Method::Matching],
                "[\"switch\",\"matching\"]",
            ),
        ] {
            let c = Compared(methods);
            assert_eq!(serde_json::to_string(&c).unwrap(), json);
            assert_eq!(serde_json::from_str::<Compared>(json).unwrap(), c);
        }
        assert!(serde_json::from_str::<Compared>("\"glory\"").is_err());
    }

    #[test]
    fn an_edited_scenario_fails_its_hash_and_names_it() {
        let s = super::super::resolve("paper").unwrap();
        let r = RunRecord::new(
            &s,
            Invocation::Rounds {
                rounds: 3,
                compare: Compared::default(),
            },
            vec![],
        );
        let text = r
            .json()
            .replace("\"radius_m\": 500.0", "\"radius_m\": 400.0");
        assert_ne!(text, r.json(), "the edit must hit the field radius");
        let e = RunRecord::from_json(&text, "x/run.json").unwrap_err();
        assert!(
            e.to_string().starts_with("x/run.json: scenario_sha256 is "),
            "{e}"
        );
    }
}
