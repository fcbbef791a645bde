//! Trust (MODEL.md §7b) on the paper scenario: in rounds mode it keeps the selfish UAVs out after
//! their first withholding and completes nearly what the fleet without them completes; in the
//! mission no selfish UAV leads after it has withheld and both targets are completed; with
//! every UAV cooperative, `trust = "filter"` changes nothing.

use covey::game::{Method, TrustMode};
use covey::mission::{EventLog, Mission, MissionEvent, RunOptions};
use covey::model::Behaviour;
use covey::rounds;
use covey::scenario::{self, Scenario};
use std::collections::BTreeSet;

fn paper() -> Scenario {
    scenario::parse(scenario::PAPER_SCENARIO, "paper.toml").expect("paper scenario")
}

fn selfish_ids(s: &Scenario) -> BTreeSet<u32> {
    s.fleet
        .iter()
        .filter(|u| u.behaviour.is_selfish())
        .map(|u| u.id)
        .collect()
}

/// (coalitions formed after round 5, those holding a selfish UAV, tasks completed, tasks).
fn rounds_figures(s: &Scenario, selfish: &BTreeSet<u32>) -> (usize, usize, usize, usize) {
    let r = rounds::run(s, 30, &[Method::MergeSplit]).expect("rounds run");
    let late: Vec<_> = r
        .coalitions
        .iter()
        .filter(|c| c.round > 5 && c.coalition.formed)
        .collect();
    let with_selfish = late
        .iter()
        .filter(|c| c.coalition.members.iter().any(|m| selfish.contains(m)))
        .count();
    (
        late.len(),
        with_selfish,
        r.completed(Method::MergeSplit),
        r.coalitions.len(),
    )
}

#[test]
fn trust_keeps_selfish_uavs_out_and_completes_what_the_fleet_without_them_does() {
    let base = paper();
    assert_eq!(
        base.game.trust,
        TrustMode::Filter,
        "paper.toml runs with trust"
    );
    let selfish = selfish_ids(&base);
    assert_eq!(selfish, BTreeSet::from([5, 6]));
    let (mut late, mut late_selfish, mut done, mut done_without) = (0, 0, 0, 0);
    let (mut off_late, mut off_selfish, mut off_done) = (0, 0, 0);
    for seed in 1..=10 {
        let s = base.with_seed(seed);
        let (l, ls, d, tasks) = rounds_figures(&s, &selfish);
        assert_eq!(tasks, 60, "30 rounds × 2 targets");
        let mut without = s.clone();
        without.fleet.retain(|u| !selfish.contains(&u.id));
        let (_, _, dw, _) = rounds_figures(&without, &selfish);
        let mut off = s.clone();
        off.game.trust = TrustMode::Off;
        let (ol, os, od, _) = rounds_figures(&off, &selfish);
        println!(
            "seed {seed}: filter completes {d}/60 (selfish in {ls}/{l} after round 5); \
             without U5, U6 {dw}/60; off {od}/60 (selfish in {os}/{ol})"
        );
        (late, late_selfish, done, done_without) =
            (late + l, late_selfish + ls, done + d, done_without + dw);
        (off_late, off_selfish, off_done) = (off_late + ol, off_selfish + os, off_done + od);
    }
    println!(
        "seeds 1–10: filter {done}/600, selfish in {late_selfish}/{late} late coalitions; \
         without them {done_without}/600; off {off_done}/600, selfish in {off_selfish}/{off_late}"
    );
    assert!(
        late_selfish as f64 <= 0.02 * late as f64,
        "after round 5, {late_selfish} of {late} coalitions hold a selfish UAV"
    );
    assert!(
        done as f64 >= 0.9 * done_without as f64,
        "trust completes {done} tasks, the fleet without U5, U6 {done_without}"
    );
    assert!(
        off_done < done,
        "the paper's credit alone ({off_done}) should complete fewer than trust ({done})"
    );
}

#[test]
fn never_chosen_uavs_keep_a_trust_of_one_half() {
    let s = paper().with_seed(3);
    let r = rounds::run(&s, 30, &[Method::MergeSplit]).expect("rounds run");
    let chosen: BTreeSet<u32> = r
        .coalitions
        .iter()
        .filter(|c| c.coalition.formed)
        .flat_map(|c| c.coalition.members.iter().copied())
        .collect();
    for row in &r.credits {
        if !chosen.contains(&row.uav) {
            assert_eq!(row.trust_value, 0.5, "U{} was never chosen", row.uav);
        }
        if !row.selfish {
            assert!(
                row.trust_value >= 0.5,
                "cooperative U{} at round {} has trust {}",
                row.uav,
                row.round,
                row.trust_value
            );
        }
    }
    // The selfish UAVs withheld once each (q = 1): 0.5 → 1/3, and then were never chosen again.
    for (u, t) in r.final_trust(Method::MergeSplit) {
        if s.fleet
            .iter()
            .any(|p| p.id == u && p.behaviour.is_selfish())
        {
            assert!(
                (s.game.trust_of(t) - 1.0 / 3.0).abs() < 1e-12,
                "U{u}: {t:?}"
            );
        }
    }
}

#[test]
fn with_every_uav_cooperative_filter_equals_off() {
    for seed in [1, 7, 42] {
        let mut s = paper().with_seed(seed);
        for u in &mut s.fleet {
            u.behaviour = Behaviour::Cooperative;
        }
        let filter = rounds::run(&s, 30, &[Method::MergeSplit, Method::Closest]).unwrap();
        s.game.trust = TrustMode::Off;
        let off = rounds::run(&s, 30, &[Method::MergeSplit, Method::Closest]).unwrap();
        assert_eq!(filter.rounds_csv(), off.rounds_csv(), "seed {seed}");
        assert_eq!(filter.credits_csv(), off.credits_csv(), "seed {seed}");
    }
}

#[test]
fn the_paper_mission_completes_both_targets_and_no_selfish_uav_leads_after_withholding() {
    let s = paper();
    let selfish = selfish_ids(&s);
    let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
    m.run(None, |_| {}).expect("mission runs");
    let mut withheld: BTreeSet<u32> = BTreeSet::new();
    let mut handovers = 0;
    for (t, e) in m.log.kept() {
        match e {
            MissionEvent::TrustUpdate { members, .. } => {
                for c in members {
                    if c.delivered < 1.0 {
                        withheld.insert(c.uav);
                    }
                }
            }
            MissionEvent::Coalition { leader, .. } => {
                assert!(
                    !withheld.contains(leader),
                    "t = {t}: U{leader} leads after it withheld"
                );
            }
            MissionEvent::LeaderHandover { from, .. } if selfish.contains(from) => {
                handovers += 1;
            }
            _ => {}
        }
    }
    assert_eq!(
        withheld, selfish,
        "both selfish UAVs were observed withholding"
    );
    assert!(handovers >= 1, "a selfish detector handed a task over");
    let summary = m.summary();
    assert_eq!(summary.completed, 2, "both targets completed");
    assert!(summary.failed <= 3, "{} shortfalls", summary.failed);
    let text = summary.text();
    assert!(
        text.contains("U5*") && text.contains("U6*"),
        "the summary names the selfish UAVs:\n{text}"
    );
}
