//! Every scenario shipped in `scenarios/` flies as a mission: a few simulated seconds
//! without error, bodies finite, and the swarm scenarios hold the fleets they promise.

use covey::mission::{EventLog, Mission, RunOptions};
use covey::scenario;

#[test]
fn every_shipped_scenario_flies() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            names.push(path);
        }
    }
    names.sort();
    assert!(names.len() >= 4, "{names:?}");
    for path in names {
        let s = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let seconds = if s.fleet.len() > 2000 { 0.5 } else { 3.0 };
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
        m.run(Some(seconds), |_| {})
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!((m.time_s() - seconds).abs() < 1e-6 || m.ended().is_some());
        for i in 0..m.uavs.len() {
            assert!(m.uav_position(i).is_finite(), "{}: UAV {i}", path.display());
        }
        match s.name.as_str() {
            "swarm-1k" => assert_eq!(m.uavs.len(), 1000),
            "swarm-10k" => {
                assert_eq!(m.uavs.len(), 10_000);
                assert!((s.physics.dt_s - 1.0 / 120.0).abs() < 1e-12);
            }
            _ => {}
        }
    }
}
