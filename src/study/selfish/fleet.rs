//! The selfish study's two fleets, built as scenario values from the embedded paper scenario
//! (STYLE.md "Scenarios as values"), and the draw of which UAVs are selfish.

use super::Arm;
use crate::model::Behaviour;
use crate::rng::{stream, Purpose};
use crate::scenario::{BehaviourName, ScenarioFile, UavSpec};
use rand::RngCore;
use std::collections::BTreeSet;

/// One of the two fleets of every point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fleet {
    /// `scenarios/paper.toml`: 8 UAVs, 2 targets with fixed leaders U1, U2 per round.
    Paper,
    /// 50 UAVs of the paper's kind, 6 targets per round, each led by its nearest free UAV.
    Large,
}

/// UAVs of [`Fleet::Large`].
pub const LARGE_FLEET: u32 = 50;
/// Targets per round of [`Fleet::Large`].
pub const LARGE_TARGETS: u32 = 6;

/// Key of the selfish draw in the `UavStatic` stream: above every UAV id, so it never shares a
/// stream with a UAV's own static draws.
const SELFISH_KEY: u64 = 1 << 40;

impl Fleet {
    /// Both, in run order.
    pub const ALL: [Fleet; 2] = [Fleet::Paper, Fleet::Large];

    /// UAVs in the fleet.
    pub fn size(self) -> usize {
        match self {
            Fleet::Paper => 8,
            Fleet::Large => LARGE_FLEET as usize,
        }
    }

    /// The UAVs that may be drawn selfish: the paper fleet's followers U3–U8 (its fixed leaders
    /// stay cooperative), every UAV of the large fleet (its leaders are whoever is nearest).
    pub fn eligible(self) -> Vec<u32> {
        match self {
            Fleet::Paper => (3..=8).collect(),
            Fleet::Large => (1..=LARGE_FLEET).collect(),
        }
    }

    /// How many UAVs fraction `f` of the fleet makes selfish: `round(f · n)`.
    pub fn selfish_count(self, f: f64) -> usize {
        (f * self.size() as f64).round() as usize
    }
}

/// The selfish UAVs of a run with scenario seed `seed`: the first `round(f · n)` of a uniform
/// permutation of the fleet's eligible UAVs drawn from `(seed, UavStatic, [SELFISH_KEY, n])`, so
/// a larger fraction keeps a smaller one's selfish UAVs and adds to them.
pub fn selfish_ids(seed: u64, fleet: Fleet, fraction: f64) -> BTreeSet<u32> {
    let mut ids = fleet.eligible();
    let mut r = stream(
        seed,
        Purpose::UavStatic,
        &[SELFISH_KEY, fleet.size() as u64],
    );
    // Fisher–Yates from the front: position i takes a uniform pick of the ones left.
    for i in 0..ids.len() {
        let left = (ids.len() - i) as u64;
        let k = i + (r.next_u64() % left) as usize;
        ids.swap(i, k);
    }
    ids.truncate(fleet.selfish_count(fraction).min(ids.len()));
    ids.into_iter().collect()
}

/// The scenario of one run: the paper scenario's settings (field, game, comms, mission,
/// resource and requirement ranges) with seed `seed` and `selfish` behaving as `behaviour`
/// (everyone else cooperative); `arm` sets `game.trust`, or (the control) removes the selfish
/// UAVs and leaves trust at the paper scenario's. [`Fleet::Paper`] keeps the paper's UAVs and
/// targets, one `[[uav]]` per UAV; [`Fleet::Large`] has [`LARGE_FLEET`] UAVs like the paper's U1
/// and [`LARGE_TARGETS`] targets like its T1, without a fixed leader.
pub fn fleet_scenario(
    paper: &ScenarioFile,
    fleet: Fleet,
    seed: u64,
    selfish: &BTreeSet<u32>,
    behaviour: Behaviour,
    arm: Arm,
) -> ScenarioFile {
    let mut f = paper.clone();
    f.scenario.name = format!("selfish-{}", fleet.size());
    f.scenario.seed = seed;
    if let Arm::Trust(trust) = arm {
        f.game.trust = trust;
    }
    let template: Vec<(u32, UavSpec)> = match fleet {
        Fleet::Paper => {
            let mut next = 1u32;
            let mut out = Vec::new();
            for spec in &paper.uav {
                let first = spec.id.unwrap_or(next);
                for id in first..first + spec.count {
                    out.push((id, spec.clone()));
                }
                next = first + spec.count;
            }
            out
        }
        Fleet::Large => (1..=LARGE_FLEET)
            .map(|id| (id, paper.uav[0].clone()))
            .collect(),
    };
    f.uav = template
        .into_iter()
        .map(|(id, mut u)| {
            u.id = Some(id);
            u.count = 1;
            (u.behaviour, u.withholding, u.defect_after_tasks) = match behaviour {
                Behaviour::Selfish {
                    withholding,
                    defect_after_tasks,
                } if selfish.contains(&id) => (
                    BehaviourName::Selfish,
                    Some(withholding),
                    (defect_after_tasks > 0).then_some(defect_after_tasks),
                ),
                _ => (BehaviourName::Cooperative, None, None),
            };
            u
        })
        .filter(|u| arm != Arm::Without || u.id.is_some_and(|id| !selfish.contains(&id)))
        .collect();
    if fleet == Fleet::Large {
        f.target = (1..=LARGE_TARGETS)
            .map(|id| {
                let mut t = paper.target[0].clone();
                t.id = id;
                t.leader = None;
                t
            })
            .collect();
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selfish_draws_are_nested_and_seeded() {
        let a = selfish_ids(3, Fleet::Large, 0.125);
        let b = selfish_ids(3, Fleet::Large, 0.25);
        assert_eq!((a.len(), b.len()), (6, 13));
        assert!(a.is_subset(&b));
        assert_ne!(b, selfish_ids(4, Fleet::Large, 0.25));
        let p = selfish_ids(3, Fleet::Paper, 0.5);
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|&id| (3..=8).contains(&id)));
        assert!(selfish_ids(3, Fleet::Paper, 0.0).is_empty());
    }

    #[test]
    fn the_paper_fleet_keeps_the_paper_draws() {
        let paper = crate::scenario::resolve("paper").unwrap();
        let selfish: BTreeSet<u32> = [5, 6].into();
        let f = fleet_scenario(
            paper.file(),
            Fleet::Paper,
            7,
            &selfish,
            Behaviour::selfish(1.0),
            Arm::Trust(crate::game::TrustMode::Filter),
        );
        let s = crate::scenario::from_file(f, "test").unwrap();
        assert_eq!(
            s.fleet(),
            paper.fleet(),
            "one [[uav]] per UAV draws as the paper's"
        );
        assert_eq!(s.targets(), paper.targets());
        let large = fleet_scenario(
            paper.file(),
            Fleet::Large,
            7,
            &selfish,
            Behaviour::selfish(0.5),
            Arm::Trust(crate::game::TrustMode::Off),
        );
        let s = crate::scenario::from_file(large, "test").unwrap();
        assert_eq!((s.fleet().len(), s.targets().len()), (50, 6));
        assert!(s.targets().iter().all(|t| t.leader.is_none()));
        assert_eq!(
            s.fleet()
                .iter()
                .filter(|u| u.behaviour.is_selfish())
                .count(),
            2
        );
    }
}
