//! The limits every accepted scenario keeps, so that no file `covey scenario check` passes can
//! exhaust memory or run without end (issue 12, cases 1–4), each a named constant documented
//! here and nowhere else; the checks that enforce them at validation, each a located error
//! naming the field, the limit and how to stay within it; and the warnings: what is allowed but
//! probably not meant (a fixed UAV or a target outside the field).
//!
//! The limits are compile-time constants: a study that needs more raises the constant here and
//! rebuilds. Like the rest of validation this reads only the parsed file; it allocates nothing
//! per UAV or target a count asks for (a `count` is compared, never expanded).

use super::file::{Motion, ScenarioFile};
use super::mission::SearchPattern;
use super::problems::{num, Problems, MAX_ID};
use super::FieldPath;
use std::collections::HashMap;

/// Most UAVs in a fleet, all `[[uav]]` entries and their counts together. A UAV costs a few
/// hundred bytes in a scenario and a few kilobytes in a mission (its Rapier body and state).
pub const MAX_UAVS: u64 = 100_000;

/// Most targets, the `[[target]]` entries and `[target_generator].count` together.
pub const MAX_TARGETS: u64 = 100_000;

/// Most `[[resource]]` types (every UAV and target holds one amount per type).
pub const MAX_RESOURCE_TYPES: usize = 64;

/// The largest field radius and top altitude, body and sensing radius, and `|coordinate|` of any
/// position (base, fixed UAVs, targets, waypoints), metres: the physics world is single
/// precision, which at 10⁶ m still resolves 6 cm.
pub const MAX_EXTENT_M: f64 = crate::model::COORDINATE_MAX_M;

/// With the lawnmower search, the field radius is at most this many sensing radii. The pattern
/// then has at most about 2.2 times as many arcs (a footprint is at least a quarter of the
/// sensing radius, arcs are 1.8 footprints apart), which a UAV going back to searching walks
/// to find its nearest waypoint; its waypoints, computed on demand, cost no memory.
pub const MAX_FIELD_PER_SENSING_RADIUS: f64 = 1e4;

/// The fastest anything in a scenario moves, m/s: a UAV's `speed_mps`, a target's
/// `constant_velocity` or `waypoints` speed, and a `random_walk`'s σ per √s (the speed of sound
/// at sea level; issue 44, case 1: σ = 1e308 overflowed a target's position and the slot
/// assignment looped on NaN distances).
pub const MAX_SPEED_MPS: f64 = 340.0;

/// The shortest physics step, seconds (a 1 MHz physics rate).
pub const MIN_DT_S: f64 = 1e-6;

/// Most physics steps in one mission: `mission.duration_s / physics.dt_s` (and `--until` over
/// `dt_s`). 10⁸ steps are 4.8 days at the default 240 Hz.
pub const MAX_PHYSICS_STEPS: f64 = 1e8;

/// Most rows of a mission's `timeseries.csv`: `mission.duration_s /
/// mission.timeseries_interval_s` (the rows are held until the run is written).
pub const MAX_TIMESERIES_ROWS: f64 = 1e6;

/// Most frames of one `covey render --every` sequence or video: `span / every + 1`. 10⁵ frames
/// are an hour and a half of video at 20 fps.
pub const MAX_FRAMES: f64 = 1e5;

/// Most operation rounds of one rounds-mode run (`covey rounds --rounds`, `rerun` of its
/// `invocation.rounds`, `study paper|selfish --rounds`, Python's `covey.rounds(rounds=…)`):
/// 10⁵ rounds of the paper's 12 UAVs take a few minutes and about 200 MB of rows.
pub const MAX_ROUNDS: u32 = 100_000;

/// Most per-UAV rows a rounds-mode run holds until it writes them (`credits.csv`: one row per
/// round, method and UAV): rounds × UAVs × methods. A row is about 60 bytes held, so 2·10⁷ rows
/// are about 1.2 GB.
pub const MAX_ROUND_ROWS: f64 = 2e7;

/// Overlapping fixed UAVs reported one by one; the rest are counted in one more message.
const OVERLAPS_SHOWN: usize = 10;

/// Names a limit built into covey (a constant of this module, not a setting).
fn raise(constant: &str) -> String {
    format!("scenario::limits::{constant}, a limit built into covey, not a setting")
}

