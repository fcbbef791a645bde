//! Scenarios as a first-time author writes them from the README's example alone (issue 26):
//! a field, a base, one to three resource types (a capability among them now and then), one
//! to three `[[uav]]` templates of 3–14 UAVs each, two to six targets, and no `[game]`,
//! `[comms]`, `[mission]` or `[physics]` section, so every one of those settings is at its
//! default. They are what the calibrated defaults (MODEL.md §10) are measured on
//! (`cargo run --release --example calibrate_defaults`) and what `tests/authored_scenarios.rs`
//! flies.
//!
//! The fleet can cover its targets: each target needs at most a third of what the fleet holds
//! of a type, and all targets together at most 70 % of it (counting each UAV's least draw), and
//! the field grows with the fleet (radius 120 m × √UAVs, within 300–900 m), with the base at
//! its centre or on its rim. Every draw comes from the stream `(seed, AuthoredScenario)`.

use crate::model::ResourceType;
use crate::rng::{self, Purpose};
use crate::scenario::{Amount, Motion, ResourceVector, ScenarioFile, TargetSpec, UavSpec};
use rand::RngCore;

/// The resource names an author would pick, in order.
const NAMES: [&str; 3] = ["fuel", "water", "medkit"];

/// What the targets of an authored scenario may need of the fleet's least holdings: each one
/// at most this share of a type…
pub const TARGET_SHARE_MAX: f64 = 1.0 / 3.0;
/// … and all of them together at most this share.
pub const TARGETS_SHARE_MAX: f64 = 0.7;

/// The scenario an author would write, number `seed`.
pub fn authored(seed: u64) -> ScenarioFile {
    let mut r = rng::stream(seed, Purpose::AuthoredScenario, &[]);
    let int = |lo: u64, hi: u64, r: &mut rand_chacha::ChaCha8Rng| lo + r.next_u64() % (hi - lo + 1);
    let mut f = ScenarioFile::new(format!("authored-{seed}"), seed);
    let types = int(1, 3, &mut r) as usize;
    for name in NAMES.iter().take(types) {
        f.resource.push(ResourceType::new(*name));
    }
    // A capability (the README's camera) in one scenario of three that has a second type.
    let camera = types >= 2 && r.next_u64() % 3 == 0;
    if camera {
        f.resource.push(ResourceType {
            name: "camera".to_string(),
            consumable: false,
        });
    }
    let templates = int(1, 3, &mut r) as usize;
    let mut least = vec![0.0f64; types];
    let mut cameras = 0u32;
    let mut fleet = 0u32;
    for _ in 0..templates {
        let count = int(3, 14, &mut r) as u32;
        let mut amounts = Vec::new();
        for held in least.iter_mut() {
            let lo = rng::uniform(&mut r, 0.2, 0.6);
            let hi = lo + rng::uniform(&mut r, 0.2, 0.8);
            amounts.push(Amount::Range(round(lo), round(hi)));
            *held += f64::from(count) * round(lo);
        }
        if camera {
            let has = r.next_u64() % 2 == 0;
            amounts.push(Amount::Fixed(if has { 1.0 } else { 0.0 }));
            cameras += if has { count } else { 0 };
        }
        let u = template(count, amounts, &mut r);
        fleet += count;
        f.uav.push(u);
    }
    field_and_base(&mut f, fleet, &mut r);
    let targets = int(2, 6, &mut r) as usize;
    for k in 0..targets {
        let mut need = Vec::new();
        for &held in &least {
            let cap = (TARGET_SHARE_MAX * held).min(TARGETS_SHARE_MAX * held / targets as f64);
            let hi = cap * rng::uniform(&mut r, 0.6, 1.0);
            need.push(Amount::Range(round_down(0.6 * hi), round_down(hi)));
        }
        if camera {
            let wants = cameras > 0 && r.next_u64() % 2 == 0;
            need.push(Amount::Fixed(if wants { 1.0 } else { 0.0 }));
        }
        let mut t = TargetSpec::new(k as u32 + 1, ResourceVector::List(need));
        t.time_s = (rng::uniform(&mut r, 0.0, 120.0)).round();
        if r.next_u64() % 3 == 0 {
            t.motion = Motion::RandomWalk { sigma_mps: 0.5 };
        }
        f.target.push(t);
    }
    f
}

