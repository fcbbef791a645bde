//! The command line's definitions (clap derive): every flag, its default and help, parsed into
//! typed values. Closed sets are `ValueEnum`s, sizes and cameras parsed types; checks that need
//! more than one flag, the scenario or the GPU are the command modules' job.

use crate::values::{
    bidder_count, bound_nodes, fleet_size, out_folder, png_path, positive_number, positive_seconds,
    ring_size, rounds_count,
};
use clap::{Parser, Subcommand};
use covey::game::{Method, TrustMode};
use covey::scenario::{Approach, CollisionPolicy, Overrides};
use covey::study::baselines::BaselinesConfig;
use covey::study::optimality::OptimalityConfig;
use covey::study::paper::PaperConfig;
use covey::study::scale::ScaleConfig;
use covey::study::selfish::{SelfishConfig, SelfishMode};
use covey::study::sweep::{Axis, SweepMode};
use covey::study::Shard;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "covey",
    version,
    about = "Coalition formation for heterogeneous UAV networks"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Print a complete annotated scenario, or check one.
    Scenario {
        /// Print every setting at its default, annotated.
        #[arg(long)]
        defaults: bool,
        #[command(subcommand)]
        action: Option<ScenarioAction>,
    },
    /// Run the paper's operation rounds without physics (MODEL.md §9).
    Rounds(RoundsArgs),
    /// Fly a mission with Rapier physics: search, detection, negotiation, flight, execution.
    /// Writes DIR/events.jsonl, timeseries.csv, tasks.csv, targets.csv, members.csv,
    /// trajectories.csv (asked, or small fleets), messages.csv (radio), summary.json, run.json.
    Run(RunArgs),
    /// Repeat a `run`, `rounds`, `render --out-dir` or study from its run.json alone: the same
    /// scenario, seed, method and options (a study's settings) give the same files.
    Rerun(RerunArgs),
    /// Solve one formation problem given as JSON; the coalitions go to stdout as JSON.
    Solve {
        /// The problem (`-` for stdin).
        file: PathBuf,
        /// Also the exact coverage bound: the most tasks any assignment covers, one task per UAV,
        /// leaders fixed (a MILP solved by HiGHS; output `bound`: `optimal`, the `incumbent`,
        /// the proven `dual_bound` and their `gap`, 0 when the optimum is proven, more when a
        /// work limit stopped the search: `stopped_by` the node limit or the LP-iteration limit;
        /// at most 10⁵ UAV–task pairs).
        #[arg(long)]
        bound: bool,
        /// Branch-and-bound nodes the bound may use (a count of work, not time: the same answer
        /// on any machine).
        #[arg(long, default_value_t = covey::game::BOUND_NODE_LIMIT, requires = "bound", value_parser = bound_nodes)]
        bound_nodes: u64,
    },
    /// Solve one relay-beamforming problem given as JSON; the weights go to stdout as JSON.
    Beamform {
        /// The problem (`-` for stdin).
        file: PathBuf,
    },
    /// Run a static layout of radios and its UDP traffic over covey's 802.11a channel (MODEL.md
    /// §8c; the file: docs/network.md); per-link delivery and delay go to stdout as CSV, header
    /// first: src,dst,distance_m,sent,received,mean_delay_s (unicast adds mac_retries).
    Network {
        /// The layout file (`[network]`, `[traffic]`, `[[node]]`).
        file: PathBuf,
        /// Also print the simulated and wall-clock seconds to stderr.
        #[arg(long)]
        bench: bool,
        /// Print the layout as ns-3's reference program reads it instead of running it
        /// (`covey network FILE --ns3-input | target/ns3-reference`; scripts/ns3-reference.sh
        /// builds it).
        #[arg(long, conflicts_with = "bench")]
        ns3_input: bool,
    },
    /// Render frames of a scenario to PNG offscreen (no display needed; Mesa lavapipe works).
    ///
    /// Time: in mission mode (the default) simulated seconds; with `--mode rounds` operation
    /// round r is at t = r seconds, so `--at 3` is round 3.
    #[cfg(feature = "render")]
    Render(Box<RenderArgs>),
    /// Play a scenario in a window: orbit (left drag), pan (right drag), zoom (wheel), egui panels.
    ///
    /// Time: in mission mode (the default) simulated seconds; with `--mode rounds` round r is at
    /// t = r seconds.
    #[cfg(feature = "window")]
    View(Box<ViewArgs>),
    /// Turn many runs into tables and figures: the paper's §IV, collisions, optimality, scale,
    /// selfish UAVs against trust, and sweeps of any setting.
    #[command(subcommand)]
    Study(StudyCommand),
}

