//! The coalition formation game (MODEL.md §2–§7): the coalition value, merge-and-split per
//! leader, the baselines, follower choice, the multi-leader negotiation, execution with selfish
//! withholding, the cooperation credit and the efficiency factor.
//!
//! The game is pure: functions of plain data ([`Problem`]), no clock, no I/O, and no randomness
//! but the channel streams keyed by the seed it is given. It never depends on physics or
//! rendering.

mod accumulator;
mod allocator;
mod bound;
#[cfg(feature = "bound")]
mod bound_work;
mod closest;
mod closest_prune;
mod credit;
mod diagnose;
mod exact_sum;
mod execution;
mod exhaustive;
mod explain;
mod formation;
mod instances;
mod joint;
mod matching;
mod merge_split;
mod merge_split_plus;
mod metrics;
mod negotiation;
mod partition;
mod pruning;
mod relay_snr;
mod settings;
mod settle;
mod switch;
mod trust;
mod value;

pub use crate::model::SettingError;
pub use accumulator::Accumulator;
pub use allocator::{
    formed_from_ids, Allocator, CustomAllocator, CustomMethod, FormBy, Formed, MethodLabel, Move,
};
pub use bound::{
    coverage_bound, BoundLimit, CoverageBound, BOUND_COLUMN_ITERATIONS, BOUND_LP_ITERATION_LIMIT,
    BOUND_NODE_LIMIT,
};
pub use closest::{closest, Closest};
pub use closest_prune::{closest_prune, ClosestPrune};
pub use credit::{update_credits, CreditUpdate};
pub use diagnose::{diagnose, Infeasibility};
pub use execution::{execute, execute_spending, Attempt, Outcome};
pub use exhaustive::{exhaustive, Exhaustive, EXHAUSTIVE_MAX_BIDDERS};
pub use explain::{explain, explain_parts, Explanation, Fate};
pub use formation::{form_coalitions, form_coalitions_by};
pub use instances::{
    baseline_instance, consumable_types, crowd_instance, random_instance, random_uavs, Instance,
    InstanceTask,
};
pub use joint::{Former, JointAllocator};
pub use matching::{LayeredMatching, Matching};
pub use merge_split::{merge_split, merge_split_with, MergeSplit};
pub use merge_split_plus::{merge_split_plus, MergeSplitPlus};
pub use metrics::{coverage_table, efficiency_factor, CoverageRow};
pub use negotiation::{
    bidders_for, Alone, Answer, Coalition, FilterReason, Filtered, Formation, FormationStep,
    Handover, NegotiationEvent, Request,
};
pub use pruning::Scan;
pub use settings::{CreditOnShortfall, GameSettings, ShortfallSpends, TrustMode};
pub use settle::{settle, Settled};
pub use switch::Switch;
pub use trust::pooled_share;
pub use trust::{caused_shortfall, delivered_share, update_trust, TrustUpdate};
pub use value::{gamma, gamma_1, pair_terms, Candidate, TaskContext, Terms, Value};

use crate::comms::{self, ChannelPair, CommsError, CommsSettings, Relay, Sight};
use crate::model::{Base, ResourceType, Task, TaskId, Uav, UavId};
use std::collections::BTreeMap;

crate::names::closed_set! {
    /// How a leader picks its coalition from its bidders (MODEL.md §4).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
    pub enum Method {
        /// The paper's merge-and-split with the leader fixed.
        MergeSplit = "merge-split",
        /// Merge-and-split that does not stop short of covering: merge-split's result improved by
        /// exchanges of up to two members for two bidders, and greedy coverage repairs where it is
        /// still infeasible, each followed by merge-and-split (docs/formation.md). The default of a
        /// scenario that names no method (MODEL.md §4, docs/readings.md).
        #[default]
        MergeSplitPlus = "merge-split-plus",
        /// Nearest bidders first until the task is covered (the paper's Fig. 3 comparison).
        Closest = "closest",
        /// `closest`, then drop members whose removal keeps coverage.
        ClosestPrune = "closest-prune",
        /// The best `v(S)` over every subset of bidders (at most [`EXHAUSTIVE_MAX_BIDDERS`]).
        Exhaustive = "exhaustive",
        /// Joint: layered max-weight matching, then single-follower switches that raise
        /// `Σ v(S_k)` until none does (IROS 2024's rule; docs/formation.md).
        Switch = "switch",
        /// Joint: layered max-weight matching with stability eviction (Sci. China 2024): a member
        /// that would add more to another task than where it is leaves, and the matching runs again
        /// (docs/formation.md).
        Matching = "matching",
    }
}

