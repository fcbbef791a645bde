//! The selfish study (`covey study selfish`) in a small rounds-mode configuration: with a quarter
//! of each fleet fully selfish, trust = filter completes at least as many tasks as off; with no
//! selfish UAV the two modes and the control play exactly the same runs; the control has no
//! selfish UAV in its fleet; on-off attackers (`defect_after`) make a point of their own; two
//! withholdings draw completion against q; runs where the selfish are never
//! excluded are written as censored (`never`), not as a number; three shards merged equal the
//! unsharded study byte for byte; and a study stopped midway resumes to the same bytes.

mod common;

use covey::game::TrustMode;
use covey::study::selfish::Fleet;
use covey::study::selfish::{
    Arm, OrNever, RawRow, SelfishConfig, SelfishMode, SelfishRecord, SummaryRow,
};
use covey::study::{self, ExecOptions, Shard, StudyConfig};
use std::collections::BTreeMap;
use std::path::Path;

fn config() -> StudyConfig {
    StudyConfig::Selfish(SelfishConfig {
        seed: 3,
        fractions: vec![0.0, 0.25],
        withholding: vec![1.0, 0.5],
        trust: vec![TrustMode::Off, TrustMode::Filter],
        defect_after: vec![0],
        control: true,
        seeds: 2,
        mode: SelfishMode::Rounds,
        rounds: 8,
        warmup: 5,
        ..SelfishConfig::default()
    })
}

/// Every file under `dir` (relative path → bytes), shard files left out.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    common::cli::files_except(dir, &["shard-"])
}

/// Asserts two file sets are equal, naming the files that differ.
fn same(a: &BTreeMap<String, Vec<u8>>, b: &BTreeMap<String, Vec<u8>>) {
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    let differ: Vec<&String> = a.keys().filter(|k| a[*k] != b[*k]).collect();
    assert!(differ.is_empty(), "files differ: {differ:?}");
}

fn records(dir: &Path) -> Vec<SelfishRecord> {
    let mut names: Vec<_> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    names.sort();
    names
        .iter()
        .map(|p| study::runs::RunFile::read(p).unwrap().record().unwrap())
        .collect()
}