#[derive(Subcommand)]
pub enum ScenarioAction {
    /// Validate a scenario file.
    Check {
        /// The file.
        file: PathBuf,
    },
    /// Every scenario built into covey (the paper's and the demos), by name, with what it shows.
    List,
}

/// The overrides of a scenario's game that every command flying or playing one takes, declared
/// once (issue 29) and applied once, with the others, by `covey::runs::Request`
/// ([`GameFlags::overrides`]).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct GameFlags {
    /// Formation method.
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override game.trust (MODEL.md §7b, §7c).
    #[arg(long, value_enum)]
    pub trust: Option<TrustMode>,
}

impl GameFlags {
    /// The overrides these flags give ([`covey::runs::Request`] applies them).
    pub fn overrides(&self) -> Overrides {
        Overrides {
            method: self.method,
            seed: self.seed,
            trust: self.trust,
            ..Overrides::default()
        }
    }
}

/// The output flags of a command that writes one folder (`run`, `rounds`), declared once.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct OutputFlags {
    /// Output folder (default: out/<scenario name>/<command>, e.g. out/paper/run).
    #[arg(long, value_parser = out_folder)]
    pub out: Option<PathBuf>,
    /// No progress output (the progress bar, each coalition's table); the summary is still
    /// printed.
    #[arg(long)]
    pub quiet: bool,
}

/// The output flags of a command whose folder must be named (`rerun`, the studies).
#[derive(clap::Args, Clone, Debug)]
pub struct FolderFlags {
    /// Output folder (a study's per-run results go under DIR/runs/, and running it again
    /// resumes).
    #[arg(long, value_parser = out_folder)]
    pub out: PathBuf,
    /// No progress output; the summary is still printed.
    #[arg(long)]
    pub quiet: bool,
}

/// The end-time flag of every command that flies a mission (`run`, `render`, `view`).
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct UntilFlag {
    /// Stop at this sim time, seconds (default: the scenario's mission.duration_s; `render`
    /// without it flies to `--at`).
    #[arg(long)]
    pub until: Option<f64>,
}

/// `covey rounds`.
#[derive(clap::Args)]
pub struct RoundsArgs {
    /// Scenario: a file, or a built-in name (`paper`, the default, or a `demo:` scenario from
    /// `covey scenario list`).
    #[arg(default_value = "paper")]
    pub scenario: String,
    /// Number of operation rounds.
    #[arg(long, default_value_t = 30, value_parser = rounds_count)]
    pub rounds: u32,
    #[command(flatten)]
    pub game: GameFlags,
    /// Also run these methods on the same draws (comma-separated or repeated, e.g.
    /// `--compare switch,matching`).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub compare: Vec<Method>,
    /// rounds.csv, members.csv, credits.csv and run.json go to `--out`.
    #[command(flatten)]
    pub output: OutputFlags,
}

/// `on`, `off` or `auto`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    /// Always.
    On,
    /// Never.
    Off,
    /// As the command decides (documented on the flag).
    #[default]
    Auto,
}

impl Switch {
    /// On or off, `auto` as the command decides it.
    pub fn is_on(self, auto: bool) -> bool {
        match self {
            Switch::On => true,
            Switch::Off => false,
            Switch::Auto => auto,
        }
    }
}