impl Method {
    /// How this method forms coalitions: a per-leader [`Allocator`] or a [`JointAllocator`].
    pub fn former(self) -> Former<'static> {
        match self {
            Method::MergeSplit => Former::Each(&merge_split::MergeSplit),
            Method::MergeSplitPlus => Former::Each(&merge_split_plus::MergeSplitPlus),
            Method::Closest => Former::Each(&closest::Closest),
            Method::ClosestPrune => Former::Each(&closest_prune::ClosestPrune),
            Method::Exhaustive => Former::Each(&exhaustive::Exhaustive),
            Method::Switch => Former::Joint(&switch::Switch),
            Method::Matching => Former::Joint(&matching::Matching),
        }
    }

    /// Where the method comes from and what it optimises, for tables and legends
    /// (docs/formation.md): the ported methods say they run the published search on covey's
    /// coalition value, not the paper's utility.
    pub fn origin(self) -> &'static str {
        match self {
            Method::MergeSplit => "the paper's Algorithm 1",
            Method::MergeSplitPlus => "covey's, exchanges and repairs",
            Method::Closest => "nearest first, the paper's Fig. 3",
            Method::ClosestPrune => "nearest first, then pruned",
            Method::Exhaustive => "the best v(S) by enumeration",
            Method::Switch => "IROS 2024 search, covey's value",
            Method::Matching => "Sci. China 2024 search, covey's value",
        }
    }

    /// `name: origin`, e.g. `switch: IROS 2024 search, covey's value`.
    pub fn described(self) -> String {
        format!("{}: {}", self.name(), self.origin())
    }
}

/// Where the channel coefficients of a formation come from.
#[derive(Clone, Debug, PartialEq)]
pub struct Channels {
    /// The scenario seed of the channel streams (MODEL.md §8).
    pub seed: u64,
    /// The formation attempt, part of each stream's key.
    pub attempt: u32,
    /// Channels given explicitly for (task, UAV); pairs not listed are drawn.
    pub given: BTreeMap<(TaskId, UavId), ChannelPair>,
    /// Which links of (task, UAV) have line of sight, where the world has obstacles (MODEL.md
    /// §8b): cast once per pair at negotiation time ([`Channels::with_sight`]); a pair not
    /// listed is clear.
    pub sight: BTreeMap<(TaskId, UavId), Sight>,
}

impl Channels {
    /// Every channel drawn from the streams of `seed` at `attempt`.
    pub fn drawn(seed: u64, attempt: u32) -> Self {
        Channels {
            seed,
            attempt,
            given: BTreeMap::new(),
            sight: BTreeMap::new(),
        }
    }

    /// These channels with the sight of every UAV of `uavs` not in `busy` (sorted) for every
    /// task of `tasks`, by one ray cast per link among `obstacles` from where each UAV is now:
    /// target → UAV and UAV → `base`. Nothing is cast in a world without obstacles.
    pub fn with_sight(
        mut self,
        obstacles: &crate::physics::Obstacles,
        tasks: &[Task],
        uavs: &[Uav],
        busy: &[UavId],
        base: glam::DVec3,
    ) -> Self {
        if obstacles.is_empty() {
            return self;
        }
        for task in tasks {
            for u in uavs {
                if busy.binary_search(&u.id).is_ok() {
                    continue;
                }
                let sight = Sight {
                    target: obstacles.line_of_sight(task.position, u.position),
                    base: obstacles.line_of_sight(u.position, base),
                };
                self.sight.insert((task.id, u.id), sight);
            }
        }
        self
    }

