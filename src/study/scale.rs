//! `covey study scale`: formation time (merge-and-split over `n` bidders, task context
//! included), physics step time (a swarm mission of `n` UAVs, field scaled to keep the density of
//! `scenarios/swarm-1k.toml`) and, with the `render` feature, offscreen frame time of an `n`-UAV
//! scene, against fleet size, on log-log axes with the fitted slope. Runs are timed one at a time
//! (a lock serialises them, whatever the thread count) so they do not disturb each other. The
//! times are the machine's and not reproducible: they live in each run's [`ScaleTiming`], never
//! in its record, and only `timings.csv`, `timings_report.md` (the slopes) and
//! `timings_scale.{png,svg}` show them; `raw.csv` and `report.md` hold what is reproducible (fleet
//! sizes and physics steps) and are the same bytes from run to run.

use super::plot::{Line, LinePlot, Series};
use super::stats::fit_line;
use super::{write_csv, write_output, Study, StudyError};
use crate::game::{merge_split, random_instance, InstanceTask, TaskContext};
use crate::mission::{EventLog, Mission, RunOptions};
use crate::model::{ResourceType, UavId};
use crate::rng::{stream, Purpose};
use crate::scenario::{self, Amount, ResourceVector, ScenarioFile, TargetGenerator, UavSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Settings of the scale study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScaleConfig {
    /// Study seed.
    pub seed: u64,
    /// Fleet sizes.
    pub fleet_sizes: Vec<usize>,
    /// Simulated seconds of each physics run.
    pub sim_s: f64,
    /// Repetitions of the formation timing.
    pub formation_reps: usize,
    /// Time frames too (feature `render`, needs a GPU adapter).
    pub frames: bool,
}

impl Default for ScaleConfig {
    fn default() -> Self {
        ScaleConfig {
            seed: 1,
            fleet_sizes: vec![10, 30, 100, 300, 1000],
            sim_s: 10.0,
            formation_reps: 5,
            frames: cfg!(feature = "render"),
        }
    }
}

/// One fleet size: what is reproducible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScaleRecord {
    /// UAVs.
    pub fleet: usize,
    /// Physics steps timed.
    pub steps: u64,
}

/// One fleet size's wall-clock times (not reproducible).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleTiming {
    /// Merge-and-split over `fleet − 1` bidders, seconds (mean of the repetitions).
    pub formation_s: f64,
    /// Mission wall time per physics step, seconds.
    pub step_s: f64,
    /// Offscreen frame time, seconds (`None` without `frames`).
    pub frame_s: Option<f64>,
}

/// One row of `raw.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// UAVs.
    pub fleet: usize,
    /// Physics steps timed.
    pub steps: u64,
}

/// One row of `timings.csv` (wall-clock, not reproducible).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRow {
    /// Run index.
    pub run: usize,
    /// UAVs.
    pub fleet: usize,
    /// Formation time, s.
    pub formation_s: f64,
    /// Wall time per physics step, s.
    pub step_s: f64,
    /// Physics steps timed.
    pub steps: u64,
    /// Offscreen frame time, s (empty without frames).
    pub frame_s: Option<f64>,
}

/// The scale study.
pub struct ScaleStudy {
    config: ScaleConfig,
}

/// Most physics work of one scale study: Σ over its fleet sizes of UAVs × physics steps
/// (`--fleet-sizes` × `--sim-s` / `physics.dt_s`). Measured (release build, 2 shared cores, under
/// `ulimit -v 4000000`): a mission costs about 1 µs per UAV-step, 10 000 UAVs × 2 400 steps took
/// 24 s and 64 MB, 20 000 × 2 400 took 38 s and 110 MB, 100 000 × 24 took 4 s and 414 MB; so
/// 3·10⁷ UAV-steps finish in well under a minute. The defaults are 3.4·10⁶ (issue 44, case 5).
pub const MAX_SCALE_UAV_STEPS: f64 = 3e7;

/// Most repetitions of the formation timing (`formation_reps` of `study.json`).
pub const MAX_FORMATION_REPS: usize = 1000;

/// A fleet size out of range; the message names the limit (the caller the flag).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "expected 2 to {} UAVs (scenario::limits::MAX_UAVS, a limit built into covey), got {given}",
    scenario::limits::MAX_UAVS
)]
pub struct FleetSizeError {
    /// The size given.
    pub given: usize,
}

