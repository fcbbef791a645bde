//! Scenario validation after parsing: one function per section, each reporting every problem it
//! finds as a [`Finding`] (the field's path and the message), in file order.
//!
//! It reads only the parsed file types and the settings' own range checks; never the mission or
//! physics' world.

use super::file::{Amount, BehaviourName, Motion, ResourceVector, ScenarioFile, UavSpec};
use super::limits::MAX_SPEED_MPS;
use super::problems::{num, Problems, MAX_ID};
use super::FieldPath;
use crate::comms::InputRange;
use crate::model::{amount_ok, ResourceType, SettingError, AMOUNT_EXPECTED};
use crate::physics::PhysicsModel;
use std::collections::{BTreeMap, BTreeSet};

/// The UAV ids a fleet takes, as disjoint ranges `start → (end, entry)`: checked and looked up
/// without one allocation per UAV, so that `count = 1000000000` costs no more than `count = 1`.
#[derive(Debug, Default)]
pub(super) struct FleetIds(BTreeMap<u64, (u64, usize)>);

impl FleetIds {
    /// Whether some entry makes UAV `id`.
    pub(super) fn contains(&self, id: u32) -> bool {
        let id = u64::from(id);
        self.0
            .range(..=id)
            .next_back()
            .is_some_and(|(_, &(end, _))| id < end)
    }

    /// Takes ids `first..end` for entry `n`; returns the parts that earlier entries already
    /// took, ascending, as `(first, end, entry)`.
    fn claim(&mut self, first: u64, end: u64, n: usize) -> Vec<(u64, u64, usize)> {
        let mut taken: Vec<(u64, u64, usize)> = self
            .0
            .range(..end)
            .rev()
            .take_while(|(_, &(e, _))| e > first)
            .map(|(&s, &(e, m))| (s.max(first), e.min(end), m))
            .collect();
        taken.reverse();
        let mut from = first;
        for &(a, b, _) in &taken {
            if from < a {
                self.0.insert(from, (a, n));
            }
            from = b;
        }
        if from < end {
            self.0.insert(from, (end, n));
        }
        taken
    }
}

fn expect(
    problems: &mut Problems,
    ok: bool,
    path: FieldPath,
    expected: &str,
    got: impl std::fmt::Display,
) {
    if !ok {
        problems.push(path, format!("expected {expected}, got {got}"));
    }
}

fn check_amount(p: &mut Problems, path: FieldPath, a: Amount, positive: bool) {
    // Amounts, speeds and power caps share model::amount_ok's range, so a ratio, a travel time
    // or an E.F. built from them stays finite.
    let what = if positive {
        "a number in [1e-12, 1e12]"
    } else {
        AMOUNT_EXPECTED
    };
    let good = |x: f64| amount_ok(x) && (!positive || x > 0.0);
    match a {
        Amount::Fixed(x) => expect(p, good(x), path, what, num(x)),
        Amount::Range(lo, hi) => {
            expect(p, good(lo), path.i(0), what, num(lo));
            expect(p, good(hi), path.i(1), what, num(hi));
            expect(
                p,
                lo <= hi,
                path,
                "a range [min, max] with min ≤ max",
                format!("[{}, {}]", num(lo), num(hi)),
            );
        }
    }
}

/// Resolves a resource vector to one amount per type, reporting wrong lengths and unknown names.
/// Whether a requirement can be told all zero: there are resource types and a list gives one
/// amount for each (otherwise its length error, or the missing `[[resource]]`, is the one
/// message; "all zero" beside it would be a second, wrong one).
fn countable(v: &ResourceVector, types: &[ResourceType]) -> bool {
    !types.is_empty() && !matches!(v, ResourceVector::List(l) if l.len() != types.len())
}

