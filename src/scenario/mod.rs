//! Scenario files (TOML): parsing with `deny_unknown_fields`, validation after parsing, and errors
//! that name the file, line, column and field with what was expected (STYLE.md "Scenario files").
//!
//! A [`Scenario`] is a validated file with its once-per-run draws made (speeds, power caps);
//! [`Scenario::uavs_for_round`] and [`Scenario::tasks_for_round`] realise the per-round draws of
//! the paper's operation rounds (MODEL.md §9). This module never depends on physics or rendering.

mod error;
mod types;

pub use error::{FieldPath, Issue, Location, ScenarioError, Seg};
pub use types::*;

use crate::comms::CommsSettings;
use crate::game::GameSettings;
use crate::mission::MissionSettings;
use crate::model::{Base, Behaviour, ResourceType, Task, TaskId, Uav, UavId};
use crate::physics::PhysicsSettings;
use crate::rng::{self, Purpose};
use glam::DVec3;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The paper's setup (MODEL.md §9), embedded so that `covey` runs with no arguments.
pub const PAPER_SCENARIO: &str = include_str!("../../scenarios/paper.toml");

/// A complete scenario with every setting at its default, each annotated
/// (`covey scenario --defaults`).
pub const DEFAULTS_SCENARIO: &str = include_str!("defaults.toml");

/// One UAV of the fleet with its once-per-run values drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct UavPlan {
    /// Its id.
    pub id: UavId,
    /// Fixed position, or `None` for a uniform draw in the field each round.
    pub position: Option<DVec3>,
    /// `v_i`, m/s.
    pub speed_mps: f64,
    /// `r_i` per type: amounts or ranges redrawn each round.
    pub resources: Vec<Amount>,
    /// Starting credit.
    pub credit: f64,
    /// `P_i^max`, watts.
    pub power_max_w: f64,
    /// `σ_i²`.
    pub noise: f64,
    /// Sensing radius, metres.
    pub sensing_radius_m: f64,
    /// Cooperative or selfish.
    pub behaviour: Behaviour,
    /// Collider radius, metres.
    pub radius_m: f64,
    /// Body mass, kg.
    pub mass_kg: f64,
    /// Flight controller's inner-loop gain, 1/s.
    pub velocity_gain: f64,
}

/// One target of the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetPlan {
    /// Target and task id.
    pub id: TaskId,
    /// When it appears, seconds.
    pub time_s: f64,
    /// Fixed position, or `None` for a uniform draw on the ground each round.
    pub position: Option<DVec3>,
    /// `Γ_k` per type: amounts or ranges.
    pub requirement: Vec<Amount>,
    /// The detecting UAV in rounds mode, if fixed.
    pub leader: Option<UavId>,
    /// How it moves.
    pub motion: Motion,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The file as written.
    pub file: ScenarioFile,
    /// `[scenario].name`.
    pub name: String,
    /// `[scenario].seed`.
    pub seed: u64,
    /// `[field]`.
    pub field: Field,
    /// `[base]`.
    pub base: Base,
    /// The resource types.
    pub resources: Vec<ResourceType>,
    /// `[game]`.
    pub game: GameSettings,
    /// `[comms]`.
    pub comms: CommsSettings,
    /// `[physics]`.
    pub physics: PhysicsSettings,
    /// `[mission]`.
    pub mission: MissionSettings,
    /// Every UAV, by id.
    pub fleet: Vec<UavPlan>,
    /// Every target (listed and generated), by id.
    pub targets: Vec<TargetPlan>,
}

/// Reads and validates the scenario at `path`.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let source = std::fs::read_to_string(path).map_err(|error| ScenarioError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    parse(&source, &path.display().to_string())
}