/// `covey rerun`.
#[derive(clap::Args)]
pub struct RerunArgs {
    /// The run.json of an earlier `run`, `rounds`, `render --out-dir` or study output folder.
    pub file: PathBuf,
    /// Required, so the original is never overwritten.
    #[command(flatten)]
    pub output: FolderFlags,
}

/// `covey run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario: a file, or a built-in name (`paper`, the default, or a `demo:` scenario from
    /// `covey scenario list`).
    #[arg(default_value = "paper")]
    pub scenario: String,
    #[command(flatten)]
    pub until: UntilFlag,
    #[command(flatten)]
    pub output: OutputFlags,
    /// Write trajectories.csv (every UAV every mission.trajectory_interval_s; auto: for fleets of
    /// at most 100 UAVs).
    #[arg(long, value_enum, default_value = "auto")]
    pub trajectories: Switch,
    #[command(flatten)]
    pub game: GameFlags,
    /// Override mission.approach.
    #[arg(long, value_enum)]
    pub approach: Option<Approach>,
    /// Override mission.collisions.
    #[arg(long, value_enum)]
    pub collisions: Option<CollisionPolicy>,
    /// Override physics.model (UAVs that name their own model keep it).
    #[arg(long, value_enum)]
    pub model: Option<covey::physics::PhysicsModel>,
    /// Override physics.airframe (the quadrotors' default airframe).
    #[arg(long, value_enum)]
    pub airframe: Option<covey::physics::AirframeName>,
    /// Override mission.avoidance.
    #[arg(long, value_enum)]
    pub avoidance: Option<covey::scenario::Avoidance>,
    /// Override physics.level_of_detail.
    #[arg(long, value_enum)]
    pub level_of_detail: Option<covey::physics::LevelOfDetail>,
    /// Threads for the per-UAV controller (the output does not depend on it).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Benchmark instead: time the mission against bare Rapier on the same bodies for
    /// --until seconds (default 60) and print the real-time factors; writes nothing.
    #[arg(long)]
    pub bench: bool,
    /// With --bench: simulated seconds of the naive bare-Rapier loop over as many balls,
    /// timed in the same run (0: skip it).
    #[arg(long, default_value_t = 5.0, value_name = "SECS")]
    pub bench_naive: f64,
}

impl RunArgs {
    /// Every override of the scenario these flags give.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            approach: self.approach,
            collisions: self.collisions,
            model: self.model,
            airframe: self.airframe,
            avoidance: self.avoidance,
            level_of_detail: self.level_of_detail,
            ..self.game.overrides()
        }
    }
}

/// An image or window size, `WIDTHxHEIGHT` (e.g. `1280x720`), each side 16 to 8192 pixels; the
/// renderer checks it again against its adapter's limit.
#[cfg(feature = "render")]
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Size {
    /// Width and height, pixels.
    pub px: [u32; 2],
    /// As given, for messages.
    pub given: String,
}

/// The largest side a [`Size`] may have before the adapter is known.
#[cfg(feature = "render")]
pub const MAX_SIDE: u32 = 8192;

#[cfg(feature = "render")]
impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Size, String> {
        covey::render::parse_size(s, MAX_SIDE)
            .map(|px| Size {
                px,
                given: s.into(),
            })
            .map_err(|e| e.to_string())
    }
}

/// Where the frames come from: one variant per scene source.
#[cfg(feature = "render")]
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SourceMode {
    /// The physics mission (`covey run`): t is simulated time.
    Mission,
    /// The paper's operation rounds without physics: round r at t = r s.
    Rounds,
}

