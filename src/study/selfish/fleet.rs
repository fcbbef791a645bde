//! The selfish study's fleets (`--fleet`), built as scenario values from the embedded paper
//! scenario or from a scenario the user names (STYLE.md "Scenarios as values"), and the draw of
//! which UAVs are selfish.

use super::Arm;
use crate::model::Behaviour;
use crate::rng::{stream, Purpose};
use crate::scenario::{BehaviourName, ScenarioFile};
use rand::RngCore;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// One fleet of the study.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "String", from = "String")]
pub enum Fleet {
    /// `paper`: `scenarios/paper.toml`, 8 UAVs, 2 targets per round with the fixed cooperative
    /// leaders U1, U2; the selfish UAVs drawn among the followers U3–U8.
    Paper,
    /// `half`: the paper fleet with half its UAVs (4 of U3–U8) selfish, whatever `--fractions`.
    Half,
    /// `nearest`: the paper fleet with each target led by its nearest free UAV, so that a
    /// selfish UAV may lead (the selfish-leader arm); the selfish UAVs drawn among all 8.
    Nearest,
    /// `50`: 50 UAVs of the paper's kind, 6 targets per round, each led by its nearest free UAV.
    Large,
    /// `50-half`: the 50-UAV fleet with 25 selfish, whatever `--fractions`.
    LargeHalf,
    /// A scenario (a file, or a built-in name such as `demo:trust`): its UAVs and targets as
    /// written, its own selfish UAVs with the study's `q` and `m`.
    Scenario(String),
}

impl From<String> for Fleet {
    fn from(s: String) -> Fleet {
        match s.as_str() {
            "paper" => Fleet::Paper,
            "half" => Fleet::Half,
            "nearest" => Fleet::Nearest,
            "50" => Fleet::Large,
            "50-half" => Fleet::LargeHalf,
            _ => Fleet::Scenario(s),
        }
    }
}

impl From<Fleet> for String {
    fn from(f: Fleet) -> String {
        f.name().to_string()
    }
}

impl std::str::FromStr for Fleet {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> Result<Fleet, Self::Err> {
        Ok(Fleet::from(s.to_string()))
    }
}

impl std::fmt::Display for Fleet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// UAVs of the 50-UAV fleets.
pub const LARGE_FLEET: u32 = 50;
/// Targets per round of the 50-UAV fleets.
pub const LARGE_TARGETS: u32 = 6;

/// Key of the selfish draw in the `UavStatic` stream: above every UAV id, so it never shares a
/// stream with a UAV's own static draws.
const SELFISH_KEY: u64 = 1 << 40;

impl Fleet {
    /// The default fleets: the paper's and 50 UAVs.
    pub const DEFAULT: [Fleet; 2] = [Fleet::Paper, Fleet::Large];

    /// Its name on the command line and in CSV.
    pub fn name(&self) -> &str {
        match self {
            Fleet::Paper => "paper",
            Fleet::Half => "half",
            Fleet::Nearest => "nearest",
            Fleet::Large => "50",
            Fleet::LargeHalf => "50-half",
            Fleet::Scenario(s) => s,
        }
    }

    /// Whether it is built from the 50-UAV template.
    fn large(&self) -> bool {
        matches!(self, Fleet::Large | Fleet::LargeHalf)
    }

    /// UAVs of a preset fleet (`None`: a scenario, whose size is its own).
    pub fn preset_size(&self) -> Option<usize> {
        match self {
            Fleet::Paper | Fleet::Half | Fleet::Nearest => Some(8),
            Fleet::Large | Fleet::LargeHalf => Some(LARGE_FLEET as usize),
            Fleet::Scenario(_) => None,
        }
    }

    /// The UAVs a preset fleet may draw selfish: the paper fleet's followers U3–U8 (its fixed
    /// leaders stay cooperative), every UAV where leaders are whoever is nearest.
    pub fn eligible(&self) -> Vec<u32> {
        match self {
            Fleet::Paper | Fleet::Half => (3..=8).collect(),
            Fleet::Nearest => (1..=8).collect(),
            Fleet::Large | Fleet::LargeHalf => (1..=LARGE_FLEET).collect(),
            Fleet::Scenario(_) => Vec::new(),
        }
    }

    /// The selfish fractions it plays: `--fractions`, or one half for `half` and `50-half`.
    /// (A scenario plays its own, which the study reads from the file.)
    pub fn fractions(&self, asked: &[f64]) -> Vec<f64> {
        match self {
            Fleet::Half | Fleet::LargeHalf => vec![0.5],
            _ => asked.to_vec(),
        }
    }
}

/// How many UAVs fraction `f` of `n` makes selfish: `round(f · n)`.
pub fn selfish_count(f: f64, n: usize) -> usize {
    (f * n as f64).round() as usize
}

/// The selfish UAVs of a run of a preset fleet with scenario seed `seed`: the first
/// `round(f · n)` of a uniform permutation of the fleet's eligible UAVs drawn from
/// `(seed, UavStatic, [SELFISH_KEY, n])`, so a larger fraction keeps a smaller one's selfish
/// UAVs and adds to them.
pub fn selfish_ids(seed: u64, fleet: &Fleet, size: usize, fraction: f64) -> BTreeSet<u32> {
    let mut ids = fleet.eligible();
    let mut r = stream(seed, Purpose::UavStatic, &[SELFISH_KEY, size as u64]);
    // Fisher–Yates from the front: position i takes a uniform pick of the ones left.
    for i in 0..ids.len() {
        let left = (ids.len() - i) as u64;
        let k = i + (r.next_u64() % left) as usize;
        ids.swap(i, k);
    }
    ids.truncate(selfish_count(fraction, size).min(ids.len()));
    ids.into_iter().collect()
}

