//! What a built scenario cannot do, said before it runs (issue 26): warnings for a target no
//! sensor can ever see (MODEL.md §2b), a requirement beyond what the whole fleet holds (§3's
//! resource term), a `game.snr_threshold` no coalition can reach (§8) and a `game.kappa` under
//! which the slowest UAV cannot cross the field in time (§3's deadline). (A `game.trust_min`
//! that filters a UAV for keeping its first promise is an error of the checker, MODEL.md §7b.)
//! Each is a
//! [`Finding`] located at the key to change, one per cause: the targets sharing a cause are
//! listed in one warning.
//!
//! [`snr_bound`] and [`kappa_needed`] are the bounds themselves, for any caller that explains an
//! infeasible target. `sight` holds the sensor check, `relay` the SNR bound. Pure functions of
//! the built scenario; it depends on the model, comms' exact solver and the scenario's own
//! types, never on the mission.

mod relay;
mod sight;

pub use relay::{favourable_point, snr_bound};

use super::file::{ResourceVector, ScenarioFile};
use super::problems::Finding;
use super::{FieldPath, Scenario};
use crate::io::significant as sig;
use crate::model::{TaskId, UavId};

/// Ids a warning lists before it says "and N more".
const IDS_SHOWN: usize = 10;

/// Every foresight warning of `s`: unseeable targets, then resource shortfalls, the SNR
/// threshold and the deadline.
pub(super) fn warnings(s: &Scenario) -> Vec<Finding> {
    let mut out = Vec::new();
    sight::unseeable(s, &mut out);
    short_of_resources(s, &mut out);
    relay::snr_out_of_reach(s, &mut out);
    if let Some(w) = deadline(s) {
        out.push(w);
    }
    out
}

/// What `game.kappa` must be for the slowest UAV to cross the field within the deadline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KappaNeed {
    /// `v̄ · d_max / (ρ · v_min)`: the least `κ` with `d_max / v_min ≤ κ ρ / v̄`.
    pub kappa: f64,
    /// The slowest UAV (the lowest id among equals).
    pub slowest: UavId,
    /// Its speed `v_min`, m/s.
    pub slowest_speed_mps: f64,
    /// `v̄`, the fleet's mean max speed, m/s.
    pub mean_speed_mps: f64,
    /// `d_max = √((2ρ)² + altitude_max²)`, the farthest a member can be from a target in the
    /// field, metres.
    pub d_max_m: f64,
}

/// The `κ` under which the slowest UAV cannot cross the field in time (MODEL.md §3: `δ = d/v_i`
/// against `f_δ(ρ) = κ ρ / v̄`, with the fleet's speeds as built); `None` for an empty fleet.
pub fn kappa_needed(s: &Scenario) -> Option<KappaNeed> {
    // The fleet is sorted by id, so the first of equal speeds is the lowest id.
    let slowest = s
        .fleet
        .iter()
        .min_by(|a, b| a.speed_mps.total_cmp(&b.speed_mps))?;
    let mean = s.fleet.iter().map(|u| u.speed_mps).sum::<f64>() / s.fleet.len() as f64;
    let rho = s.field.radius_m;
    let d_max = (2.0 * rho).hypot(s.field.altitude_max_m);
    Some(KappaNeed {
        kappa: mean * d_max / (rho * slowest.speed_mps),
        slowest: slowest.id,
        slowest_speed_mps: slowest.speed_mps,
        mean_speed_mps: mean,
        d_max_m: d_max,
    })
}

// ---------------------------------------------------------------------------------------------
// 2. Requirements beyond the fleet.

fn short_of_resources(s: &Scenario, out: &mut Vec<Finding>) {
    let types = s.resources.len();
    let mut held = vec![0.0; types];
    let mut has = vec![false; types];
    for u in &s.fleet {
        for (j, a) in u.resources.iter().enumerate().take(types) {
            held[j] += a.max();
            has[j] |= a.max() > 0.0;
        }
    }
    // Per type: the targets short of it, with what each needs.
    let mut short: Vec<Vec<(TaskId, f64)>> = vec![Vec::new(); types];
    for t in &s.targets {
        for (j, a) in t.requirement.iter().enumerate().take(types) {
            let need = a.min();
            let missing = if s.resources[j].consumable {
                need > held[j]
            } else {
                need > 0.0 && !has[j]
            };
            if missing {
                short[j].push((t.id, need));
            }
        }
    }
    for (j, list) in short.into_iter().enumerate() {
        let Some(&(first, _)) = list.first() else {
            continue;
        };
        let name = &s.resources[j].name;
        let ids: Vec<TaskId> = list.iter().map(|x| x.0).collect();
        let them = if ids.len() == 1 { "it" } else { "them" };
        let message = if s.resources[j].consumable {
            let lo = list.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
            let hi = list.iter().map(|x| x.1).fold(0.0, f64::max);
            let need = if lo == hi {
                written(lo)
            } else {
                format!("{} to {}", written(lo), written(hi))
            };
            format!(
                "{} {} at least {need} of `{name}` (the requirement's minimum), but the whole \
                 fleet holds at most {} (every UAV's largest amount, summed): no coalition can \
                 cover {them}; lower the requirement to {} or less, or add UAVs carrying `{name}`",
                listed("target", &ids),
                if ids.len() == 1 { "needs" } else { "need" },
                sig(held[j]),
                sig_down(held[j])
            )
        } else {
            format!(
                "{} {} `{name}` (a capability, not consumed), but no UAV has it (held: 0): no \
                 coalition can cover {them}; give some UAV `{name}` = 1 or drop it from the \
                 requirement",
                listed("target", &ids),
                if ids.len() == 1 { "needs" } else { "need" },
            )
        };
        out.push(Finding {
            path: requirement_path(&s.file, first.get(), j, name),
            message,
        });
    }
}

