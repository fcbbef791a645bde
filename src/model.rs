//! Plain data shared by every module: resource types, UAVs, tasks, the base station and the field
//! (MODEL.md §1). No behaviour beyond small accessors; no I/O, no randomness.

mod ids;
mod sensor;

pub use ids::{TaskId, UavId};
pub use sensor::{Sensor, SensorKind, DEFAULT_FOV_DEG, DEFAULT_RANGE_M};

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A member's part in a coalition (the `role` column of `members.csv`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The coalition's leader.
    Leader,
    /// Any other member.
    #[default]
    Follower,
}

impl Role {
    /// `uav`'s role in a coalition led by `leader`.
    pub fn of(uav: UavId, leader: UavId) -> Role {
        if uav == leader {
            Role::Leader
        } else {
            Role::Follower
        }
    }
}

/// A resource type `j` (MODEL.md §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResourceType {
    /// Display name, e.g. `"fuel"` or `"camera"`.
    pub name: String,
    /// Consumable resources are spent at execution; non-consumables are capabilities (`r = ∞`).
    #[serde(default = "yes")]
    pub consumable: bool,
}

fn yes() -> bool {
    true
}

impl ResourceType {
    /// A type with this name, consumable as when `consumable` is left out of the file.
    pub fn new(name: impl Into<String>) -> Self {
        ResourceType {
            name: name.into(),
            consumable: yes(),
        }
    }
}

/// How a UAV behaves once it is a coalition member (MODEL.md §1, §6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Contributes everything it committed.
    Cooperative,
    /// Withholds the fraction `withholding` (`q_i ∈ (0, 1]`) of each consumable it committed, and
    /// each capability it committed with probability `q_i` (MODEL.md §6).
    Selfish {
        /// `q_i`: the paper's selfish UAVs have `q = 1`.
        withholding: f64,
        /// `m`: it behaves cooperatively in its first `m` executions (the on-off attack; 0:
        /// selfish from the first).
        defect_after_tasks: u32,
    },
}

impl Behaviour {
    /// A selfish UAV with withholding `q` from its first execution.
    pub fn selfish(withholding: f64) -> Behaviour {
        Behaviour::Selfish {
            withholding,
            defect_after_tasks: 0,
        }
    }

    /// `q_i` in an execution after `executions` earlier ones: 0 while cooperative (always, or
    /// in an on-off attacker's first `m`).
    pub fn withholding_at(self, executions: u32) -> f64 {
        match self {
            Behaviour::Cooperative => 0.0,
            Behaviour::Selfish {
                withholding,
                defect_after_tasks,
            } => {
                if executions < defect_after_tasks {
                    0.0
                } else {
                    withholding
                }
            }
        }
    }

    /// Whether the UAV is selfish (an on-off attacker included, before it defects too).
    pub fn is_selfish(self) -> bool {
        matches!(self, Behaviour::Selfish { .. })
    }
}

/// Trust evidence (MODEL.md §7b, §7c): `s` promises kept and `f` broken (the evidence weights
/// `w`), `d` the delivered shares `o`, all discounted by `λ` per observation and starting at 0;
/// and the executions the UAV took part in (what an on-off attacker counts, §6). What a UAV's
/// trust is depends on the prior ([`Trust::value`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "TrustInput")]
pub struct Trust {
    /// `s_i = Σ_n λ^n w_{i,n}`.
    pub s: f64,
    /// `f_i = Σ_n λ^n (1 − w_{i,n})`.
    pub f: f64,
    /// `Σ_n λ^n o_{i,n}`: the delivered shares, for the expected delivery of §7c.
    pub d: f64,
    /// Executions the UAV took part in.
    pub executions: u32,
}

/// Trust evidence as an input gives it (`covey solve`): `d` and `executions` may be left out;
/// a missing `d` is `s` (no shortfall blamed), resolved here so that [`Trust`] always holds it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrustInput {
    s: f64,
    f: f64,
    #[serde(default)]
    d: Option<f64>,
    #[serde(default)]
    executions: u32,
}

impl From<TrustInput> for Trust {
    fn from(t: TrustInput) -> Trust {
        Trust {
            s: t.s,
            f: t.f,
            d: t.d.unwrap_or(t.s),
            executions: t.executions,
        }
    }
}

