//! The relay-SNR bound of a target (MODEL.md §8) and the warning for a `game.snr_threshold`
//! above it: the fleet as relays straight above the target, channels at their mean gains, solved
//! by comms' exact rule.

use super::{listed, sig, sig_down, written, OrdF64};
use crate::comms::{self, CommsError, CommsSettings, Relay, SolverKind, C64};
use crate::model::TaskId;
use crate::scenario::problems::Finding;
use crate::scenario::{FieldPath, Scenario};
use glam::DVec3;
use std::collections::BTreeMap;

/// The point of the field's disc nearest the base station, on the ground: where a target placed
/// at random is most favourably placed for relaying to the base.
pub fn favourable_point(s: &Scenario) -> DVec3 {
    let b = s.base.position;
    let r = b.x.hypot(b.y);
    let scale = if r > s.field.radius_m {
        s.field.radius_m / r
    } else {
        1.0
    };
    DVec3::new(b.x * scale, b.y * scale, 0.0)
}

/// The relay SNR no coalition for a target at `target` can beat in expectation (MODEL.md §8):
/// the exact optimum `SNR*` with every UAV of the fleet relaying at its full power (the
/// largest `power_max_w` of its entry), each straight above the target at
/// `field.altitude_min_m`, with every channel at its mean gain (`|h|²` the variance
/// `(d₀/d)^η`, no fading). Linear. An error only for inputs validation already rejects.
pub fn snr_bound(s: &Scenario, target: DVec3) -> Result<f64, CommsError> {
    Relays::of(s).snr(s, distances(s, target))
}

/// The distances of a relay straight above `target` at `field.altitude_min_m` to the target
/// and to the base.
fn distances(s: &Scenario, target: DVec3) -> (f64, f64) {
    let above = DVec3::new(target.x, target.y, s.field.altitude_min_m);
    (above.distance(target), above.distance(s.base.position))
}

/// The fleet as relays at one point: `(noise, full power, how many)`, UAVs of the same noise
/// and power cap being the same relay there.
struct Relays(Vec<(f64, f64, u64)>);

impl Relays {
    fn of(s: &Scenario) -> Self {
        let mut classes: BTreeMap<(OrdF64, OrdF64), u64> = BTreeMap::new();
        for u in &s.file.uav {
            *classes
                .entry((OrdF64(u.noise), OrdF64(u.power_max_w.max())))
                .or_insert(0) += u64::from(u.count);
        }
        Relays(
            classes
                .into_iter()
                .map(|((noise, power), n)| (noise.0, power.0, n))
                .collect(),
        )
    }

    /// `SNR*` with every relay `d_tu` from the target and `d_ub` from the base. It falls as
    /// either distance grows: at any powers `P_i` the SNR is `(Σ s_i)² / (Σ n_i + σ²)` with
    /// `s_i = |h_UB| √P_i |h_TU| / √(|h_TU|² + σ_i²)` rising and `n_i = |h_UB|² P_i σ_i² /
    /// (|h_TU|² + σ_i²)` falling in `|h_TU|`, and both scaling as `|h_UB|²` against a fixed
    /// `σ²`; the variances fall with distance.
    fn snr(&self, s: &Scenario, (d_tu, d_ub): (f64, f64)) -> Result<f64, CommsError> {
        let gain = |d: f64| {
            let h = comms::variance(d, true, &s.comms).sqrt();
            // As a drawn channel: a part too small to square is 0 (comms::InputRange::Channel).
            if h < comms::MAGNITUDE_MIN {
                0.0
            } else {
                h
            }
        };
        let (g_tu, g_ub) = (gain(d_tu), gain(d_ub));
        let relays: Vec<Relay> = self
            .0
            .iter()
            .map(|&(noise, power_max_w, n)| equivalent_relay(g_tu, g_ub, noise, power_max_w, n))
            .collect();
        let exact = CommsSettings {
            solver: SolverKind::Exact,
            ..s.comms
        };
        comms::solve(&relays, s.base.noise, &exact).map(|b| b.snr)
    }
}

/// `n` identical relays (channel magnitudes `g_tu`, `g_ub`, noise `σ_i²`, cap `P`) as one relay
/// with the same optimum. The exact rule gives identical relays the same `x_i` (they share
/// `ρ_i`, and a prefix cannot end between equal `ρ`s), so together they are one relay with
/// `a' = n·a`, `b' = n·b`, `u' = u`: both channels scaled by `√n` (`a ∝ |h_UB||h_TU|`,
/// `b = |h_UB|²`) and the cap raised to `u²·c'` so that `√(P'/c') = u`.
fn equivalent_relay(g_tu: f64, g_ub: f64, noise: f64, power_max_w: f64, n: u64) -> Relay {
    let one = Relay {
        h_tu: C64::new(g_tu, 0.0),
        h_ub: C64::new(g_ub, 0.0),
        noise,
        power_max_w,
    };
    if n <= 1 {
        return one;
    }
    let root = (n as f64).sqrt();
    let mut joint = Relay {
        h_tu: one.h_tu * root,
        h_ub: one.h_ub * root,
        ..one
    };
    let u = one.weight_cap();
    joint.power_max_w = u * u * joint.c();
    joint
}

