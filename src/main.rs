//! The `covey` command line: parse arguments, call the library, map errors to exit codes
//! (0 success, 2 bad input, 1 anything else).

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use covey::game::Method;
use covey::mission::{self, Approach, CollisionPolicy, RunOptions};
use covey::rounds::{self, RoundsResult};
use covey::scenario::{self, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "covey",
    version,
    about = "Coalition formation for heterogeneous UAV networks"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print a complete annotated scenario, or check one.
    Scenario {
        /// Print every setting at its default, annotated.
        #[arg(long)]
        defaults: bool,
        #[command(subcommand)]
        action: Option<ScenarioAction>,
    },
    /// Run the paper's operation rounds without physics (MODEL.md §9).
    Rounds {
        /// Scenario file (`paper` for the embedded paper scenario).
        scenario: String,
        /// Number of operation rounds.
        #[arg(long, default_value_t = 30)]
        rounds: u32,
        /// Formation method: merge-split, closest, closest-prune or exhaustive.
        #[arg(long, default_value = "merge-split", value_parser = parse_method)]
        method: Method,
        /// Also run this method on the same draws.
        #[arg(long, value_parser = parse_method)]
        compare: Option<Method>,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Output folder for rounds.csv and credits.csv.
        #[arg(long, default_value = "out/rounds")]
        out: PathBuf,
        /// Print only the summary, not each coalition's table.
        #[arg(long)]
        quiet: bool,
    },
    /// Fly a mission with Rapier physics: search, detection, negotiation, flight, execution.
    /// Writes DIR/events.jsonl, DIR/timeseries.csv and DIR/summary.json.
    Run {
        /// Scenario file (`paper` for the embedded paper scenario).
        scenario: String,
        /// Stop at this sim time, seconds (default: the scenario's mission.duration_s).
        #[arg(long)]
        until: Option<f64>,
        /// Output folder (default: out/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Formation method: merge-split, closest, closest-prune or exhaustive.
        #[arg(long, default_value = "merge-split", value_parser = parse_method)]
        method: Method,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override mission.approach: direct or slots.
        #[arg(long, value_parser = parse_approach)]
        approach: Option<Approach>,
        /// Override mission.collisions: count or disable.
        #[arg(long, value_parser = parse_policy)]
        collisions: Option<CollisionPolicy>,
        /// Threads for the per-UAV controller (the output does not depend on it).
        #[arg(long, default_value_t = 1)]
        threads: usize,
        /// Benchmark instead: time the mission against bare Rapier on the same bodies for
        /// --until seconds (default 60) and print the real-time factors; writes nothing.
        #[arg(long)]
        bench: bool,
        /// No progress bar and no summary on stdout.
        #[arg(long)]
        quiet: bool,
    },
    /// Solve one formation problem given as JSON; the coalitions go to stdout as JSON.
    Solve {
        /// The problem (`-` for stdin).
        file: PathBuf,
    },
    /// Solve one relay-beamforming problem given as JSON; the weights go to stdout as JSON.
    Beamform {
        /// The problem.
        file: PathBuf,
    },
}

#[derive(Subcommand)]
enum ScenarioAction {
    /// Validate a scenario file.
    Check {
        /// The file.
        file: PathBuf,
    },
}

fn parse_method(s: &str) -> Result<Method, String> {
    Method::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        format!("unknown method `{s}`; expected one of {}", names.join(", "))
    })
}

fn parse_approach(s: &str) -> Result<Approach, String> {
    match s {
        "direct" => Ok(Approach::Direct),
        "slots" => Ok(Approach::Slots),
        _ => Err(format!("unknown approach `{s}`; expected direct or slots")),
    }
}

fn parse_policy(s: &str) -> Result<CollisionPolicy, String> {
    match s {
        "count" => Ok(CollisionPolicy::Count),
        "disable" => Ok(CollisionPolicy::Disable),
        _ => Err(format!(
            "unknown collision policy `{s}`; expected count or disable"
        )),
    }
}

struct MissionArgs {
    until: Option<f64>,
    out: PathBuf,
    options: RunOptions,
    bench: bool,
    quiet: bool,
}

fn run_mission(s: &Scenario, a: MissionArgs) -> anyhow::Result<()> {
    if let Some(u) = a.until {
        if !(u.is_finite() && u > 0.0) {
            return Err(BadInput(format!("--until: expected seconds > 0, got {u}")).into());
        }
    }
    if a.options.threads == 0 {
        return Err(BadInput("--threads: expected at least 1".into()).into());
    }
    if a.bench {
        let report = mission::bench(s, a.options, a.until.unwrap_or(60.0))?;
        print!("{}", report.text(s, a.options.threads));
        return Ok(());
    }
    let summary = mission::run_to_dir(s, a.options, a.until, &a.out, !a.quiet)?;
    if !a.quiet {
        print!("{}", summary.text());
        println!(
            "wrote {}, {} and {}",
            a.out.join("events.jsonl").display(),
            a.out.join("timeseries.csv").display(),
            a.out.join("summary.json").display()
        );
    }
    Ok(())
}

/// An error that is the input's fault: exit code 2.
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

fn load_scenario(name: &str) -> anyhow::Result<Scenario> {
    let s = if name == "paper" {
        scenario::parse(scenario::PAPER_SCENARIO, "scenarios/paper.toml (embedded)")
    } else {
        scenario::load(Path::new(name))
    };
    s.map_err(|e| BadInput(e.to_string()).into())
}