/// The harder set (issue 42): fleets of 50–300 UAVs in one to three templates, two or three
/// consumable types (a camera in one scenario of three), three to ten targets, each needing
/// every type and one of them several UAVs' worth (three to six times a UAV's mean holding).
/// As in [`authored`], each target needs at most [`TARGET_SHARE_MAX`] of what the fleet holds
/// of a type at its least, and all together at most [`TARGETS_SHARE_MAX`]; no section but the
/// README example's, so every game, mission and physics setting is at its default. Every draw
/// comes from the stream `(seed, AuthoredScenario, [1])`.
pub fn authored_large(seed: u64) -> ScenarioFile {
    let mut r = rng::stream(seed, Purpose::AuthoredScenario, &[1]);
    let int = |lo: u64, hi: u64, r: &mut rand_chacha::ChaCha8Rng| lo + r.next_u64() % (hi - lo + 1);
    let mut f = ScenarioFile::new(format!("authored-large-{seed}"), seed);
    let types = int(2, 3, &mut r) as usize;
    for name in NAMES.iter().take(types) {
        f.resource.push(ResourceType::new(*name));
    }
    let camera = r.next_u64() % 3 == 0;
    if camera {
        f.resource.push(ResourceType {
            name: "camera".to_string(),
            consumable: false,
        });
    }
    let fleet_size = int(50, 300, &mut r) as u32;
    let templates = int(1, 3, &mut r) as u32;
    let (mut least, mut mean) = (vec![0.0f64; types], vec![0.0f64; types]);
    let mut cameras = 0u32;
    for k in 0..templates {
        let count = if k + 1 == templates {
            fleet_size - (fleet_size / templates) * (templates - 1)
        } else {
            fleet_size / templates
        };
        let mut amounts = Vec::new();
        for j in 0..types {
            let lo = round(rng::uniform(&mut r, 0.2, 0.6));
            let hi = round(lo + rng::uniform(&mut r, 0.2, 0.8));
            amounts.push(Amount::Range(lo, hi));
            least[j] += f64::from(count) * lo;
            mean[j] += f64::from(count) * 0.5 * (lo + hi);
        }
        if camera {
            let has = r.next_u64() % 2 == 0 || (k + 1 == templates && cameras == 0);
            amounts.push(Amount::Fixed(if has { 1.0 } else { 0.0 }));
            cameras += if has { count } else { 0 };
        }
        let u = template(count, amounts, &mut r);
        f.uav.push(u);
    }
    let mean: Vec<f64> = mean.iter().map(|m| m / f64::from(fleet_size)).collect();
    field_and_base(&mut f, fleet_size, &mut r);
    let targets = int(3, 10, &mut r) as usize;
    for k in 0..targets {
        let big = (r.next_u64() % types as u64) as usize;
        let mut need = Vec::new();
        for j in 0..types {
            let cap =
                (TARGET_SHARE_MAX * least[j]).min(TARGETS_SHARE_MAX * least[j] / targets as f64);
            let hi = if j == big {
                (mean[j] * rng::uniform(&mut r, 3.0, 6.0)).min(cap)
            } else {
                (mean[j] * rng::uniform(&mut r, 0.5, 2.0)).min(cap)
            };
            need.push(Amount::Range(round_down(0.8 * hi), round_down(hi)));
        }
        if camera {
            need.push(Amount::Fixed(if r.next_u64() % 2 == 0 { 1.0 } else { 0.0 }));
        }
        let mut t = TargetSpec::new(k as u32 + 1, ResourceVector::List(need));
        t.time_s = (rng::uniform(&mut r, 0.0, 300.0)).round();
        if r.next_u64() % 3 == 0 {
            t.motion = Motion::RandomWalk { sigma_mps: 0.5 };
        }
        f.target.push(t);
    }
    f
}

/// The field for a fleet of `fleet` (radius 120 m × √UAVs, within 300–900 m), and the base at
/// its centre or (as often) on its rim, where the relays' links are longest.
fn field_and_base(f: &mut ScenarioFile, fleet: u32, r: &mut rand_chacha::ChaCha8Rng) {
    f.field.radius_m = (120.0 * f64::from(fleet).sqrt())
        .clamp(300.0, 900.0)
        .round();
    if r.next_u64() % 2 == 0 {
        f.base.position = glam::DVec3::new(f.field.radius_m, 0.0, 0.0);
    }
}

/// A `[[uav]]` template of `count` UAVs holding `amounts`: as often as not the README's speed
/// range `[8, 12]` m/s instead of 10, and one in three with 10 W relays.
fn template(count: u32, amounts: Vec<Amount>, r: &mut rand_chacha::ChaCha8Rng) -> UavSpec {
    let mut u = UavSpec::new(ResourceVector::List(amounts));
    u.count = count;
    if r.next_u64() % 2 == 0 {
        u.speed_mps = Amount::Range(8.0, 12.0);
    }
    if r.next_u64() % 3 == 0 {
        u.power_max_w = Amount::Fixed(10.0);
    }
    u
}

/// Rounded to the hundredth, as an author writes amounts.
fn round(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// Rounded down to the hundredth (never above the cap it was drawn under).
fn round_down(x: f64) -> f64 {
    (x * 100.0).floor() / 100.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn authored_scenarios_are_valid_and_within_the_fleet() {
        let small = (0..50).map(authored);
        let large = (0..20).map(authored_large);
        for f in small.chain(large) {
            let name = f.scenario.name.clone();
            let s = crate::scenario::from_file(f.clone(), "authored").unwrap();
            assert!(s.fleet().len() >= 3 && s.targets().len() >= 2);
            for j in 0..s.resources().len() {
                if !s.resources()[j].consumable {
                    continue;
                }
                let least: f64 = s.fleet().iter().map(|u| u.resources[j].min()).sum();
                let total: f64 = s.targets().iter().map(|t| t.requirement[j].max()).sum();
                assert!(total <= TARGETS_SHARE_MAX * least + 1e-9, "{name} type {j}");
                for t in s.targets() {
                    assert!(t.requirement[j].max() <= TARGET_SHARE_MAX * least + 1e-9);
                }
            }
            // No section but the ones the README's example needs.
            assert_eq!(f.game, Default::default());
            assert_eq!(f.mission, Default::default());
            assert_eq!(f.physics, Default::default());
        }
    }
}
