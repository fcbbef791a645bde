//! The scenario file format: serde types with `deny_unknown_fields` and their defaults.
//!
//! Only the shapes of the file; validation and building live beside it. It depends on the model
//! and the settings types, never on the mission or physics' world.

use super::mission::MissionSettings;
use crate::comms::CommsSettings;
use crate::game::GameSettings;
use crate::model::{Base, Field, ResourceType};
use crate::network::NetworkSettings;
use crate::physics::{Airframe, AirframeName, PhysicsModel, PhysicsSettings};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A number, or a `[min, max]` range drawn uniformly (each operation round, or once per run).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Amount {
    /// Exactly this.
    Fixed(f64),
    /// Uniform in `[min, max]`.
    Range(f64, f64),
}

impl Amount {
    /// The smallest value it can take.
    pub fn min(self) -> f64 {
        match self {
            Amount::Fixed(x) => x,
            Amount::Range(a, _) => a,
        }
    }
    /// The largest value it can take.
    pub fn max(self) -> f64 {
        match self {
            Amount::Fixed(x) => x,
            Amount::Range(_, b) => b,
        }
    }
    /// Draws a value.
    pub fn draw(self, rng: &mut impl rand::RngCore) -> f64 {
        match self {
            Amount::Fixed(x) => x,
            Amount::Range(a, b) => crate::rng::uniform(rng, a, b),
        }
    }
}

impl<'de> Deserialize<'de> for Amount {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Amount;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or a [min, max] range")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Amount, E> {
                Ok(Amount::Fixed(x))
            }
            fn visit_i64<E: de::Error>(self, x: i64) -> Result<Amount, E> {
                Ok(Amount::Fixed(x as f64))
            }
            fn visit_u64<E: de::Error>(self, x: u64) -> Result<Amount, E> {
                Ok(Amount::Fixed(x as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Amount, A::Error> {
                let a: f64 = s
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let b: f64 = s
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if s.next_element::<f64>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(Amount::Range(a, b))
            }
        }
        d.deserialize_any(V)
    }
}

/// A per-resource vector: a list with one [`Amount`] per declared type, in declaration order, or
/// a table by resource name (types not named are 0). Written back the same way (a list, or a
/// table in file order), so a scenario survives `run.json`.
#[derive(Clone, Debug, PartialEq)]
pub enum ResourceVector {
    /// `[a, b, c]`.
    List(Vec<Amount>),
    /// `{ fuel = 2, camera = 1 }`, in file order.
    Named(Vec<(String, Amount)>),
}

impl<'de> Deserialize<'de> for ResourceVector {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ResourceVector;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a list with one amount per resource type, or a table by resource name")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<ResourceVector, A::Error> {
                let mut v = Vec::new();
                while let Some(a) = s.next_element()? {
                    v.push(a);
                }
                Ok(ResourceVector::List(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<ResourceVector, A::Error> {
                let mut v = Vec::new();
                while let Some((k, a)) = m.next_entry()? {
                    v.push((k, a));
                }
                Ok(ResourceVector::Named(v))
            }
        }
        d.deserialize_any(V)
    }
}

impl Serialize for ResourceVector {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            ResourceVector::List(v) => v.serialize(s),
            ResourceVector::Named(v) => {
                let mut m = s.serialize_map(Some(v.len()))?;
                for (k, a) in v {
                    m.serialize_entry(k, a)?;
                }
                m.end()
            }
        }
    }
}

impl ResourceVector {
    /// A list of fixed amounts, one per declared type in declaration order.
    pub fn fixed(amounts: &[f64]) -> Self {
        ResourceVector::List(amounts.iter().map(|&x| Amount::Fixed(x)).collect())
    }
}

/// `[scenario]`: name, description and the seed of every random stream.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// A short name, used in output folders and plots.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The scenario seed (MODEL.md §8 channel streams, placements, draws).
    #[serde(default)]
    pub seed: u64,
}

impl Meta {
    /// `[scenario]` with this name and seed, the description empty as when it is left out.
    pub fn new(name: impl Into<String>, seed: u64) -> Self {
        Meta {
            name: name.into(),
            description: String::new(),
            seed,
        }
    }
}

/// `behaviour = "cooperative" | "selfish"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BehaviourName {
    /// Contributes all it committed.
    #[default]
    Cooperative,
    /// Withholds `withholding` of it.
    Selfish,
}

fn one_u32() -> u32 {
    1
}
fn speed_default() -> Amount {
    Amount::Fixed(10.0)
}
fn power_default() -> Amount {
    Amount::Fixed(1.0)
}
fn noise_default() -> f64 {
    1.0
}

