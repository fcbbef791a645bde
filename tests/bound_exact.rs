//! The exact coverage bound is an integer optimum, not its LP relaxation: on a hand-built
//! instance whose relaxation covers both tasks with fractional members, HiGHS proves the integer
//! optimum that enumerating every assignment gives (one task); a search stopped by its node limit
//! reports its incumbent, its proven dual bound and their gap, never the dual bound as the
//! optimum; the same problem gives the same figures every time (a count of work, no clock).

use covey::game::{baseline_instance, bidders_for, coverage_bound, Instance, BOUND_NODE_LIMIT};
use covey::model::{TaskId, UavId};
use covey::rng::{stream, Purpose};
use std::collections::BTreeSet;

fn instance(seed: u64, uavs: usize, tasks: usize) -> Instance {
    let mut rng = stream(seed, Purpose::TargetGenerator, &[uavs as u64, tasks as u64]);
    baseline_instance(&mut rng, uavs, tasks, seed)
}

/// Two tasks led by U1 and U2 (who hold nothing of the first type), each needing 2 of it;
/// followers U3 and U4 hold 1.5, U5 holds 1.0 (4.0 in all).
///
/// LP relaxation: task 1 gets U3 whole and half of U5 (1.5 + 0.5 = 2), task 2 U4 whole and the
/// other half of U5 (2): both y = 1, objective 2. Integers: a task needs two of the three
/// followers (no one holds 2 alone), so two tasks need four followers: at most one task.
fn fractional() -> Instance {
    let mut inst = instance(11, 5, 2);
    for (u, r) in inst.uavs.iter_mut().zip([0.0, 0.0, 1.5, 1.5, 1.0]) {
        u.resources = vec![r, 0.0, 0.0];
        u.credit = 1.0;
    }
    inst.tasks[0].leader = UavId(1);
    inst.tasks[1].leader = UavId(2);
    for t in &mut inst.tasks {
        t.requirement = vec![2.0, 0.0, 0.0];
    }
    inst
}

/// The most tasks any assignment of the followers (each to no task or one task) covers.
fn enumerated(inst: &Instance) -> usize {
    let p = inst.problem();
    let followers: Vec<UavId> = (3..=5).map(UavId).collect();
    let mut best = 0;
    for code in 0..3usize.pow(followers.len() as u32) {
        let mut sums = [0.0_f64; 2];
        let mut c = code;
        for &f in &followers {
            let to = c % 3;
            c /= 3;
            if to > 0 {
                sums[to - 1] += p.uav(f).unwrap().resources[0];
            }
        }
        best = best.max(sums.iter().filter(|&&s| s >= 2.0).count());
    }
    best
}

#[test]
fn the_bound_proves_the_integer_optimum_where_the_relaxation_is_fractional() {
    let inst = fractional();
    let p = inst.problem();
    for t in &inst.tasks {
        let b: Vec<UavId> = bidders_for(&p, t, &BTreeSet::new());
        assert_eq!(b, vec![UavId(3), UavId(4), UavId(5)], "task {}", t.id);
    }
    // The relaxation's point above: feasible and worth 2 (checked here, not assumed).
    let r = |id: u32| p.uav(UavId(id)).unwrap().resources[0];
    assert_eq!(r(3) + 0.5 * r(5), 2.0);
    assert_eq!(r(4) + 0.5 * r(5), 2.0);
    assert_eq!(enumerated(&inst), 1);
    let b = coverage_bound(&p, BOUND_NODE_LIMIT, &[]).unwrap();
    assert!(b.optimal, "{b:?}");
    assert_eq!(
        (b.optimum(), b.incumbent, b.dual_bound, b.gap),
        (Some(1), 1, 1, 0)
    );
    assert_eq!(b.tasks, 2);
    assert_eq!(b.completion(), 0.5);
    // Either task can be the one covered: no task id is favoured in what is reported.
    assert_eq!(inst.tasks[0].id, TaskId(1));
}

/// A search stopped by its node limit says so: the incumbent and the dual bound bracket the
/// optimum the unlimited search proves, and the gap is their difference.
#[test]
fn a_stopped_search_reports_incumbent_dual_bound_and_gap() {
    let mut stopped_once = false;
    for seed in 0..40 {
        let inst = instance(seed, 30, 12);
        let p = inst.problem();
        let full = coverage_bound(&p, BOUND_NODE_LIMIT, &[]).unwrap();
        assert!(full.optimal, "seed {seed}: {full:?}");
        let short = coverage_bound(&p, 1, &[]).unwrap();
        assert_eq!(short.node_limit, 1);
        assert!(short.incumbent <= full.incumbent && full.dual_bound <= short.dual_bound);
        assert_eq!(short.gap, short.dual_bound - short.incumbent);
        assert_eq!(short.optimal, short.gap == 0);
        if !short.optimal {
            assert_eq!(short.optimum(), None);
            stopped_once = true;
        }
        // The same problem, the same figures: the limit counts work, not time.
        assert_eq!(coverage_bound(&p, 1, &[]).unwrap(), short, "seed {seed}");
    }
    assert!(
        stopped_once,
        "one node should leave some of these 40 instances unproven"
    );
}

/// HiGHS 1.16 hands back the starting assignment, not its own, when presolve solves the whole
/// problem: on this instance (found by the joint-formation proptest) a start covering one task
/// came back beside a proven optimum of two. The bound solves again without the start, so the
/// incumbent it reports is one that covers what it proved, whatever start it was given.
#[test]
fn a_start_the_solver_hands_back_does_not_hide_the_optimum() {
    let inst = instance(3_523_828_835_947_962_963, 10, 2);
    let p = inst.problem();
    let f = covey::game::form_coalitions(&p, covey::game::Method::MergeSplit).unwrap();
    assert_eq!(f.coalitions.iter().filter(|c| c.covers).count(), 2);
    for known in [
        &f.coalitions[..],
        &f.coalitions[..1],
        &f.coalitions[1..],
        &[],
    ] {
        let b = coverage_bound(&p, BOUND_NODE_LIMIT, known).unwrap();
        assert_eq!(
            (b.optimal, b.incumbent, b.dual_bound),
            (true, 2, 2),
            "{b:?}"
        );
    }
}
