//! Every scenario file shipped in `scenarios/` loads and validates (the directory is read at test
//! time, so a new file is covered the moment it is added); `paper.toml` says what MODEL.md §9
//! says; the embedded `PAPER_SCENARIO` is that file byte for byte and `DEFAULTS_SCENARIO` parses;
//! and the per-round draws of `Scenario::uavs_for_round` are deterministic, change from round to
//! round, and stay inside the field's cylinder, its altitude band and each resource's range
//! (STYLE.md "Scenario files", openrr's `tests/test_robot_config.rs`).

use covey::model::{Behaviour, TaskId, UavId};
use covey::scenario::{self, Scenario, DEFAULTS_SCENARIO, PAPER_SCENARIO};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
}

/// Every `*.toml` under `scenarios/`, sorted by name.
fn scenario_files() -> Vec<PathBuf> {
    let dir = scenarios_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn load(path: &Path) -> Scenario {
    scenario::load(path).unwrap_or_else(|e| panic!("{} does not load:\n{e}", path.display()))
}

fn paper() -> Scenario {
    load(&scenarios_dir().join("paper.toml"))
}

#[test]
fn every_scenario_file_loads() {
    let files = scenario_files();
    assert!(
        files.len() >= 2,
        "expected at least paper.toml and small-mixed.toml in scenarios/, found {files:?}"
    );
    for f in &files {
        let s = load(f);
        assert!(!s.fleet().is_empty(), "{}: empty fleet", f.display());
        assert!(
            !s.resources().is_empty(),
            "{}: no resource types",
            f.display()
        );
    }
}

#[test]
fn paper_scenario_is_the_papers_setup() {
    let s = paper();
    assert_eq!(s.fleet().len(), 8, "2 leaders and 6 followers");
    assert_eq!(
        s.fleet().iter().map(|u| u.id).collect::<Vec<_>>(),
        (1..=8).collect::<Vec<_>>()
    );
    assert_eq!(s.resources().len(), 5, "5 resource types");
    for u in s.fleet() {
        match u.id {
            UavId(5) | UavId(6) => assert_eq!(
                u.behaviour,
                Behaviour::selfish(1.0),
                "U{} is selfish and withholds everything",
                u.id
            ),
            _ => assert_eq!(u.behaviour, Behaviour::Cooperative, "U{}", u.id),
        }
    }
    let leaders: Vec<_> = s.targets().iter().map(|t| (t.id, t.leader)).collect();
    assert_eq!(
        leaders,
        [(TaskId(1), Some(UavId(1))), (TaskId(2), Some(UavId(2)))]
    );
}

#[test]
fn embedded_paper_scenario_is_the_file() {
    let path = scenarios_dir().join("paper.toml");
    let text = std::fs::read_to_string(&path).expect("scenarios/paper.toml is readable");
    assert_eq!(PAPER_SCENARIO, text);
    let embedded =
        scenario::parse(PAPER_SCENARIO, "paper.toml (embedded)").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(embedded, paper());
}

#[test]
fn defaults_scenario_parses() {
    let s = scenario::parse(DEFAULTS_SCENARIO, "defaults.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.fleet().len(), 1);
    assert_eq!(s.targets().len(), 1);
}

/// The mixed scenario keeps the features it exists to exercise (see its header comment).
#[test]
fn small_mixed_scenario_exercises_the_format() {
    let s = load(&scenarios_dir().join("small-mixed.toml"));
    let camera = s
        .resources()
        .iter()
        .position(|r| r.name == "camera")
        .expect("a camera type");
    assert!(!s.resources()[camera].consumable);
    // U1 fixed, U2..=U11 from the template, U12 selfish with q = 0.5.
    assert_eq!(s.fleet().len(), 12);
    assert!(s.fleet()[0].position.is_some());
    assert!(s.fleet()[1..11]
        .iter()
        .all(|u| u.position.is_none() && u.resources[camera] == scenario::Amount::Fixed(1.0)));
    assert_eq!(s.fleet()[11].id, 12);
    assert_eq!(s.fleet()[11].behaviour, Behaviour::selfish(0.5));
    // Template ranges drawn once per UAV: inside the range, and not all the same.
    let speeds: Vec<f64> = s.fleet()[1..11].iter().map(|u| u.speed_mps).collect();
    assert!(
        speeds.iter().all(|v| (8.0..=12.0).contains(v)),
        "{speeds:?}"
    );
    assert!(speeds.windows(2).any(|w| w[0] != w[1]), "{speeds:?}");
    // Two listed targets (one led, one not, one moving) and three generated.
    assert_eq!(
        s.targets().iter().map(|t| t.id).collect::<Vec<_>>(),
        [1, 2, 3, 4, 5]
    );
    assert_eq!(s.targets()[0].leader, Some(UavId(1)));
    assert!(s.targets()[1..].iter().all(|t| t.leader.is_none()));
    assert_eq!(
        s.targets()[1].motion,
        scenario::Motion::ConstantVelocity {
            velocity_mps: [1.0, 0.0, 0.0]
        }
    );
}

#[test]
fn round_draws_are_deterministic_and_change_between_rounds() {
    for f in scenario_files() {
        let s = load(&f);
        let credits = BTreeMap::new();
        let a = s.uavs_for_round(3, &credits);
        let b = s.uavs_for_round(3, &credits);
        assert_eq!(a, b, "{}: the same round drew differently", f.display());
        let again = load(&f).uavs_for_round(3, &credits);
        assert_eq!(a, again, "{}: a second load drew differently", f.display());
        let c = s.uavs_for_round(4, &credits);
        for ((plan, u3), u4) in s.fleet().iter().zip(&a).zip(&c) {
            if plan.position.is_none() {
                assert_ne!(
                    u3.position,
                    u4.position,
                    "{}: U{} did not move between rounds",
                    f.display(),
                    plan.id
                );
            } else {
                assert_eq!(
                    u3.position,
                    u4.position,
                    "{}: fixed U{} moved",
                    f.display(),
                    plan.id
                );
            }
            if plan.resources.iter().any(|r| r.min() < r.max()) {
                assert_ne!(
                    u3.resources,
                    u4.resources,
                    "{}: U{}'s ranges were not redrawn",
                    f.display(),
                    plan.id
                );
            }
        }
    }
}

#[test]
fn round_draws_stay_inside_the_field_and_the_ranges() {
    for f in scenario_files() {
        let s = load(&f);
        let credits = BTreeMap::new();
        for round in 1..=20 {
            for (plan, u) in s.fleet().iter().zip(s.uavs_for_round(round, &credits)) {
                assert_eq!(plan.id, u.id);
                let here = format!("{} round {round} U{}", f.display(), u.id);
                if plan.position.is_none() {
                    let r = u.position.truncate().length();
                    assert!(r <= s.field().radius_m, "{here}: {r} m from the centre");
                    assert!(
                        (s.field().altitude_min_m..=s.field().altitude_max_m)
                            .contains(&u.position.z),
                        "{here}: altitude {}",
                        u.position.z
                    );
                }
                assert_eq!(u.resources.len(), s.resources().len(), "{here}");
                for (j, (&x, a)) in u.resources.iter().zip(&plan.resources).enumerate() {
                    assert!(
                        a.min() <= x && x <= a.max(),
                        "{here}: resource {j} = {x} outside [{}, {}]",
                        a.min(),
                        a.max()
                    );
                }
                assert_eq!(u.credit, plan.credit, "{here}");
            }
            for t in s.targets() {
                let (p, req) = s.target_for_round(t, round);
                assert!(p.truncate().length() <= s.field().radius_m || t.position.is_some());
                for (&x, a) in req.iter().zip(&t.requirement) {
                    assert!(a.min() <= x && x <= a.max(), "target {}: {x}", t.id);
                }
            }
        }
    }
}

/// Credits and trust passed in replace the plan's; missing ones keep it (and no evidence).
#[test]
fn round_draws_take_the_credits_given() {
    let s = paper();
    let trust = covey::model::Trust::new(1.0, 2.0);
    let credits = BTreeMap::from([(
        UavId(5),
        covey::model::Standing {
            credit: 0.25,
            trust,
        },
    )]);
    let uavs = s.uavs_for_round(1, &credits);
    let u5 = uavs.iter().find(|u| u.id == 5).unwrap();
    assert_eq!((u5.credit, u5.trust), (0.25, trust));
    let u6 = uavs.iter().find(|u| u.id == 6).unwrap();
    assert_eq!((u6.credit, u6.trust), (1.0, Default::default()));
    // Credits do not disturb the draws.
    let plain = s.uavs_for_round(1, &BTreeMap::new());
    for (a, b) in uavs.iter().zip(&plain) {
        assert_eq!((a.position, &a.resources), (b.position, &b.resources));
    }
}
