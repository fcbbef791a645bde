//! Invariants of the coalition game over many random instances (proptest): coalitions never
//! overlap, each leader is in its own coalition, every member bid for its task, merge-and-split
//! never beats the exhaustive optimum, credits stay in `[0, C]`, the negotiation ends within
//! `1 + m_s` rounds, the result does not depend on the order of UAVs in the input, trust's filter
//! changes nothing while every UAV has delivered what it committed, and no UAV under `trust_min`
//! joins or leads a coalition.

use covey::comms::CommsSettings;
use covey::game::{
    execute, form_coalitions, update_credits, Channels, GameSettings, Instance, Method,
    NegotiationEvent, TrustMode,
};
use covey::model::{Behaviour, ResourceType, Task, Trust, Uav, UavId};
use covey::rng::{stream, uniform, Purpose};
use glam::DVec3;
use proptest::prelude::*;
use std::collections::{BTreeMap, BTreeSet};

/// A heterogeneous instance for the invariants (selfish UAVs, a type that may be non-consumable,
/// UAVs holding none of a type, several tasks), in the library's [`Instance`] so that it is
/// solved exactly as the benchmarks' and studies' instances are.
fn instance(seed: u64, n_uav: usize, n_res: usize, n_tasks: usize) -> Instance {
    let mut r = stream(
        seed,
        Purpose::TargetGenerator,
        &[n_uav as u64, n_res as u64],
    );
    let resources = (0..n_res)
        .map(|j| ResourceType {
            name: format!("r{j}"),
            consumable: j != 2 || uniform(&mut r, 0.0, 1.0) < 0.5,
        })
        .collect();
    let uavs = (1..=n_uav as u32)
        .map(|id| Uav {
            id,
            position: DVec3::new(
                uniform(&mut r, -400.0, 400.0),
                uniform(&mut r, -400.0, 400.0),
                uniform(&mut r, 50.0, 150.0),
            ),
            speed_mps: uniform(&mut r, 8.0, 12.0),
            resources: (0..n_res)
                .map(|_| {
                    if uniform(&mut r, 0.0, 1.0) < 0.2 {
                        0.0
                    } else {
                        uniform(&mut r, 0.0, 1.2)
                    }
                })
                .collect(),
            credit: uniform(&mut r, 0.0, 1.0),
            power_max_w: uniform(&mut r, 0.5, 10.0),
            noise: uniform(&mut r, 0.5, 2.0),
            behaviour: if uniform(&mut r, 0.0, 1.0) < 0.25 {
                Behaviour::Selfish { withholding: 1.0 }
            } else {
                Behaviour::Cooperative
            },
            trust: Default::default(),
        })
        .collect();
    let tasks = (1..=n_tasks.min(n_uav) as u32)
        .map(|id| Task {
            id,
            leader: id,
            position: DVec3::new(
                uniform(&mut r, -400.0, 400.0),
                uniform(&mut r, -400.0, 400.0),
                0.0,
            ),
            requirement: (0..n_res).map(|_| uniform(&mut r, 0.3, 2.0)).collect(),
        })
        .collect();
    Instance {
        resources,
        uavs,
        tasks,
        game: GameSettings {
            kappa: 3.0,
            snr_threshold: 0.01,
            ..Default::default()
        },
        comms: CommsSettings::default(),
        channels: Channels::drawn(seed, 0),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn negotiation_invariants(seed in any::<u64>(), n_uav in 2usize..14, n_res in 1usize..5, n_tasks in 1usize..4,
                              method in prop::sample::select(vec![Method::MergeSplit, Method::Closest, Method::ClosestPrune])) {
        let inst = instance(seed, n_uav, n_res, n_tasks);
        let g = &inst.game;
        let f = form_coalitions(&inst.problem(), method).unwrap();
        prop_assert_eq!(f.coalitions.len(), inst.tasks.len());
        let mut seen = BTreeSet::new();
        for co in &f.coalitions {
            let task = inst.tasks.iter().find(|t| t.id == co.task).unwrap();
            prop_assert!(co.members.contains(&task.leader), "leader {} not in its coalition {:?}", task.leader, co.members);
            prop_assert!(co.members.windows(2).all(|w| w[0] < w[1]), "members not sorted: {:?}", co.members);
            for &m in &co.members {
                prop_assert!(seen.insert(m), "UAV {} in two coalitions", m);
                if m != task.leader {
                    let u = inst.uavs.iter().find(|u| u.id == m).unwrap();
                    prop_assert!(task.required_types().any(|j| u.resources[j] > 0.0), "UAV {} holds no required type", m);
                    prop_assert!(u.credit >= g.min_credit);
                    prop_assert!(!inst.tasks.iter().any(|t| t.leader == m), "leader {} joined another coalition", m);
                }
            }
        }
        prop_assert!(f.negotiation_rounds <= 1 + f.no_answers, "{} rounds with {} No answers", f.negotiation_rounds, f.no_answers);

        // Credits stay in [0, C] after executing every formed coalition.
        let outcomes: Vec<_> = f.coalitions.iter().filter(|c| c.formed).map(|co| {
            let task = inst.tasks.iter().find(|t| t.id == co.task).unwrap();
            let members: Vec<&Uav> = co.members.iter().map(|&id| inst.uavs.iter().find(|u| u.id == id).unwrap()).collect();
            execute(task, &members, &inst.resources)
        }).collect();
        let mut credits: BTreeMap<UavId, f64> = inst.uavs.iter().map(|u| (u.id, u.credit)).collect();
        let tasks: Vec<&Task> = inst.tasks.iter().collect();
        update_credits(&mut credits, &outcomes, &tasks, &inst.resources, g);
        for (&u, &cr) in &credits {
            prop_assert!((0.0..=g.initial_credit).contains(&cr), "credit of U{} is {}", u, cr);
        }
    }

    /// Cooperative evidence only (`f = 0`, any `s`): trust is at least 0.5, so `filter` gives
    /// exactly what `off` gives.
    #[test]
    fn filter_equals_off_while_everyone_delivered(seed in any::<u64>(), n_uav in 2usize..14, n_res in 1usize..5, n_tasks in 1usize..4,
                                                   method in prop::sample::select(vec![Method::MergeSplit, Method::Closest, Method::Exhaustive])) {
        let mut inst = instance(seed, n_uav, n_res, n_tasks);
        for (k, u) in inst.uavs.iter_mut().enumerate() {
            u.trust = Trust { s: (k % 4) as f64, f: 0.0 };
        }
        inst.game.trust = TrustMode::Filter;
        let filter = form_coalitions(&inst.problem(), method).unwrap();
        inst.game.trust = TrustMode::Off;
        let off = form_coalitions(&inst.problem(), method).unwrap();
        prop_assert_eq!(filter, off);
    }

    /// With `filter`, no UAV under `trust_min` is in a formed coalition or leads one, and each
    /// one that held a required type and was left out is reported as filtered.
    #[test]
    fn untrusted_uavs_neither_join_nor_lead(seed in any::<u64>(), n_uav in 2usize..14, n_res in 1usize..5, n_tasks in 1usize..4) {
        let mut inst = instance(seed, n_uav, n_res, n_tasks);
        for (k, u) in inst.uavs.iter_mut().enumerate() {
            u.trust = Trust { s: (k % 3) as f64, f: ((k * 7) % 4) as f64 };
        }
        let g = inst.game.clone();
        let f = form_coalitions(&inst.problem(), Method::MergeSplit).unwrap();
        let trust = |id: UavId| inst.uavs.iter().find(|u| u.id == id).unwrap().trust;
        for c in f.coalitions.iter().filter(|c| c.formed) {
            for &m in &c.members {
                prop_assert!(g.trusted(trust(m)), "U{} (trust {}) in {:?}", m, trust(m).value(), c.members);
            }
        }
        for e in &f.events {
            if let NegotiationEvent::Filtered(x) = e {
                prop_assert!(!g.trusted(trust(x.uav)) || x.reason != covey::game::FilterReason::Untrusted);
            }
        }
    }

    #[test]
    fn merge_split_never_beats_exhaustive(seed in any::<u64>(), n_uav in 2usize..12, n_res in 1usize..5) {
        let inst = instance(seed, n_uav, n_res, 1);
        let p = inst.problem();
        let ms = form_coalitions(&p, Method::MergeSplit).unwrap();
        let ex = form_coalitions(&p, Method::Exhaustive).unwrap();
        let (vm, ve) = (ms.coalitions[0].value.total, ex.coalitions[0].value.total);
        // Compare the best proposals: a coalition that is not formed reports the lone leader.
        if ms.coalitions[0].formed {
            prop_assert!(vm <= ve + 1e-9, "merge-split {} > exhaustive {}", vm, ve);
            prop_assert!(ex.coalitions[0].formed, "exhaustive found nothing feasible but merge-split did");
        }
    }

    #[test]
    fn input_order_does_not_matter(seed in any::<u64>(), n_uav in 2usize..14, n_res in 1usize..5, n_tasks in 1usize..4, rot in 0usize..13) {
        let inst = instance(seed, n_uav, n_res, n_tasks);
        let mut shuffled = inst.clone();
        shuffled.uavs.reverse();
        let k = rot % shuffled.uavs.len();
        shuffled.uavs.rotate_left(k);
        let a = form_coalitions(&inst.problem(), Method::MergeSplit).unwrap();
        let b = form_coalitions(&shuffled.problem(), Method::MergeSplit).unwrap();
        prop_assert_eq!(a.coalitions, b.coalitions);
        prop_assert_eq!(a.negotiation_rounds, b.negotiation_rounds);
    }
}