/// What `render` and `view` share: the scenario and how its scenes are produced.
#[cfg(feature = "render")]
#[derive(clap::Args, Debug)]
pub struct SourceArgs {
    /// Scenario: a file, or a built-in name (`paper`, the default, or a `demo:` scenario from
    /// `covey scenario list`).
    pub scenario: Option<String>,
    /// Where the scenes come from.
    #[arg(long, value_enum, default_value = "mission")]
    pub mode: SourceMode,
    /// Mission mode: seconds of sim time between frames (trails and the window's time slider).
    #[arg(long, default_value_t = 0.5)]
    pub frame_s: f64,
    /// Mission mode: the end time.
    #[command(flatten)]
    pub until: UntilFlag,
    #[command(flatten)]
    pub game: GameFlags,
    /// Operation rounds to play (rounds mode; default: enough for `--at`, else 30).
    #[arg(long, value_parser = rounds_count)]
    pub rounds: Option<u32>,
    /// Camera: `orbit`, `orbit:DEGREES`, `top` or `follow:K` (coalition of task K).
    #[arg(long, default_value = "orbit")]
    pub camera: covey::render::CameraPreset,
    /// Draw the sensing radii.
    #[arg(long)]
    pub sensing: bool,
    /// Draw flight trails (auto: when frames are one continuous flight, not in rounds mode); the
    /// same spelling as `run --trajectories`.
    #[arg(long, value_enum, default_value = "auto")]
    pub trails: Switch,
    /// Leave out the labels.
    #[arg(long)]
    pub no_labels: bool,
    /// Draw the legend of colours and shapes, in a column at the right of the view.
    #[arg(long)]
    pub legend: bool,
    /// Colours.
    #[arg(long, value_enum, default_value = "screen")]
    pub theme: covey::render::Theme,
    /// Rounds mode: before each round, a frame per request round of its negotiation (each
    /// leader's proposal of that request round), at fractional times between the rounds.
    #[arg(long)]
    pub negotiation_steps: bool,
}

/// `covey render`.
#[cfg(feature = "render")]
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// The time of the frame, seconds (rounds mode: the round); one of --at and --every is
    /// required, and a time past the mission's end is an error that names the end.
    #[arg(long, conflicts_with = "every")]
    pub at: Option<f64>,
    /// Render a frame every SECS seconds into `--out-dir` or `--video`.
    #[arg(long)]
    pub every: Option<f64>,
    /// Folder for `--every` frames (frame_0001.png, ...).
    #[arg(long, value_parser = out_folder, conflicts_with = "video")]
    pub out_dir: Option<PathBuf>,
    /// Write the `--every` frames as one animation: `.gif` (encoded by covey), `.mp4` or `.webm`
    /// (through the `ffmpeg` program), with sim time in the title and the latest event along the
    /// bottom.
    #[arg(long, conflicts_with = "at")]
    pub video: Option<PathBuf>,
    /// Video frames per second.
    #[arg(long, default_value_t = 10.0, requires = "video")]
    pub fps: f64,
    /// Simulated seconds per video second: draws a frame every SPEED / FPS sim-seconds (instead
    /// of `--every`).
    #[arg(long, requires = "video", conflicts_with = "every")]
    pub speed: Option<f64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: Size,
    /// Output PNG of `--at`.
    #[arg(long, default_value = "frame.png", value_parser = png_path)]
    pub out: PathBuf,
    /// Print frames per second for the paper scenario and 1 000 / 10 000-UAV swarms at `--size`
    /// (offscreen, readback included) instead of rendering.
    #[arg(long)]
    pub bench: bool,
}

/// `covey view`.
#[cfg(feature = "window")]
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: Size,
    /// Capture the window's contents to this PNG after `--frames` frames, then exit. The window
    /// plays meanwhile (from `--at`, else the start) on a fixed clock of 1/60 s per frame, so
    /// `--frames 600` shows 10 s of play and the same arguments give the same picture.
    #[arg(long, requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// Frames to draw before the screenshot.
    #[arg(long)]
    pub frames: Option<u32>,
    /// Start at this time, seconds (rounds mode: the round).
    #[arg(long)]
    pub at: Option<f64>,
}

