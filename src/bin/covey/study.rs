//! `covey study paper|collisions|optimality|baselines|scale|selfish|sweep|merge`: flags into study configs, the
//! run, and the list of files written.

use crate::args::{CollisionsArgs, Common, NetworkArgs, SelfishArgs, StudyCommand, SweepArgs};
use crate::BadInput;
use covey::study::{
    self, baselines::BaselinesConfig, collisions::CollisionsConfig, optimality::OptimalityConfig,
    paper::PaperConfig, scale::ScaleConfig, selfish::SelfishConfig, sweep::SweepConfig,
    ExecOptions, StudyConfig, StudyError,
};
use std::path::Path;

/// Runs `config` into `c.out` as `c` asks and says what it did.
pub fn exec(config: StudyConfig, c: &Common) -> anyhow::Result<()> {
    let opts = ExecOptions {
        shard: c.shard,
        threads: c.threads,
        progress: !c.output.quiet,
        stop_after: None,
        argv: Some(crate::run::argv()),
    };
    let r = study::execute(&config, &c.output.out, &opts).map_err(err)?;
    report(&r)
}

/// `covey study sweep`'s study seed when `--seed` is not given.
pub(crate) const SWEEP_SEED: u64 = 1;

fn report(r: &study::ExecReport) -> anyhow::Result<()> {
    let out = &r.dir;
    {
        // Diagnostics, not results: on standard error, and a failure to write them is ignored.
        use std::io::Write as _;
        let mut e = std::io::stderr().lock();
        for redo in &r.redone {
            let _ = writeln!(e, "warning: {redo}");
        }
        if r.untimed > 0 {
            let _ = writeln!(
                e,
                "warning: {}: {} runs have no timing file; the timings* outputs leave them out",
                out.display(),
                r.untimed
            );
        }
    }
    outln!(
        "{}: {} runs ({} run now, {} found done); wrote {} files",
        out.display(),
        r.runs,
        r.ran,
        r.reused,
        r.outputs.len()
    )?;
    for p in &r.outputs {
        outln!("  {}", p.display())?;
    }
    Ok(())
}

fn err(e: StudyError) -> anyhow::Error {
    if let StudyError::Threads(limit) = &e {
        return BadInput(format!("--threads: {limit}")).into();
    }
    match e {
        StudyError::Settings { .. }
        | StudyError::Sweep(_)
        | StudyError::TooManyRuns(_)
        | StudyError::Scenario(_)
        | StudyError::StudyJson { .. }
        | StudyError::ConfigMismatch { .. }
        | StudyError::Narrowed { .. }
        | StudyError::Merge(_)
        | StudyError::Shard { .. } => BadInput(e.to_string()).into(),
        other => other.into(),
    }
}

/// The collisions config: the sweep file's (or the defaults), with the flags over it.
fn collisions_config(a: &CollisionsArgs) -> anyhow::Result<CollisionsConfig> {
    let mut c = match &a.sweep {
        Some(p) => {
            let text = covey::input::read_file(p).map_err(|e| BadInput(e.to_string()))?;
            toml::from_str::<CollisionsConfig>(&text)
                .map_err(|e| BadInput(format!("{}: {e}", p.display())))?
        }
        None => CollisionsConfig::default(),
    };
    c.seed = a.common.seed.unwrap_or(c.seed);
    c.sizes = a.sizes.clone().unwrap_or(c.sizes);
    c.approaches = a.approaches.clone().unwrap_or(c.approaches);
    c.speeds_mps = a.speeds.clone().unwrap_or(c.speeds_mps);
    c.radii_m = a.radii.clone().unwrap_or(c.radii_m);
    c.replicates = a.replicates.unwrap_or(c.replicates);
    c.duration_s = a.duration.unwrap_or(c.duration_s);
    c.alpha5 = a.alpha5.unwrap_or(c.alpha5);
    c.fit &= !a.no_fit;
    c.models = a.models.clone().unwrap_or(c.models);
    c.airframes = a.airframes.clone().unwrap_or(c.airframes);
    c.avoidance = a.avoidance.clone().unwrap_or(c.avoidance);
    c.loss_above_mps = a.loss_above.unwrap_or(c.loss_above_mps);
    c.worlds = a.world.clone().or(c.worlds);
    c.level_of_detail = a.level_of_detail.unwrap_or(c.level_of_detail);
    Ok(c)
}