pub(super) fn resolve_vector(
    p: &mut Problems,
    path: FieldPath,
    v: &ResourceVector,
    types: &[ResourceType],
) -> Vec<Amount> {
    let mut out = vec![Amount::Fixed(0.0); types.len()];
    match v {
        ResourceVector::List(list) => {
            if list.len() != types.len() {
                p.push(
                    path.clone(),
                    format!(
                        "expected {} amounts (one per [[resource]]), got {}",
                        types.len(),
                        list.len()
                    ),
                );
            }
            for (j, &a) in list.iter().enumerate().take(types.len()) {
                check_amount(p, path.i(j), a, false);
                out[j] = a;
            }
        }
        ResourceVector::Named(named) => {
            for (name, a) in named {
                match types.iter().position(|t| &t.name == name) {
                    Some(j) => {
                        check_amount(p, path.k(name), *a, false);
                        out[j] = *a;
                    }
                    None => {
                        let known: Vec<&str> = types.iter().map(|t| t.name.as_str()).collect();
                        p.push(
                            path.k(name).name(),
                            format!("`{name}` is not a declared resource type; expected one of {known:?}"),
                        );
                    }
                }
            }
        }
    }
    out
}

fn check_point(p: &mut Problems, path: FieldPath, x: [f64; 3]) {
    for (i, &c) in x.iter().enumerate() {
        expect(p, c.is_finite(), path.i(i), "a finite coordinate", num(c));
    }
}

/// Every problem of `f`, section by section in file order, then the limits of
/// [`super::limits`] and the warnings; and the world [`super::world::check`] built on the way,
/// which the build reuses (`None` only where the world has errors).
pub(super) fn validate(f: &ScenarioFile) -> (Problems, Option<crate::physics::Obstacles>) {
    let mut p = Problems::default();
    name(&mut p, f);
    resources(&mut p, f);
    field_and_base(&mut p, f);
    settings(&mut p, f);
    let ids = fleet(&mut p, f);
    let tids = targets(&mut p, f, &ids);
    let generated = f
        .target_generator
        .as_ref()
        .map(|g| target_generator(&mut p, f, g, &tids));
    super::clock::check(&mut p, f, generated);
    super::limits::check(&mut p, f);
    let world = super::world::check(&mut p, f);
    (p, world)
}

/// The longest `[scenario].name`, in characters: it names the output folder `out/NAME/`, and
/// file systems allow 255 bytes a name.
pub const MAX_NAME_CHARS: usize = 100;

/// `[scenario].name`: at most [`MAX_NAME_CHARS`] characters, at least one a letter or digit, so
/// that every scenario has an output folder of its own (`""`, `"."`, `".."` all went to
/// `out/scenario/`).
fn name(p: &mut Problems, f: &ScenarioFile) {
    let n = &f.scenario.name;
    let chars = n.chars().count();
    expect(
        p,
        chars <= MAX_NAME_CHARS && n.chars().any(|c| c.is_alphanumeric()),
        FieldPath::key("scenario").k("name"),
        "a name of 1 to 100 characters with at least one letter or digit (it names the \
         output folder out/NAME/)",
        if chars > MAX_NAME_CHARS {
            format!("{chars} characters")
        } else {
            format!("{n:?}")
        },
    );
}

/// `[[resource]]`: at least one, named, names unique.
fn resources(p: &mut Problems, f: &ScenarioFile) {
    expect(
        p,
        !f.resource.is_empty(),
        FieldPath::key("resource"),
        "at least one [[resource]]",
        "none",
    );
    let mut names = BTreeSet::new();
    for (j, r) in f.resource.iter().enumerate() {
        let path = FieldPath::key("resource").i(j).k("name");
        expect(
            p,
            !r.name.is_empty(),
            path.clone(),
            "a non-empty name",
            "\"\"",
        );
        if !names.insert(r.name.as_str()) {
            p.push(path, format!("duplicate resource name `{}`", r.name));
        }
    }
}

/// `[field]` and `[base]`.
fn field_and_base(p: &mut Problems, f: &ScenarioFile) {
    let fp = FieldPath::key("field");
    expect(
        p,
        f.field.radius_m.is_finite() && f.field.radius_m > 0.0,
        fp.k("radius_m"),
        "a finite number > 0",
        f.field.radius_m,
    );
    expect(
        p,
        f.field.altitude_min_m.is_finite() && f.field.altitude_min_m >= 0.0,
        fp.k("altitude_min_m"),
        "a finite number ≥ 0",
        f.field.altitude_min_m,
    );
    expect(
        p,
        f.field.altitude_max_m.is_finite() && f.field.altitude_max_m >= f.field.altitude_min_m,
        fp.k("altitude_max_m"),
        "a finite number ≥ altitude_min_m",
        f.field.altitude_max_m,
    );
    check_point(
        p,
        FieldPath::key("base").k("position"),
        f.base.position.to_array(),
    );
    expect(
        p,
        InputRange::Noise.admits(f.base.noise),
        FieldPath::key("base").k("noise"),
        InputRange::Noise.expected(),
        num(f.base.noise),
    );
}