/// The key of target `id`'s requirement for type `j`: its `[[target]]` entry or the generator.
fn requirement_path(f: &ScenarioFile, id: u32, j: usize, name: &str) -> FieldPath {
    let (base, vector) = match f.target.iter().position(|t| t.id == id) {
        Some(n) => (FieldPath::key("target").i(n), &f.target[n].requirement),
        None => match &f.target_generator {
            Some(g) => (FieldPath::key("target_generator"), &g.requirement),
            None => return FieldPath::key("target"),
        },
    };
    let req = base.k("requirement");
    match vector {
        ResourceVector::List(_) => req.i(j),
        ResourceVector::Named(v) if v.iter().any(|(k, _)| k == name) => req.k(name),
        ResourceVector::Named(_) => req,
    }
}

// ---------------------------------------------------------------------------------------------
// 4. A deadline the slowest UAV cannot meet.

fn deadline(s: &Scenario) -> Option<Finding> {
    let need = kappa_needed(s)?;
    let kappa = s.game.kappa;
    if kappa >= need.kappa {
        return None;
    }
    let rho = s.field.radius_m;
    let message = format!(
        "game.kappa = {} gives a deadline f_δ = κρ/v̄ = {} s (ρ = {} m, v̄ = {} m/s, the fleet's \
         mean speed), but UAV {}, the slowest at {} m/s, needs {} s to cross the field \
         (d_max = √((2ρ)² + altitude_max²) = {} m); raise game.kappa to {} or more \
         (κ ≥ v̄·d_max/(ρ·v_min)), or speed up the slowest UAVs",
        written(kappa),
        sig(kappa * rho / need.mean_speed_mps),
        written(rho),
        sig(need.mean_speed_mps),
        need.slowest,
        sig(need.slowest_speed_mps),
        sig(need.d_max_m / need.slowest_speed_mps),
        sig(need.d_max_m),
        sig_up(need.kappa)
    );
    Some(Finding {
        path: FieldPath::key("game").k("kappa"),
        message,
    })
}

// ---------------------------------------------------------------------------------------------
// Helpers.

/// An `f64` ordered by `total_cmp`, to key maps.
#[derive(Clone, Copy, Debug)]
struct OrdF64(f64);

impl PartialEq for OrdF64 {
    fn eq(&self, o: &Self) -> bool {
        self.0.total_cmp(&o.0).is_eq()
    }
}
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// `target 3`, `targets 1, 2 and 3`, or the first [`IDS_SHOWN`] `and N more`.
fn listed<T: std::fmt::Display>(noun: &str, ids: &[T]) -> String {
    match ids {
        [] => format!("no {noun}"),
        [one] => format!("{noun} {one}"),
        _ => {
            let shown: Vec<String> = ids.iter().take(IDS_SHOWN).map(T::to_string).collect();
            if ids.len() > IDS_SHOWN {
                format!(
                    "{noun}s {} and {} more",
                    shown.join(", "),
                    ids.len() - IDS_SHOWN
                )
            } else {
                let (last, rest) = shown.split_last().expect("two or more");
                format!("{noun}s {} and {last}", rest.join(", "))
            }
        }
    }
}

/// `x` as a scenario writes it, in full: `0.05`, `22`, `1e6`, `2.5e-5`.
fn written(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `x` rounded to three significant digits in `dir` (+1 up, −1 down), so that a suggested
/// setting still satisfies the bound it is written from.
fn sig_rounded(x: f64, dir: f64) -> String {
    if x <= 0.0 || !x.is_finite() {
        return sig(x);
    }
    let step = 10f64.powi(x.log10().floor() as i32 - 2);
    let q = x / step;
    // A quotient a rounding error away from an integer is that integer.
    let q = if (q - q.round()).abs() < 1e-9 {
        q.round()
    } else if dir > 0.0 {
        q.ceil()
    } else {
        q.floor()
    };
    sig(q * step)
}

fn sig_up(x: f64) -> String {
    sig_rounded(x, 1.0)
}

fn sig_down(x: f64) -> String {
    sig_rounded(x, -1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(sig(0.8000000000000002), "0.8");
        assert_eq!(sig(2375.3), "2375");
        assert_eq!(sig(2.953), "2.95");
        assert_eq!(sig(1.5e9), "1.50e9");
        assert_eq!(sig_up(2.0224), "2.03");
        assert_eq!(sig_up(2.02), "2.02");
        assert_eq!(sig_down(0.8), "0.8");
        assert_eq!(sig_down(0.12345), "0.123");
        assert_eq!(listed("target", &[4]), "target 4");
        assert_eq!(listed("target", &[1, 2, 3]), "targets 1, 2 and 3");
        let many: Vec<u32> = (1..=13).collect();
        assert_eq!(
            listed("target", &many),
            "targets 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 and 3 more"
        );
    }
}