/// What every study shares: where, which slice, how many threads.
#[derive(clap::Args, Debug)]
pub struct Common {
    /// Per-run results go under DIR/runs/; a rerun resumes.
    #[command(flatten)]
    pub output: FolderFlags,
    /// Run only slice K of N (1-based) and write DIR/shard-K-of-N.jsonl; combine with
    /// `covey study merge`.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// Worker threads (default: all cores; results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Study seed (run seeds derive from it and the run index).
    #[arg(long)]
    pub seed: Option<u64>,
}

#[derive(clap::Subcommand, Debug)]
pub enum StudyCommand {
    /// The paper's §IV: Table 1, Figs. 2–4 and DIR/report.md beside the paper's numbers.
    Paper {
        #[command(flatten)]
        common: Common,
        /// Scenario file (`paper` for the embedded paper scenario).
        #[arg(long, default_value_t = PaperConfig::default().scenario)]
        scenario: String,
        /// Runs (seeds).
        #[arg(long, default_value_t = PaperConfig::default().seeds)]
        seeds: usize,
        /// Operation rounds per run.
        #[arg(long, default_value_t = PaperConfig::default().rounds, value_parser = rounds_count)]
        rounds: u32,
        /// Skip fig2_scene.png, the wgpu view of Fig. 2's round (needs a GPU adapter or Mesa lavapipe); the plotters Fig. 2 is always drawn.
        #[arg(long)]
        no_render: bool,
    },
    /// Physics missions sweeping coalition size (and approach, speed, radius): collisions and
    /// near misses per task, a fitted collision-cost curve and what it changes.
    Collisions(Box<CollisionsArgs>),
    /// Merge-and-split and merge-split-plus against exhaustive, closest and closest-prune, on
    /// random instances and on the paper scenario's rounds.
    Optimality {
        #[command(flatten)]
        common: Common,
        /// Bidder counts, e.g. 4,8,12,16,20.
        #[arg(long, value_delimiter = ',', value_parser = bidder_count)]
        bidders: Option<Vec<usize>>,
        /// Instances per bidder count.
        #[arg(long, default_value_t = OptimalityConfig::default().instances)]
        instances: usize,
        /// Seeds of the paper scenario's rounds (trust off), one run each.
        #[arg(long, value_delimiter = ',')]
        paper_seeds: Option<Vec<u64>>,
        /// Rounds per paper-scenario run.
        #[arg(long, default_value_t = OptimalityConfig::default().paper_rounds, value_parser = rounds_count)]
        paper_rounds: u32,
        /// Leave out the paper scenario's rounds.
        #[arg(long, conflicts_with = "paper_seeds")]
        no_paper: bool,
    },
    /// covey's methods against the 2024 methods (switch, matching) and the exact coverage
    /// bound, on instances where coalitions are needed: raw.csv, summary.csv, completion plot,
    /// report.md with paired sign tests.
    Baselines {
        #[command(flatten)]
        common: Common,
        /// Instance sizes, UAVSxTASKS, e.g. 10x3,50x10,50x20,100x40.
        #[arg(long, value_delimiter = ',')]
        sizes: Option<Vec<covey::study::baselines::Size>>,
        /// Instances per size.
        #[arg(long, default_value_t = BaselinesConfig::default().seeds)]
        seeds: usize,
        /// Methods, the first the reference of the paired tests.
        #[arg(long, value_delimiter = ',')]
        methods: Option<Vec<covey::game::Method>>,
        /// Branch-and-bound nodes the bound may use per instance.
        #[arg(long, default_value_t = BaselinesConfig::default().bound_nodes, value_parser = bound_nodes)]
        bound_nodes: u64,
    },
    /// Formation, physics step and frame time against fleet size (log-log, fitted slope).
    Scale {
        #[command(flatten)]
        common: Common,
        /// Fleet sizes, e.g. 10,100,1000.
        #[arg(long, value_delimiter = ',', value_parser = fleet_size)]
        fleet_sizes: Option<Vec<usize>>,
        /// Simulated seconds per physics run.
        #[arg(long, default_value_t = ScaleConfig::default().sim_s, value_parser = positive_seconds)]
        sim_s: f64,
        /// Skip the frame time (needs a GPU adapter or Mesa lavapipe).
        #[arg(long)]
        no_frames: bool,
    },
    /// Selfish UAVs against trust: completion, coalitions with selfish members, resources
    /// wasted and rounds until the selfish are excluded, on the fleets of `--fleet`.
    Selfish(SelfishArgs),
    /// A grid over any scenario keys (`--set KEY=V1,V2,...`, repeat for more axes), each point
    /// run for --seeds paired replicates as a mission or as rounds: raw.csv, summary.csv, a plot
    /// per metric and report.md. A folder can be extended with more seeds or values.
    Sweep(SweepArgs),
    /// Paired ideal and radio missions (MODEL.md §8c) over any scenario keys: completion,
    /// negotiation latency, E.F., frames per task, delivery and the channel's busy share with
    /// 95 % intervals (a sweep whose last axis is network.model = ideal, radio).
    Network(NetworkArgs),
    /// Combine shard files (or folders holding them) into DIR and write the final outputs.
    Merge {
        /// Shard files or folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, value_parser = out_folder)]
        out: PathBuf,
        /// Worker threads.
        #[arg(long)]
        threads: Option<usize>,
    },
}

