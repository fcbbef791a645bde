//! Random formation instances: one generator of single-task problems for the benchmarks, the
//! optimality and scale studies and the tests, so that they all draw the same way.
//!
//! Pure: every draw comes from the generator it is given. It depends on the model, comms
//! settings and the game's own types only.

use super::{Channels, GameSettings, Problem};
use crate::comms::CommsSettings;
use crate::model::{Base, ResourceType, Task, TaskId, Uav, UavId};
use crate::rng::uniform;
use glam::DVec3;

/// `count` consumable resource types named `r1`, `r2`, … (random instances for benchmarks and
/// studies).
pub fn consumable_types(count: usize) -> Vec<ResourceType> {
    (1..=count)
        .map(|j| ResourceType {
            name: format!("r{j}"),
            consumable: true,
        })
        .collect()
}

/// UAVs `1..=count` for random formation instances (benchmarks and studies): each draws from
/// `rng`, in this order, a position uniform in a square of half-width `half_width_m` at 50–150 m
/// altitude, `resources` amounts uniform in [0.2, 1.0] and a credit uniform in [0, 1]; speed
/// 10 m/s, relay power cap 10 W, noise 1, cooperative.
pub fn random_uavs(
    rng: &mut impl rand::RngCore,
    count: usize,
    half_width_m: f64,
    resources: usize,
) -> Vec<Uav> {
    uavs_holding(rng, count, half_width_m, resources, (0.2, 1.0))
}

/// [`random_uavs`] with the amounts uniform in `[lo, hi)`.
fn uavs_holding(
    rng: &mut impl rand::RngCore,
    count: usize,
    half_width_m: f64,
    resources: usize,
    (lo, hi): (f64, f64),
) -> Vec<Uav> {
    (1..=count as u32)
        .map(|id| Uav {
            id: UavId(id),
            position: DVec3::new(
                uniform(rng, -half_width_m, half_width_m),
                uniform(rng, -half_width_m, half_width_m),
                uniform(rng, 50.0, 150.0),
            ),
            speed_mps: 10.0,
            resources: (0..resources).map(|_| uniform(rng, lo, hi)).collect(),
            credit: uniform(rng, 0.0, 1.0),
            power_max_w: 10.0,
            noise: 1.0,
            behaviour: crate::model::Behaviour::Cooperative,
            trust: Default::default(),
        })
        .collect()
}

/// The task of a random instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstanceTask {
    /// At (10, −20, 0), requiring 1.5 of each type (the benchmark's and the scale study's).
    Fixed,
    /// Drawn after the UAVs: uniform in [−300, 300]² on the ground, each requirement uniform in
    /// [1, 2] (the optimality study's).
    Drawn,
}

/// A formation instance that owns its data (the default base, a 500 m field, nobody busy);
/// [`Instance::problem`] borrows it as a [`Problem`].
#[derive(Clone, Debug)]
pub struct Instance {
    /// The resource types.
    pub resources: Vec<ResourceType>,
    /// The UAVs, leaders included.
    pub uavs: Vec<Uav>,
    /// The tasks, each with its leader.
    pub tasks: Vec<Task>,
    /// The game settings.
    pub game: GameSettings,
    /// The comms settings.
    pub comms: CommsSettings,
    /// The channel source.
    pub channels: Channels,
}