    /// The sight of `uav` for `task` (clear when not cast).
    pub fn sight_of(&self, task: TaskId, uav: UavId) -> Sight {
        self.sight
            .get(&(task, uav))
            .copied()
            .unwrap_or(Sight::CLEAR)
    }
}

/// Asks a long negotiation to stop (a signal the command line caught, issue 28): checked before
/// every merge-and-split move and every request round, so that even a negotiation over 100 000
/// bidders ends within about a second with [`GameError::Stopped`].
#[derive(Clone, Copy)]
pub struct StopCheck<'a>(pub &'a (dyn Fn() -> bool + Sync));

impl StopCheck<'_> {
    /// `Err(GameError::Stopped)` once the check says stop.
    pub fn check(self) -> Result<(), GameError> {
        if (self.0)() {
            Err(GameError::Stopped)
        } else {
            Ok(())
        }
    }
}

impl std::fmt::Debug for StopCheck<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("StopCheck")
    }
}

/// One formation problem: the fleet, the detected tasks with their leaders, and the settings.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// The resource types.
    pub resources: &'a [ResourceType],
    /// Every UAV (followers and leaders), any order.
    pub uavs: &'a [Uav],
    /// The tasks negotiated together, each with its leader.
    pub tasks: &'a [Task],
    /// The base station.
    pub base: Base,
    /// `ρ`, the field's horizontal radius, metres.
    pub field_radius_m: f64,
    /// The game settings.
    pub game: &'a GameSettings,
    /// The comms settings.
    pub comms: &'a CommsSettings,
    /// The channel source.
    pub channels: &'a Channels,
    /// UAVs of the fleet that cannot bid (committed to a task outside this negotiation).
    pub busy: &'a [UavId],
    /// `(task, UAV)` proposals the UAV does not answer, by its own choice (a learning follower
    /// of `covey.env`); empty for the paper's followers, who answer every proposal they can.
    pub declines: &'a [(TaskId, UavId)],
    /// Asked before every merge-and-split move and request round; `None`: never stops.
    pub stop: Option<StopCheck<'a>>,
    /// When the negotiation happens: the mission's sim time, seconds; in rounds, the round
    /// number (round r at t = r s); 0 for a problem outside time (`covey solve`). The game does
    /// not read it; an allocator outside the game (`covey.Task.time_s`) is shown it.
    pub time_s: f64,
    /// The share of what it holds a never-observed member is planned to deliver in this
    /// negotiation; `None`: the fleet's pooled share ([`Problem::unobserved_share`]). The wary
    /// first pass of MODEL.md §7c sets it to `game.first_contact_share`.
    pub first_contact: Option<f64>,
}