pub(super) fn snr_out_of_reach(s: &Scenario, out: &mut Vec<Finding>) {
    let threshold = s.game.snr_threshold;
    let relays = Relays::of(s);
    let below = |d: (f64, f64)| relays.snr(s, d).ok().filter(|&snr| threshold > snr);
    // (target, SNR*, placed at random) for every target the threshold is above.
    let mut failing: Vec<(TaskId, f64, bool)> = Vec::new();
    if s.targets.iter().any(|t| t.position.is_none()) {
        if let Some(snr) = below(distances(s, favourable_point(s))) {
            let drawn = s.targets.iter().filter(|t| t.position.is_none());
            failing.extend(drawn.map(|t| (t.id, snr, true)));
        }
    }
    // Fixed targets by their distance to the relays above them, then to the base: SNR* falls
    // along each group (Relays::snr), so the targets out of reach are a suffix, found by
    // bisection.
    let mut groups: BTreeMap<OrdF64, Vec<(f64, TaskId)>> = BTreeMap::new();
    for t in &s.targets {
        if let Some(p) = t.position {
            let (d_tu, d_ub) = distances(s, p);
            groups.entry(OrdF64(d_tu)).or_default().push((d_ub, t.id));
        }
    }
    for (OrdF64(d_tu), mut group) in groups {
        group.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let first = group.partition_point(|&(d_ub, _)| below((d_tu, d_ub)).is_none());
        if let Some(snr) = group.get(first).and_then(|&(d_ub, _)| below((d_tu, d_ub))) {
            // The nearest of the suffix has the best SNR*; the rest are shown with it.
            failing.push((group[first].1, snr, false));
            failing.extend(group[first + 1..].iter().map(|&(_, id)| (id, 0.0, false)));
        }
    }
    failing.sort_by_key(|x| x.0);
    let Some(&(best_id, best, random)) = failing
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
    else {
        return;
    };
    let ids: Vec<TaskId> = failing.iter().map(|x| x.0).collect();
    let at = if ids.len() == s.targets.len() {
        "every target".to_string()
    } else {
        listed("target", &ids)
    };
    let p = favourable_point(s);
    let place = if random {
        format!(
            " (a target placed at random, at its most favourable place: the field's point \
             nearest the base, [{}, {}, 0])",
            sig(p.x),
            sig(p.y)
        )
    } else if ids.len() > 1 {
        format!(" (target {best_id}, the best of them)")
    } else {
        String::new()
    };
    let fleet = match s.fleet.len() {
        1 => "the fleet's one UAV".to_string(),
        n => format!("all {n} UAVs"),
    };
    let message = format!(
        "no coalition can reach game.snr_threshold = {} ({}) at {at}: with {fleet} relaying at \
         full power from straight above the target at field.altitude_min_m = {} m, channel \
         gains at their means (MODEL.md §8), the exact optimum is SNR* = {} ({}){place}; lower \
         game.snr_threshold to {} or less, or give the UAVs more relay power",
        written(threshold),
        crate::io::decibels(threshold),
        written(s.field.altitude_min_m),
        sig(best),
        crate::io::decibels(best),
        sig_down(best)
    );
    out.push(Finding {
        path: FieldPath::key("game").k("snr_threshold"),
        message,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three identical relays (h_tu = h_ub = 1, σ_i² = 1, P = 2) are one relay of the same
    /// optimum: each has a = b = 1, c = 2, u = 1, ρ = 1; with σ² = 1, prefix {1}: λ = 2 ≥ ρ_2,
    /// prefix {1,2}: λ = 3/2 ≥ ρ_3, so all saturate: SNR* = 3²/(1 + 3) = 9/4.
    #[test]
    fn identical_relays_are_one_relay() {
        let settings = CommsSettings::default();
        let one = equivalent_relay(1.0, 1.0, 1.0, 2.0, 1);
        let three = comms::solve(&[one; 3], 1.0, &settings).unwrap().snr;
        assert!((three - 2.25).abs() < 1e-12, "{three}");
        let joint = equivalent_relay(1.0, 1.0, 1.0, 2.0, 3);
        let snr = comms::solve(&[joint], 1.0, &settings).unwrap().snr;
        assert!((snr - three).abs() < 1e-12, "{snr}");
        // Mixed with a different relay, still the same as the expanded list.
        let other = equivalent_relay(0.5, 2.0, 0.5, 7.0, 1);
        let expanded = comms::solve(&[one, other, one, one], 1.0, &settings)
            .unwrap()
            .snr;
        let grouped = comms::solve(&[joint, other], 1.0, &settings).unwrap().snr;
        assert!(
            (expanded - grouped).abs() < 1e-12 * expanded,
            "{expanded} {grouped}"
        );
    }
}