/// Scale-study settings that ask for too much or too little; each message names the flag.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScaleError {
    /// No fleet size.
    #[error("--fleet-sizes: give at least one fleet size")]
    NoFleetSizes,
    /// A fleet size out of range.
    #[error("--fleet-sizes {given}: {0}", given = .0.given)]
    FleetSize(FleetSizeError),
    /// A simulated time that is not a run's length.
    #[error("--sim-s {}: {source}", scenario::num(*.sim_s))]
    SimS {
        /// The time given.
        sim_s: f64,
        /// Why not.
        source: scenario::limits::LimitError,
    },
    /// More than [`MAX_SCALE_UAV_STEPS`].
    #[error(
        "--fleet-sizes totalling {uavs} UAVs × --sim-s {} s ({steps} physics steps at dt_s = {} \
         s) is {work:.3e} UAV-steps, more than the limit of {MAX_SCALE_UAV_STEPS:e} \
         (study::scale::MAX_SCALE_UAV_STEPS, about half a minute of physics); give fewer or \
         smaller fleet sizes or a shorter --sim-s",
        scenario::num(*.sim_s),
        scenario::num(*.dt_s)
    )]
    Work {
        /// UAVs over all fleet sizes.
        uavs: f64,
        /// Simulated seconds each.
        sim_s: f64,
        /// Physics steps each.
        steps: f64,
        /// The physics step.
        dt_s: f64,
        /// UAV-steps.
        work: f64,
    },
    /// Formation repetitions out of range.
    #[error(
        "formation_reps {0}: expected 1 to {MAX_FORMATION_REPS} (study::scale::MAX_FORMATION_REPS)"
    )]
    FormationReps(usize),
}

/// A fleet size of the scale study is 2 to [`MAX_UAVS`](scenario::limits::MAX_UAVS), the
/// largest fleet a scenario may hold; the message names the limit (the caller the flag).
pub fn check_fleet_size(n: usize) -> Result<usize, FleetSizeError> {
    if n < 2 || n as u64 > scenario::limits::MAX_UAVS {
        return Err(FleetSizeError { given: n });
    }
    Ok(n)
}

/// `fleet_sizes` flown for `sim_s` simulated seconds each keep every fleet size within
/// [`check_fleet_size`], `sim_s` within [`check_until`](scenario::limits::check_until) and the
/// study's UAV-steps within [`MAX_SCALE_UAV_STEPS`]; the message names the flags.
pub fn check_work(fleet_sizes: &[usize], sim_s: f64) -> Result<(), ScaleError> {
    if fleet_sizes.is_empty() {
        return Err(ScaleError::NoFleetSizes);
    }
    for &n in fleet_sizes {
        check_fleet_size(n).map_err(ScaleError::FleetSize)?;
    }
    let dt_s = crate::physics::PhysicsSettings::default().dt_s;
    scenario::limits::check_until(sim_s, dt_s)
        .map_err(|source| ScaleError::SimS { sim_s, source })?;
    let steps = (sim_s / dt_s).ceil();
    let uavs: f64 = fleet_sizes.iter().map(|&n| n as f64).sum();
    let work = uavs * steps;
    if work > MAX_SCALE_UAV_STEPS {
        return Err(ScaleError::Work {
            uavs,
            sim_s,
            steps,
            dt_s,
            work,
        });
    }
    Ok(())
}

impl ScaleStudy {
    /// Checks the settings ([`check_work`], formation repetitions 1 to [`MAX_FORMATION_REPS`]).
    pub fn new(config: ScaleConfig) -> Result<Self, StudyError> {
        let bad = |e: ScaleError| StudyError::settings("scale", e);
        check_work(&config.fleet_sizes, config.sim_s).map_err(bad)?;
        if !(1..=MAX_FORMATION_REPS).contains(&config.formation_reps) {
            return Err(bad(ScaleError::FormationReps(config.formation_reps)));
        }
        Ok(ScaleStudy { config })
    }
}