/// `[game]`, `[comms]`, `[physics]` and `[mission]`: each section's own range checks.
fn settings(p: &mut Problems, f: &ScenarioFile) {
    p.settings("game", f.game.check());
    p.settings("comms", f.comms.check());
    let physics = f
        .physics
        .check()
        .into_iter()
        .map(SettingError::from)
        .collect();
    p.settings("physics", physics);
    p.settings("mission", f.mission.check());
    p.settings("network", f.network.check());
}

/// `[[uav]]`'s `model` and `airframe`: an airframe only for a quadrotor, its constants in range,
/// no point-model body keys on a quadrotor; a speed above the airframe's is a warning (it flies
/// at the airframe's).
fn body(p: &mut Problems, up: &FieldPath, u: &UavSpec, f: &ScenarioFile) {
    let model = u.model_of(&f.physics);
    if model == PhysicsModel::Point {
        if u.airframe.is_some() {
            p.push(
                up.k("airframe"),
                "an airframe applies to model = \"quadrotor\" only (this UAV is model = \"point\")"
                    .into(),
            );
        }
        return;
    }
    for (key, given) in [
        ("radius_m", u.radius_m),
        ("mass_kg", u.mass_kg),
        ("velocity_gain", u.velocity_gain),
    ] {
        if given.is_some() {
            p.push(
                up.k(key),
                format!(
                    "{key} applies to model = \"point\" only: a quadrotor's hull, mass and gains \
                     are its airframe's"
                ),
            );
        }
    }
    let Some(airframe) = u.quadrotor_airframe(&f.physics) else {
        return;
    };
    for (key, expected) in airframe.check(f.physics.gravity_mps2) {
        p.push(up.k("airframe").k(key), format!("expected {expected}"));
    }
    let top = u.speed_mps.max();
    if top > airframe.max_speed_mps {
        p.warn(
            up.k("speed_mps"),
            format!(
                "{} m/s is above the airframe's top speed {} m/s: this UAV flies (and the game \
                 plans) at {} m/s",
                num(top),
                num(airframe.max_speed_mps),
                num(airframe.max_speed_mps)
            ),
        );
    }
}

/// `[[uav]]`: every entry and the ids they take; returns the ids, each with its entry.
fn fleet(p: &mut Problems, f: &ScenarioFile) -> FleetIds {
    let mut ids = FleetIds::default();
    let taken = f.uav_ids();
    for (n, u) in f.uav.iter().enumerate() {
        let up = FieldPath::key("uav").i(n);
        expect(p, u.count >= 1, up.k("count"), "an integer ≥ 1", u.count);
        if u.position.is_some() && u.count > 1 {
            p.push(
                up.k("position"),
                format!("a fixed position needs count = 1, got count = {}", u.count),
            );
        }
        if let Some(x) = u.position {
            check_point(p, up.k("position"), x);
        }
        check_amount(p, up.k("speed_mps"), u.speed_mps, true);
        expect(
            p,
            // A NaN is check_amount's to report.
            u.speed_mps.max() <= MAX_SPEED_MPS || u.speed_mps.max().is_nan(),
            up.k("speed_mps"),
            &format!(
                "a speed of at most {} m/s (scenario::limits::MAX_SPEED_MPS, the speed of sound)",
                num(MAX_SPEED_MPS)
            ),
            num(u.speed_mps.max()),
        );
        check_amount(p, up.k("power_max_w"), u.power_max_w, false);
        resolve_vector(p, up.k("resources"), &u.resources, &f.resource);
        if let Some(cr) = u.credit {
            expect(
                p,
                cr.is_finite() && (0.0..=f.game.initial_credit).contains(&cr),
                up.k("credit"),
                "a number in [0, game.initial_credit]",
                cr,
            );
        }
        expect(
            p,
            InputRange::Noise.admits(u.noise),
            up.k("noise"),
            InputRange::Noise.expected(),
            u.noise,
        );
        sensing(p, &up, u);
        if let Some(x) = u.radius_m {
            expect(
                p,
                x.is_finite() && x > 0.0,
                up.k("radius_m"),
                "a finite number > 0",
                x,
            );
        }
        for (key, x, b) in [
            ("mass_kg", u.mass_kg, crate::physics::MASS_KG_BOUNDS),
            (
                "velocity_gain",
                u.velocity_gain,
                crate::physics::VELOCITY_GAIN_BOUNDS,
            ),
        ] {
            if let Some(x) = x {
                expect(p, b.admits(x), up.k(key), b.expected, x);
            }
        }
        behaviour(p, &up, u);
        body(p, &up, u, f);
        let (first, end) = (taken[n].start, taken[n].end);
        if end > MAX_ID + 1 {
            p.push(
                up.k("id"),
                format!("ids {first}..{} run past the largest id {MAX_ID}", end - 1),
            );
        }
        for (a, b, prev) in ids.claim(first, end.min(MAX_ID + 1), n) {
            let which = if b - a == 1 {
                format!("duplicate UAV id {a}")
            } else {
                format!("duplicate UAV ids {a} to {}", b - 1)
            };
            p.push(up.k("id"), format!("{which} (already used by uav[{prev}])"));
        }
    }
    expect(
        p,
        !ids.0.is_empty(),
        FieldPath::key("uav"),
        "at least one [[uav]] (the fleet is empty)",
        "none",
    );
    ids
}

