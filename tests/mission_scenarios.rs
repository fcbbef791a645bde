//! Every scenario shipped in `scenarios/` flies as a mission under both body models: a few
//! simulated seconds without error (the small ones a minute as quadrotors), bodies finite, no
//! quadrotor tilted beyond 60° at any step checked, and the swarm scenarios hold the fleets they
//! promise.

use covey::mission::{EventLog, Mission, RunOptions};
use covey::physics::{tilt_rad, PhysicsModel};
use covey::scenario;

/// The largest tilt of any UAV of `m` now, degrees.
fn max_tilt_deg(m: &Mission) -> f64 {
    (0..m.uavs().len())
        .map(|i| tilt_rad(m.world().uav_attitude(i)).to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn every_shipped_scenario_flies_as_quadrotors_without_a_flip() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    for path in names {
        let s = scenario::load(&path)
            .unwrap_or_else(|e| panic!("{e}"))
            .edited(|f| f.physics.model = PhysicsModel::Quadrotor)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (seconds, every) = match s.fleet().len() {
            n if n > 20_000 => (0.05, 3),
            n if n > 2000 => (0.3, 12),
            n if n > 100 => (2.0, 48),
            _ => (60.0, 4),
        };
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
        let mut worst: f64 = 0.0;
        let steps = (seconds / s.physics().dt_s).round() as u64;
        for k in 0..steps {
            if m.ended().is_some() {
                break;
            }
            m.step()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            if k % every == 0 {
                worst = worst.max(max_tilt_deg(&m));
            }
        }
        worst = worst.max(max_tilt_deg(&m));
        assert!(
            worst < 60.0,
            "{}: a quadrotor tilted {worst:.1}°",
            path.display()
        );
        for i in 0..m.uavs().len() {
            assert!(m.uav_position(i).is_finite(), "{}: UAV {i}", path.display());
            assert!(m.world().is_quadrotor(i), "{}: UAV {i}", path.display());
        }
        eprintln!(
            "{}: {seconds} s as quadrotors, max tilt {worst:.1}°",
            path.display()
        );
    }
}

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
        let seconds = match s.fleet().len() {
            n if n > 20_000 => 0.1,
            n if n > 2000 => 0.5,
            _ => 3.0,
        };
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::in_memory());
        m.run(Some(seconds), |_| {})
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!((m.time_s() - seconds).abs() < 1e-6 || m.ended().is_some());
        for i in 0..m.uavs().len() {
            assert!(m.uav_position(i).is_finite(), "{}: UAV {i}", path.display());
        }
        match s.name() {
            "swarm-1k" => assert_eq!(m.uavs().len(), 1000),
            "swarm-1k-quad" => {
                assert_eq!(m.uavs().len(), 1000);
                assert!((0..1000).all(|i| m.world().is_quadrotor(i)));
            }
            "swarm-10k" => {
                assert_eq!(m.uavs().len(), 10_000);
                assert!((s.physics().dt_s - 1.0 / 120.0).abs() < 1e-12);
            }
            "swarm-100k" => {
                assert_eq!(m.uavs().len(), 100_000);
                assert!((s.physics().dt_s - 1.0 / 120.0).abs() < 1e-12);
            }
            _ => {}
        }
    }
}