/// `covey study collisions`.
#[derive(clap::Args, Debug)]
pub struct CollisionsArgs {
    #[command(flatten)]
    pub common: Common,
    /// A sweep file (TOML with the keys of the flags below: sizes, approaches,
    /// speeds_mps, radii_m, replicates, duration_s, fit, alpha5, models, airframes, avoidance,
    /// loss_above_mps); flags override it.
    #[arg(long)]
    pub sweep: Option<PathBuf>,
    /// Coalition sizes, e.g. 2,4,6,8.
    #[arg(long, value_delimiter = ',', value_parser = ring_size)]
    pub sizes: Option<Vec<usize>>,
    /// Approaches, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub approaches: Option<Vec<Approach>>,
    /// UAV speeds, m/s, e.g. 8,12.
    #[arg(long, value_delimiter = ',', value_parser = positive_number)]
    pub speeds: Option<Vec<f64>>,
    /// UAV radii, m, e.g. 0.5,1.
    #[arg(long, value_delimiter = ',', value_parser = positive_number)]
    pub radii: Option<Vec<f64>>,
    /// Replicates per setting.
    #[arg(long)]
    pub replicates: Option<usize>,
    /// Mission length, s.
    #[arg(long, value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// α5 of the effect run.
    #[arg(long)]
    pub alpha5: Option<f64>,
    /// No fitted collision-cost curve.
    #[arg(long)]
    pub no_fit: bool,
    /// Body models, comma-separated (point flies each of --radii, quadrotor each of
    /// --airframes).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub models: Option<Vec<covey::physics::PhysicsModel>>,
    /// Quadrotor airframes, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub airframes: Option<Vec<covey::physics::AirframeName>>,
    /// Local avoidance, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub avoidance: Option<Vec<covey::scenario::Avoidance>>,
    /// A member struck faster than this (relative speed at the contact point, m/s) counts as lost.
    #[arg(long)]
    pub loss_above: Option<f64>,
    /// Worlds, comma-separated (MODEL.md §8b). Given, the outputs gain a `world` column and a
    /// curve per world.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub world: Option<Vec<covey::study::collisions::World>>,
    /// physics.level_of_detail of every mission.
    #[arg(long, value_enum)]
    pub level_of_detail: Option<covey::physics::LevelOfDetail>,
}