/// A `[[uav]]`'s sensor: `sensing` or `sensing_radius_m`, not both, each in range.
fn sensing(p: &mut Problems, up: &FieldPath, u: &UavSpec) {
    if let Some(r) = u.sensing_radius_m {
        expect(
            p,
            r.is_finite() && r > 0.0,
            up.k("sensing_radius_m"),
            "a finite number > 0",
            r,
        );
        if u.sensing.is_some() {
            p.push(
                up.k("sensing_radius_m"),
                "expected either `sensing` or `sensing_radius_m` (a sphere of that radius), \
                 not both"
                    .to_string(),
            );
        }
    }
    if let Some(sensor) = &u.sensing {
        for (key, expected) in sensor.check() {
            p.push(
                up.k("sensing").k(key),
                format!("expected {expected} for a {} sensor", sensor.kind()),
            );
        }
    }
}

/// A `[[uav]]`'s behaviour: `withholding` and `defect_after_tasks` only on a selfish one.
fn behaviour(p: &mut Problems, up: &FieldPath, u: &UavSpec) {
    match (u.behaviour, u.withholding) {
        (BehaviourName::Cooperative, Some(q)) => p.push(
            up.k("withholding"),
            format!("withholding applies to behaviour = \"selfish\" only (got {q} for a cooperative UAV)"),
        ),
        (BehaviourName::Selfish, Some(q)) => {
            expect(p, q > 0.0 && q <= 1.0, up.k("withholding"), "a fraction in (0, 1]", q)
        }
        _ => {}
    }
    if let (BehaviourName::Cooperative, Some(m)) = (u.behaviour, u.defect_after_tasks) {
        p.push(
            up.k("defect_after_tasks"),
            format!(
                "defect_after_tasks applies to behaviour = \"selfish\" only (got {m} for a \
                 cooperative UAV)"
            ),
        );
    }
}

/// `[[target]]`, against the fleet's ids; returns the target ids.
fn targets(p: &mut Problems, f: &ScenarioFile, ids: &FleetIds) -> BTreeSet<u32> {
    let mut tids = BTreeSet::new();
    let mut leaders: BTreeMap<u32, u32> = BTreeMap::new();
    for (n, t) in f.target.iter().enumerate() {
        let tp = FieldPath::key("target").i(n);
        if !tids.insert(t.id) {
            p.push(tp.k("id"), format!("duplicate target id {}", t.id));
        }
        expect(
            p,
            t.time_s.is_finite() && t.time_s >= 0.0,
            tp.k("time_s"),
            "a finite number ≥ 0",
            t.time_s,
        );
        if let Some(x) = t.position {
            check_point(p, tp.k("position"), x);
        }
        let req = resolve_vector(p, tp.k("requirement"), &t.requirement, &f.resource);
        expect(
            p,
            !countable(&t.requirement, &f.resource) || req.iter().any(|a| a.max() > 0.0),
            tp.k("requirement"),
            "at least one required type (an amount > 0)",
            "all zero",
        );
        if let Some(l) = t.leader {
            expect(
                p,
                ids.contains(l),
                tp.k("leader"),
                "the id of a UAV in the fleet",
                l,
            );
            if let Some(other) = leaders.insert(l, t.id) {
                p.push(
                    tp.k("leader"),
                    format!("UAV {l} already leads target {other}; a UAV leads one task at a time"),
                );
            }
        }
        check_motion(p, tp.k("motion"), &t.motion);
    }
    tids
}

