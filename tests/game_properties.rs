//! Invariants of the coalition game over many random instances (proptest): coalitions never
//! overlap, each leader is in its own coalition, every member bid for its task, merge-and-split
//! never beats the exhaustive optimum, credits stay in `[0, C]`, the negotiation ends within
//! `1 + m_s` rounds, the result does not depend on the order of UAVs in the input, trust's filter
//! changes nothing while every UAV has delivered what it committed, no UAV under `trust_min`
//! joins or leads a coalition, and the incremental evaluation of merge-and-split (running sums)
//! gives the from-scratch value bit for bit and the from-scratch reference's coalition, and the
//! bounded search (`Scan::Bounded`) makes exactly the moves of trying every move.

mod common;

use covey::comms::CommsSettings;
use covey::game::{
    bidders_for, crowd_instance, execute, form_coalitions, merge_split, merge_split_with,
    update_credits, Accumulator, Channels, GameSettings, Instance, Method, NegotiationEvent, Scan,
    TaskContext, TrustMode,
};
use covey::model::{Behaviour, ResourceType, Task, TaskId, Trust, Uav, UavId};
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
            id: UavId(id),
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
                Behaviour::selfish(1.0)
            } else {
                Behaviour::Cooperative
            },
            trust: Default::default(),
        })
        .collect();
    let tasks = (1..=n_tasks.min(n_uav) as u32)
        .map(|id| Task {
            id: TaskId(id),
            leader: UavId(id),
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
                              method in prop::sample::select(vec![Method::MergeSplit, Method::Closest, Method::ClosestPrune, Method::Switch, Method::Matching])) {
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
            execute(task, &members, &inst.resources, covey::game::Attempt { seed, attempt: 0 })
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
            u.trust = Trust::new((k % 4) as f64, 0.0);
        }
        inst.game.trust = TrustMode::Filter;
        let filter = form_coalitions(&inst.problem(), method).unwrap();
        inst.game.trust = TrustMode::Off;
        let off = form_coalitions(&inst.problem(), method).unwrap();
        prop_assert_eq!(filter, off);
    }

    /// Without probation, no UAV under `trust_min` is in a formed coalition or leads one, and
    /// each one that held a required type and was left out is reported as filtered; on
    /// probation (the default) one may join, planned at nothing, but never leads.
    #[test]
    fn untrusted_uavs_neither_join_nor_lead(seed in any::<u64>(), n_uav in 2usize..14, n_res in 1usize..5, n_tasks in 1usize..4) {
        let mut inst = instance(seed, n_uav, n_res, n_tasks);
        for (k, u) in inst.uavs.iter_mut().enumerate() {
            u.trust = Trust::new((k % 3) as f64, ((k * 7) % 4) as f64);
        }
        let trust = |id: UavId| inst.uavs.iter().find(|u| u.id == id).unwrap().trust;
        let on_probation = form_coalitions(&inst.problem(), Method::MergeSplit).unwrap();
        for c in on_probation.coalitions.iter().filter(|c| c.formed) {
            prop_assert!(inst.game.trusted(trust(c.leader)), "U{} leads {:?}", c.leader, c.members);
            for &m in &c.members {
                if !inst.game.trusted(trust(m)) {
                    prop_assert_eq!(inst.game.planned_share(trust(m), 1.0), 0.0);
                }
            }
        }
        let mut strict = inst.clone();
        strict.game.trust_probation = false;
        let g = strict.game.clone();
        let f = form_coalitions(&strict.problem(), Method::MergeSplit).unwrap();
        for c in f.coalitions.iter().filter(|c| c.formed) {
            for &m in &c.members {
                prop_assert!(g.trusted(trust(m)), "U{} (trust {}) in {:?}", m, g.trust_of(trust(m)), c.members);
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

/// Merge-and-split written the slow way, every candidate move valued from scratch with
/// [`TaskContext::value`]: the reference the incremental one must match member for member and
/// bit for bit.
fn merge_split_from_scratch(ctx: &TaskContext<'_>) -> (Vec<usize>, covey::game::Value) {
    let g = ctx.game().clone();
    let n = ctx.len();
    let mut set: Vec<usize> = vec![0];
    let mut value = ctx.value(&set).unwrap();
    loop {
        loop {
            let mut best: Option<(usize, covey::game::Value)> = None;
            for u in (1..n).filter(|u| !set.contains(u)) {
                let mut with = set.clone();
                with.push(u);
                let v = ctx.value(&with).unwrap();
                if best.as_ref().is_none_or(|(_, b)| v.total > b.total) {
                    best = Some((u, v));
                }
            }
            match best {
                Some((u, v)) if v.total > value.total + g.value_epsilon => {
                    set.push(u);
                    value = v;
                }
                _ => break,
            }
        }
        set.sort_unstable();
        let removable: Vec<usize> = set.iter().copied().filter(|&i| i != 0).collect();
        let subsets = common::game::split_candidates(&removable, set.len(), &g);
        let mut best: Option<(Vec<usize>, covey::game::Value)> = None;
        for drop in subsets {
            let rest: Vec<usize> = set.iter().copied().filter(|i| !drop.contains(i)).collect();
            let v = ctx.value(&rest).unwrap();
            let better = match &best {
                None => true,
                Some((d, b)) => v.total > b.total || (v.total == b.total && drop.len() < d.len()),
            };
            if better {
                best = Some((drop, v));
            }
        }
        match best {
            Some((drop, v)) if v.total > value.total + g.value_epsilon => {
                set.retain(|i| !drop.contains(i));
                value = v;
            }
            _ => break,
        }
    }
    set.sort_unstable();
    (set, value)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The running sums give, for `v(S ∪ {u})`, `v(S \ T)` and `v(S)`, exactly the bits a
    /// from-scratch evaluation of that set gives (in any member order), along a random walk of
    /// joins and leaves; the incremental SNR agrees with `comms::snr` to rounding. Base noise
    /// 0, small and large exercises the relay SNR's saturated-prefix paths.
    #[test]
    fn incremental_value_is_the_from_scratch_value(seed in any::<u64>(), n_uav in 2usize..40, n_res in 1usize..5,
                                                   noise in prop::sample::select(vec![0.0, 1e-3, 1.0, 30.0]),
                                                   steps in prop::collection::vec(any::<u16>(), 1..24)) {
        let inst = instance(seed, n_uav, n_res, 1);
        let mut p = inst.problem();
        p.base.noise = noise;
        let task = &inst.tasks[0];
        let bidders = bidders_for(&p, task, &BTreeSet::new());
        let ctx = TaskContext::new(&p, task, &bidders).unwrap();
        let n = ctx.len();
        let mut set: Vec<usize> = vec![0];
        let mut acc = Accumulator::of(&ctx, &set);
        for step in steps {
            let v = acc.value(&ctx).unwrap();
            prop_assert_eq!(v, ctx.value(&set).unwrap());
            let mut reversed = set.clone();
            reversed.reverse();
            prop_assert_eq!(v, ctx.value(&reversed).unwrap());
            let relays: Vec<_> = set.iter().map(|&i| ctx.candidates[i].relay).collect();
            let snr = covey::comms::snr(&relays, noise, &inst.comms).unwrap();
            prop_assert!((v.snr - snr).abs() <= 1e-12 * snr.abs().max(1e-300), "SNR {} vs comms {}", v.snr, snr);
            for u in (0..n).filter(|u| !set.contains(u)) {
                let mut with = set.clone();
                with.push(u);
                prop_assert_eq!(acc.value_with(&ctx, u).unwrap(), ctx.value(&with).unwrap(), "with {}", u);
            }
            for (a, &x) in set.iter().enumerate() {
                for drop in std::iter::once(vec![x]).chain(set[a + 1..].iter().map(|&y| vec![x, y])) {
                    let rest: Vec<usize> = set.iter().copied().filter(|i| !drop.contains(i)).collect();
                    prop_assert_eq!(acc.value_without(&ctx, &drop).unwrap(), ctx.value(&rest).unwrap(), "without {:?}", drop);
                }
            }
            // Join a non-member or drop a member, as the step's bits say.
            let outside: Vec<usize> = (1..n).filter(|u| !set.contains(u)).collect();
            let inside: Vec<usize> = set.iter().copied().filter(|&i| i != 0).collect();
            if step & 1 == 0 && !outside.is_empty() || inside.is_empty() {
                if let Some(&u) = outside.get(step as usize / 2 % outside.len().max(1)) {
                    acc.add(&ctx, u);
                    set.push(u);
                }
            } else {
                let d = inside[step as usize / 2 % inside.len()];
                acc.remove(&ctx, d);
                set.retain(|&i| i != d);
            }
        }
    }

    /// Merge-and-split on running sums forms the coalition, and the value, that the
    /// from-scratch reference forms.
    #[test]
    fn merge_split_matches_the_from_scratch_reference(seed in any::<u64>(), n_uav in 2usize..30, n_res in 1usize..5,
                                                      noise in prop::sample::select(vec![0.0, 1.0, 30.0])) {
        let inst = instance(seed, n_uav, n_res, 1);
        let mut p = inst.problem();
        p.base.noise = noise;
        let task = &inst.tasks[0];
        let bidders = bidders_for(&p, task, &BTreeSet::new());
        let ctx = TaskContext::new(&p, task, &bidders).unwrap();
        let fast = merge_split(&ctx, &[]).unwrap();
        let (members, value) = merge_split_from_scratch(&ctx);
        prop_assert_eq!(&fast.members, &members);
        prop_assert_eq!(fast.value, value);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// The bounded search skips only moves that cannot win: on crowds (one task needing a share
    /// of the fleet, so the coalition grows past the exhaustive-split size and pairs are tried),
    /// with and without base noise, collision cost, followers already fixed and either split
    /// size, it makes the moves `Scan::Every` makes, to the bit, and never evaluates more.
    #[test]
    fn bounded_search_makes_the_moves_of_every_move(seed in any::<u64>(), n in 13usize..90,
                                                     share in 0.1f64..1.3,
                                                     noise in prop::sample::select(vec![0.0, 1e-3, 1.0, 30.0]),
                                                     split_max in 1usize..=2,
                                                     alpha5 in prop::sample::select(vec![0.0, 1e-4, 0.01]),
                                                     exhaustive_below in prop::sample::select(vec![4usize, 12]),
                                                     fixed in 0usize..3) {
        let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64]);
        let mut inst = crowd_instance(&mut rng, n, 1, share, seed);
        inst.game.split_max = split_max;
        inst.game.alpha5 = alpha5;
        inst.game.split_exhaustive_below = exhaustive_below;
        let mut p = inst.problem();
        p.base.noise = noise;
        let task = &inst.tasks[0];
        let bidders = bidders_for(&p, task, &BTreeSet::new());
        let ctx = TaskContext::new(&p, task, &bidders).unwrap();
        let fixed: Vec<usize> = (1..ctx.len()).take(fixed).collect();
        let every = merge_split_with(&ctx, &fixed, Scan::Every).unwrap();
        let bounded = merge_split_with(&ctx, &fixed, Scan::Bounded).unwrap();
        prop_assert_eq!(&bounded.members, &every.members);
        prop_assert_eq!(bounded.value, every.value);
        prop_assert_eq!((bounded.merges, bounded.splits), (every.merges, every.splits));
        prop_assert!(bounded.evaluations <= every.evaluations,
                     "bounded {} > every {}", bounded.evaluations, every.evaluations);
    }
}

/// On the 400-bidder crowd of the benchmark the bounded search forms the coalition trying every
/// move forms, with under a tenth of its evaluations.
#[test]
fn bounded_search_on_a_large_crowd() {
    let n = 400usize;
    let mut rng = stream(5, Purpose::TargetGenerator, &[n as u64 + 1]);
    let inst = crowd_instance(&mut rng, n + 1, 1, 0.8, 7);
    let p = inst.problem();
    let task = &inst.tasks[0];
    let bidders = bidders_for(&p, task, &BTreeSet::new());
    let ctx = TaskContext::new(&p, task, &bidders).unwrap();
    let every = merge_split_with(&ctx, &[], Scan::Every).unwrap();
    let bounded = merge_split_with(&ctx, &[], Scan::Bounded).unwrap();
    assert_eq!(bounded.members, every.members);
    assert_eq!(bounded.value, every.value);
    assert!(every.members.len() > 300, "{} members", every.members.len());
    assert!(
        bounded.evaluations * 10 < every.evaluations,
        "bounded {} vs every {} evaluations",
        bounded.evaluations,
        every.evaluations
    );
}