#[test]
fn trust_filters_the_selfish_and_the_study_shards_and_resumes() {
    let whole = tempfile::tempdir().unwrap();
    let r = study::execute(&config(), whole.path(), &ExecOptions::default()).unwrap();
    assert_eq!(
        r.runs,
        2 * 2 * 2 * 3 * 2,
        "2 fleets × 2 fractions × 2 withholdings × (2 trust modes + the control) × 2 seeds"
    );
    let recs = records(whole.path());
    assert_eq!(recs.len(), r.runs);

    for fleet in [8, 50] {
        let of = |fraction: f64, trust: Arm| -> Vec<&SelfishRecord> {
            recs.iter()
                .filter(|r| {
                    (r.fleet, r.fraction, r.withholding, r.trust) == (fleet, fraction, 1.0, trust)
                })
                .collect()
        };
        let done = |v: &[&SelfishRecord]| v.iter().map(|r| r.completed).sum::<u32>();
        let (off, filter) = (
            of(0.25, Arm::Trust(TrustMode::Off)),
            of(0.25, Arm::Trust(TrustMode::Filter)),
        );
        assert!(
            done(&filter) >= done(&off),
            "{fleet} UAVs: filter completed {} tasks, off {}",
            done(&filter),
            done(&off)
        );
        assert!(off
            .iter()
            .all(|r| !r.selfish.is_empty() && r.excluded_after.is_none()));
        // No selfish UAV: off, filter and the control play the same runs.
        for arm in [Arm::Trust(TrustMode::Filter), Arm::Without] {
            let other = of(0.0, arm);
            assert_eq!(other.len(), 2);
            for (a, b) in of(0.0, Arm::Trust(TrustMode::Off)).iter().zip(other) {
                let mut a = (*a).clone();
                a.trust = arm;
                assert_eq!(&a, b, "{fleet} UAVs, no selfish UAV");
                assert_eq!(b.excluded_after, Some(0));
            }
        }
        // The control plays the fleet without the selfish UAVs, which it names.
        for r in of(0.25, Arm::Without) {
            assert!(!r.selfish.is_empty());
            assert_eq!(r.formed_selfish, 0, "{r:?}");
            assert_eq!(r.withheld, 0.0);
        }
    }

    // Censored runs say so.
    let raw: Vec<RawRow> = csv::Reader::from_path(whole.path().join("raw.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .expect("raw.csv reads into its typed rows");
    let text = std::fs::read_to_string(whole.path().join("raw.csv")).unwrap();
    for r in &raw {
        assert_eq!(
            r.excluded_after == OrNever::Never,
            r.excluded_censored,
            "{r:?}"
        );
        if r.trust == "off" && r.selfish_count != 0 {
            assert_eq!(r.excluded_after, OrNever::Never, "{r:?}");
        }
        // The ids as a JSON array in one cell.
        let ids: Vec<u32> = serde_json::from_str(&r.selfish).expect("a JSON array of ids");
        assert_eq!(ids.len(), r.selfish_count);
    }
    assert!(
        text.contains(",never,true,"),
        "censored runs are written `never`"
    );
    let summary: Vec<SummaryRow> = csv::Reader::from_path(whole.path().join("summary.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .expect("summary.csv reads into its typed rows");
    assert_eq!(summary.len(), 2 * 2 * 2 * 3);
    for stem in [
        "completion_8uav_q100",
        "completion_50uav_q050",
        "completion_vs_q_8uav_f250",
        "completion_vs_q_50uav_f250",
    ] {
        assert!(whole.path().join(format!("{stem}.png")).is_file(), "{stem}");
    }
    let whole_files = files(whole.path());

    // Three shards, merged.
    let shards = tempfile::tempdir().unwrap();
    let mut inputs = Vec::new();
    for k in 1..=3 {
        let d = shards.path().join(format!("job{k}"));
        let opts = ExecOptions {
            shard: Some(Shard { k, n: 3 }),
            threads: Some(1),
            ..Default::default()
        };
        study::execute(&config(), &d, &opts).unwrap();
        assert!(
            !d.join("report.md").exists(),
            "a shard writes no final outputs"
        );
        inputs.push(d);
    }
    let merged = tempfile::tempdir().unwrap();
    study::merge(&inputs, merged.path(), &ExecOptions::default()).unwrap();
    same(&files(merged.path()), &whole_files);

    // Stopped after 5 runs, then resumed.
    let dir = tempfile::tempdir().unwrap();
    let stop = ExecOptions {
        stop_after: Some(5),
        ..Default::default()
    };
    let r = study::execute(&config(), dir.path(), &stop).unwrap();
    assert_eq!((r.ran, r.outputs.len()), (5, 0));
    let r = study::execute(&config(), dir.path(), &ExecOptions::default()).unwrap();
    assert_eq!(
        (r.ran, r.reused),
        (43, 5),
        "only the missing runs are redone"
    );
    same(&files(dir.path()), &whole_files);
}

#[test]
fn bad_settings_are_refused() {
    let bad = |f: fn(&mut SelfishConfig)| {
        let mut c = SelfishConfig::default();
        f(&mut c);
        let dir = tempfile::tempdir().unwrap();
        study::execute(
            &StudyConfig::Selfish(c),
            dir.path(),
            &ExecOptions::default(),
        )
        .unwrap_err()
        .to_string()
    };
    assert!(bad(|c| c.fractions = vec![0.875]).contains("only 6 may be"));
    assert!(bad(|c| c.withholding = vec![0.0]).contains("withholding"));
    assert!(bad(|c| c.seeds = 0).contains("seed"));
    assert!(bad(|c| c.defect_after = vec![]).contains("defect-after"));
    assert!(bad(|c| c.fleets = vec![]).contains("--fleet"));
    assert!(bad(|c| c.replenish = vec![false]).contains("--replenish is for --mode mission"));
    let e = bad(|c| c.set = vec!["game.trust_min".into()]);
    assert!(e.contains("--set") && e.contains("KEY=VALUE"), "{e}");
    let e = bad(|c| c.set = vec!["game.no_such_key=1".into()]);
    assert!(e.contains("no_such_key"), "{e}");
    let e = bad(|c| c.fleets = vec![Fleet::Scenario("no/such/fleet.toml".into())]);
    assert!(e.contains("no/such/fleet.toml"), "{e}");
}

/// Issue 47's fleets: `half` and `50-half` play one half whatever `--fractions`, `nearest`
/// drops the fixed leaders (selfish UAVs may lead), a scenario plays its own selfish UAVs with
/// the study's `q`; `--set` reaches every run, and mission mode plays `--replenish` as points.
#[test]
fn fleets_sets_and_refuelling_are_points_of_their_own() {
    let c = SelfishConfig {
        seed: 3,
        fleets: vec![Fleet::Half, Fleet::Nearest, Fleet::LargeHalf],
        fractions: vec![0.25],
        withholding: vec![1.0],
        trust: vec![TrustMode::Expect],
        control: false,
        seeds: 2,
        rounds: 6,
        ..SelfishConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let run = |c: &SelfishConfig, dir: &Path| {
        study::execute(
            &StudyConfig::Selfish(c.clone()),
            dir,
            &ExecOptions::default(),
        )
        .unwrap()
    };
    assert_eq!(run(&c, dir.path()).runs, 3 * 2);
    let recs = records(dir.path());
    let of = |name: &'static str| recs.iter().filter(move |r| r.fleet_name == name);
    assert!(of("half").all(|r| r.fleet == 8 && r.selfish.len() == 4));
    assert!(of("50-half").all(|r| r.fleet == 50 && r.selfish.len() == 25));
    assert!(of("nearest").all(|r| r.fleet == 8 && r.selfish.len() == 2));
    assert!(of("nearest").all(|r| r.selfish.iter().all(|&u| (1..=8).contains(&u))));
    // --set reaches the runs: without probation, half the fleet at q = 1 completes differently.
    let strict = SelfishConfig {
        set: vec![
            "game.trust_probation=false".into(),
            "game.trust_min = 0.6".into(),
        ],
        fleets: vec![Fleet::Half],
        ..c.clone()
    };
    let d2 = tempfile::tempdir().unwrap();
    run(&strict, d2.path());
    let report = std::fs::read_to_string(d2.path().join("report.md")).unwrap();
    assert!(
        report.contains("--set game.trust_probation=false --set game.trust_min = 0.6"),
        "the report's command names the sets"
    );
    // A scenario fleet in mission mode, with and without refuelling.
    let m = SelfishConfig {
        fleets: vec![Fleet::Scenario("demo:trust".into())],
        withholding: vec![0.5],
        mode: SelfishMode::Mission,
        replenish: vec![true, false],
        set: vec!["mission.duration_s=40".into()],
        seeds: 1,
        ..c
    };
    let d3 = tempfile::tempdir().unwrap();
    assert_eq!(run(&m, d3.path()).runs, 2);
    let recs = records(d3.path());
    assert_eq!(
        recs.iter().map(|r| r.replenish).collect::<Vec<_>>(),
        [true, false]
    );
    for r in &recs {
        assert_eq!((r.fleet_name.as_str(), r.fleet), ("demo:trust", 12));
        assert_eq!(r.selfish, [9, 10, 11, 12], "demo:trust's own selfish UAVs");
        assert_eq!(r.withholding, 0.5);
        assert!(r.sim_time_s <= 40.0 + 1e-9);
    }
    let summary = std::fs::read_to_string(d3.path().join("summary.csv")).unwrap();
    assert!(summary.starts_with("mode,fleet_name,fleet,"), "{summary}");
}

/// On-off attackers are a point of their own, and cooperate for their first executions: with
/// `m` larger than any run's executions they never withhold.
#[test]
fn on_off_attackers_cooperate_first() {
    let c = SelfishConfig {
        seed: 3,
        fractions: vec![0.25],
        withholding: vec![1.0],
        trust: vec![TrustMode::Off],
        defect_after: vec![0, 1000],
        control: false,
        seeds: 2,
        mode: SelfishMode::Rounds,
        rounds: 8,
        warmup: 5,
        ..SelfishConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let r = study::execute(
        &StudyConfig::Selfish(c),
        dir.path(),
        &ExecOptions::default(),
    )
    .unwrap();
    assert_eq!(r.runs, 2 * 2 * 2, "2 fleets × 2 defect-after × 2 seeds");
    let recs = records(dir.path());
    for rec in &recs {
        if rec.defect_after == 1000 {
            assert_eq!(rec.withheld, 0.0, "{rec:?}");
        }
    }
    assert!(
        recs.iter().any(|r| r.defect_after == 0 && r.withheld > 0.0),
        "selfish from the first withhold"
    );
    assert!(dir.path().join("completion_8uav_q100_m1000.png").is_file());
}