/// Parses and validates scenario text; `file` names it in errors.
pub fn parse(source: &str, file: &str) -> Result<Scenario, ScenarioError> {
    let invalid = |issues: Vec<Issue>| ScenarioError::Invalid {
        file: file.to_string(),
        issues,
    };
    let parsed: ScenarioFile = toml::from_str(source).map_err(|e| {
        let field = match (e.span(), toml::de::DeTable::parse(source)) {
            (Some(span), Ok(doc)) => path_at(&doc, span).to_string(),
            _ => String::new(),
        };
        invalid(vec![Issue {
            field,
            message: plain_types(e.message().trim()),
            location: e.span().map(|s| Location::of(source, s)),
        }])
    })?;
    let problems = validate(&parsed);
    if !problems.is_empty() {
        let doc = toml::de::DeTable::parse(source).ok();
        return Err(invalid(
            problems
                .into_iter()
                .map(|(path, message)| Issue {
                    location: doc
                        .as_ref()
                        .and_then(|d| locate(d, &path))
                        .map(|s| Location::of(source, s)),
                    field: path.to_string(),
                    message,
                })
                .collect(),
        ));
    }
    Ok(build(parsed))
}

/// Rust type names in serde's messages, in the words of a scenario author.
fn plain_types(message: &str) -> String {
    let mut m = message.to_string();
    for (rust, plain) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a non-negative integer"),
        ("expected u32", "expected a non-negative integer"),
        ("expected usize", "expected a non-negative integer"),
        ("expected a boolean", "expected true or false"),
    ] {
        m = m.replace(rust, plain);
    }
    m
}

/// The path of the key or element whose span most tightly contains `span`. Tables declared
/// with a `[header]` span only their header, so the whole tree is searched rather than descended.
fn path_at(doc: &toml::Spanned<toml::de::DeTable<'_>>, span: std::ops::Range<usize>) -> FieldPath {
    use toml::de::DeValue;
    fn visit(
        v: &DeValue<'_>,
        path: &mut FieldPath,
        span: &std::ops::Range<usize>,
        best: &mut Option<(usize, FieldPath)>,
    ) {
        fn consider(
            r: std::ops::Range<usize>,
            path: &FieldPath,
            span: &std::ops::Range<usize>,
            best: &mut Option<(usize, FieldPath)>,
        ) {
            if r.start <= span.start && span.end <= r.end.max(r.start + 1) {
                let width = r.end - r.start;
                if best.as_ref().is_none_or(|(w, _)| width < *w) {
                    *best = Some((width, path.clone()));
                }
            }
        }
        if let Some(t) = v.as_table() {
            for (k, child) in t.iter() {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                consider(k.span(), path, span, best);
                consider(child.span(), path, span, best);
                visit(child.get_ref(), path, span, best);
                path.0.pop();
            }
        } else if let Some(a) = v.as_array() {
            for (i, child) in a.iter().enumerate() {
                path.0.push(Seg::Index(i));
                consider(child.span(), path, span, best);
                visit(child.get_ref(), path, span, best);
                path.0.pop();
            }
        }
    }
    let mut best = None;
    let root = DeValue::Table(doc.get_ref().clone());
    visit(&root, &mut FieldPath::default(), &span, &mut best);
    best.map(|(_, p)| p).unwrap_or_default()
}

fn seg_len(seg: &Seg) -> usize {
    match seg {
        Seg::Key(k) => k.len(),
        _ => 1,
    }
}

