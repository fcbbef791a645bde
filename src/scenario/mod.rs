//! Scenario files (TOML): parsing with `deny_unknown_fields`, validation after parsing, and errors
//! that name the file, line, column and field with what was expected (STYLE.md "Scenario files").
//!
//! A [`Scenario`] is a validated file with its once-per-run draws made (speeds, power caps);
//! [`Scenario::uavs_for_round`] and [`Scenario::tasks_for_round`] realise the per-round draws of
//! the paper's operation rounds (MODEL.md §9). [`resolve`] is the one place a scenario name
//! (`paper` or a path) becomes a scenario.
//!
//! Layout: `file` holds the TOML types, `mission` the `[mission]` settings, `validate` the checks
//! (one function per section), [`limits`] the bounds that keep every accepted scenario within
//! memory and time and the warnings, `build` the scenario and its draws, `foresight`'s
//! warnings what the built scenario cannot do (unseeable targets, requirements beyond the fleet,
//! an unreachable SNR threshold or deadline), `clock` the warnings for targets that appear at or
//! after `mission.duration_s`, `error` the located errors and warnings.
//! This module depends on the model, the settings of game, comms and physics, and the RNG;
//! never on the mission, physics' world or rendering.

mod build;
mod clock;
mod error;
mod file;
mod foresight;
mod layout;
mod lengths;
pub mod limits;
mod mission;
mod overrides;
mod problems;
#[cfg(feature = "study")]
pub(crate) use problems::num;
pub mod provenance;
pub mod settings;
mod suggest;
mod validate;
pub mod world;

pub use crate::model::Field;
pub use error::{FieldPath, Issue, Location, ScenarioError, Seg, Warning};
pub use file::*;
pub use foresight::{favourable_point, kappa_needed, snr_bound, KappaNeed};
pub use layout::{load_layout, parse_layout, MAX_PACKET_BYTES};
pub use mission::{
    Approach, Avoidance, CollisionPolicy, MissionSettings, SearchPattern, OBSTACLE_CLEARANCE_M,
};
pub use overrides::Overrides;

use crate::comms::CommsSettings;
use crate::game::GameSettings;
use crate::model::{Base, Behaviour, ResourceType, TaskId, UavId};
use crate::physics::{BodyModel, PhysicsSettings};
use glam::DVec3;
use std::path::Path;

/// The paper's setup (MODEL.md §9), embedded so that `covey` runs with no arguments.
pub const PAPER_SCENARIO: &str = include_str!("../../scenarios/paper.toml");

/// A complete scenario with every setting at its default, each annotated
/// (`covey scenario --defaults`).
pub const DEFAULTS_SCENARIO: &str = include_str!("defaults.toml");

/// One UAV of the fleet with its once-per-run values drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct UavPlan {
    /// Its id.
    pub id: UavId,
    /// Fixed position, or `None` for a uniform draw in the field each round.
    pub position: Option<DVec3>,
    /// `v_i`, m/s.
    pub speed_mps: f64,
    /// `r_i` per type: amounts or ranges redrawn each round.
    pub resources: Vec<Amount>,
    /// Starting credit.
    pub credit: f64,
    /// `P_i^max`, watts.
    pub power_max_w: f64,
    /// `σ_i²`.
    pub noise: f64,
    /// Its sensor (MODEL.md §2b).
    pub sensor: crate::model::Sensor,
    /// Cooperative or selfish.
    pub behaviour: Behaviour,
    /// Hull radius, metres: the ball's radius (point model) or the rotor span radius (a
    /// quadrotor: arm + rotor radius).
    pub radius_m: f64,
    /// Body mass, kg (a quadrotor's airframe mass).
    pub mass_kg: f64,
    /// Flight controller's inner-loop gain, 1/s (the point model's).
    pub velocity_gain: f64,
    /// How its body is simulated.
    pub body: BodyModel,
}