/// `[target_generator]`, against the listed target ids; returns the first generated id.
fn target_generator(
    p: &mut Problems,
    f: &ScenarioFile,
    g: &super::file::TargetGenerator,
    tids: &BTreeSet<u32>,
) -> u64 {
    let gp = FieldPath::key("target_generator");
    expect(
        p,
        g.start_s.is_finite() && g.start_s >= 0.0,
        gp.k("start_s"),
        "a finite number ≥ 0",
        g.start_s,
    );
    expect(
        p,
        g.interval_s.is_finite() && g.interval_s >= 0.0,
        gp.k("interval_s"),
        "a finite number ≥ 0",
        g.interval_s,
    );
    let req = resolve_vector(p, gp.k("requirement"), &g.requirement, &f.resource);
    expect(
        p,
        !countable(&g.requirement, &f.resource) || req.iter().any(|a| a.max() > 0.0),
        gp.k("requirement"),
        "at least one required type (an amount > 0)",
        "all zero",
    );
    let first = g
        .first_id
        .map_or(tids.last().map_or(1, |&m| u64::from(m) + 1), u64::from);
    let end = first + u64::from(g.count);
    if end > MAX_ID + 1 {
        p.push(
            gp.k("first_id"),
            format!(
                "generated ids {first}..{} run past the largest id {MAX_ID}",
                end - 1
            ),
        );
    }
    // The first listed id among the generated ones, found without walking `count` ids.
    let listed = (first <= MAX_ID)
        .then(|| tids.range(first as u32..).next())
        .flatten()
        .filter(|&&id| u64::from(id) < end);
    if let Some(id) = listed {
        p.push(
            gp.k("first_id"),
            format!("generated target id {id} collides with a [[target]] id"),
        );
    }
    check_motion(p, gp.k("motion"), &g.motion);
    first
}

fn check_motion(p: &mut Problems, path: FieldPath, m: &Motion) {
    match m {
        Motion::Static => {}
        Motion::ConstantVelocity { velocity_mps } => {
            let speed = velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt();
            expect(
                p,
                speed <= MAX_SPEED_MPS,
                path.k("velocity_mps"),
                &format!(
                    "a velocity of at most {} m/s (scenario::limits::MAX_SPEED_MPS)",
                    num(MAX_SPEED_MPS)
                ),
                format!(
                    "[{}, {}, {}]",
                    num(velocity_mps[0]),
                    num(velocity_mps[1]),
                    num(velocity_mps[2])
                ),
            )
        }
        Motion::RandomWalk { sigma_mps } => expect(
            p,
            (0.0..=MAX_SPEED_MPS).contains(sigma_mps),
            path.k("sigma_mps"),
            &format!(
                "a number in [0, {}] m/s per √s (scenario::limits::MAX_SPEED_MPS)",
                num(MAX_SPEED_MPS)
            ),
            num(*sigma_mps),
        ),
        Motion::Waypoints { points, speed_mps } => {
            expect(
                p,
                !points.is_empty(),
                path.k("points"),
                "at least one point",
                "none",
            );
            for (i, x) in points.iter().enumerate() {
                check_point(p, path.k("points").i(i), *x);
            }
            expect(
                p,
                *speed_mps > 0.0 && *speed_mps <= MAX_SPEED_MPS,
                path.k("speed_mps"),
                &format!(
                    "a speed in (0, {}] m/s (scenario::limits::MAX_SPEED_MPS)",
                    num(MAX_SPEED_MPS)
                ),
                num(*speed_mps),
            );
        }
    }
}