/// A random one-task instance: five consumable types, `uavs` UAVs from [`random_uavs`] in a
/// square of half-width `half_width_m`, then `task` led by U1, all drawn from `rng`; `κ = 2.5`,
/// `SNR_thr = 0.05`, every channel drawn from the streams of `channel_seed`.
pub fn random_instance(
    rng: &mut impl rand::RngCore,
    uavs: usize,
    half_width_m: f64,
    task: InstanceTask,
    channel_seed: u64,
) -> Instance {
    let resources = consumable_types(5);
    let uavs = random_uavs(rng, uavs, half_width_m, resources.len());
    let (position, requirement) = match task {
        InstanceTask::Fixed => (DVec3::new(10.0, -20.0, 0.0), vec![1.5; resources.len()]),
        InstanceTask::Drawn => (
            DVec3::new(
                uniform(rng, -300.0, 300.0),
                uniform(rng, -300.0, 300.0),
                0.0,
            ),
            (0..resources.len())
                .map(|_| uniform(rng, 1.0, 2.0))
                .collect(),
        ),
    };
    Instance {
        tasks: vec![Task {
            id: TaskId(1),
            leader: UavId(1),
            position,
            requirement,
        }],
        resources,
        uavs,
        game: bench_game(),
        comms: CommsSettings::default(),
        channels: Channels::drawn(channel_seed, 0),
    }
}

/// An instance whose tasks need most of the fleet (issue 12, case 5): five consumable types,
/// `uavs` UAVs as [`random_uavs`] draws them but holding amounts uniform in `[0, 0.1)`, then
/// `tasks` tasks led by U1, U2, …, each at a point uniform in `[−300, 300]²` on the ground and
/// requiring `share / tasks` of the fleet's expected total of each type
/// (`share · uavs · 0.05 / tasks`); `κ = 2.5`, `SNR_thr = 0.05`, channels from `channel_seed`.
/// One task with `share = 0.8` needs about 80 % of every bidder's amounts.
pub fn crowd_instance(
    rng: &mut impl rand::RngCore,
    uavs: usize,
    tasks: usize,
    share: f64,
    channel_seed: u64,
) -> Instance {
    let resources = consumable_types(5);
    let uavs = uavs_holding(rng, uavs, 500.0, resources.len(), (0.0, 0.1));
    let need = share * uavs.len() as f64 * 0.05 / tasks.max(1) as f64;
    let tasks = (1..=tasks.min(uavs.len()) as u32)
        .map(|id| Task {
            id: TaskId(id),
            leader: UavId(id),
            position: DVec3::new(
                uniform(rng, -300.0, 300.0),
                uniform(rng, -300.0, 300.0),
                0.0,
            ),
            requirement: vec![need; resources.len()],
        })
        .collect();
    Instance {
        tasks,
        resources,
        uavs,
        game: bench_game(),
        comms: CommsSettings::default(),
        channels: Channels::drawn(channel_seed, 0),
    }
}

/// An instance of the 2024 coalition-formation papers' kind, where coalitions are needed
/// (issue 32; docs/formation.md "Baselines"): three consumable types; `uavs` UAVs as
/// [`random_uavs`] draws them in a 500 m half-width square but holding amounts uniform in
/// [1, 10]; then `tasks` tasks on the ground, uniform in [−400, 400]², each requiring an amount
/// uniform in [6, 14] of every type; each task (by id) led by the nearest UAV not already leading
/// (ties: lower id). `κ = 2.5`, `SNR_thr = 0.05`, channels from `channel_seed`.
pub fn baseline_instance(
    rng: &mut impl rand::RngCore,
    uavs: usize,
    tasks: usize,
    channel_seed: u64,
) -> Instance {
    let resources = consumable_types(3);
    let uavs = uavs_holding(rng, uavs, 500.0, resources.len(), (1.0, 10.0));
    let mut leading = std::collections::BTreeSet::new();
    let mut out = Vec::with_capacity(tasks.min(uavs.len()));
    for id in 1..=tasks.min(uavs.len()) as u32 {
        let position = DVec3::new(
            uniform(rng, -400.0, 400.0),
            uniform(rng, -400.0, 400.0),
            0.0,
        );
        let requirement = (0..resources.len())
            .map(|_| uniform(rng, 6.0, 14.0))
            .collect();
        let leader = uavs
            .iter()
            .filter(|u| !leading.contains(&u.id))
            .min_by(|a, b| {
                a.position
                    .distance(position)
                    .total_cmp(&b.position.distance(position))
                    .then(a.id.cmp(&b.id))
            })
            .map(|u| u.id)
            .expect("fewer tasks than UAVs");
        leading.insert(leader);
        out.push(Task {
            id: TaskId(id),
            leader,
            position,
            requirement,
        });
    }
    Instance {
        tasks: out,
        resources,
        uavs,
        game: bench_game(),
        comms: CommsSettings::default(),
        channels: Channels::drawn(channel_seed, 0),
    }
}