/// `[[uav]]`: one UAV, or with `count > 1` a template for several with consecutive ids.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    /// The (first) id; default: one more than the largest id before it.
    #[serde(default)]
    pub id: Option<u32>,
    /// How many UAVs this entry makes.
    #[serde(default = "one_u32")]
    pub count: u32,
    /// Fixed position, metres (only with `count = 1`); default: uniform in the field, redrawn
    /// each operation round.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Max speed `v_i`, m/s: a number or a range drawn once per UAV.
    #[serde(default = "speed_default")]
    pub speed_mps: Amount,
    /// Resource vector `r_i`: amounts or ranges (ranges are redrawn each operation round).
    pub resources: ResourceVector,
    /// Starting credit (default: `game.initial_credit`).
    #[serde(default)]
    pub credit: Option<f64>,
    /// Relay power cap `P_i^max`, watts: a number or a range drawn once per UAV.
    #[serde(default = "power_default")]
    pub power_max_w: Amount,
    /// Receiver noise variance `σ_i²`.
    #[serde(default = "noise_default")]
    pub noise: f64,
    /// The sensor (MODEL.md §2b): `{ kind = "cone", fov_deg, range_m }` or `{ kind =
    /// "sphere", radius_m }`; default: the downward camera of 90° and 300 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<crate::model::Sensor>,
    /// A sphere sensor of this radius, metres (the first model; the same as `sensing = { kind
    /// = "sphere", radius_m }`, and not together with `sensing`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing_radius_m: Option<f64>,
    /// `"cooperative"` or `"selfish"`.
    #[serde(default)]
    pub behaviour: BehaviourName,
    /// `q_i ∈ (0, 1]` for a selfish UAV (default 1, the paper's).
    #[serde(default)]
    pub withholding: Option<f64>,
    /// `m`: a selfish UAV behaves cooperatively in its first `m` executions, then withholds
    /// (the on-off attack, MODEL.md §6; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defect_after_tasks: Option<u32>,
    /// Collider radius, metres (default `physics.uav_radius_m`).
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Body mass, kg (default `physics.uav_mass_kg`).
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Flight controller's inner-loop gain, 1/s (default `physics.velocity_gain`; point
    /// model only).
    #[serde(default)]
    pub velocity_gain: Option<f64>,
    /// `"point"` or `"quadrotor"` (default `physics.model`, or `"quadrotor"` when `airframe` is
    /// given).
    #[serde(default)]
    pub model: Option<PhysicsModel>,
    /// A quadrotor's airframe: a shipped one by name or explicit constants (default
    /// `physics.airframe`).
    #[serde(default)]
    pub airframe: Option<AirframeChoice>,
}

/// `[[uav]] airframe`: a shipped airframe by name, or every constant given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "an airframe name (\"cf2x\" or \"f450\") or a table of every airframe constant \
                 (mass_kg, inertia_kgm2, arm_m, …, gains: see docs/scenarios.md, \"Bodies\")"
)]
pub enum AirframeChoice {
    /// A shipped airframe.
    Named(AirframeName),
    /// Explicit constants.
    Custom(Box<Airframe>),
}

impl AirframeChoice {
    /// Its constants.
    pub fn airframe(&self) -> Airframe {
        match self {
            AirframeChoice::Named(n) => n.airframe(),
            AirframeChoice::Custom(a) => **a,
        }
    }
}

impl UavSpec {
    /// The sensor this entry resolves to: `sensing`, else a sphere of `sensing_radius_m`, else
    /// the default camera.
    pub fn sensor(&self) -> crate::model::Sensor {
        match (self.sensing, self.sensing_radius_m) {
            (Some(s), _) => s,
            (None, Some(radius_m)) => crate::model::Sensor::Sphere { radius_m },
            (None, None) => crate::model::Sensor::default(),
        }
    }

    /// The model this entry resolves to: its own `model`, else `"quadrotor"` when it names an
    /// `airframe`, else `physics.model`.
    pub fn model_of(&self, physics: &PhysicsSettings) -> PhysicsModel {
        self.model.unwrap_or(if self.airframe.is_some() {
            PhysicsModel::Quadrotor
        } else {
            physics.model
        })
    }

    /// The airframe of an entry that resolves to a quadrotor (its own, else
    /// `physics.airframe`); `None` for the point model.
    pub fn quadrotor_airframe(&self, physics: &PhysicsSettings) -> Option<Airframe> {
        match self.model_of(physics) {
            PhysicsModel::Point => None,
            PhysicsModel::Quadrotor => Some(
                self.airframe
                    .as_ref()
                    .map_or_else(|| physics.airframe.airframe(), AirframeChoice::airframe),
            ),
        }
    }