impl Trust {
    /// Evidence `s`, `f` with the delivered shares equal to the weights (no shortfall blamed).
    pub fn new(s: f64, f: f64) -> Trust {
        Trust {
            s,
            f,
            d: s,
            executions: 0,
        }
    }

    /// `s_i + f_i = Σ_n λ^n`: how much evidence there is.
    pub fn evidence(self) -> f64 {
        self.s + self.f
    }

    /// `t_i = (s_i + a₀) / (s_i + f_i + a₀ + b₀)` with the Beta prior `[a₀, b₀]`.
    pub fn value(self, prior: [f64; 2]) -> f64 {
        (self.s + prior[0]) / (self.s + self.f + prior[0] + prior[1])
    }

    /// `t̂_i = Σ λ^n o / Σ λ^n`: the discounted mean share of its commitments it delivered
    /// (MODEL.md §7c); `None` while it was never observed.
    pub fn expected(self) -> Option<f64> {
        let e = self.evidence();
        (e > 0.0).then(|| (self.d / e).clamp(0.0, 1.0))
    }

    /// The evidence after one execution in which the UAV delivered the share `o` with evidence
    /// weight `w` (both in `[0, 1]`), with forgetting `λ ∈ (0, 1]`: `s ← λ s + w`,
    /// `f ← λ f + (1 − w)`, `d ← λ d + o` (MODEL.md §7b).
    pub fn observed(self, o: f64, w: f64, forgetting: f64) -> Trust {
        Trust {
            s: forgetting * self.s + w,
            f: forgetting * self.f + (1.0 - w),
            d: forgetting * self.d + o,
            executions: self.executions,
        }
    }

    /// The same evidence, one execution later (whether or not it committed anything).
    pub fn executed(self) -> Trust {
        Trust {
            executions: self.executions.saturating_add(1),
            ..self
        }
    }
}

/// What the fleet knows of a UAV's past: its credit (MODEL.md §7a) and trust evidence (§7b).
/// Both persist across operation rounds and through a mission.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Standing {
    /// `C_i`.
    pub credit: f64,
    /// `s_i`, `f_i`.
    pub trust: Trust,
}

/// A UAV `U_i` as the game sees it at formation time.
#[derive(Clone, Debug, PartialEq)]
pub struct Uav {
    /// `i`.
    pub id: UavId,
    /// World position, metres (z up).
    pub position: DVec3,
    /// Maximum speed `v_i`, metres per second.
    pub speed_mps: f64,
    /// Resource vector `r_i`, one entry per resource type; for a non-consumable type any positive
    /// amount means "has it".
    pub resources: Vec<f64>,
    /// Cooperation credit `C_i ∈ [0, C]`.
    pub credit: f64,
    /// Relay power cap `P_i^max`, watts.
    pub power_max_w: f64,
    /// Receiver noise variance `σ_i²`.
    pub noise: f64,
    /// Cooperative or selfish.
    pub behaviour: Behaviour,
    /// The evidence of what it delivered against what it committed (MODEL.md §7b).
    pub trust: Trust,
}

/// A detected task `k` with its leader (the detecting UAV).
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// `k`, the id of the target.
    pub id: TaskId,
    /// The UAV that detected the target and leads the coalition.
    pub leader: UavId,
    /// The target's position at formation time, metres.
    pub position: DVec3,
    /// Requirement vector `Γ_k`, one entry per resource type (`τ_k^j ≥ 0`).
    pub requirement: Vec<f64>,
}

impl Task {
    /// `J_k`: the indices of the required types (`τ_k^j > 0`), ascending.
    pub fn required_types(&self) -> impl Iterator<Item = usize> + '_ {
        self.requirement
            .iter()
            .enumerate()
            .filter(|(_, &t)| t > 0.0)
            .map(|(j, _)| j)
    }

    /// `τ_k = Σ_{j ∈ J_k, consumable} τ_k^j`, the task's value (MODEL.md §1).
    pub fn value(&self, resources: &[ResourceType]) -> f64 {
        self.required_types()
            .filter(|&j| resources[j].consumable)
            .map(|j| self.requirement[j])
            .sum()
    }
}