/// Every limit of `f` and its warnings.
pub(super) fn check(p: &mut Problems, f: &ScenarioFile) {
    sizes(p, f);
    extents(p, f);
    steps(p, f);
    sweep(p, f);
    density(p, f);
    overlaps(p, f);
    outside_the_field(p, f);
}

/// A count or length given outside a scenario file that is over its limit; each message names
/// the numbers and the limit.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// A worker-thread count of 0 or more than four per core.
    #[error("expected 1 to {max} (four per core; this machine has {cores}), got {given}")]
    Threads {
        /// The count asked for.
        given: usize,
        /// The most allowed: four per core.
        max: usize,
        /// This machine's cores.
        cores: usize,
    },
    /// A rounds count of 0 or over [`MAX_ROUNDS`].
    #[error(
        "expected 1 to {MAX_ROUNDS} operation rounds, got {given} ({})",
        raise("MAX_ROUNDS")
    )]
    Rounds {
        /// The count asked for.
        given: u32,
    },
    /// More credit rows than [`MAX_ROUND_ROWS`].
    #[error(
        "{rounds} rounds × {uavs} UAVs × {methods} method(s) hold {rows:.3e} credit rows until \
         they are written, more than the limit of {MAX_ROUND_ROWS:e} ({}); play fewer rounds or \
         compare fewer methods",
        raise("MAX_ROUND_ROWS")
    )]
    RoundRows {
        /// Rounds.
        rounds: u32,
        /// UAVs.
        uavs: usize,
        /// Methods (at least 1).
        methods: usize,
        /// Rows they hold.
        rows: f64,
    },
    /// More frames than [`MAX_FRAMES`].
    #[error(
        "--every {} s over {span} is {frames:.3e} frames, more than the limit of {MAX_FRAMES:e} \
         ({}); raise --every or shorten the span",
        num(*.every_s),
        raise("MAX_FRAMES")
    )]
    Frames {
        /// Seconds between frames.
        every_s: f64,
        /// The span, as said (`--until 60 s`, `30 rounds`).
        span: String,
        /// Frames that makes.
        frames: f64,
    },
    /// An end time that is not a finite number of seconds > 0.
    #[error("expected seconds > 0, got {until_s}")]
    Until {
        /// The time given.
        until_s: f64,
    },
    /// More physics steps than [`MAX_PHYSICS_STEPS`].
    #[error(
        "{} s at physics.dt_s = {} s is {steps:.3e} physics steps, more than the limit of \
         {MAX_PHYSICS_STEPS:e} (scenario::limits::MAX_PHYSICS_STEPS); run for less or raise dt_s",
        num(*.until_s),
        num(*.dt_s)
    )]
    RunLength {
        /// The run's length.
        until_s: f64,
        /// The physics step.
        dt_s: f64,
        /// Steps that makes.
        steps: f64,
    },
}

/// A worker-thread count (`--threads`, `covey.run(threads=…)`) is at least 1 and at most four per
/// core of this machine; the message says why not.
pub fn check_threads(n: usize) -> Result<usize, LimitError> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let max = 4 * cores;
    if n == 0 || n > max {
        return Err(LimitError::Threads {
            given: n,
            max,
            cores,
        });
    }
    Ok(n)
}

/// A rounds-mode run of `rounds` rounds is within [`MAX_ROUNDS`]; the message names the count
/// and the limit (checked by every caller before anything is written).
pub fn check_rounds(rounds: u32) -> Result<u32, LimitError> {
    if rounds == 0 || rounds > MAX_ROUNDS {
        return Err(LimitError::Rounds { given: rounds });
    }
    Ok(rounds)
}

/// `rounds` rounds of a fleet of `uavs` with `methods` methods hold at most
/// [`MAX_ROUND_ROWS`] credit rows until they are written; the message names the product.
pub fn check_round_rows(rounds: u32, uavs: usize, methods: usize) -> Result<(), LimitError> {
    check_rounds(rounds)?;
    let rows = f64::from(rounds) * (uavs as f64 + 1.0) * methods.max(1) as f64;
    if rows > MAX_ROUND_ROWS {
        return Err(LimitError::RoundRows {
            rounds,
            uavs,
            methods: methods.max(1),
            rows,
        });
    }
    Ok(())
}