/// One target of the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetPlan {
    /// Target and task id.
    pub id: TaskId,
    /// When it appears, seconds.
    pub time_s: f64,
    /// Fixed position, or `None` for a uniform draw on the ground each round.
    pub position: Option<DVec3>,
    /// `Γ_k` per type: amounts or ranges.
    pub requirement: Vec<Amount>,
    /// The detecting UAV in rounds mode, if fixed.
    pub leader: Option<UavId>,
    /// How it moves.
    pub motion: Motion,
}

/// A validated scenario. Its fields are private: [`Scenario::edited`] (and [`Scenario::with_seed`],
/// [`Scenario::with_settings`]) is the one way to change one, so that [`Scenario::file`] always
/// holds what runs and `run.json` records it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The file as written.
    file: ScenarioFile,
    /// `[scenario].name`.
    name: String,
    /// `[scenario].seed`.
    seed: u64,
    /// `[field]`.
    field: Field,
    /// `[base]`.
    base: Base,
    /// The resource types.
    resources: Vec<ResourceType>,
    /// `[game]`.
    game: GameSettings,
    /// `[comms]`.
    comms: CommsSettings,
    /// `[physics]`.
    physics: PhysicsSettings,
    /// `[mission]`.
    mission: MissionSettings,
    /// Every UAV, by id.
    fleet: Vec<UavPlan>,
    /// Every target (listed and generated), by id.
    targets: Vec<TargetPlan>,
    /// `[[obstacle]]` and `[city]`'s blocks, under one BVH (MODEL.md §8b); shared with every
    /// scene drawn of the scenario.
    obstacles: std::sync::Arc<crate::physics::Obstacles>,
    /// What validation found allowed but probably not meant, in file order.
    warnings: Vec<Warning>,
}

/// Read access to every part of a scenario.
impl Scenario {
    /// The file as written.
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// `[scenario].name`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// `[scenario].seed`.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// `[field]`.
    pub fn field(&self) -> &Field {
        &self.field
    }

    /// `[base]`.
    pub fn base(&self) -> &Base {
        &self.base
    }

    /// The resource types.
    pub fn resources(&self) -> &[ResourceType] {
        &self.resources
    }

    /// `[game]`.
    pub fn game(&self) -> &GameSettings {
        &self.game
    }

    /// `[comms]`.
    pub fn comms(&self) -> &CommsSettings {
        &self.comms
    }

    /// The fleet's mean hull radius, metres (0 for an empty fleet).
    pub fn mean_uav_radius_m(&self) -> f64 {
        let n = self.fleet.len().max(1) as f64;
        self.fleet.iter().map(|u| u.radius_m).sum::<f64>() / n
    }

    /// `[physics]`.
    pub fn physics(&self) -> &PhysicsSettings {
        &self.physics
    }

    /// `[mission]`.
    pub fn mission(&self) -> &MissionSettings {
        &self.mission
    }

    /// `[network]` (MODEL.md §8c).
    pub fn network(&self) -> &crate::network::NetworkSettings {
        &self.file.network
    }

    /// Every UAV, by id.
    pub fn fleet(&self) -> &[UavPlan] {
        &self.fleet
    }

    /// Every target (listed and generated), by id.
    pub fn targets(&self) -> &[TargetPlan] {
        &self.targets
    }

    /// What validation found allowed but probably not meant, in file order.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }

    /// The static obstacles: `[[obstacle]]` as written, then `[city]`'s blocks (MODEL.md §8b).
    pub fn obstacles(&self) -> &crate::physics::Obstacles {
        &self.obstacles
    }

    /// The same obstacles as one shared value, for a scene to hold without copying them.
    pub fn shared_obstacles(&self) -> std::sync::Arc<crate::physics::Obstacles> {
        self.obstacles.clone()
    }

    /// The altitude UAVs cruise at or above: the tallest roof plus
    /// `mission.obstacle_clearance_m`; `None` in a world without obstacles.
    pub fn cruise_floor_m(&self) -> Option<f64> {
        (!self.obstacles.is_empty())
            .then(|| self.obstacles.tallest_m() + self.mission.obstacle_clearance_m)
    }
}

/// A scenario built into covey, run by name.
#[derive(Clone, Copy, Debug)]
pub struct Embedded {
    /// The name `resolve` takes: `paper`, `demo:trust`, ….
    pub name: &'static str,
    /// The file it was built from, in the repository.
    pub file: &'static str,
    /// Its text.
    pub text: &'static str,
}

