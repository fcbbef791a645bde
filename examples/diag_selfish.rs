//! TEMPORARY diagnostic.
use covey::game::{Method, TrustMode};
use covey::model::Behaviour;
use covey::study::selfish::{fleet_scenario, selfish_ids, Arm, Fleet};
use std::collections::{BTreeMap, BTreeSet};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fleet = if args[1] == "50" { Fleet::Large } else { Fleet::Paper };
    let frac: f64 = args[2].parse().unwrap();
    let q: f64 = args[3].parse().unwrap();
    let paper = covey::scenario::resolve("paper").unwrap().file().clone();
    let (mut tot, mut fail, mut fail_sel_first, mut fail_sel, mut fail_nosel, mut unformed) = (0, 0, 0, 0, 0, 0);
    let mut by_round = BTreeMap::new();
    for r in 0..10 {
        let seed = covey::study::run_seed(1, r);
        let selfish = selfish_ids(seed, fleet, frac);
        let arm = Arm::Trust(TrustMode::Expect);
        let mut f = fleet_scenario(&paper, fleet, seed, &selfish, Behaviour::selfish(q), arm);
        if let Ok(v) = std::env::var("COVEY_EXP") {
            for kv in v.split(';').filter(|x| !x.is_empty()) {
                let (k, v) = kv.split_once('=').unwrap();
                match k {
                    "u" => f.game.expect_unobserved = v.parse().unwrap(),
                    "p" => f.game.trust_probation = v == "1",
                    "w" => f.game.first_pass_share = v.parse().unwrap(),
                    "l" => f.game.lead_observed = v == "1",
                    _ => panic!("{k}"),
                }
            }
        }
        let s = covey::scenario::from_file(f, "diag").unwrap();
        let res = covey::rounds::run(&s, 30, &[Method::MergeSplit]).unwrap();
        let mut seen: BTreeSet<u32> = BTreeSet::new();
        for c in &res.coalitions {
            tot += 1;
            match &c.outcome {
                None => unformed += 1,
                Some(o) if !o.completed() => {
                    fail += 1;
                    *by_round.entry(c.round).or_insert(0) += 1;
                    let sel: Vec<u32> = o.members.iter().map(|m| m.get()).filter(|m| selfish.contains(m)).collect();
                    if sel.is_empty() { fail_nosel += 1 } else if sel.iter().any(|m| !seen.contains(m)) { fail_sel_first += 1 } else { fail_sel += 1 }
                }
                _ => {}
            }
            if let Some(o) = &c.outcome { for m in &o.members { seen.insert(m.get()); } }
        }
    }
    println!("tasks {tot} failed {fail} (selfish first contact {fail_sel_first}, selfish seen before {fail_sel}, no selfish {fail_nosel}) unformed {unformed}");
    println!("fails by round {by_round:?}");
}