fn read_input(file: &Path) -> anyhow::Result<(String, String)> {
    if file == Path::new("-") {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s).context("reading stdin")?;
        Ok((s, "<stdin>".into()))
    } else {
        let s = std::fs::read_to_string(file)
            .map_err(|e| BadInput(format!("{}: cannot read: {e}", file.display())))?;
        Ok((s, file.display().to_string()))
    }
}

struct RoundsArgs<'a> {
    scenario: &'a Scenario,
    rounds: u32,
    methods: Vec<Method>,
    out: &'a Path,
    tables: Tables,
}

#[derive(Clone, Copy, PartialEq)]
enum Tables {
    All,
    FirstRound,
    None,
}

fn run_rounds(a: RoundsArgs<'_>) -> anyhow::Result<()> {
    let result: RoundsResult = rounds::run(a.scenario, a.rounds, &a.methods)?;
    for r in &result.coalitions {
        if a.tables == Tables::All || (a.tables == Tables::FirstRound && r.round == 1) {
            println!("{}", rounds::format_table(r, &a.scenario.resources));
        }
    }
    result
        .write(a.out)
        .with_context(|| format!("writing results to {}", a.out.display()))?;
    println!(
        "scenario `{}`, seed {}, {} operation rounds",
        a.scenario.name, a.scenario.seed, a.rounds
    );
    for &m in &a.methods {
        let formed = result
            .coalitions
            .iter()
            .filter(|c| c.method == m && c.coalition.formed)
            .count();
        let total = result.coalitions.iter().filter(|c| c.method == m).count();
        let ef = result
            .mean_efficiency_factor(m)
            .map_or("n/a".to_string(), |e| format!("{e:.3}"));
        println!("  {m:<14} coalitions formed {formed}/{total}, mean E.F. {ef}");
        let credits = result.final_credits(m);
        let line: Vec<String> = a
            .scenario
            .fleet
            .iter()
            .map(|u| {
                let tag = if u.behaviour.is_selfish() { "*" } else { "" };
                format!(
                    "U{}{tag} {:.2}",
                    u.id,
                    credits.get(&u.id).copied().unwrap_or(0.0)
                )
            })
            .collect();
        println!(
            "  {:<14} final credits: {}   (* selfish)",
            "",
            line.join(", ")
        );
    }
    println!(
        "wrote {} and {}",
        a.out.join("rounds.csv").display(),
        a.out.join("credits.csv").display()
    );
    Ok(())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => {
            // The main job: the embedded paper scenario flown as a physics mission.
            let s = load_scenario("paper")?;
            run_mission(
                &s,
                MissionArgs {
                    until: None,
                    out: PathBuf::from("out/paper"),
                    options: RunOptions::default(),
                    bench: false,
                    quiet: false,
                },
            )
        }
        Some(Command::Run {
            scenario,
            until,
            out,
            method,
            seed,
            approach,
            collisions,
            threads,
            bench,
            quiet,
        }) => {
            let mut s = load_scenario(&scenario)?;
            if let Some(seed) = seed {
                s = s.with_seed(seed);
            }
            if let Some(a) = approach {
                s.mission.approach = a;
            }
            if let Some(c) = collisions {
                s.mission.collisions = c;
            }
            let out = out.unwrap_or_else(|| Path::new("out").join(&s.name));
            run_mission(
                &s,
                MissionArgs {
                    until,
                    out,
                    options: RunOptions { method, threads },
                    bench,
                    quiet,
                },
            )
        }
        Some(Command::Scenario { defaults, action }) => match (defaults, action) {
            (true, None) => {
                print!("{}", scenario::DEFAULTS_SCENARIO);
                Ok(())
            }
            (false, Some(ScenarioAction::Check { file })) => {
                let s = load_scenario(&file.display().to_string())?;
                println!(
                    "{}: ok — scenario `{}`, {} resource types, {} UAVs, {} targets",
                    file.display(),
                    s.name,
                    s.resources.len(),
                    s.fleet.len(),
                    s.targets.len()
                );
                Ok(())
            }
            _ => Err(BadInput(
                "use `covey scenario --defaults` or `covey scenario check FILE`".into(),
            )
            .into()),
        },
        Some(Command::Rounds {
            scenario,
            rounds,
            method,
            compare,
            seed,
            out,
            quiet,
        }) => {
            let mut s = load_scenario(&scenario)?;
            if let Some(seed) = seed {
                s = s.with_seed(seed);
            }
            let mut methods = vec![method];
            methods.extend(compare.filter(|c| *c != method));
            run_rounds(RoundsArgs {
                scenario: &s,
                rounds,
                methods,
                out: &out,
                tables: if quiet { Tables::None } else { Tables::All },
            })
        }
        Some(Command::Solve { file }) => {
            let (text, name) = read_input(&file)?;
            let out = covey::solve::solve_json(&text, &name).map_err(|e| match e {
                covey::solve::SolveError::Game { .. } => anyhow::Error::from(e),
                other => BadInput(other.to_string()).into(),
            })?;
            println!("{}", serde_json::to_string_pretty(&out)?);
            Ok(())
        }
        Some(Command::Beamform { file }) => {
            use covey::comms::beamform_cli::BeamformInputError as E;
            let out = covey::comms::beamform_cli::run_file(&file).map_err(|e| match &e {
                // A solver failure on valid input is not the input's fault: exit code 1.
                E::InFile { source, .. } if matches!(**source, E::Solve(_)) => {
                    anyhow::anyhow!("{e}")
                }
                _ => BadInput(e.to_string()).into(),
            })?;
            println!("{}", out.trim_end());
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