/// The byte span of the deepest part of `path` present in the document.
fn locate(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    path: &FieldPath,
) -> Option<std::ops::Range<usize>> {
    use toml::de::DeValue;
    let mut span = None;
    let mut table = Some(doc.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for (n, seg) in path.0.iter().enumerate() {
        let (key_start, next) = match seg {
            Seg::Name => continue,
            Seg::Key(k) => match table.and_then(|t| t.get_key_value(k.as_str())) {
                Some((key, v)) => (Some(key.span().start), Some(v)),
                None => (None, None),
            },
            Seg::Index(i) => (
                None,
                value.and_then(|v| v.as_array()).and_then(|a| a.get(*i)),
            ),
        };
        let Some(next) = next else { break };
        // Issues about a name (an undeclared resource type) point at the key, others at the value.
        let s = next.span();
        span = Some(match key_start {
            Some(k) if path.0.get(n + 1) == Some(&Seg::Name) => k..k + seg_len(seg),
            _ => s,
        });
        value = Some(next.get_ref());
        table = next.get_ref().as_table();
    }
    span
}

type Problems = Vec<(FieldPath, String)>;

/// The largest UAV or target id.
const MAX_ID: u64 = u32::MAX as u64;

fn expect(
    problems: &mut Problems,
    ok: bool,
    path: FieldPath,
    expected: &str,
    got: impl std::fmt::Display,
) {
    if !ok {
        problems.push((path, format!("expected {expected}, got {got}")));
    }
}

fn check_amount(p: &mut Problems, path: FieldPath, a: Amount, positive: bool) {
    let what = if positive {
        "a finite number > 0"
    } else {
        "a finite number ≥ 0"
    };
    let good = |x: f64| x.is_finite() && if positive { x > 0.0 } else { x >= 0.0 };
    match a {
        Amount::Fixed(x) => expect(p, good(x), path, what, x),
        Amount::Range(lo, hi) => {
            expect(p, good(lo), path.i(0), what, lo);
            expect(p, good(hi), path.i(1), what, hi);
            expect(
                p,
                lo <= hi,
                path,
                "a range [min, max] with min ≤ max",
                format!("[{lo}, {hi}]"),
            );
        }
    }
}

/// Resolves a resource vector to one amount per type, reporting wrong lengths and unknown names.
fn resolve_vector(
    p: &mut Problems,
    path: FieldPath,
    v: &ResourceVector,
    types: &[ResourceType],
) -> Vec<Amount> {
    let mut out = vec![Amount::Fixed(0.0); types.len()];
    match v {
        ResourceVector::List(list) => {
            if list.len() != types.len() {
                p.push((
                    path.clone(),
                    format!(
                        "expected {} amounts (one per [[resource]]), got {}",
                        types.len(),
                        list.len()
                    ),
                ));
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
                        p.push((
                            path.k(name).name(),
                            format!("`{name}` is not a declared resource type; expected one of {known:?}"),
                        ));
                    }
                }
            }
        }
    }
    out
}

fn check_point(p: &mut Problems, path: FieldPath, x: [f64; 3]) {
    for (i, &c) in x.iter().enumerate() {
        expect(p, c.is_finite(), path.i(i), "a finite coordinate", c);
    }
}

