//! The joint formation methods (`switch`, `matching`) and the exact coverage bound, on the
//! instances of `covey study baselines`: `switch` stops at a partition no single move improves
//! (proptest), the bound is at least every method's coverage on every instance, the joint hook
//! keeps busy and declining UAVs out and leaders in place, and the baselines study gives the
//! same bytes sharded and merged.

mod common;

use covey::game::{
    baseline_instance, bidders_for, coverage_bound, form_coalitions, Method, NegotiationEvent,
    TaskContext, BOUND_NODE_LIMIT,
};
use covey::model::{TaskId, UavId};
use covey::rng::{stream, Purpose};
use covey::study::{self, baselines::BaselinesConfig, ExecOptions, Shard, StudyConfig};
use proptest::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn instance(seed: u64, uavs: usize, tasks: usize) -> covey::game::Instance {
    let mut rng = stream(seed, Purpose::TargetGenerator, &[uavs as u64, tasks as u64]);
    baseline_instance(&mut rng, uavs, tasks, seed)
}

/// The partition a joint method chose (formation steps: infeasible coalitions included).
fn partition(f: &covey::game::Formation) -> BTreeMap<TaskId, Vec<UavId>> {
    f.events
        .iter()
        .filter_map(|e| match e {
            NegotiationEvent::Formation(s) => Some((s.task, s.members.clone())),
            _ => None,
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// No follower gains `Σ v` by leaving its coalition or moving to another task it bid for.
    #[test]
    fn switch_ends_nash_stable(seed in any::<u64>(), tasks in 1usize..4, extra in 2usize..8) {
        let inst = instance(seed, tasks + extra, tasks);
        let p = inst.problem();
        let f = form_coalitions(&p, Method::Switch).unwrap();
        // The tasks the joint method partitioned (a leader covering its task alone is settled
        // before it and takes no followers).
        let parts = partition(&f);
        let none = BTreeSet::new();
        let ctxs: BTreeMap<TaskId, TaskContext<'_>> = inst.tasks.iter().filter(|t| parts.contains_key(&t.id)).map(|t| {
            (t.id, TaskContext::new(&p, t, &bidders_for(&p, t, &none)).unwrap())
        }).collect();
        let idx = |k: TaskId, ids: &[UavId]| -> Vec<usize> {
            ids.iter().map(|id| ctxs[&k].candidates.iter().position(|c| c.id == *id).unwrap()).collect()
        };
        let v = |k: TaskId, ids: &[UavId]| ctxs[&k].value(&idx(k, ids)).unwrap().total;
        let at: BTreeMap<UavId, TaskId> = parts.iter()
            .flat_map(|(k, ms)| ms.iter().skip(1).map(move |m| (*m, *k))).collect();
        for (k, ctx) in &ctxs {
            prop_assert_eq!(parts[k][0], ctx.task.leader, "the leader leads its own");
        }
        for (&k, ctx) in &ctxs {
            for c in ctx.candidates.iter().skip(1) {
                let u = c.id;
                let (before_p, after_p) = match at.get(&u) {
                    Some(&p0) => {
                        let now = parts[&p0].clone();
                        let without: Vec<UavId> = now.iter().copied().filter(|m| *m != u).collect();
                        (v(p0, &now), v(p0, &without))
                    }
                    None => (0.0, 0.0),
                };
                if at.get(&u) == Some(&k) {
                    let tol = 1e-6 * (1.0 + before_p.abs());
                    prop_assert!(after_p <= before_p + tol, "U{} gains by leaving task {}", u, k);
                    continue;
                }
                let now_q = parts[&k].clone();
                let mut with = now_q.clone();
                with.push(u);
                let (before_q, after_q) = (v(k, &now_q), v(k, &with));
                let tol = 1e-6 * (1.0 + before_p.abs() + before_q.abs());
                prop_assert!(after_p + after_q <= before_p + before_q + tol,
                    "U{} gains {} by moving to task {}", u, after_p + after_q - before_p - before_q, k);
            }
        }
    }

    /// The bound covers at least as many tasks as any method forms covering coalitions for.
    #[test]
    fn the_bound_is_at_least_every_methods_coverage(seed in any::<u64>(), tasks in 1usize..5, extra in 1usize..10) {
        let inst = instance(seed, tasks + extra, tasks);
        let p = inst.problem();
        let b = coverage_bound(&p, BOUND_NODE_LIMIT, &[]).unwrap();
        for m in [Method::MergeSplit, Method::MergeSplitPlus, Method::Switch, Method::Matching, Method::Closest, Method::ClosestPrune] {
            let f = form_coalitions(&p, m).unwrap();
            let covered = f.coalitions.iter().filter(|c| c.formed && c.covers).count();
            prop_assert!(b.dual_bound >= covered, "{}: {} covered, bound {}", m, covered, b.dual_bound);
            prop_assert!(b.optimal, "{m}: small instances are proven: {b:?}");
            // Seeded with this method's coalitions, the bound proves the same optimum.
            let seeded = coverage_bound(&p, BOUND_NODE_LIMIT, &f.coalitions).unwrap();
            prop_assert!(seeded.incumbent >= covered && seeded.dual_bound >= covered);
            prop_assert_eq!(b.optimum(), seeded.optimum());
        }
    }
}