/// A frame every `every_s` over `span_s` (the mission's `--until` or duration, or rounds mode's
/// rounds) is within [`MAX_FRAMES`], counted before anything is drawn; the message names the
/// count.
pub fn check_frame_count(every_s: f64, span_s: f64, span: &str) -> Result<(), LimitError> {
    let frames = (span_s / every_s).floor() + 1.0;
    if !(frames <= MAX_FRAMES) {
        return Err(LimitError::Frames {
            every_s,
            span: span.into(),
            frames,
        });
    }
    Ok(())
}

/// The one rule for a run's end time given outside the file (`--until`, Python's `until=`): a
/// finite number of seconds > 0 whose physics steps are within [`MAX_PHYSICS_STEPS`]; the
/// message says which part fails (issue 29: one rule, one message, whoever asks).
pub fn check_until(until_s: f64, dt_s: f64) -> Result<(), LimitError> {
    if !(until_s.is_finite() && until_s > 0.0) {
        return Err(LimitError::Until { until_s });
    }
    check_run_length(until_s, dt_s)
}

/// A run of `until_s` seconds at `dt_s` is within [`MAX_PHYSICS_STEPS`]; the message says why
/// not (for `--until`, which the file does not hold).
pub fn check_run_length(until_s: f64, dt_s: f64) -> Result<(), LimitError> {
    let steps = until_s / dt_s;
    if steps > MAX_PHYSICS_STEPS {
        return Err(LimitError::RunLength {
            until_s,
            dt_s,
            steps,
        });
    }
    Ok(())
}

/// Fleet, target and resource-type counts.
fn sizes(p: &mut Problems, f: &ScenarioFile) {
    if f.resource.len() > MAX_RESOURCE_TYPES {
        p.push(
            FieldPath::key("resource").i(MAX_RESOURCE_TYPES),
            format!(
                "{} resource types, more than the limit of {MAX_RESOURCE_TYPES} ({})",
                f.resource.len(),
                raise("MAX_RESOURCE_TYPES")
            ),
        );
    }
    let mut total = 0u64;
    for (n, u) in f.uav.iter().enumerate() {
        total += u64::from(u.count);
        if u64::from(u.count) > MAX_UAVS {
            p.push(
                FieldPath::key("uav").i(n).k("count"),
                format!(
                    "expected at most {MAX_UAVS} UAVs ({}), got {}",
                    raise("MAX_UAVS"),
                    u.count
                ),
            );
            break;
        }
        if total > MAX_UAVS {
            p.push(
                FieldPath::key("uav").i(n).k("count"),
                format!(
                    "with this entry the fleet has {total} UAVs, more than the limit of \
                     {MAX_UAVS} ({})",
                    raise("MAX_UAVS")
                ),
            );
            break;
        }
    }
    let listed = f.target.len() as u64;
    if listed > MAX_TARGETS {
        p.push(
            FieldPath::key("target").i(MAX_TARGETS as usize),
            format!(
                "{listed} [[target]] entries, more than the limit of {MAX_TARGETS} targets ({})",
                raise("MAX_TARGETS")
            ),
        );
    } else if let Some(g) = &f.target_generator {
        let total = listed + u64::from(g.count);
        if total > MAX_TARGETS {
            p.push(
                FieldPath::key("target_generator").k("count"),
                format!(
                    "expected at most {} generated targets ({listed} listed; {MAX_TARGETS} in \
                     all, {}), got {}",
                    MAX_TARGETS - listed,
                    raise("MAX_TARGETS"),
                    g.count
                ),
            );
        }
    }
}

/// An error unless the finite `x` is at most [`MAX_EXTENT_M`] in size.
fn within_extent(p: &mut Problems, path: FieldPath, what: &str, x: f64) {
    if x.is_finite() && x.abs() > MAX_EXTENT_M {
        p.push(
            path,
            format!(
                "expected {what} within {MAX_EXTENT_M:e} m (scenario::limits::MAX_EXTENT_M: the \
                 physics world is single precision), got {}",
                num(x)
            ),
        );
    }
}