fn validate(f: &ScenarioFile) -> Problems {
    let mut p = Problems::new();
    // Resource types.
    expect(
        &mut p,
        !f.resource.is_empty(),
        FieldPath::key("resource"),
        "at least one [[resource]]",
        "none",
    );
    let mut names = BTreeSet::new();
    for (j, r) in f.resource.iter().enumerate() {
        let path = FieldPath::key("resource").i(j).k("name");
        expect(
            &mut p,
            !r.name.is_empty(),
            path.clone(),
            "a non-empty name",
            "\"\"",
        );
        if !names.insert(r.name.as_str()) {
            p.push((path, format!("duplicate resource name `{}`", r.name)));
        }
    }
    // Field and base.
    let fp = FieldPath::key("field");
    expect(
        &mut p,
        f.field.radius_m.is_finite() && f.field.radius_m > 0.0,
        fp.k("radius_m"),
        "a finite number > 0",
        f.field.radius_m,
    );
    expect(
        &mut p,
        f.field.altitude_min_m.is_finite() && f.field.altitude_min_m >= 0.0,
        fp.k("altitude_min_m"),
        "a finite number ≥ 0",
        f.field.altitude_min_m,
    );
    expect(
        &mut p,
        f.field.altitude_max_m.is_finite() && f.field.altitude_max_m >= f.field.altitude_min_m,
        fp.k("altitude_max_m"),
        "a finite number ≥ altitude_min_m",
        f.field.altitude_max_m,
    );
    check_point(
        &mut p,
        FieldPath::key("base").k("position"),
        f.base.position.to_array(),
    );
    expect(
        &mut p,
        f.base.noise.is_finite() && f.base.noise > 0.0,
        FieldPath::key("base").k("noise"),
        "a finite number > 0",
        f.base.noise,
    );
    // Settings.
    for e in f.game.check() {
        let path = match e.key.split_once('[') {
            Some((k, rest)) => FieldPath::key("game")
                .k(k)
                .i(rest.trim_end_matches(']').parse().unwrap_or(0)),
            None => FieldPath::key("game").k(&e.key),
        };
        p.push((path, format!("expected {}", e.expected)));
    }
    let cp = FieldPath::key("comms");
    for (key, expected) in f.comms.check() {
        p.push((cp.k(key), format!("expected {expected}")));
    }
    let pp = FieldPath::key("physics");
    for (key, expected) in f.physics.check() {
        p.push((pp.k(key), format!("expected {expected}")));
    }
    let mp = FieldPath::key("mission");
    for (key, expected) in f.mission.check() {
        p.push((mp.k(key), format!("expected {expected}")));
    }
    // Fleet.
    let mut ids: BTreeMap<u32, usize> = BTreeMap::new();
    let mut next_id = 1u64;
    for (n, u) in f.uav.iter().enumerate() {
        let up = FieldPath::key("uav").i(n);
        expect(
            &mut p,
            u.count >= 1,
            up.k("count"),
            "an integer ≥ 1",
            u.count,
        );
        if u.position.is_some() && u.count > 1 {
            p.push((
                up.k("position"),
                format!("a fixed position needs count = 1, got count = {}", u.count),
            ));
        }
        if let Some(x) = u.position {
            check_point(&mut p, up.k("position"), x);
        }
        check_amount(&mut p, up.k("speed_mps"), u.speed_mps, true);
        check_amount(&mut p, up.k("power_max_w"), u.power_max_w, false);
        resolve_vector(&mut p, up.k("resources"), &u.resources, &f.resource);
        if let Some(cr) = u.credit {
            expect(
                &mut p,
                cr.is_finite() && (0.0..=f.game.initial_credit).contains(&cr),
                up.k("credit"),
                "a number in [0, game.initial_credit]",
                cr,
            );
        }
        expect(
            &mut p,
            u.noise.is_finite() && u.noise > 0.0,
            up.k("noise"),
            "a finite number > 0",
            u.noise,
        );
        expect(
            &mut p,
            u.sensing_radius_m.is_finite() && u.sensing_radius_m > 0.0,
            up.k("sensing_radius_m"),
            "a finite number > 0",
            u.sensing_radius_m,
        );
        for (key, x) in [
            ("radius_m", u.radius_m),
            ("mass_kg", u.mass_kg),
            ("velocity_gain", u.velocity_gain),
        ] {
            if let Some(x) = x {
                expect(
                    &mut p,
                    x.is_finite() && x > 0.0,
                    up.k(key),
                    "a finite number > 0",
                    x,
                );
            }
        }
        match (u.behaviour, u.withholding) {
            (BehaviourName::Cooperative, Some(q)) => p.push((
                up.k("withholding"),
                format!("withholding applies to behaviour = \"selfish\" only (got {q} for a cooperative UAV)"),
            )),
            (BehaviourName::Selfish, Some(q)) => {
                expect(&mut p, q > 0.0 && q <= 1.0, up.k("withholding"), "a fraction in (0, 1]", q)
            }
            _ => {}
        }
        let first = u.id.map_or(next_id, u64::from);
        let end = first + u64::from(u.count.max(1));
        if end > MAX_ID + 1 {
            p.push((
                up.k("id"),
                format!("ids {first}..{} run past the largest id {MAX_ID}", end - 1),
            ));
        }
        for id in first..end.min(MAX_ID + 1) {
            if let Some(prev) = ids.insert(id as u32, n) {
                p.push((
                    up.k("id"),
                    format!("duplicate UAV id {id} (already used by uav[{prev}])"),
                ));
            }
        }
        next_id = end;
    }
    expect(
        &mut p,
        !ids.is_empty(),
        FieldPath::key("uav"),
        "at least one [[uav]] (the fleet is empty)",
        "none",
    );
    // Targets.
    let mut tids = BTreeSet::new();
    let mut leaders: BTreeMap<u32, u32> = BTreeMap::new();
    for (n, t) in f.target.iter().enumerate() {
        let tp = FieldPath::key("target").i(n);
        if !tids.insert(t.id) {
            p.push((tp.k("id"), format!("duplicate target id {}", t.id)));
        }
        expect(
            &mut p,
            t.time_s.is_finite() && t.time_s >= 0.0,
            tp.k("time_s"),
            "a finite number ≥ 0",
            t.time_s,
        );
        if let Some(x) = t.position {
            check_point(&mut p, tp.k("position"), x);
        }
        let req = resolve_vector(&mut p, tp.k("requirement"), &t.requirement, &f.resource);
        expect(
            &mut p,
            req.iter().any(|a| a.max() > 0.0),
            tp.k("requirement"),
            "at least one required type (an amount > 0)",
            "all zero",
        );
        if let Some(l) = t.leader {
            expect(
                &mut p,
                ids.contains_key(&l),
                tp.k("leader"),
                "the id of a UAV in the fleet",
                l,
            );
            if let Some(other) = leaders.insert(l, t.id) {
                p.push((
                    tp.k("leader"),
                    format!("UAV {l} already leads target {other}; a UAV leads one task at a time"),
                ));
            }
        }
        check_motion(&mut p, tp.k("motion"), &t.motion);
    }
    if let Some(g) = &f.target_generator {
        let gp = FieldPath::key("target_generator");
        expect(
            &mut p,
            g.start_s.is_finite() && g.start_s >= 0.0,
            gp.k("start_s"),
            "a finite number ≥ 0",
            g.start_s,
        );
        expect(
            &mut p,
            g.interval_s.is_finite() && g.interval_s >= 0.0,
            gp.k("interval_s"),
            "a finite number ≥ 0",
            g.interval_s,
        );
        let req = resolve_vector(&mut p, gp.k("requirement"), &g.requirement, &f.resource);
        expect(
            &mut p,
            req.iter().any(|a| a.max() > 0.0),
            gp.k("requirement"),
            "at least one required type (an amount > 0)",
            "all zero",
        );
        let first = g
            .first_id
            .map_or(tids.last().map_or(1, |&m| u64::from(m) + 1), u64::from);
        let end = first + u64::from(g.count);
        if end > MAX_ID + 1 {
            p.push((
                gp.k("first_id"),
                format!(
                    "generated ids {first}..{} run past the largest id {MAX_ID}",
                    end - 1
                ),
            ));
        }
        for id in first..end.min(MAX_ID + 1) {
            if tids.contains(&(id as u32)) {
                p.push((
                    gp.k("first_id"),
                    format!("generated target id {id} collides with a [[target]] id"),
                ));
                break;
            }
        }
        check_motion(&mut p, gp.k("motion"), &g.motion);
    }
    p
}