/// The base station: where the coalition relays the target's signal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Position, metres.
    #[serde(default)]
    pub position: DVec3,
    /// Receiver noise variance `σ²`.
    #[serde(default = "one")]
    pub noise: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for Base {
    fn default() -> Self {
        Base {
            position: DVec3::ZERO,
            noise: 1.0,
        }
    }
}

/// Whether UAV `uav`, planned at `share` of what it holds (1, or its expected delivery with
/// `trust = "expect"`, MODEL.md §7c), alone covers `task`: every required type `j` has
/// `share · r^j ≥ τ^j`, or for a non-consumable type, `r^j > 0` and `share ≥ 0.5`
/// (MODEL.md §2 step 2).
pub fn covers_alone(uav: &Uav, task: &Task, resources: &[ResourceType], share: f64) -> bool {
    task.required_types().all(|j| {
        if resources[j].consumable {
            share * uav.resources[j] >= task.requirement[j]
        } else {
            uav.resources[j] > 0.0 && share >= CAPABILITY_PRESENT
        }
    })
}

/// With expected delivery (MODEL.md §7c), a capability counts as present when its holders'
/// planned shares sum to at least this.
pub const CAPABILITY_PRESENT: f64 = 0.5;

/// `[field]`: the cylinder the UAVs search (MODEL.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Field {
    /// `ρ`: horizontal radius, metres, centred on the origin.
    pub radius_m: f64,
    /// Lowest UAV altitude, metres.
    pub altitude_min_m: f64,
    /// Highest UAV altitude, metres.
    pub altitude_max_m: f64,
}

impl Default for Field {
    fn default() -> Self {
        Field {
            radius_m: 500.0,
            altitude_min_m: 50.0,
            altitude_max_m: 150.0,
        }
    }
}

/// A setting out of its range: which key of its section, and the form it must take.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SettingError {
    /// The key, e.g. `alpha1` or `collision_cost`.
    pub key: &'static str,
    /// The element of a list-valued key, e.g. `Some(2)` for `collision_cost[2]`.
    pub index: Option<usize>,
    /// The form it must take.
    pub expected: &'static str,
}

impl SettingError {
    /// A scalar key out of range.
    pub fn new(key: &'static str, expected: &'static str) -> Self {
        SettingError {
            key,
            index: None,
            expected,
        }
    }

    /// The key as written in a file: `alpha1`, `collision_cost[2]`.
    pub fn key_path(&self) -> String {
        match self.index {
            Some(i) => format!("{}[{i}]", self.key),
            None => self.key.to_string(),
        }
    }
}

impl From<(&'static str, &'static str)> for SettingError {
    fn from((key, expected): (&'static str, &'static str)) -> Self {
        SettingError::new(key, expected)
    }
}

/// The range of every resource amount and requirement (MODEL.md §1): 0, or a number in
/// `[AMOUNT_MIN, AMOUNT_MAX]`. With it a coverage ratio `R / τ` or an efficiency factor stays
/// below 1e30 even summed over the largest fleet, so no `inf` reaches an output.
pub const AMOUNT_MAX: f64 = 1e12;
/// See [`AMOUNT_MAX`].
pub const AMOUNT_MIN: f64 = 1e-12;
/// What [`amount_ok`] admits, for error messages.
pub const AMOUNT_EXPECTED: &str = "0 or a number in [1e-12, 1e12]";

/// Whether `x` is a resource amount covey accepts (see [`AMOUNT_MAX`]).
pub fn amount_ok(x: f64) -> bool {
    x == 0.0 || (AMOUNT_MIN..=AMOUNT_MAX).contains(&x)
}

/// The largest coordinate magnitude, metres (MODEL.md §1), for scenarios and `solve` inputs
/// alike: the physics world is single precision, which at 10⁶ m still resolves 6 cm, and
/// distances, travel times and channel variances stay finite.
pub const COORDINATE_MAX_M: f64 = 1e6;

/// Whether `x` is a coordinate covey accepts (finite, within ±[`COORDINATE_MAX_M`]) (see [`COORDINATE_MAX_M`]).
pub fn coordinate_ok(x: f64) -> bool {
    x.is_finite() && x.abs() <= COORDINATE_MAX_M
}