/// Every scenario built into covey: the paper's and the demo gallery (`scenarios/demos/`), each
/// showing one thing (`covey scenario list` prints them with their descriptions).
pub const EMBEDDED: &[Embedded] = &[
    Embedded {
        name: "paper",
        file: "scenarios/paper.toml",
        text: PAPER_SCENARIO,
    },
    Embedded {
        name: "demo:trust",
        file: "scenarios/demos/trust.toml",
        text: include_str!("../../scenarios/demos/trust.toml"),
    },
    Embedded {
        name: "demo:chase",
        file: "scenarios/demos/chase.toml",
        text: include_str!("../../scenarios/demos/chase.toml"),
    },
    Embedded {
        name: "demo:approach",
        file: "scenarios/demos/approach.toml",
        text: include_str!("../../scenarios/demos/approach.toml"),
    },
    Embedded {
        name: "demo:city",
        file: "scenarios/demos/city.toml",
        text: include_str!("../../scenarios/demos/city.toml"),
    },
    Embedded {
        name: "demo:network",
        file: "scenarios/demos/network.toml",
        text: include_str!("../../scenarios/demos/network.toml"),
    },
    Embedded {
        name: "demo:swarm",
        file: "scenarios/swarm-1k.toml",
        text: include_str!("../../scenarios/swarm-1k.toml"),
    },
];

/// The scenario named `name`: one of [`EMBEDDED`] (`paper`, `demo:trust`, …), anything else a
/// path. An unknown `demo:` name is an error listing the demos.
pub fn resolve(name: &str) -> Result<Scenario, ScenarioError> {
    if let Some(e) = EMBEDDED.iter().find(|e| e.name == name) {
        return parse(e.text, &format!("{} (embedded)", e.file));
    }
    if name.starts_with("demo:") {
        return Err(ScenarioError::Invalid {
            file: name.to_string(),
            issues: vec![Issue {
                field: String::new(),
                message: format!("no such demo scenario; {}", suggest::hint(name)),
                location: None,
            }],
        });
    }
    match load(Path::new(name)) {
        Err(ScenarioError::Read(crate::input::InputError::Io { name: file, source }))
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            Err(ScenarioError::NotFound {
                hint: suggest::hint(name),
                source: crate::input::InputError::Io { name: file, source },
            })
        }
        other => other,
    }
}

/// Reads and validates the scenario at `path`.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let source = crate::input::read_file(path)?;
    parse(&source, &path.display().to_string())
}

/// Parses and validates scenario text; `file` names it in errors.
pub fn parse(source: &str, file: &str) -> Result<Scenario, ScenarioError> {
    let parsed: ScenarioFile = toml::from_str(source).map_err(|e| ScenarioError::Invalid {
        file: file.to_string(),
        issues: vec![toml_issue(source, &e)],
    })?;
    let doc = std::cell::OnceCell::new();
    let located = |path: &FieldPath| {
        doc.get_or_init(|| toml::de::DeTable::parse(source).ok())
            .as_ref()
            .and_then(|d| error::locate(d, path))
            .map(|s| Location::of(source, s))
    };
    let issues = truncated_arrays(source, &parsed, &located);
    if !issues.is_empty() {
        return Err(ScenarioError::Invalid {
            file: file.to_string(),
            issues,
        });
    }
    checked(parsed, file, located)
}

/// A TOML or format error of `source` as an issue at its field and place.
fn toml_issue(source: &str, e: &toml::de::Error) -> Issue {
    let doc = toml::de::DeTable::parse(source).ok();
    let message = e.message().trim();
    match (e.span(), &doc) {
        (Some(span), Some(doc)) => match error::wrong_length(doc, span.clone(), message) {
            Some((path, at, message)) => Issue {
                field: path.to_string(),
                message,
                location: Some(Location::of(source, at)),
            },
            None => Issue {
                field: error::path_at(doc, span.clone()).to_string(),
                message: error::plain_types(message),
                location: Some(Location::of(source, span)),
            },
        },
        _ => Issue {
            field: String::new(),
            message: error::plain_types(message),
            location: e.span().map(|s| Location::of(source, s)),
        },
    }
}