fn check_motion(p: &mut Problems, path: FieldPath, m: &Motion) {
    match m {
        Motion::Static => {}
        Motion::ConstantVelocity { velocity_mps } => {
            check_point(p, path.k("velocity_mps"), *velocity_mps)
        }
        Motion::RandomWalk { sigma_mps } => expect(
            p,
            sigma_mps.is_finite() && *sigma_mps >= 0.0,
            path.k("sigma_mps"),
            "a finite number ≥ 0",
            sigma_mps,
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
                speed_mps.is_finite() && *speed_mps > 0.0,
                path.k("speed_mps"),
                "a finite number > 0",
                speed_mps,
            );
        }
    }
}

/// Builds the scenario from a file that passed validation.
fn build(f: ScenarioFile) -> Scenario {
    let mut ignore = Problems::new();
    let mut fleet = Vec::new();
    let mut next_id = 1u64;
    for u in &f.uav {
        let resources =
            resolve_vector(&mut ignore, FieldPath::default(), &u.resources, &f.resource);
        let first = u.id.map_or(next_id, u64::from);
        for id in (first..first + u64::from(u.count)).map(|id| id as u32) {
            let mut s = rng::stream(f.scenario.seed, Purpose::UavStatic, &[u64::from(id)]);
            fleet.push(UavPlan {
                id,
                position: u.position.map(DVec3::from_array),
                speed_mps: u.speed_mps.draw(&mut s),
                power_max_w: u.power_max_w.draw(&mut s),
                resources: resources.clone(),
                credit: u.credit.unwrap_or(f.game.initial_credit),
                noise: u.noise,
                sensing_radius_m: u.sensing_radius_m,
                radius_m: u.radius_m.unwrap_or(f.physics.uav_radius_m),
                mass_kg: u.mass_kg.unwrap_or(f.physics.uav_mass_kg),
                velocity_gain: u.velocity_gain.unwrap_or(f.physics.velocity_gain),
                behaviour: match u.behaviour {
                    BehaviourName::Cooperative => Behaviour::Cooperative,
                    BehaviourName::Selfish => Behaviour::Selfish {
                        withholding: u.withholding.unwrap_or(1.0),
                    },
                },
            });
        }
        next_id = first + u64::from(u.count);
    }
    fleet.sort_by_key(|u| u.id);
    let mut targets: Vec<TargetPlan> = f
        .target
        .iter()
        .map(|t| TargetPlan {
            id: t.id,
            time_s: t.time_s,
            position: t.position.map(DVec3::from_array),
            requirement: resolve_vector(
                &mut ignore,
                FieldPath::default(),
                &t.requirement,
                &f.resource,
            ),
            leader: t.leader,
            motion: t.motion.clone(),
        })
        .collect();
    if let Some(g) = &f.target_generator {
        let first = g.first_id.map_or(
            targets
                .iter()
                .map(|t| u64::from(t.id) + 1)
                .max()
                .unwrap_or(1),
            u64::from,
        );
        let requirement = resolve_vector(
            &mut ignore,
            FieldPath::default(),
            &g.requirement,
            &f.resource,
        );
        for n in 0..g.count {
            targets.push(TargetPlan {
                id: (first + u64::from(n)) as u32,
                time_s: g.start_s + g.interval_s * n as f64,
                position: None,
                requirement: requirement.clone(),
                leader: None,
                motion: g.motion.clone(),
            });
        }
    }
    targets.sort_by_key(|t| t.id);
    Scenario {
        name: f.scenario.name.clone(),
        seed: f.scenario.seed,
        field: f.field,
        base: f.base,
        resources: f.resource.clone(),
        game: f.game.clone(),
        comms: f.comms,
        physics: f.physics,
        mission: f.mission,
        fleet,
        targets,
        file: f,
    }
}