/// The joint hook: busy UAVs and declines are respected, each follower is in one coalition,
/// and leaders stay the tasks' leaders.
#[test]
fn the_joint_hook_respects_busy_declines_and_leaders() {
    for seed in 0..6 {
        let inst = instance(seed, 24, 6);
        let mut p = inst.problem();
        let busy = [UavId(7), UavId(8)];
        let declines: Vec<(TaskId, UavId)> = inst.tasks.iter().map(|t| (t.id, UavId(9))).collect();
        p.busy = &busy;
        p.declines = &declines;
        for m in [Method::Switch, Method::Matching] {
            let f = form_coalitions(&p, m).unwrap();
            let mut seen = BTreeSet::new();
            for (task, members) in partition(&f) {
                let t = inst.tasks.iter().find(|t| t.id == task).unwrap();
                assert_eq!(members[0], t.leader, "{m}: task {task} led by its leader");
                for id in &members[1..] {
                    assert!(
                        !busy.contains(id) && *id != UavId(9),
                        "{m}: U{id} busy or declined"
                    );
                    assert!(seen.insert(*id), "{m}: U{id} in two coalitions");
                    assert!(bidders_for(&p, t, &BTreeSet::new()).contains(id));
                }
            }
            for c in &f.coalitions {
                assert!(
                    !c.formed || c.value.feasible,
                    "{m}: only feasible coalitions form"
                );
            }
        }
    }
}

/// On a hand-built instance a per-leader choice can block: U3 holds both types, U4 only the
/// first. Task 1 needs the first type, task 2 the second: both joint methods give U3 to task 2
/// and U4 to task 1, covering both.
#[test]
fn joint_methods_find_the_covering_partition_by_hand() {
    let mut inst = instance(3, 4, 2);
    for (u, r) in inst.uavs.iter_mut().zip([
        [0.5, 0.5, 0.0],
        [0.5, 0.5, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
    ]) {
        u.resources = r.to_vec();
        u.position = glam::DVec3::new(0.0, 10.0 * u.id.get() as f64, 60.0);
        u.credit = 0.5;
    }
    inst.tasks[0].leader = UavId(1);
    inst.tasks[1].leader = UavId(2);
    inst.tasks[0].requirement = vec![1.2, 0.0, 0.0];
    inst.tasks[1].requirement = vec![0.0, 1.2, 0.0];
    for t in &mut inst.tasks {
        t.position = glam::DVec3::new(5.0, 5.0, 0.0);
    }
    let p = inst.problem();
    for m in [Method::Switch, Method::Matching] {
        let f = form_coalitions(&p, m).unwrap();
        let got: Vec<(TaskId, Vec<UavId>, bool)> = f
            .coalitions
            .iter()
            .map(|c| (c.task, c.members.clone(), c.covers))
            .collect();
        assert_eq!(
            got,
            vec![
                (TaskId(1), vec![UavId(1), UavId(4)], true),
                (TaskId(2), vec![UavId(2), UavId(3)], true)
            ],
            "{m}"
        );
    }
    let b = coverage_bound(&p, BOUND_NODE_LIMIT, &[]).unwrap();
    assert_eq!((b.optimum(), b.gap), (Some(2), 0));
}

/// Every file of a study folder but the wall-clock ones (timings) and shard files.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    common::cli::files_except(dir, &["timing", "shard-"])
}