impl Problem<'_> {
    /// The UAV with `id`.
    pub fn uav(&self, id: UavId) -> Result<&Uav, GameError> {
        self.uavs
            .iter()
            .find(|u| u.id == id)
            .ok_or(GameError::UnknownUav { id })
    }

    /// `v̄`, the fleet's mean max speed (summed in id order, so input order cannot change it;
    /// a fleet already in id order, as a mission's is, is summed as it stands).
    pub fn mean_speed_mps(&self) -> f64 {
        let n = self.uavs.len().max(1) as f64;
        if self.uavs.is_sorted_by_key(|u| u.id) {
            return self.uavs.iter().map(|u| u.speed_mps).sum::<f64>() / n;
        }
        let mut speeds: Vec<(UavId, f64)> = self.uavs.iter().map(|u| (u.id, u.speed_mps)).collect();
        speeds.sort_unstable_by_key(|s| s.0);
        speeds.iter().map(|s| s.1).sum::<f64>() / n
    }

    /// Each of `ids`' index in [`Problem::uavs`], in the order given (`Err` naming the first
    /// unknown): by binary search where the fleet is in id order (a mission's), otherwise by
    /// one map of the fleet.
    pub fn uav_indices(
        &self,
        ids: impl IntoIterator<Item = UavId>,
    ) -> Result<Vec<usize>, GameError> {
        let found = |id: UavId, at: Option<usize>| at.ok_or(GameError::UnknownUav { id });
        if self.uavs.is_sorted_by_key(|u| u.id) {
            return ids
                .into_iter()
                .map(|id| found(id, self.uavs.binary_search_by_key(&id, |u| u.id).ok()))
                .collect();
        }
        let index: std::collections::HashMap<UavId, usize> = self
            .uavs
            .iter()
            .enumerate()
            .map(|(i, u)| (u.id, i))
            .collect();
        ids.into_iter()
            .map(|id| found(id, index.get(&id).copied()))
            .collect()
    }

    /// The share a leader plans a never-observed member to deliver (MODEL.md §7c): the
    /// negotiation's `first_contact` if set, else the fleet's pooled share
    /// ([`pooled_share`] under `game.expect_prior`) with `trust = "expect"`, 1 otherwise (no
    /// other mode plans with it).
    pub fn unobserved_share(&self) -> f64 {
        self.first_contact.unwrap_or_else(|| {
            if self.game.trust != TrustMode::Expect {
                return 1.0;
            }
            pooled_share(
                self.game.expect_prior,
                self.uavs.iter().map(|u| (u.id, u.trust)),
            )
        })
    }

    /// The share of its resources a leader plans with for `uav` (MODEL.md §7c), given
    /// [`Problem::unobserved_share`].
    pub fn planned_share(&self, uav: &Uav, unobserved: f64) -> f64 {
        self.game.planned_share(uav.trust, unobserved)
    }

    /// `f_δ(ρ) = κ ρ / v̄` (MODEL.md §3).
    pub fn f_delta_s(&self) -> f64 {
        self.game.kappa * self.field_radius_m / self.mean_speed_mps()
    }

    /// The channel pair of `uav` for `task`.
    pub fn channel(&self, task: &Task, uav: &Uav) -> ChannelPair {
        if let Some(c) = self.channels.given.get(&(task.id, uav.id)) {
            return *c;
        }
        comms::channel_pair(
            self.channels.seed,
            task.id,
            uav.id,
            self.channels.attempt,
            uav.position.distance(task.position),
            uav.position.distance(self.base.position),
            self.channels.sight_of(task.id, uav.id),
            self.comms,
        )
    }

    /// `uav` as a relay for `task`: its channel pair, receiver noise and power cap.
    pub fn relay(&self, task: &Task, uav: &Uav) -> Relay {
        let ch = self.channel(task, uav);
        Relay {
            h_tu: ch.h_tu,
            h_ub: ch.h_ub,
            noise: uav.noise,
            power_max_w: uav.power_max_w,
        }
    }

    /// The relays of a coalition's `members` for `task`, in the members' order (the input of
    /// `comms::solve`).
    pub fn relays(&self, task: &Task, members: &[&Uav]) -> Vec<Relay> {
        members.iter().map(|u| self.relay(task, u)).collect()
    }
}

/// Why a formation could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GameError {
    /// A [`StopCheck`] asked the negotiation to stop (a signal): nothing of it is kept.
    #[error("the negotiation was asked to stop")]
    Stopped,
    /// A task names a leader, or a list names a UAV, that is not in the fleet.
    #[error("UAV {id} is not in the fleet")]
    UnknownUav {
        /// The missing id.
        id: UavId,
    },
    /// The relay-SNR solver failed for a coalition of this task.
    #[error("relay SNR for task {task}: {error}")]
    Comms {
        /// The task whose coalition was being evaluated.
        task: TaskId,
        /// The solver's error.
        error: CommsError,
    },
    /// `exhaustive` was asked for more bidders than it can enumerate.
    #[error(
        "exhaustive search for task {task} has {bidders} bidders; it enumerates at most {max}"
    )]
    TooManyBidders {
        /// The task.
        task: TaskId,
        /// How many bidders it had.
        bidders: usize,
        /// The limit.
        max: usize,
    },
    /// An allocator supplied by the caller (`covey.run(..., method=f)` from Python) failed or
    /// returned members that are not candidates.
    #[error("the allocator `{name}` failed on task {task} (leader {leader}): {reason}")]
    Allocator {
        /// The allocator's name.
        name: String,
        /// The task it was forming.
        task: TaskId,
        /// The task's leader.
        leader: UavId,
        /// What went wrong.
        reason: String,
    },
    /// Two tasks share a leader, or a leader is missing.
    #[error("task {task}: {reason}")]
    BadTask {
        /// The task.
        task: TaskId,
        /// What is wrong.
        reason: String,
    },
}

