//! The mission tests' scenario, built as a value through `covey::scenario::from_file` (the same
//! validation and defaults as a file): one resource type `r1`, a game that forms coalitions
//! readily (`kappa = 10`, `snr_threshold = 0.001`), one static target at the origin, and the UAVs
//! each test places. It depends only on covey's scenario types.

use covey::model::ResourceType;
use covey::scenario::{self, Field, ResourceVector, Scenario, ScenarioFile};
use covey::scenario::{TargetSpec, UavSpec};

/// The field: horizontal radius and the altitude band, metres.
pub fn field(radius_m: f64, altitude_min_m: f64, altitude_max_m: f64) -> Field {
    Field {
        radius_m,
        altitude_min_m,
        altitude_max_m,
    }
}

/// A scenario with resource `r1`, `kappa = 10`, `snr_threshold = 0.001`, a mission of
/// `duration_s` and target 1 at the origin needing `requirement` of `r1`; no UAVs yet.
pub fn one_target(
    name: &str,
    seed: u64,
    field: Field,
    duration_s: f64,
    requirement: f64,
) -> ScenarioFile {
    let mut f = ScenarioFile::new(name, seed);
    f.field = field;
    f.resource.push(ResourceType::new("r1"));
    f.game.kappa = 10.0;
    f.game.snr_threshold = 0.001;
    f.mission.duration_s = duration_s;
    let mut target = TargetSpec::new(1, ResourceVector::fixed(&[requirement]));
    target.position = Some([0.0; 3]);
    f.target.push(target);
    f
}

/// UAV `id` at `position` carrying `r1` of the one resource and a 50 m sphere sensor, every
/// other key at its default.
/// The position is rounded to the millimetre, as these tests' scenarios were written.
pub fn uav(id: u32, position: [f64; 3], r1: f64) -> UavSpec {
    let mut u = UavSpec::new(ResourceVector::fixed(&[r1]));
    u.id = Some(id);
    u.position = Some(position.map(|x| (x * 1e3).round() / 1e3));
    // These tests were written for the first sensor model: a sphere of 50 m.
    u.sensing_radius_m = Some(50.0);
    u
}

/// The validated scenario of `file`; panics with the validation error.
pub fn build(file: ScenarioFile) -> Scenario {
    let origin = format!("test scenario `{}`", file.scenario.name);
    scenario::from_file(file, &origin).unwrap_or_else(|e| panic!("{e}"))
}