    /// A `[[uav]]` entry with these resources and every other key at the default it takes when
    /// left out of the file.
    pub fn new(resources: ResourceVector) -> Self {
        UavSpec {
            id: None,
            count: one_u32(),
            position: None,
            speed_mps: speed_default(),
            resources,
            credit: None,
            power_max_w: power_default(),
            noise: noise_default(),
            sensing: None,
            sensing_radius_m: None,
            behaviour: BehaviourName::default(),
            withholding: None,
            defect_after_tasks: None,
            radius_m: None,
            mass_kg: None,
            velocity_gain: None,
            model: None,
            airframe: None,
        }
    }
}

/// How a target moves after it appears.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Stays put.
    #[default]
    Static,
    /// Moves at a constant velocity, m/s.
    ConstantVelocity {
        /// Velocity, m/s.
        velocity_mps: [f64; 3],
    },
    /// Horizontal random walk: velocity changes with this standard deviation per √s.
    RandomWalk {
        /// m/s per √s.
        sigma_mps: f64,
    },
    /// Visits these points in turn at a speed.
    Waypoints {
        /// The points, metres.
        points: Vec<[f64; 3]>,
        /// Speed, m/s.
        speed_mps: f64,
    },
}

/// `[[target]]`: one target and its task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Target (and task) id.
    pub id: u32,
    /// When it appears, seconds.
    #[serde(default)]
    pub time_s: f64,
    /// Fixed position, metres; default: uniform on the ground in the field, redrawn each round.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Requirement `Γ_k`: amounts or ranges (redrawn each round).
    pub requirement: ResourceVector,
    /// Rounds mode: the UAV that detects it and leads (default: the nearest UAV).
    #[serde(default)]
    pub leader: Option<u32>,
    /// How it moves (physics mode).
    #[serde(default)]
    pub motion: Motion,
}

impl TargetSpec {
    /// A `[[target]]` entry with this id and requirement and every other key at the default it
    /// takes when left out of the file.
    pub fn new(id: u32, requirement: ResourceVector) -> Self {
        TargetSpec {
            id,
            time_s: 0.0,
            position: None,
            requirement,
            leader: None,
            motion: Motion::default(),
        }
    }
}

/// `[target_generator]`: targets arriving over time at random positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetGenerator {
    /// How many targets.
    pub count: u32,
    /// Id of the first (default: one more than the largest `[[target]]` id).
    #[serde(default)]
    pub first_id: Option<u32>,
    /// When the first appears, seconds.
    #[serde(default)]
    pub start_s: f64,
    /// Seconds between arrivals.
    #[serde(default)]
    pub interval_s: f64,
    /// Requirement of each: amounts or ranges.
    pub requirement: ResourceVector,
    /// How they move.
    #[serde(default)]
    pub motion: Motion,
}

impl TargetGenerator {
    /// A `[target_generator]` of `count` targets with this requirement and every other key at
    /// the default it takes when left out of the file.
    pub fn new(count: u32, requirement: ResourceVector) -> Self {
        TargetGenerator {
            count,
            first_id: None,
            start_s: 0.0,
            interval_s: 0.0,
            requirement,
            motion: Motion::default(),
        }
    }

    /// When its target `n` (from 0) appears, seconds.
    pub fn time_s(&self, n: u32) -> f64 {
        self.start_s + self.interval_s * f64::from(n)
    }
}

/// `[city]`: square blocks of `block_m` on a grid with streets of `street_m` between them,
/// centred on the field's centre, filling the field's disc (or `radius_m`) except around the
/// base, fixed UAVs and fixed targets; each chosen lot built to a height drawn in `height_m`.
/// The draws come from the scenario seed's own stream, so a seed gives one city.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct City {
    /// Side of a block, metres.
    pub block_m: f64,
    /// Width of a street between blocks, metres.
    pub street_m: f64,
    /// `[min, max]` height of a block, metres, drawn uniformly per block.
    pub height_m: [f64; 2],
    /// The share of the lots that are built, in (0, 1] (default 0.5 unless `blocks` is given; `scenario::world` builds the city).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<f64>,
    /// How many blocks are built (instead of `coverage`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blocks: Option<u32>,
    /// Horizontal radius the city fills, metres (default `field.radius_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Clear ground kept around the base, around fixed targets and under fixed UAVs, metres
    /// (default: one street width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clear_m: Option<f64>,
}