fn point_within_extent(p: &mut Problems, path: FieldPath, x: [f64; 3]) {
    for (i, &c) in x.iter().enumerate() {
        within_extent(p, path.i(i), "a coordinate", c);
    }
}

fn motion_within_extent(p: &mut Problems, path: FieldPath, m: &Motion) {
    if let Motion::Waypoints { points, .. } = m {
        for (i, &x) in points.iter().enumerate() {
            point_within_extent(p, path.k("points").i(i), x);
        }
    }
}

/// Lengths and coordinates the physics world holds.
fn extents(p: &mut Problems, f: &ScenarioFile) {
    let fp = FieldPath::key("field");
    within_extent(p, fp.k("radius_m"), "a radius", f.field.radius_m);
    within_extent(
        p,
        fp.k("altitude_max_m"),
        "an altitude",
        f.field.altitude_max_m,
    );
    point_within_extent(
        p,
        FieldPath::key("base").k("position"),
        f.base.position.to_array(),
    );
    within_extent(
        p,
        FieldPath::key("physics").k("uav_radius_m"),
        "a body radius",
        f.physics.uav_radius_m,
    );
    for (n, u) in f.uav.iter().enumerate() {
        let up = FieldPath::key("uav").i(n);
        if let Some(x) = u.position {
            point_within_extent(p, up.k("position"), x);
        }
        if let Some(r) = u.radius_m {
            within_extent(p, up.k("radius_m"), "a body radius", r);
        }
        let (key, sensor) = match u.sensing {
            Some(s) => (up.k("sensing"), s),
            None => (up.k("sensing_radius_m"), u.sensor()),
        };
        within_extent(p, key, "a sensing range", sensor.reach_m());
    }
    for (n, t) in f.target.iter().enumerate() {
        let tp = FieldPath::key("target").i(n);
        if let Some(x) = t.position {
            point_within_extent(p, tp.k("position"), x);
        }
        motion_within_extent(p, tp.k("motion"), &t.motion);
    }
    if let Some(g) = &f.target_generator {
        motion_within_extent(p, FieldPath::key("target_generator").k("motion"), &g.motion);
    }
}

/// The physics step, the steps of a mission and the rows of its timeseries.
fn steps(p: &mut Problems, f: &ScenarioFile) {
    let good = |x: f64| x.is_finite() && x > 0.0;
    let (dt, duration) = (f.physics.dt_s, f.mission.duration_s);
    // A derived limit points at the key the author set: the step when it is not the default,
    // else the duration (paper.toml has no `dt_s` line to point at).
    let default_dt = dt == crate::physics::PhysicsSettings::default().dt_s;
    let path = if default_dt {
        FieldPath::key("mission").k("duration_s")
    } else {
        FieldPath::key("physics").k("dt_s")
    };
    if good(dt) && dt < MIN_DT_S {
        p.push(
            FieldPath::key("physics").k("dt_s"),
            format!(
                "expected a step of at least {MIN_DT_S:e} s (scenario::limits::MIN_DT_S), got {}",
                num(dt)
            ),
        );
    } else if good(dt) && good(duration) && duration / dt > MAX_PHYSICS_STEPS {
        p.push(
            path,
            format!(
                "mission.duration_s = {} s at dt_s = {} s is {:.3e} physics steps, more \
                 than the limit of {MAX_PHYSICS_STEPS:e} (scenario::limits::MAX_PHYSICS_STEPS); \
                 raise dt_s or shorten mission.duration_s",
                num(duration),
                num(dt),
                duration / dt
            ),
        );
    }
    let interval = f.mission.timeseries_interval_s;
    if good(interval) && good(duration) && duration / interval > MAX_TIMESERIES_ROWS {
        let default_interval = interval == super::MissionSettings::default().timeseries_interval_s;
        p.push(
            FieldPath::key("mission").k(if default_interval {
                "duration_s"
            } else {
                "timeseries_interval_s"
            }),
            format!(
                "expected at least mission.duration_s / {MAX_TIMESERIES_ROWS:e} = {} s \
                 (scenario::limits::MAX_TIMESERIES_ROWS rows of timeseries.csv), got {}",
                num(duration / MAX_TIMESERIES_ROWS),
                num(interval)
            ),
        );
    }
}