/// The fixed-length arrays of `source` written longer than they parse ([`lengths`]), each an
/// issue at its key.
fn truncated_arrays(
    source: &str,
    parsed: &ScenarioFile,
    located: &dyn Fn(&FieldPath) -> Option<Location>,
) -> Vec<Issue> {
    let written = toml::from_str::<toml::Table>(source)
        .ok()
        .and_then(|t| serde_json::to_value(t).ok());
    let (Some(written), Ok(typed)) = (written, serde_json::to_value(parsed)) else {
        return Vec::new();
    };
    lengths::truncated(&written, &typed)
        .into_iter()
        .map(|(path, expected, got)| Issue {
            field: path.to_string(),
            message: format!("expected {expected} numbers, got {got}"),
            location: located(&path),
        })
        .collect()
}

/// Validates and builds a scenario given as a value, exactly as [`parse`] does a file's text;
/// `origin` names it in errors, whose issues name the field path (a value has no lines).
pub fn from_file(file: ScenarioFile, origin: &str) -> Result<Scenario, ScenarioError> {
    checked(file, origin, |_| None)
}

impl Scenario {
    /// This scenario with its file edited by `edit` (a command-line override), validated and
    /// built again, so that [`Scenario::file`] always holds what runs (`run.json` records it).
    pub fn edited(&self, edit: impl FnOnce(&mut ScenarioFile)) -> Result<Scenario, ScenarioError> {
        let mut f = self.file.clone();
        edit(&mut f);
        from_file(f, &self.name)
    }

    /// This scenario with its drawn UAV plans changed by `edit` past validation, for tests of the
    /// mission's fault paths (a controller gain or a mass no valid file can give). The file no
    /// longer describes the result, so nothing a user runs goes through here.
    #[doc(hidden)]
    pub fn with_plans_unchecked(&self, edit: impl FnOnce(&mut [UavPlan])) -> Scenario {
        let mut s = self.clone();
        edit(&mut s.fleet);
        s
    }
}

/// `message` about `path`, ending with the ids of the `[[uav]]` or `[[target]]` entry the path
/// is in when it is in one: `… got -1 (uav[2] is U3–U4)`, `… (target[0] is T1)`; the field stays
/// the bare path, for tools.
fn named(
    file: &ScenarioFile,
    uav_ids: &[std::ops::Range<u64>],
    path: &FieldPath,
    message: String,
) -> String {
    match path.0.as_slice() {
        // A message about the entry's ids names them already.
        [Seg::Key(_), Seg::Index(_), Seg::Key(k)] if k == "id" => message,
        [Seg::Key(table), Seg::Index(i), ..] => match file.entry_name(uav_ids, table, *i) {
            Some(name) => format!("{message} ({table}[{i}] is {name})"),
            None => message,
        },
        _ => message,
    }
}