/// `covey study sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub common: Common,
    /// Scenario file (`paper` for the embedded paper scenario).
    pub scenario: String,
    /// An axis: KEY=V1,V2,... with a scenario key (MODEL.md §10 names, physics.*, mission.*, city.*),
    /// e.g. game.alpha1=0.1,0.2 or mission.duration_s=60; repeat for a grid (first slowest).
    #[arg(long = "set", required = true)]
    pub set: Vec<Axis>,
    /// Replicates (scenario seeds) per point.
    #[arg(long, default_value_t = 5)]
    pub seeds: usize,
    /// What each run plays.
    #[arg(long, value_enum, default_value = "mission")]
    pub mode: SweepMode,
    /// Operation rounds per run (rounds mode).
    #[arg(long, default_value_t = 30, value_parser = rounds_count)]
    pub rounds: u32,
    /// Metrics to write, e.g. tasks_completed,collisions (default: every one the mode
    /// produces; see docs/studies.md).
    #[arg(long = "metric", value_delimiter = ',')]
    pub metric: Vec<String>,
}

/// `covey study network`.
#[derive(clap::Args, Debug)]
pub struct NetworkArgs {
    #[command(flatten)]
    pub common: Common,
    /// Scenario file or built-in name (`paper`, `demo:network`, …).
    #[arg(default_value = "demo:network")]
    pub scenario: String,
    /// An axis: KEY=V1,V2,... (fleet size uav.count, network.tx_power_dbm, network.rate_mbps,
    /// network.path_loss_exponent, …); repeat for a grid (first slowest). Default:
    /// network.tx_power_dbm=5,10,15,20 (a 104, 185, 328, 584 m range).
    #[arg(long = "set")]
    pub set: Vec<Axis>,
    /// Replicates (scenario seeds) per point; each plays both networks.
    #[arg(long, default_value_t = 5)]
    pub seeds: usize,
    /// Metrics to write (default: every one; docs/studies.md).
    #[arg(long = "metric", value_delimiter = ',')]
    pub metric: Vec<String>,
}

/// `covey study selfish`.
#[derive(clap::Args, Debug)]
pub struct SelfishArgs {
    #[command(flatten)]
    pub common: Common,
    /// Fleets: paper, half, nearest, 50, 50-half, or a scenario (docs/studies.md).
    #[arg(long = "fleet", value_delimiter = ',', default_value = "paper,50")]
    pub fleets: Vec<covey::study::selfish::Fleet>,
    /// Fractions of the fleet that are selfish, e.g. 0,0.125,0.25,0.5.
    #[arg(long, value_delimiter = ',')]
    pub fractions: Option<Vec<f64>>,
    /// Withholding q of the selfish UAVs, e.g. 1.0,0.5.
    #[arg(long, value_delimiter = ',')]
    pub withholding: Option<Vec<f64>>,
    /// Trust modes, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub trust: Option<Vec<TrustMode>>,
    /// On-off attackers: the selfish cooperate for their first m executions, e.g. 0,5 (default 0).
    #[arg(long, value_delimiter = ',')]
    pub defect_after: Option<Vec<u32>>,
    /// Leave out the control arm (the same fleet without its selfish UAVs).
    #[arg(long)]
    pub no_control: bool,
    /// Replicates (scenario seeds) per point.
    #[arg(long, default_value_t = SelfishConfig::default().seeds)]
    pub seeds: usize,
    /// What each run plays.
    #[arg(long, value_enum, default_value_t = SelfishConfig::default().mode)]
    pub mode: SelfishMode,
    /// Operation rounds per run (rounds mode).
    #[arg(long, default_value_t = SelfishConfig::default().rounds, value_parser = rounds_count)]
    pub rounds: u32,
    /// Mission mode: `mission.replenish` values played, e.g. true,false (default: the scenario's).
    #[arg(long, value_delimiter = ',')]
    pub replenish: Vec<bool>,
    /// A scenario setting for every run, e.g. game.trust_min=0.55; repeat for more.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}