/// A whole scenario file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[scenario]`.
    pub scenario: Meta,
    /// `[field]`.
    #[serde(default)]
    pub field: Field,
    /// `[base]`.
    #[serde(default)]
    pub base: Base,
    /// `[[resource]]`: the resource types, in order.
    #[serde(default)]
    pub resource: Vec<ResourceType>,
    /// `[game]`.
    #[serde(default)]
    pub game: GameSettings,
    /// `[comms]`.
    #[serde(default)]
    pub comms: CommsSettings,
    /// `[physics]`.
    #[serde(default)]
    pub physics: PhysicsSettings,
    /// `[mission]`.
    #[serde(default)]
    pub mission: MissionSettings,
    /// `[network]` (MODEL.md §8c). Written only when not at its defaults, so a scenario without
    /// it records the same bytes as before it existed.
    #[serde(default, skip_serializing_if = "NetworkSettings::is_default")]
    pub network: NetworkSettings,
    /// `[[uav]]`.
    #[serde(default)]
    pub uav: Vec<UavSpec>,
    /// `[[target]]`.
    #[serde(default)]
    pub target: Vec<TargetSpec>,
    /// `[target_generator]`.
    #[serde(default)]
    pub target_generator: Option<TargetGenerator>,
    /// `[[obstacle]]`: static boxes and cylinders (MODEL.md §8b). Written only when there are
    /// some.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacle: Vec<crate::physics::Obstacle>,
    /// `[city]`: a seeded grid of blocks (MODEL.md §8b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub city: Option<City>,
}

impl ScenarioFile {
    /// A file with only `[scenario]` written: every section at its default, no resource types,
    /// UAVs or targets yet (add them before [`super::from_file`], which wants at least one of the
    /// first two).
    pub fn new(name: impl Into<String>, seed: u64) -> Self {
        ScenarioFile {
            scenario: Meta::new(name, seed),
            field: Field::default(),
            base: Base::default(),
            resource: Vec::new(),
            game: GameSettings::default(),
            comms: CommsSettings::default(),
            physics: PhysicsSettings::default(),
            mission: MissionSettings::default(),
            network: NetworkSettings::default(),
            uav: Vec::new(),
            target: Vec::new(),
            target_generator: None,
            obstacle: Vec::new(),
            city: None,
        }
    }

    /// The ids each `[[uav]]` entry takes, in entry order: from its `id` (else one past the
    /// entry before) for `count` UAVs, at least one, so a bad count does not shift the ids
    /// after it. The one place ids are counted.
    pub fn uav_ids(&self) -> Vec<std::ops::Range<u64>> {
        let mut next = 1u64;
        self.uav
            .iter()
            .map(|u| {
                let first = u.id.map_or(next, u64::from);
                next = first + u64::from(u.count.max(1));
                first..next
            })
            .collect()
    }

    /// The ids of `[[uav]]` entry `entry` (`U3` or `U3–U4`; `uav_ids` is [`Self::uav_ids`],
    /// counted once by the caller for all its messages) or of `[[target]]` entry `entry` (`T2`),
    /// as error messages name them beside the entry's index.
    pub fn entry_name(
        &self,
        uav_ids: &[std::ops::Range<u64>],
        table: &str,
        entry: usize,
    ) -> Option<String> {
        match table {
            "uav" => uav_ids.get(entry).map(|r| {
                if r.end - r.start <= 1 {
                    format!("U{}", r.start)
                } else {
                    format!("U{}–U{}", r.start, r.end - 1)
                }
            }),
            "target" => self.target.get(entry).map(|t| format!("T{}", t.id)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_take_the_defaults_of_a_minimal_table() {
        let uav: UavSpec = toml::from_str("resources = [1.0, 0.5]").unwrap();
        assert_eq!(uav, UavSpec::new(ResourceVector::fixed(&[1.0, 0.5])));
        let target: TargetSpec = toml::from_str("id = 4\nrequirement = [2.0]").unwrap();
        assert_eq!(target, TargetSpec::new(4, ResourceVector::fixed(&[2.0])));
        let g: TargetGenerator = toml::from_str("count = 3\nrequirement = [2.0]").unwrap();
        assert_eq!(g, TargetGenerator::new(3, ResourceVector::fixed(&[2.0])));
        let r: ResourceType = toml::from_str("name = \"fuel\"").unwrap();
        assert_eq!(r, ResourceType::new("fuel"));
        let file: ScenarioFile = toml::from_str("[scenario]\nname = \"x\"\nseed = 7").unwrap();
        assert_eq!(file, ScenarioFile::new("x", 7));
    }
}