#[test]
fn the_baselines_study_shards_merges_and_reports() {
    let config = StudyConfig::Baselines(BaselinesConfig {
        sizes: vec!["10x3".parse().unwrap(), "16x5".parse().unwrap()],
        seeds: 4,
        ..Default::default()
    });
    let whole = tempfile::tempdir().unwrap();
    study::execute(&config, whole.path(), &ExecOptions::default()).unwrap();
    let a = files(whole.path());
    for f in [
        "raw.csv",
        "summary.csv",
        "report.md",
        "completion.svg",
        "completion.png",
    ] {
        assert!(a.contains_key(f), "{f} written");
    }
    let shards = tempfile::tempdir().unwrap();
    let mut inputs = Vec::new();
    for k in 1..=2 {
        let d = shards.path().join(format!("job{k}"));
        study::execute(
            &config,
            &d,
            &ExecOptions {
                shard: Some(Shard { k, n: 2 }),
                ..Default::default()
            },
        )
        .unwrap();
        inputs.push(d);
    }
    let merged = tempfile::tempdir().unwrap();
    study::merge(&inputs, merged.path(), &ExecOptions::default()).unwrap();
    assert_eq!(
        files(merged.path()),
        a,
        "sharded and merged: the same bytes"
    );

    // raw.csv read strictly: one row per run and method, completions within the bound.
    let mut rdr = csv::Reader::from_path(whole.path().join("raw.csv")).unwrap();
    let rows: Vec<covey::study::baselines::RawRow> =
        rdr.deserialize().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2 * 4 * 6);
    for r in &rows {
        assert!(r.completion <= r.bound_completion + 1e-12, "{r:?}");
        assert!((0.0..=1.0).contains(&r.completion));
    }
    let report = std::fs::read_to_string(whole.path().join("report.md")).unwrap();
    let first: Vec<&str> = report.lines().take(2).collect();
    assert!(
        first[0].starts_with("- **10×3**:") && first[1].starts_with("- **16×5**:"),
        "{report}"
    );
    // Issue 49: with 4 instances a size whose first two methods' intervals overlap (and who do
    // not tie) says so.
    let summary: Vec<covey::study::baselines::SummaryRow> =
        csv::Reader::from_path(whole.path().join("summary.csv"))
            .unwrap()
            .deserialize()
            .map(|r| r.unwrap())
            .collect();
    for (line, size) in first.iter().zip([(10, 3), (16, 5)]) {
        let mut at: Vec<_> = summary
            .iter()
            .filter(|r| (r.uavs, r.tasks) == size)
            .collect();
        at.sort_by(|a, b| b.completion.total_cmp(&a.completion));
        let half =
            |r: &covey::study::baselines::SummaryRow| 0.5 * (r.completion_high - r.completion_low);
        let lead = at[0].completion - at[1].completion;
        let overlap = lead > 0.0 && half(at[0]) + half(at[1]) > lead;
        assert_eq!(
            line.contains("too few instances to rank them"),
            overlap,
            "{line}"
        );
    }
    assert!(whole.path().join("timings.csv").is_file());
}