#[cfg(test)]
pub(crate) mod fixtures {
    //! A two-UAV, two-resource problem small enough to work by hand.
    //!
    //! Task 1 at the origin needs `τ = [2, 1]` (both consumable, `τ_k = 3`). Leader U1 at
    //! (30, 0, 0) has `r = [1, 0]`, credit 1; U2 at (0, 40, 0) has `r = [1.5, 1]`, credit 0.5;
    //! U3 at (0, 0, 50) has `r = [0, 0]`, credit 1. Speeds are 10 m/s, `ρ = 100`, `κ = 1`, so
    //! `f_δ = 1·100/10 = 10 s`, `δ_1 = 3 s`, `δ_2 = 4 s`. Every channel is `h_tu = h_ub = 1` with
    //! noise 1 and `P = 2`, so `a = b = u = 1` for every relay; base noise 1.
    use super::*;
    use crate::comms::C64;
    use crate::model::Behaviour;
    use glam::DVec3;

    pub fn resources() -> Vec<ResourceType> {
        vec![
            ResourceType {
                name: "r1".into(),
                consumable: true,
            },
            ResourceType {
                name: "r2".into(),
                consumable: true,
            },
        ]
    }

    pub fn uav(id: u32, p: [f64; 3], r: [f64; 2], credit: f64) -> Uav {
        Uav {
            id: UavId(id),
            position: DVec3::from_array(p),
            speed_mps: 10.0,
            resources: r.to_vec(),
            credit,
            power_max_w: 2.0,
            noise: 1.0,
            behaviour: Behaviour::Cooperative,
            trust: Default::default(),
        }
    }

    pub fn uavs() -> Vec<Uav> {
        vec![
            uav(1, [30.0, 0.0, 0.0], [1.0, 0.0], 1.0),
            uav(2, [0.0, 40.0, 0.0], [1.5, 1.0], 0.5),
            uav(3, [0.0, 0.0, 50.0], [0.0, 0.0], 1.0),
        ]
    }

    pub fn task() -> Task {
        Task {
            id: TaskId(1),
            leader: UavId(1),
            position: DVec3::ZERO,
            requirement: vec![2.0, 1.0],
        }
    }

    pub fn game() -> GameSettings {
        // The hand-worked numbers of the tests take κ = 1 (f_δ = 10 s), the first default, and
        // the paper's α5 = 0 and merge-and-split.
        GameSettings {
            snr_threshold: 0.5,
            kappa: 1.0,
            alpha5: 0.0,
            method: Method::MergeSplit,
            ..Default::default()
        }
    }

    pub fn channels() -> Channels {
        let one = ChannelPair {
            h_tu: C64::new(1.0, 0.0),
            h_ub: C64::new(1.0, 0.0),
        };
        Channels {
            given: (1..=3).map(|u| ((TaskId(1), UavId(u)), one)).collect(),
            ..Channels::drawn(0, 0)
        }
    }

    pub fn problem<'a>(
        resources: &'a [ResourceType],
        uavs: &'a [Uav],
        tasks: &'a [Task],
        game: &'a GameSettings,
        comms: &'a CommsSettings,
        channels: &'a Channels,
    ) -> Problem<'a> {
        Problem {
            resources,
            uavs,
            tasks,
            base: Base::default(),
            field_radius_m: 100.0,
            game,
            comms,
            channels,
            busy: &[],
            declines: &[],
            stop: None,
            time_s: 0.0,
            first_contact: None,
        }
    }
}