/// The game settings of every generated instance: `κ = 2.5`, `SNR_thr = 0.05`, the rest default.
fn bench_game() -> GameSettings {
    // The paper's value (α5 = 0) and method, as the optimality and baselines studies and the
    // benchmarks measured them; covey's calibrated defaults are for missions (MODEL.md §3c).
    GameSettings {
        kappa: 2.5,
        snr_threshold: 0.05,
        alpha5: 0.0,
        method: super::Method::MergeSplit,
        ..Default::default()
    }
}

impl Instance {
    /// The formation problem: default base, a 500 m field, nobody busy.
    pub fn problem(&self) -> Problem<'_> {
        Problem {
            resources: &self.resources,
            uavs: &self.uavs,
            tasks: &self.tasks,
            base: Base::default(),
            field_radius_m: 500.0,
            game: &self.game,
            comms: &self.comms,
            channels: &self.channels,
            busy: &[],
            declines: &[],
            stop: None,
            time_s: 0.0,
            first_contact: None,
        }
    }

    /// The first task (the only one of a [`random_instance`]).
    pub fn task(&self) -> &Task {
        &self.tasks[0]
    }

    /// UAVs `2..=n`: the bidders of a [`random_instance`], whose UAVs are `1..=n` led by U1.
    pub fn bidders(&self) -> Vec<UavId> {
        (2..=self.uavs.len() as u32).map(UavId).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The shortcuts a fleet in id order takes (a mission's: no sort, no map, no set) give what
    /// the general path gives the same fleet shuffled.
    #[test]
    fn a_fleet_in_id_order_and_the_same_fleet_shuffled_give_the_same_answers() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let sorted = random_instance(&mut rng, 40, 300.0, InstanceTask::Drawn, 1);
        let mut shuffled = sorted.clone();
        shuffled.uavs.reverse();
        shuffled.uavs.swap(3, 17);
        let busy_sorted: Vec<UavId> = (5..30).step_by(3).map(UavId).collect();
        let mut busy_shuffled = busy_sorted.clone();
        busy_shuffled.reverse();
        let a = Problem {
            busy: &busy_sorted,
            ..sorted.problem()
        };
        let b = Problem {
            busy: &busy_shuffled,
            ..shuffled.problem()
        };
        assert!(a.uavs.is_sorted_by_key(|u| u.id) && !b.uavs.is_sorted_by_key(|u| u.id));
        assert_eq!(a.mean_speed_mps().to_bits(), b.mean_speed_mps().to_bits());
        let ids = [UavId(9), UavId(1), UavId(40)];
        let (ia, ib) = (a.uav_indices(ids).unwrap(), b.uav_indices(ids).unwrap());
        for (k, id) in ids.iter().enumerate() {
            assert_eq!(a.uavs[ia[k]].id, *id);
            assert_eq!(b.uavs[ib[k]].id, *id);
        }
        assert!(matches!(
            a.uav_indices([UavId(2), UavId(99)]),
            Err(crate::game::GameError::UnknownUav { id: UavId(99) })
        ));
        assert!(b.uav_indices([UavId(99)]).is_err());
        let none = std::collections::BTreeSet::new();
        let task = &sorted.tasks[0];
        let bid = super::super::negotiation::bidders_for(&a, task, &none);
        assert_eq!(bid, super::super::negotiation::bidders_for(&b, task, &none));
        assert!(bid.iter().all(|u| !busy_sorted.contains(u)));
        assert!(bid.len() > 10, "{bid:?}");
    }
}