/// `covey study network`: a sweep in network mode over the flags' axes (default: the transmit
/// power), each point played over both networks (the last axis, so that each figure has an
/// ideal and a radio line).
fn network_config(a: &NetworkArgs) -> anyhow::Result<SweepConfig> {
    let scenario = match covey::scenario::EMBEDDED
        .iter()
        .find(|e| e.name == a.scenario)
    {
        Some(e) => e.text.to_string(),
        None => {
            covey::input::read_file(Path::new(&a.scenario)).map_err(|e| BadInput(e.to_string()))?
        }
    };
    let mut axes = a.set.clone();
    if axes.is_empty() {
        axes.push(
            "network.tx_power_dbm=5,10,15,20"
                .parse()
                .expect("a valid axis"),
        );
    }
    if axes.iter().any(|x| x.key == "network.model") {
        return Err(BadInput(
            "--set network.model: the study plays both networks at every point".into(),
        )
        .into());
    }
    axes.push("network.model=ideal,radio".parse().expect("a valid axis"));
    Ok(SweepConfig {
        scenario_name: a.scenario.clone(),
        scenario,
        axes,
        seeds: a.seeds,
        mode: covey::runs::measure::SweepMode::Network,
        rounds: 1,
        metrics: a.metric.clone(),
        seed: a.common.seed.unwrap_or(SWEEP_SEED),
    })
}

/// The selfish config: the defaults with the flags over them.
fn sweep_config(a: &SweepArgs) -> anyhow::Result<SweepConfig> {
    let scenario = if a.scenario == "paper" {
        covey::scenario::PAPER_SCENARIO.to_string()
    } else {
        covey::input::read_file(Path::new(&a.scenario)).map_err(|e| BadInput(e.to_string()))?
    };
    Ok(SweepConfig {
        scenario_name: a.scenario.clone(),
        scenario,
        axes: a.set.clone(),
        seeds: a.seeds,
        mode: a.mode,
        rounds: a.rounds,
        metrics: a.metric.clone(),
        seed: a.common.seed.unwrap_or(SWEEP_SEED),
    })
}

fn selfish_config(a: &SelfishArgs) -> SelfishConfig {
    let d = SelfishConfig::default();
    SelfishConfig {
        seed: a.common.seed.unwrap_or(d.seed),
        fleets: a.fleets.clone(),
        fractions: a.fractions.clone().unwrap_or(d.fractions),
        withholding: a.withholding.clone().unwrap_or(d.withholding),
        trust: a.trust.clone().unwrap_or(d.trust),
        defect_after: a.defect_after.clone().unwrap_or(d.defect_after),
        control: !a.no_control,
        seeds: a.seeds,
        mode: a.mode,
        rounds: a.rounds,
        warmup: d.warmup,
        replenish: a.replenish.clone(),
        set: a.set.clone(),
    }
}

/// `covey study …`.
pub fn run(cmd: StudyCommand) -> anyhow::Result<()> {
    match cmd {
        StudyCommand::Paper {
            common,
            scenario,
            seeds,
            rounds,
            no_render,
        } => {
            let d = PaperConfig::default();
            let config = PaperConfig {
                scenario,
                seed: common.seed.unwrap_or(d.seed),
                seeds,
                rounds,
                render: d.render && !no_render,
            };
            exec(StudyConfig::Paper(config), &common)
        }
        StudyCommand::Collisions(a) => {
            exec(StudyConfig::Collisions(collisions_config(&a)?), &a.common)
        }
        StudyCommand::Optimality {
            common,
            bidders,
            instances,
            paper_seeds,
            paper_rounds,
            no_paper,
        } => {
            let d = OptimalityConfig::default();
            let config = OptimalityConfig {
                seed: common.seed.unwrap_or(d.seed),
                bidders: bidders.unwrap_or(d.bidders),
                instances,
                paper_seeds: if no_paper {
                    Vec::new()
                } else {
                    paper_seeds.unwrap_or(d.paper_seeds)
                },
                paper_rounds,
            };
            exec(StudyConfig::Optimality(config), &common)
        }
        StudyCommand::Baselines {
            common,
            sizes,
            seeds,
            methods,
            bound_nodes,
        } => {
            let d = BaselinesConfig::default();
            let config = BaselinesConfig {
                seed: common.seed.unwrap_or(d.seed),
                sizes: sizes.unwrap_or(d.sizes),
                seeds,
                methods: methods.unwrap_or(d.methods),
                bound_nodes,
            };
            exec(StudyConfig::Baselines(config), &common)
        }
        StudyCommand::Scale {
            common,
            fleet_sizes,
            sim_s,
            no_frames,
        } => {
            let d = ScaleConfig::default();
            let config = ScaleConfig {
                seed: common.seed.unwrap_or(d.seed),
                fleet_sizes: fleet_sizes.unwrap_or(d.fleet_sizes),
                sim_s,
                formation_reps: d.formation_reps,
                frames: d.frames && !no_frames,
            };
            exec(StudyConfig::Scale(config), &common)
        }
        StudyCommand::Selfish(a) => exec(StudyConfig::Selfish(selfish_config(&a)), &a.common),
        StudyCommand::Sweep(a) => exec(StudyConfig::Sweep(sweep_config(&a)?), &a.common),
        StudyCommand::Network(a) => exec(StudyConfig::Sweep(network_config(&a)?), &a.common),
        StudyCommand::Merge {
            inputs,
            out,
            threads,
        } => {
            let opts = ExecOptions {
                threads,
                argv: Some(crate::run::argv()),
                ..Default::default()
            };
            let r = study::merge(&inputs, &out, &opts).map_err(err)?;
            report(&r)
        }
    }
}