/// A swarm of `n` at the density of `swarm-1k` (1 000 UAVs in a 3 km disc).
pub fn swarm_scenario(seed: u64, n: usize, sim_s: f64) -> ScenarioFile {
    let ranges = |fuel: (f64, f64), payload: (f64, f64)| {
        ResourceVector::Named(vec![
            ("fuel".into(), Amount::Range(fuel.0, fuel.1)),
            ("payload".into(), Amount::Range(payload.0, payload.1)),
        ])
    };
    let mut f = ScenarioFile::new(format!("scale-{n}"), seed);
    f.field.radius_m = 3000.0 * (n as f64 / 1000.0).sqrt();
    f.field.altitude_min_m = 40.0;
    f.field.altitude_max_m = 120.0;
    f.resource = vec![ResourceType::new("fuel"), ResourceType::new("payload")];
    f.physics.solver_iterations = 1;
    f.game.alpha5 = 0.05;
    f.game.kappa = 2.0;
    f.game.snr_threshold = 0.05;
    f.mission.duration_s = sim_s;
    f.mission.end_when_done = false;
    f.mission.comms_range_m = 1500.0;
    let mut uav = UavSpec::new(ranges((0.2, 1.0), (0.2, 1.0)));
    uav.count = n as u32;
    uav.speed_mps = Amount::Range(8.0, 14.0);
    uav.power_max_w = Amount::Range(1.0, 10.0);
    uav.sensing_radius_m = Some(150.0);
    f.uav.push(uav);
    let mut targets = TargetGenerator::new((n / 2).max(1) as u32, ranges((1.0, 2.5), (0.5, 1.5)));
    targets.interval_s = (1.5 * 1000.0 / n as f64).clamp(0.1, 30.0);
    f.target_generator = Some(targets);
    f
}

fn formation_time(seed: u64, n: usize, reps: usize) -> Result<f64, crate::game::GameError> {
    let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64]);
    let instance = random_instance(&mut rng, n, 500.0, InstanceTask::Fixed, seed);
    let problem = instance.problem();
    let bidders: Vec<UavId> = (2..=n as u32).map(UavId).collect();
    let t0 = Instant::now();
    for _ in 0..reps {
        let ctx = TaskContext::new(&problem, instance.task(), &bidders)?;
        std::hint::black_box(merge_split(&ctx, &[])?);
    }
    Ok(t0.elapsed().as_secs_f64() / reps as f64)
}

static TIMING: Mutex<()> = Mutex::new(());