/// Validates `file`, placing each issue with `locate`, and builds it when nothing is wrong.
fn checked(
    file: ScenarioFile,
    origin: &str,
    locate: impl Fn(&FieldPath) -> Option<Location>,
) -> Result<Scenario, ScenarioError> {
    let (found, world) = validate::validate(&file);
    // Counted once for every message (a file of 100 000 entries may have as many issues).
    let uav_ids = file.uav_ids();
    let issue = |file: &ScenarioFile, f: problems::Finding| Issue {
        location: locate(&f.path),
        field: f.path.to_string(),
        message: named(file, &uav_ids, &f.path, f.message),
    };
    if !found.errors.is_empty() {
        return Err(ScenarioError::Invalid {
            file: origin.to_string(),
            issues: found.errors.into_iter().map(|f| issue(&file, f)).collect(),
        });
    }
    let world = world.expect("validation builds the world of a file without errors");
    let mut scenario = build::build(file, world);
    let foreseen = foresight::warnings(&scenario);
    let warnings = found
        .warnings
        .into_iter()
        .chain(foreseen)
        .map(|f| Warning {
            file: origin.to_string(),
            issue: issue(scenario.file(), f),
        })
        .collect();
    scenario.warnings = warnings;
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_file_parses_to_the_defaults() {
        let s = parse(DEFAULTS_SCENARIO, "defaults.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.game, GameSettings::default());
        assert_eq!(s.comms, CommsSettings::default());
        assert_eq!(s.field, Field::default());
        assert_eq!(s.base, Base::default());
        assert_eq!(s.physics, PhysicsSettings::default());
        assert_eq!(s.mission, MissionSettings::default());
        // Every key of [physics] and [mission] is written out, so the file is complete.
        let doc: toml::Table = toml::from_str(DEFAULTS_SCENARIO).unwrap();
        for (table, value) in [
            (
                "physics",
                toml::Table::try_from(PhysicsSettings::default()).unwrap(),
            ),
            (
                "mission",
                toml::Table::try_from(MissionSettings::default()).unwrap(),
            ),
        ] {
            let written = doc[table].as_table().unwrap();
            for key in value.keys() {
                assert!(
                    written.contains_key(key),
                    "[{table}] {key} missing from defaults.toml"
                );
            }
        }
    }

    #[test]
    fn a_value_builds_as_its_text_parses() {
        let text = "[scenario]\nname = \"v\"\nseed = 9\n[[resource]]\nname = \"r1\"\n\
                    [[uav]]\ncount = 3\nresources = [[0.2, 1.0]]\nspeed_mps = [8.0, 14.0]\n\
                    [[target]]\nid = 1\nrequirement = [0.5]\n";
        let mut f = ScenarioFile::new("v", 9);
        f.resource.push(ResourceType::new("r1"));
        let mut uav = UavSpec::new(ResourceVector::List(vec![Amount::Range(0.2, 1.0)]));
        uav.count = 3;
        uav.speed_mps = Amount::Range(8.0, 14.0);
        f.uav.push(uav);
        f.target
            .push(TargetSpec::new(1, ResourceVector::fixed(&[0.5])));
        let (mut value, mut parsed) = (
            from_file(f, "value").unwrap(),
            parse(text, "v.toml").unwrap(),
        );
        // Warnings name their origin, and from text a line: compare what they say.
        let said = |s: &Scenario| -> Vec<(String, String)> {
            s.warnings
                .iter()
                .map(|w| (w.issue.field.clone(), w.issue.message.clone()))
                .collect()
        };
        assert_eq!(said(&value), said(&parsed));
        value.warnings.clear();
        parsed.warnings.clear();
        assert_eq!(value, parsed);
    }

    #[test]
    fn an_invalid_value_names_the_field_without_a_line() {
        let mut f = ScenarioFile::new("v", 1);
        f.resource.push(ResourceType::new("r1"));
        let mut uav = UavSpec::new(ResourceVector::fixed(&[1.0]));
        uav.speed_mps = Amount::Fixed(-1.0);
        f.uav.push(uav);
        let e = from_file(f, "ring scenario").unwrap_err();
        assert_eq!(e.issues().len(), 1);
        assert_eq!(e.issues()[0].location, None);
        assert_eq!(
            e.to_string(),
            "ring scenario: uav[0].speed_mps: expected a number in [1e-12, 1e12], got -1 (uav[0] is U1)"
        );
    }

    #[test]
    fn every_embedded_scenario_builds_and_says_what_it_shows() {
        for e in EMBEDDED {
            let s = resolve(e.name).unwrap_or_else(|err| panic!("{}: {err}", e.name));
            // Their warnings (none but listed ones) are tests/scenario_foresight.rs's.
            assert!(
                !s.file.scenario.description.is_empty(),
                "{} has no description",
                e.name
            );
        }
        let e = resolve("demo:nope").unwrap_err().to_string();
        assert!(e.contains("demo:trust") && e.contains("demo:nope"), "{e}");
    }

    #[test]
    fn location_is_one_based() {
        let l = Location::of("a = 1\nbb = 2\n", 6..8);
        assert_eq!(
            (l.line, l.column, l.width, l.text.as_str()),
            (2, 1, 2, "bb = 2")
        );
    }
}