impl Scenario {
    /// The same scenario under another seed, with every draw (once-per-run ones included) redone,
    /// exactly as if the file said `seed = seed`.
    pub fn with_seed(&self, seed: u64) -> Scenario {
        let mut f = self.file.clone();
        f.scenario.seed = seed;
        build(f)
    }

    /// A uniform point in the field's disc at altitude `z`.
    fn point_in_field(&self, rng: &mut impl rand::RngCore, z: f64) -> DVec3 {
        let r = self.field.radius_m * rng::uniform(rng, 0.0, 1.0).sqrt();
        let th = rng::uniform(rng, 0.0, std::f64::consts::TAU);
        DVec3::new(r * th.cos(), r * th.sin(), z)
    }

    /// The fleet as it stands in operation round `round`: positions and resource ranges drawn
    /// from streams keyed by (seed, round, UAV), credits from `credits` (missing: the plan's).
    pub fn uavs_for_round(&self, round: u32, credits: &BTreeMap<UavId, f64>) -> Vec<Uav> {
        self.fleet
            .iter()
            .map(|u| {
                let key = [round as u64, u.id as u64];
                let mut ps = rng::stream(self.seed, Purpose::UavPlacement, &key);
                let position = u.position.unwrap_or_else(|| {
                    let z = rng::uniform(
                        &mut ps,
                        self.field.altitude_min_m,
                        self.field.altitude_max_m,
                    );
                    self.point_in_field(&mut ps, z)
                });
                let mut rs = rng::stream(self.seed, Purpose::UavResources, &key);
                Uav {
                    id: u.id,
                    position,
                    speed_mps: u.speed_mps,
                    resources: u.resources.iter().map(|a| a.draw(&mut rs)).collect(),
                    credit: credits.get(&u.id).copied().unwrap_or(u.credit),
                    power_max_w: u.power_max_w,
                    noise: u.noise,
                    behaviour: u.behaviour,
                }
            })
            .collect()
    }

