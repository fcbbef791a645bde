//! `merge-split-plus` (docs/formation.md) over many random instances (proptest): its value is
//! never below merge-split's and never above the exhaustive optimum, its coalition is D_hp-stable
//! (no single merge and no split of at most `split_max` members gains more than `ε_v`, every
//! subset tried below `split_exhaustive_below`, each valued from scratch), the bid order changes
//! nothing, it is feasible wherever merge-split's coalition is, and where it finds nothing
//! strictly better it returns merge-split's coalition.

mod common;

use covey::game::{
    exhaustive, form_coalitions, merge_split, merge_split_plus, random_instance, Instance,
    InstanceTask, Method, TaskContext,
};
use covey::rng::{stream, Purpose};
use proptest::prelude::*;

/// A random instance of the optimality study's kind (5 types, the task drawn), with `n` bidders;
/// `non_consumable` makes type 3 non-consumable, `short` scales every amount so that covering
/// needs more bidders.
fn instance(seed: u64, n: usize, non_consumable: bool, short: f64) -> Instance {
    let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64]);
    let mut inst = random_instance(&mut rng, n + 1, 400.0, InstanceTask::Drawn, seed);
    inst.resources[2].consumable = !non_consumable;
    for u in &mut inst.uavs {
        for r in &mut u.resources {
            *r *= short;
        }
    }
    inst
}

/// Whether some single merge or split of `members` gains more than `ε_v`, each valued from
/// scratch with [`TaskContext::value`].
fn improving_move(ctx: &TaskContext<'_>, members: &[usize]) -> Option<String> {
    let g = ctx.game().clone();
    let v = ctx.value(members).unwrap().total;
    for u in (1..ctx.len()).filter(|u| !members.contains(u)) {
        let mut with = members.to_vec();
        with.push(u);
        let w = ctx.value(&with).unwrap().total;
        if w > v + g.value_epsilon {
            return Some(format!("merging {u} gives {w} > {v}"));
        }
    }
    let removable: Vec<usize> = members.iter().copied().filter(|&i| i != 0).collect();
    let drops = common::game::split_candidates(&removable, members.len(), &g);
    for d in drops {
        let rest: Vec<usize> = members.iter().copied().filter(|i| !d.contains(i)).collect();
        let w = ctx.value(&rest).unwrap().total;
        if w > v + g.value_epsilon {
            return Some(format!("splitting {d:?} gives {w} > {v}"));
        }
    }
    None
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn never_below_merge_split_never_above_the_optimum_and_stable(
        seed in any::<u64>(),
        n in 2usize..14,
        non_consumable in any::<bool>(),
        short in prop::sample::select(vec![0.5, 1.0]),
    ) {
        let inst = instance(seed, n, non_consumable, short);
        let p = inst.problem();
        let ctx = TaskContext::new(&p, inst.task(), &inst.bidders()).unwrap();
        let ms = merge_split(&ctx, &[]).unwrap();
        let plus = merge_split_plus(&ctx, &[]).unwrap();
        let ex = exhaustive(&ctx, &[]).unwrap();
        prop_assert!(plus.value.total >= ms.value.total,
            "plus {} < merge-split {}", plus.value.total, ms.value.total);
        prop_assert!(plus.value.total <= ex.value.total + 1e-9,
            "plus {} > exhaustive {}", plus.value.total, ex.value.total);
        prop_assert!(plus.members.contains(&0));
        // Its value is the from-scratch value of its coalition.
        prop_assert_eq!(ctx.value(&plus.members).unwrap().total.to_bits(), plus.value.total.to_bits());
        if let Some(m) = improving_move(&ctx, &plus.members) {
            prop_assert!(false, "not D_hp-stable: {}", m);
        }
        if ms.value.feasible {
            prop_assert!(plus.value.feasible, "merge-split's coalition is feasible, plus's is not");
        }
        if plus.value.total == ms.value.total {
            prop_assert_eq!(&plus.members, &ms.members, "no better value found: merge-split's coalition");
        }
    }

    #[test]
    fn fixed_members_stay_and_the_bid_order_does_not_matter(
        seed in any::<u64>(),
        n in 2usize..14,
        rot in 0usize..13,
        fixed_one in any::<bool>(),
    ) {
        let inst = instance(seed, n, false, 0.5);
        let p = inst.problem();
        let bidders = inst.bidders();
        let ctx = TaskContext::new(&p, inst.task(), &bidders).unwrap();
        let mut shuffled = bidders.clone();
        shuffled.reverse();
        let k = rot % shuffled.len();
        shuffled.rotate_left(k);
        let ctx2 = TaskContext::new(&p, inst.task(), &shuffled).unwrap();
        let fixed: Vec<usize> = if fixed_one { vec![ctx.len() - 1] } else { vec![] };
        let a = merge_split_plus(&ctx, &fixed).unwrap();
        let b = merge_split_plus(&ctx2, &fixed).unwrap();
        let ids = |c: &TaskContext<'_>, m: &[usize]| -> Vec<covey::model::UavId> { m.iter().map(|&i| c.candidates[i].id).collect() };
        prop_assert_eq!(ids(&ctx, &a.members), ids(&ctx2, &b.members));
        prop_assert_eq!(a.value.total.to_bits(), b.value.total.to_bits());
        for f in &fixed {
            prop_assert!(a.members.contains(f), "fixed member {} dropped", f);
        }
        // The whole negotiation, UAVs given in another order: the same coalitions.
        let mut reordered = inst.clone();
        reordered.uavs.reverse();
        let x = form_coalitions(&inst.problem(), Method::MergeSplitPlus).unwrap();
        let y = form_coalitions(&reordered.problem(), Method::MergeSplitPlus).unwrap();
        prop_assert_eq!(x.coalitions, y.coalitions);
    }
}

/// A task that needs two more bidders at once: the case merge-and-split stops short on. The
/// leader holds nothing; type 1 needs 1.5 and every bidder holds 0.8 of it, so one bidder leaves
/// it short (−L) and two cover it. Merge-split stays at the lone leader; merge-split-plus covers.
#[test]
fn crosses_a_two_bidder_step() {
    let mut inst = instance(3, 6, false, 1.0);
    inst.tasks[0].requirement = vec![1.5, 0.0, 0.0, 0.0, 0.0];
    for (k, u) in inst.uavs.iter_mut().enumerate() {
        u.resources = vec![if k == 0 { 0.0 } else { 0.8 }, 0.0, 0.0, 0.0, 0.0];
        u.position = glam::DVec3::new(50.0 + 10.0 * k as f64, 0.0, 100.0);
        u.credit = 0.0;
    }
    inst.tasks[0].position = glam::DVec3::new(0.0, 0.0, 0.0);
    let p = inst.problem();
    let ctx = TaskContext::new(&p, inst.task(), &inst.bidders()).unwrap();
    let ms = merge_split(&ctx, &[]).unwrap();
    let plus = merge_split_plus(&ctx, &[]).unwrap();
    assert!(
        !ctx.covers(&ms.members),
        "merge-split covers: {:?}",
        ms.members
    );
    assert!(
        ctx.covers(&plus.members),
        "merge-split-plus does not cover: {:?} (v = {})",
        plus.members,
        plus.value.total
    );
    assert_eq!(
        plus.members.len(),
        3,
        "leader and two bidders: {:?}",
        plus.members
    );
    assert!(plus.value.total > ms.value.total);
}
