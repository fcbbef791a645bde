//! The mission of one collision-study run: `n` UAVs on a jittered ring around one target, with
//! the run's approach, avoidance, body and world, and the check, before anything is written,
//! that every setting of the study builds a valid scenario. No wgpu, winit or egui here.

use super::{city_around, Body, CollisionsStudy, World, CITY_OFFSET_M};
use crate::model::ResourceType;
use crate::physics::PhysicsModel;
use crate::rng::{stream, uniform, Purpose};
use crate::scenario::{
    self, AirframeChoice, Amount, ResourceVector, ScenarioFile, TargetSpec, UavSpec,
};
use crate::study::{SettingsError, StudyError};

/// The largest coalition the study flies: its ring of UAVs 50–70 m out stays clear of overlap
/// at the default radius, and a run of 64 members takes about a second.
pub const MAX_RING_SIZE: usize = 64;

/// A coalition size out of range; the message names the limit (the caller the flag).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "expected a coalition size of 2 to {MAX_RING_SIZE} members (study::collisions::MAX_RING_SIZE), \
     got {given}"
)]
pub struct RingSizeError {
    /// The size given.
    pub given: usize,
}

/// A coalition size is 2 to [`MAX_RING_SIZE`]; the message names the limit (the caller the
/// flag).
pub fn check_size(n: usize) -> Result<usize, RingSizeError> {
    if !(2..=MAX_RING_SIZE).contains(&n) {
        return Err(RingSizeError { given: n });
    }
    Ok(n)
}

/// The scenario of one run: `n` UAVs on a jittered ring around a target that needs them all,
/// balls of `radius_m` (the point model).
pub fn ring_scenario(
    seed: u64,
    n: usize,
    speed_mps: f64,
    radius_m: f64,
    duration_s: f64,
) -> ScenarioFile {
    ring_of(
        seed,
        n,
        speed_mps,
        Body::Point(radius_m.to_bits()),
        duration_s,
    )
}

/// [`ring_scenario`] of any body.
pub fn ring_of(seed: u64, n: usize, speed_mps: f64, body: Body, duration_s: f64) -> ScenarioFile {
    let mut r = stream(seed, Purpose::UavPlacement, &[n as u64]);
    let mut f = ScenarioFile::new(format!("ring-{n}"), seed);
    f.field.radius_m = 300.0;
    f.field.altitude_min_m = 20.0;
    f.field.altitude_max_m = 60.0;
    f.resource.push(ResourceType::new("r1"));
    f.game.kappa = 10.0;
    f.game.snr_threshold = 0.001;
    f.mission.duration_s = duration_s;
    f.mission.service_time_s = 10.0;
    let mut target = TargetSpec::new(1, ResourceVector::fixed(&[0.1 * n as f64 - 0.05]));
    target.position = Some([0.0; 3]);
    f.target.push(target);
    let ring_m = uniform(&mut r, 50.0, 70.0);
    let phase = uniform(&mut r, 0.0, std::f64::consts::TAU);
    for k in 0..n {
        let jitter = uniform(&mut r, -0.3, 0.3) / n as f64;
        let a = phase + std::f64::consts::TAU * (k as f64 + jitter) / n as f64;
        let z = uniform(&mut r, 35.0, 45.0);
        let mut uav = UavSpec::new(ResourceVector::fixed(&[0.1]));
        uav.id = Some(k as u32 + 1);
        uav.position = Some([ring_m * a.cos(), ring_m * a.sin(), z].map(millimetres));
        uav.sensing_radius_m = Some(100.0);
        uav.speed_mps = Amount::Fixed(speed_mps);
        match body {
            Body::Point(r) => uav.radius_m = Some(f64::from_bits(r)),
            Body::Quadrotor(a) => {
                uav.model = Some(PhysicsModel::Quadrotor);
                uav.airframe = Some(AirframeChoice::Named(a));
                // A quadrotor flies no faster than its airframe (the scenario would warn).
                uav.speed_mps = Amount::Fixed(speed_mps.min(a.airframe().max_speed_mps));
            }
        }
        f.uav.push(uav);
    }
    f
}

