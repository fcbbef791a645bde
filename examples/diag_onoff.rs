//! TEMPORARY diagnostic: on-off attackers U5, U6 (m, q) in the paper fleet, late coalitions.
use covey::game::Method;
use covey::scenario::{self, BehaviourName};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let m: u32 = args[1].parse().unwrap();
    let q: f64 = args[2].parse().unwrap();
    let text: String = scenario::PAPER_SCENARIO
        .lines()
        .filter(|l| !l.starts_with("trust"))
        .map(|l| format!("{l}\n"))
        .collect();
    let base = scenario::parse(&text, "paper").unwrap();
    let (mut late, mut with, mut done) = (0, 0, 0);
    for seed in 1..=10 {
        let s = base
            .edited(|f| {
                f.scenario.seed = seed;
                for u in f.uav.iter_mut().filter(|u| u.behaviour == BehaviourName::Selfish) {
                    u.withholding = Some(q);
                    u.defect_after_tasks = (m > 0).then_some(m);
                }
                if let Ok(v) = std::env::var("COVEY_EXP") {
                    for kv in v.split(';').filter(|x| !x.is_empty()) {
                        let (k, v) = kv.split_once('=').unwrap();
                        match k {
                            "w" => f.game.first_contact_share = v.parse().unwrap(),
                            "p" => f.game.trust_probation = v == "1",
                            "l" => f.game.lead_observed = v == "1",
                            "tm" => f.game.trust_min = v.parse().unwrap(),
                            "lam" => f.game.trust_forgetting = v.parse().unwrap(),
                            "nl" => if v == "1" { for t in &mut f.target { t.leader = None; } },
                            _ => panic!("{k}"),
                        }
                    }
                }
            })
            .unwrap();
        let r = covey::rounds::run(&s, 30, &[Method::MergeSplit]).unwrap();
        done += r.completed(Method::MergeSplit);
        for c in r.coalitions.iter().filter(|c| c.round > 15 && c.coalition.formed) {
            late += 1;
            with += usize::from(c.coalition.members.iter().any(|m| m.get() == 5 || m.get() == 6));
        }
    }
    println!("m={m} q={q}: completed {done}/600; attackers in {with} of {late} late coalitions");
}