    /// The position and requirement of `target` in round `round`.
    pub fn target_for_round(&self, target: &TargetPlan, round: u32) -> (DVec3, Vec<f64>) {
        let key = [round as u64, target.id as u64];
        let mut ps = rng::stream(self.seed, Purpose::TargetPlacement, &key);
        let position = target
            .position
            .unwrap_or_else(|| self.point_in_field(&mut ps, 0.0));
        let mut rs = rng::stream(self.seed, Purpose::TargetRequirement, &key);
        (
            position,
            target.requirement.iter().map(|a| a.draw(&mut rs)).collect(),
        )
    }

    /// Every target of round `round` as a task with its leader: the named one, else the nearest
    /// UAV that leads nothing yet (ties by id). Targets beyond the fleet's size get no leader and
    /// are left out.
    pub fn tasks_for_round(&self, round: u32, uavs: &[Uav]) -> Vec<Task> {
        let mut taken: BTreeSet<UavId> = self.targets.iter().filter_map(|t| t.leader).collect();
        let mut tasks = Vec::new();
        for t in &self.targets {
            let (position, requirement) = self.target_for_round(t, round);
            let leader = t.leader.or_else(|| {
                let best = uavs
                    .iter()
                    .filter(|u| !taken.contains(&u.id))
                    .min_by(|a, b| {
                        a.position
                            .distance(position)
                            .total_cmp(&b.position.distance(position))
                            .then(a.id.cmp(&b.id))
                    })?
                    .id;
                taken.insert(best);
                Some(best)
            });
            if let Some(leader) = leader {
                tasks.push(Task {
                    id: t.id,
                    leader,
                    position,
                    requirement,
                });
            }
        }
        tasks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_file_parses_to_the_defaults() {
        let s = parse(DEFAULTS_SCENARIO, "defaults.toml").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.game, GameSettings::default());
        assert_eq!(s.comms, CommsSettings::default());
        assert_eq!(s.field, Field::default());
        assert_eq!(s.base, Base::default());
        assert_eq!(s.physics, PhysicsSettings::default());
        assert_eq!(s.mission, MissionSettings::default());
        // Every key of [physics] and [mission] is written out, so the file is complete.
        let doc: toml::Table = toml::from_str(DEFAULTS_SCENARIO).unwrap();
        for (table, value) in [
            (
                "physics",
                toml::Table::try_from(PhysicsSettings::default()).unwrap(),
            ),
            (
                "mission",
                toml::Table::try_from(MissionSettings::default()).unwrap(),
            ),
        ] {
            let written = doc[table].as_table().unwrap();
            for key in value.keys() {
                assert!(
                    written.contains_key(key),
                    "[{table}] {key} missing from defaults.toml"
                );
            }
        }
    }

    #[test]
    fn location_is_one_based() {
        let l = Location::of("a = 1\nbb = 2\n", 6..8);
        assert_eq!(
            (l.line, l.column, l.width, l.text.as_str()),
            (2, 1, 2, "bb = 2")
        );
    }
}