/// `x` metres rounded to the millimetre, as the ring's positions have always been written.
fn millimetres(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

impl CollisionsStudy {
    /// Every speed, body and world builds a valid mission scenario (the checker's own rules:
    /// speeds and radii within the scenario's ranges, the ring's bodies apart), each tried on
    /// the largest coalition with replicate 0's seed and the defaults' speed and body for the
    /// others, so the message names the flag and the value at fault; then the study's first
    /// setting as given. All before anything is written (issue 44, case 10). With `fit`, ten
    /// times α5 (the effect run's largest) must be a valid `game.alpha5`.
    pub(super) fn check_missions(&self) -> Result<(), StudyError> {
        let c = &self.config;
        let d = super::CollisionsConfig::default();
        let (speed, body) = (d.speeds_mps[0], Body::Point(d.radii_m[0].to_bits()));
        let largest = c.sizes.iter().copied().max().unwrap_or(2);
        // One probe: this config with one speed, one body, one world and the largest size.
        let probe = |speed: f64, body: Body, world: Option<World>| CollisionsStudy {
            config: super::CollisionsConfig {
                speeds_mps: vec![speed],
                sizes: vec![largest],
                worlds: world.map(|w| vec![w]),
                ..c.clone()
            },
            bodies: vec![body],
        };
        let mut tries: Vec<(String, CollisionsStudy)> = Vec::new();
        for &v in &c.speeds_mps {
            tries.push((
                format!("--speeds (speeds_mps) {}", scenario::num(v)),
                probe(v, body, None),
            ));
        }
        for &b in &self.bodies {
            let flag = match b {
                Body::Point(r) => format!("--radii (radii_m) {}", scenario::num(f64::from_bits(r))),
                Body::Quadrotor(a) => format!("--airframes {}", a.name()),
            };
            tries.push((flag, probe(speed, b, None)));
        }
        for &w in c.worlds.iter().flatten() {
            tries.push((format!("--world {}", w.name()), probe(speed, body, Some(w))));
        }
        let first = probe(
            c.speeds_mps[0],
            self.bodies[0],
            c.worlds.as_ref().map(|w| w[0]),
        );
        tries.push(("the first setting".into(), first));
        let seed = crate::study::run_seed(c.seed, 0);
        for (flag, study) in tries {
            if let Err(e) = scenario::from_file(study.file_at(&[0; 7], seed), "ring scenario") {
                let first = e
                    .issues()
                    .first()
                    .map_or(e.to_string(), |i| format!("{}: {}", i.field, i.message));
                return Err(StudyError::settings(
                    "collisions",
                    SettingsError::InvalidMission {
                        flag,
                        uavs: largest,
                        first,
                        more: e.issues().len().saturating_sub(1),
                    },
                ));
            }
        }
        if c.fit {
            let paper = scenario::resolve("paper").map_err(StudyError::Scenario)?;
            if let Err(e) = paper.edited(|f| f.game.alpha5 = 10.0 * c.alpha5) {
                return Err(StudyError::settings(
                    "collisions",
                    SettingsError::InvalidEffect {
                        alpha5: c.alpha5,
                        error: e,
                    },
                ));
            }
        }
        Ok(())
    }

    /// The mission file of the run at grid place `at` (world, approach, avoidance, speed, body,
    /// size, replicate) with scenario seed `seed`.
    pub(super) fn file_at(&self, at: &[usize; 7], seed: u64) -> ScenarioFile {
        let c = &self.config;
        let [w, a, v, sp, b, n, _] = *at;
        let world = c.worlds.as_ref().map(|_| c.worlds()[w]);
        let mut file = ring_of(
            seed,
            c.sizes[n],
            c.speeds_mps[sp],
            self.bodies[b],
            c.duration_s,
        );
        file.mission.approach = c.approaches[a];
        file.mission.avoidance = c.avoidance[v];
        file.physics.level_of_detail = c.level_of_detail;
        if world == Some(World::City) {
            let shift = |p: &mut Option<[f64; 3]>| {
                if let Some(x) = p {
                    x[0] += CITY_OFFSET_M;
                    x[1] += CITY_OFFSET_M;
                }
            };
            file.uav.iter_mut().for_each(|u| shift(&mut u.position));
            file.target.iter_mut().for_each(|t| shift(&mut t.position));
            file.city = Some(city_around());
        }
        file
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetres_round_as_three_decimals_written_and_read_back() {
        let mut r = stream(1, Purpose::UavPlacement, &[0]);
        for _ in 0..100_000 {
            let x = uniform(&mut r, -80.0, 80.0);
            let written: f64 = format!("{x:.3}").parse().unwrap();
            assert_eq!(millimetres(x).to_bits(), written.to_bits(), "{x:?}");
        }
    }
}