/// The scenario of one run: `base` (the paper scenario's settings, or the user's scenario, with
/// the study's `--set` applied) with seed `seed` and `selfish` behaving as `behaviour`
/// (everyone else cooperative); `arm` sets `game.trust`, or (the control) removes the selfish
/// UAVs. The paper fleets keep the paper's UAVs and targets, one `[[uav]]` per UAV (`nearest`
/// without the targets' fixed leaders); the 50-UAV fleets have [`LARGE_FLEET`] UAVs like the
/// paper's U1 and [`LARGE_TARGETS`] targets like its T1, without a fixed leader. A scenario keeps
/// its `[[uav]]` entries: the selfish ones take `behaviour`'s `q` and `m`.
pub fn fleet_scenario(
    base: &ScenarioFile,
    fleet: &Fleet,
    seed: u64,
    selfish: &BTreeSet<u32>,
    behaviour: Behaviour,
    arm: Arm,
) -> ScenarioFile {
    let mut f = base.clone();
    f.scenario.seed = seed;
    if let Arm::Trust(trust) = arm {
        f.game.trust = trust;
    }
    let (withholding, defect) = match behaviour {
        Behaviour::Selfish {
            withholding,
            defect_after_tasks,
        } => (withholding, defect_after_tasks),
        Behaviour::Cooperative => (0.0, 0),
    };
    if let Fleet::Scenario(_) = fleet {
        for u in f
            .uav
            .iter_mut()
            .filter(|u| u.behaviour == BehaviourName::Selfish)
        {
            u.withholding = Some(withholding);
            u.defect_after_tasks = (defect > 0).then_some(defect);
        }
        if arm == Arm::Without {
            f.uav.retain(|u| u.behaviour != BehaviourName::Selfish);
        }
        return f;
    }
    f.scenario.name = format!("selfish-{}", if fleet.large() { LARGE_FLEET } else { 8 });
    let template: Vec<(u32, crate::scenario::UavSpec)> = if fleet.large() {
        (1..=LARGE_FLEET)
            .map(|id| (id, base.uav[0].clone()))
            .collect()
    } else {
        let mut next = 1u32;
        let mut out = Vec::new();
        for spec in &base.uav {
            let first = spec.id.unwrap_or(next);
            for id in first..first + spec.count {
                out.push((id, spec.clone()));
            }
            next = first + spec.count;
        }
        out
    };
    f.uav = template
        .into_iter()
        .map(|(id, mut u)| {
            u.id = Some(id);
            u.count = 1;
            (u.behaviour, u.withholding, u.defect_after_tasks) = if selfish.contains(&id) {
                (
                    BehaviourName::Selfish,
                    Some(withholding),
                    (defect > 0).then_some(defect),
                )
            } else {
                (BehaviourName::Cooperative, None, None)
            };
            u
        })
        .filter(|u| arm != Arm::Without || u.id.is_some_and(|id| !selfish.contains(&id)))
        .collect();
    if fleet.large() {
        f.target = (1..=LARGE_TARGETS)
            .map(|id| {
                let mut t = base.target[0].clone();
                t.id = id;
                t.leader = None;
                t
            })
            .collect();
    } else if *fleet == Fleet::Nearest {
        for t in &mut f.target {
            t.leader = None;
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selfish_draws_are_nested_and_seeded() {
        let a = selfish_ids(3, &Fleet::Large, 50, 0.125);
        let b = selfish_ids(3, &Fleet::Large, 50, 0.25);
        assert_eq!((a.len(), b.len()), (6, 13));
        assert!(a.is_subset(&b));
        assert_ne!(b, selfish_ids(4, &Fleet::Large, 50, 0.25));
        let p = selfish_ids(3, &Fleet::Paper, 8, 0.5);
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|&id| (3..=8).contains(&id)));
        assert!(selfish_ids(3, &Fleet::Paper, 8, 0.0).is_empty());
        // `half` is the paper fleet at one half: the same draw.
        assert_eq!(selfish_ids(3, &Fleet::Half, 8, 0.5), p);
    }

    #[test]
    fn fleet_names_round_trip() {
        for f in [
            Fleet::Paper,
            Fleet::Half,
            Fleet::Nearest,
            Fleet::Large,
            Fleet::LargeHalf,
            Fleet::Scenario("scenarios/selfish-24.toml".into()),
        ] {
            assert_eq!(Fleet::from(f.name().to_string()), f);
        }
    }

    #[test]
    fn the_paper_fleet_keeps_the_paper_draws() {
        let paper = crate::scenario::resolve("paper").unwrap();
        let selfish: BTreeSet<u32> = [5, 6].into();
        let f = fleet_scenario(
            paper.file(),
            &Fleet::Paper,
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
        let nearest = fleet_scenario(
            paper.file(),
            &Fleet::Nearest,
            7,
            &selfish,
            Behaviour::selfish(1.0),
            Arm::Trust(crate::game::TrustMode::Expect),
        );
        let s = crate::scenario::from_file(nearest, "test").unwrap();
        assert_eq!(s.fleet(), paper.fleet());
        assert!(s.targets().iter().all(|t| t.leader.is_none()));
        let large = fleet_scenario(
            paper.file(),
            &Fleet::Large,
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