/// The lawnmower's field radius against each sensing radius.
fn sweep(p: &mut Problems, f: &ScenarioFile) {
    let rho = f.field.radius_m;
    if f.mission.search != SearchPattern::Lawnmower
        || !(rho.is_finite() && rho > 0.0 && rho <= MAX_EXTENT_M)
    {
        return;
    }
    let least = rho / MAX_FIELD_PER_SENSING_RADIUS;
    for (n, u) in f.uav.iter().enumerate() {
        let r = u.sensor().reach_m();
        if r.is_finite() && r > 0.0 && r < least {
            p.push(
                FieldPath::key("uav").i(n).k(if u.sensing.is_some() {
                    "sensing"
                } else {
                    "sensing_radius_m"
                }),
                format!(
                    "expected at least field.radius_m / {MAX_FIELD_PER_SENSING_RADIUS:e} = {} m \
                     for the lawnmower search (scenario::limits::MAX_FIELD_PER_SENSING_RADIUS), \
                     got {}; raise it, shrink field.radius_m or set mission.search = \
                     \"random_waypoint\"",
                    num(least),
                    num(r)
                ),
            );
        }
    }
}

/// The most of the space UAVs are drawn in that their bodies may fill: above it, bodies drawn
/// at random overlap in crowds and Rapier's contact pairs grow with the square of the fleet
/// (issue 28, case 2: 3 000 UAVs in a field of 1 mm aborted at 3.6 GB). At 10 % a body meets
/// on average fewer than one other at t = 0, so contacts stay O(UAVs).
pub const MAX_BODY_FILL: f64 = 0.1;

/// The drawn UAVs' bodies against the space they are drawn in: the field's disc times the
/// altitude band (at least one body diameter thick).
fn density(p: &mut Problems, f: &ScenarioFile) {
    let field = &f.field;
    let (rho, band) = (field.radius_m, field.altitude_max_m - field.altitude_min_m);
    if !(rho.is_finite() && rho > 0.0 && band.is_finite() && band >= 0.0) {
        return;
    }
    let mut bodies_m3 = 0.0;
    let mut widest = 0.0f64;
    let mut drawn = 0u64;
    for u in f.uav.iter().filter(|u| u.position.is_none()) {
        let r = u.quadrotor_airframe(&f.physics).map_or_else(
            || u.radius_m.unwrap_or(f.physics.uav_radius_m),
            |a| a.span_radius_m(),
        );
        if !(r.is_finite() && r > 0.0) {
            return;
        }
        bodies_m3 += f64::from(u.count) * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        widest = widest.max(r);
        drawn += u64::from(u.count);
    }
    if drawn == 0 {
        return;
    }
    let space_m3 = std::f64::consts::PI * rho * rho * band.max(2.0 * widest);
    let fill = bodies_m3 / space_m3;
    if fill > MAX_BODY_FILL {
        p.push(
            FieldPath::key("field").k("radius_m"),
            format!(
                "{drawn} UAVs drawn at random would fill {} % of the space they are drawn in \
                 (their bodies {} m³ in the field's disc of radius {} m times the altitude band of \
                 {} m), more than {} % (scenario::limits::MAX_BODY_FILL): they would start \
                 packed into each other; enlarge the field or the altitude band, or fly fewer or \
                 smaller UAVs",
                num(100.0 * fill),
                num(bodies_m3),
                num(rho),
                num(band.max(2.0 * widest)),
                num(100.0 * MAX_BODY_FILL)
            ),
        );
    }
}

/// A fixed UAV's body at t = 0, for the overlap check.
struct Body {
    entry: usize,
    id: u64,
    at: [f64; 3],
    radius_m: f64,
}

/// The fixed UAVs whose position and radius are valid, with their ids.
fn fixed_bodies(f: &ScenarioFile) -> Vec<Body> {
    let mut bodies = Vec::new();
    for ((entry, u), ids) in f.uav.iter().enumerate().zip(f.uav_ids()) {
        let first = ids.start;
        let radius_m = u.radius_m.unwrap_or(f.physics.uav_radius_m);
        let Some(at) = u.position else { continue };
        let placed = at.iter().all(|c| c.is_finite() && c.abs() <= MAX_EXTENT_M);
        let sized = radius_m.is_finite() && radius_m > 0.0 && radius_m <= MAX_EXTENT_M;
        if u.count == 1 && placed && sized && first <= MAX_ID {
            bodies.push(Body {
                entry,
                id: first,
                at,
                radius_m,
            });
        }
    }
    bodies
}