impl Study for ScaleStudy {
    type Record = ScaleRecord;
    type Timing = ScaleTiming;

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.config.fleet_sizes.len()
    }

    fn run(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(ScaleRecord, Option<ScaleTiming>), StudyError> {
        let _guard = TIMING.lock().unwrap_or_else(|p| p.into_inner());
        let n = self.config.fleet_sizes[index];
        let formation_s =
            formation_time(seed, n, self.config.formation_reps).map_err(StudyError::run(index))?;
        let s = scenario::from_file(swarm_scenario(seed, n, self.config.sim_s), "swarm scenario")
            .map_err(StudyError::run(index))?;
        let mut m = Mission::new(&s, RunOptions::default(), EventLog::discard());
        let t0 = Instant::now();
        m.run(Some(self.config.sim_s), |_| {})
            .map_err(StudyError::run(index))?;
        let wall = t0.elapsed().as_secs_f64();
        let steps = m.summary().steps.max(1);
        let frame_s = if self.config.frames {
            frame_time(n).map_err(StudyError::run(index))?
        } else {
            None
        };
        Ok((
            ScaleRecord { fleet: n, steps },
            Some(ScaleTiming {
                formation_s,
                step_s: wall / steps as f64,
                frame_s,
            }),
        ))
    }

    fn finish(&self, records: &[ScaleRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut csv = Vec::new();
        let mut md = String::from(
            "# Scale: time against fleet size\n\nThe times are wall-clock, measured on the machine \
             that ran the study, and not reproducible, so they are not here: `timings.csv` holds \
             them, `timings_report.md` the log-log slopes and `timings_scale.svg` the plot.\n\n\
             | run | fleet | physics steps timed |\n|---:|---:|---:|\n",
        );
        for (i, r) in records.iter().enumerate() {
            csv.push(RawRow {
                run: i,
                fleet: r.fleet,
                steps: r.steps,
            });
            let _ = writeln!(md, "| {i} | {} | {} |", r.fleet, r.steps);
        }
        Ok(vec![
            write_csv(dir, "raw.csv", &csv)?,
            write_output(dir, "report.md", &md)?,
        ])
    }

    fn finish_timings(
        &self,
        records: &[ScaleRecord],
        timings: &[Option<ScaleTiming>],
        dir: &Path,
    ) -> Result<Vec<PathBuf>, StudyError> {
        let mut out = Vec::new();
        let mut csv = Vec::new();
        let timed: Vec<(usize, &ScaleRecord, &ScaleTiming)> = records
            .iter()
            .zip(timings)
            .enumerate()
            .filter_map(|(i, (r, t))| t.as_ref().map(|t| (i, r, t)))
            .collect();
        for &(i, r, t) in &timed {
            csv.push(TimingRow {
                run: i,
                fleet: r.fleet,
                formation_s: t.formation_s,
                step_s: t.step_s,
                steps: r.steps,
                frame_s: t.frame_s,
            });
        }
        out.push(write_csv(dir, "timings.csv", &csv)?);
        let mut cols: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
        for &(_, r, t) in &timed {
            let x = (r.fleet as f64).log10();
            cols.entry("formation")
                .or_default()
                .push((x, t.formation_s.max(1e-12).log10()));
            cols.entry("physics step")
                .or_default()
                .push((x, t.step_s.max(1e-12).log10()));
            if let Some(f) = t.frame_s {
                cols.entry("frame")
                    .or_default()
                    .push((x, f.max(1e-12).log10()));
            }
        }
        let mut md = String::from(
            "# Scale: time against fleet size (wall-clock, not reproducible)\n\nLog-log \
             least-squares slopes (time ∝ n^slope) with the slope's standard error and R², \
             measured on the machine that ran the study (see `timings.csv`):\n\n\
             | quantity | slope | standard error | R² | points |\n|---|---:|---:|---:|---:|\n",
        );
        let mut series = Vec::new();
        for (k, (name, pts)) in cols.into_iter().enumerate() {
            let fit = fit_line(&pts);
            let slope = fit.map_or("n/a".to_string(), |f| format!("{:.2}", f.slope));
            let se = fit
                .and_then(|f| f.slope_se)
                .map_or("n/a".to_string(), |e| format!("{e:.2}"));
            let r2 = fit.map_or("n/a".to_string(), |f| format!("{:.3}", f.r2));
            let _ = writeln!(md, "| {name} | {slope} | {se} | {r2} | {} |", pts.len());
            series.push(Series {
                name: format!("{name}, slope {slope} ± {se}"),
                points: pts.clone(),
                markers: true,
                line: Line::Hidden,
                color: Some(k),
                ..Default::default()
            });
            if let Some(f) = fit {
                let (x0, x1) = (pts[0].0, pts[pts.len() - 1].0);
                series.push(Series {
                    points: vec![
                        (x0, f.intercept + f.slope * x0),
                        (x1, f.intercept + f.slope * x1),
                    ],
                    line: Line::Fit,
                    color: Some(k),
                    ..Default::default()
                });
            }
        }
        md.push_str(
            "\n`timings_scale.{svg,png}` (3.5 in; `_wide`: 7.16 in): log10 seconds against log10 \
             fleet size, one colour per quantity, the measured points and (dashed) the fitted \
             line; the legend gives slope ± standard error.\n",
        );
        out.push(write_output(dir, "timings_report.md", &md)?);
        let p = LinePlot {
            x_label: "log10 fleet size".into(),
            y_label: "log10 seconds".into(),
            series,
            ..Default::default()
        };
        if !timed.is_empty() {
            out.extend(p.write(dir, "timings_scale")?);
        }
        Ok(out)
    }
}

#[cfg(feature = "render")]
fn frame_time(n: usize) -> Result<Option<f64>, crate::render::RenderError> {
    use crate::render::{self, Gpu, Offscreen, Renderer};
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, render::COLOR_FORMAT);
    let target = Offscreen::new(&gpu, [640, 360]);
    let scene = crate::scene::Scene::synthetic_swarm(n);
    let row = render::bench::time_scene(&gpu, &mut renderer, &target, "scale", &scene, 5)?;
    Ok(Some(row.secs_per_frame))
}

#[cfg(not(feature = "render"))]
fn frame_time(_n: usize) -> Result<Option<f64>, std::convert::Infallible> {
    Ok(None)
}