/// Fixed UAVs whose bodies overlap at t = 0: each is checked against the bodies placed before it
/// that overlap none before them, found through a grid of cells two largest radii wide (the
/// neighbouring 27 cells hold every body that can touch it), so a fleet costs O(n) lookups when
/// the radii are alike, never O(n²) pairs.
fn overlaps(p: &mut Problems, f: &ScenarioFile) {
    let bodies = fixed_bodies(f);
    let Some(widest) = bodies.iter().map(|b| b.radius_m).reduce(f64::max) else {
        return;
    };
    let side = 2.0 * widest;
    let cell = |x: [f64; 3]| x.map(|c| (c / side).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    let mut found = 0usize;
    for (k, b) in bodies.iter().enumerate() {
        let c = cell(b.at);
        let apart = |o: &Body| {
            let d = (0..3)
                .map(|i| (b.at[i] - o.at[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            (d < b.radius_m + o.radius_m).then_some(d)
        };
        let mut hit = None;
        'cells: for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let key = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    for &j in grid.get(&key).map_or(&[][..], Vec::as_slice) {
                        if let Some(d) = apart(&bodies[j]) {
                            hit = Some((j, d));
                            break 'cells;
                        }
                    }
                }
            }
        }
        let Some((j, d)) = hit else {
            grid.entry(c).or_default().push(k);
            continue;
        };
        found += 1;
        if found <= OVERLAPS_SHOWN {
            let o = &bodies[j];
            p.push(
                FieldPath::key("uav").i(b.entry).k("position"),
                format!(
                    "UAV {} overlaps UAV {} (uav[{}]) at t = 0: their bodies of radius {} m and \
                     {} m are {d} m apart, centre to centre; place them at least {} m apart",
                    b.id,
                    o.id,
                    o.entry,
                    b.radius_m,
                    o.radius_m,
                    b.radius_m + o.radius_m
                ),
            );
        }
    }
    if found > OVERLAPS_SHOWN {
        p.push(
            FieldPath::key("uav"),
            format!(
                "{found} fixed UAVs overlap a body placed before them at t = 0 (the first \
                 {OVERLAPS_SHOWN} are shown)"
            ),
        );
    }
}

/// Warnings: fixed UAVs and targets outside the field's cylinder.
fn outside_the_field(p: &mut Problems, f: &ScenarioFile) {
    let (rho, lo, hi) = (
        f.field.radius_m,
        f.field.altitude_min_m,
        f.field.altitude_max_m,
    );
    let valid = |x: [f64; 3]| x.iter().all(|c| c.is_finite() && c.abs() <= MAX_EXTENT_M);
    let beyond = |x: [f64; 3]| x[0].hypot(x[1]) - rho;
    for (n, u) in f.uav.iter().enumerate() {
        let Some(x) = u.position.filter(|&x| valid(x)) else {
            continue;
        };
        let path = FieldPath::key("uav").i(n).k("position");
        if beyond(x) > 0.0 {
            p.warn(
                path.clone(),
                format!(
                    "[{}, {}, {}] lies {:.1} m outside the field (field.radius_m = {rho}); the \
                     UAV flies in to search",
                    x[0],
                    x[1],
                    x[2],
                    beyond(x)
                ),
            );
        }
        if x[2] < lo || x[2] > hi {
            p.warn(
                path.i(2),
                format!(
                    "altitude {} m is outside the field's band [{lo}, {hi}] m; the UAV climbs or \
                     descends into it to search",
                    x[2]
                ),
            );
        }
    }
    for (n, t) in f.target.iter().enumerate() {
        let Some(x) = t.position.filter(|&x| valid(x)) else {
            continue;
        };
        if beyond(x) > 0.0 {
            p.warn(
                FieldPath::key("target").i(n).k("position"),
                format!(
                    "[{}, {}, {}] lies {:.1} m outside the field (field.radius_m = {rho}), where \
                     no search pattern goes",
                    x[0],
                    x[1],
                    x[2],
                    beyond(x)
                ),
            );
        }
    }
}
