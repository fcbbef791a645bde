//! `covey study paper`: the paper's §IV redone (MODEL.md §9). Each run is one seed of the
//! scenario played for `rounds` operation rounds with merge-and-split and `closest` on the same
//! draws. Outputs: Table 1 (`table1.md`, `table1.csv`) from run 0's first round; Fig. 2
//! (`fig2_coalitions.*`, a top-down plotters figure of run 0's first round, and with the
//! `render` feature the wgpu picture `fig2_scene.png`); Fig. 3 (`fig3_efficiency.*`: (a) E.F. per
//! round, mean over seeds with a 95 % CI band, (b) the per-seed paired difference; every run's
//! points in `fig3_efficiency.csv`, the differences in `fig3_paired.csv`); Fig. 4
//! (`fig4_credits.*`: (a) the followers' credits under the paper's mechanism alone,
//! `game.trust = "off"`, mean over seeds; (b) the share of formed coalitions holding a selfish UAV
//! per round, `off` against `filter` and `expect`; every run's points in `fig4_credits.csv` and
//! `fig4_selfish_share.csv`); `report.md` with the paper's numbers beside covey's and the
//! figures' captions. Every figure is `NAME.{svg,png}` (3.5 in) and `NAME_wide.{svg,png}`
//! (7.16 in). Table 1 and Fig. 3 use the scenario's own `game.trust`.

mod fig2;
mod figures;
mod report;

pub use fig2::{place_labels, uav_label, Fig2};
pub use figures::{
    fig3_figure, fig4_figure, selfish_figures, CreditRow, Fig3Row, PairedRow, ShareRow,
};

use super::stats::summary;
use super::{write_output, Study, StudyError};
use crate::game::{Method, TrustMode};
use crate::scenario::{self, Scenario};
use figures::{fig4, table1};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Settings of the paper study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperConfig {
    /// Scenario file, or `paper` for the embedded paper scenario.
    pub scenario: String,
    /// Study seed (run seeds derive from it).
    pub seed: u64,
    /// Runs (seeds).
    pub seeds: usize,
    /// Operation rounds per run.
    pub rounds: u32,
    /// Also render Fig. 2's round with wgpu as `fig2_scene.png` (needs the `render` feature and a
    /// GPU adapter); the plotters Fig. 2 is drawn either way.
    pub render: bool,
}

impl Default for PaperConfig {
    fn default() -> Self {
        PaperConfig {
            scenario: "paper".into(),
            seed: 7,
            seeds: 10,
            rounds: 30,
            render: cfg!(feature = "render"),
        }
    }
}

/// One row of Table 1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TableRow {
    /// `S1{U1,U3,..}`.
    pub coalition: String,
    /// Resource name.
    pub resource: String,
    /// `R_k^j`.
    pub available: f64,
    /// `τ_k^j`.
    pub required: f64,
    /// `R ≥ τ`.
    pub covers: bool,
    /// `R / τ`.
    pub ratio: f64,
    /// The coalition's E.F.
    pub efficiency_factor: f64,
}

/// E.F. of one round under one method.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RoundPoint {
    /// Operation round.
    pub round: u32,
    /// Method name.
    pub method: String,
    /// Mean E.F. of the round's formed coalitions (none formed: `None`).
    pub efficiency_factor: Option<f64>,
    /// Coalitions formed / tasks.
    pub formed: usize,
    /// Tasks in the round.
    pub tasks: usize,
    /// Formed coalitions that cover their task.
    pub covering: usize,
}

/// One follower's credit after a round (merge-and-split).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CreditPoint {
    /// Operation round (0: start).
    pub round: u32,
    /// The UAV.
    pub uav: crate::model::UavId,
    /// Whether it is selfish.
    pub selfish: bool,
    /// Its credit.
    pub credit: f64,
    /// Its credit never min–max rescaled: the start plus every `ΔC_i` (0 in a run recorded
    /// before it was kept).
    #[serde(default)]
    pub raw_credit: f64,
}

/// Formed coalitions of one round under one trust mode (merge-and-split), and how many of them
/// hold a selfish UAV.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SharePoint {
    /// Operation round.
    pub round: u32,
    /// `"off"`, `"filter"` or `"expect"`.
    pub trust: String,
    /// Coalitions formed (leaders alone excluded).
    pub formed: usize,
    /// Of those, the ones holding a selfish UAV.
    pub with_selfish: usize,
    /// Tasks completed in the round.
    pub completed: usize,
}

/// One run of the paper study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperRecord {
    /// The scenario seed of the run.
    pub scenario_seed: u64,
    /// Per round and method.
    pub rounds: Vec<RoundPoint>,
    /// Followers' credits under merge-and-split with `trust = "off"` (Fig. 4a).
    pub credits: Vec<CreditPoint>,
    /// Per round and trust mode (Fig. 4b).
    pub selfish_share: Vec<SharePoint>,
    /// Table 1 of round 1 under merge-and-split, every coalition.
    pub table: Vec<TableRow>,
}

/// The paper study.
pub struct PaperStudy {
    config: PaperConfig,
    scenario: Scenario,
}

const METHODS: [Method; 2] = [Method::MergeSplit, Method::Closest];
const TRUST_MODES: [TrustMode; 3] = [TrustMode::Off, TrustMode::Filter, TrustMode::Expect];

impl PaperStudy {
    /// Checks the settings and loads the scenario.
    pub fn new(config: PaperConfig) -> Result<Self, StudyError> {
        use crate::study::SettingsError as E;
        let bad = |e: E| StudyError::settings("paper", e);
        if config.seeds == 0 {
            return Err(bad(E::Expected {
                flag: "--seeds (seeds)",
                value: "0".into(),
                expected: "at least 1 run",
            }));
        }
        crate::scenario::limits::check_rounds(config.rounds).map_err(|e| {
            bad(E::Limit {
                flag: "--rounds (rounds)",
                value: config.rounds.to_string(),
                source: e.into(),
            })
        })?;
        let scenario = scenario::resolve(&config.scenario).map_err(StudyError::Scenario)?;
        Ok(PaperStudy { config, scenario })
    }

    fn label(members: &[crate::model::UavId], task: crate::model::TaskId) -> String {
        let m: Vec<String> = members.iter().map(|u| format!("U{u}")).collect();
        format!("S{task}{{{}}}", m.join(","))
    }
}

impl Study for PaperStudy {
    type Record = PaperRecord;
    type Timing = ();

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.config.seeds
    }

    fn run(&self, index: usize, seed: u64) -> Result<(PaperRecord, Option<()>), StudyError> {
        let s = self.scenario.with_seed(seed);
        let result =
            crate::rounds::run(&s, self.config.rounds, &METHODS).map_err(StudyError::run(index))?;
        let selfish: Vec<crate::model::UavId> = s
            .fleet()
            .iter()
            .filter(|u| u.behaviour.is_selfish())
            .map(|u| u.id)
            .collect();
        let mut selfish_share = Vec::new();
        let mut off_credits = Vec::new();
        for mode in TRUST_MODES {
            let by_mode = if mode == s.game().trust {
                result.clone()
            } else {
                let t = s
                    .edited(|f| f.game.trust = mode)
                    .map_err(StudyError::run(index))?;
                crate::rounds::run(&t, self.config.rounds, &[Method::MergeSplit])
                    .map_err(StudyError::run(index))?
            };
            for round in 1..=self.config.rounds {
                let cs: Vec<_> = by_mode
                    .coalitions
                    .iter()
                    .filter(|c| c.method == Method::MergeSplit && c.round == round)
                    .collect();
                let formed: Vec<_> = cs
                    .iter()
                    .filter(|c| c.coalition.formed && !c.coalition.alone)
                    .collect();
                selfish_share.push(SharePoint {
                    round,
                    trust: mode.name().into(),
                    formed: formed.len(),
                    with_selfish: formed
                        .iter()
                        .filter(|c| c.coalition.members.iter().any(|m| selfish.contains(m)))
                        .count(),
                    completed: cs
                        .iter()
                        .filter(|c| c.outcome.as_ref().is_some_and(|o| o.completed()))
                        .count(),
                });
            }
            if mode == TrustMode::Off {
                off_credits = by_mode.credits;
            }
        }
        let leaders: Vec<crate::model::UavId> =
            s.targets().iter().filter_map(|t| t.leader).collect();
        let rounds = round_points(&result, self.config.rounds);
        let credits = off_credits
            .iter()
            .filter(|c| c.method == Method::MergeSplit && !leaders.contains(&c.uav))
            .map(|c| CreditPoint {
                round: c.round,
                uav: c.uav,
                selfish: c.selfish,
                credit: c.credit,
                raw_credit: c.raw_credit,
            })
            .collect();
        let table = table_rows(&s, &result);
        Ok((
            PaperRecord {
                scenario_seed: seed,
                rounds,
                credits,
                selfish_share,
                table,
            },
            None,
        ))
    }

    fn finish(&self, records: &[PaperRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut out = Vec::new();
        let efs = table1(&records[0], dir, &mut out)?;
        let (means, warning) = self.fig3(records, dir, &mut out)?;
        fig4(records, dir, &mut out)?;
        // Fig. 2: the plotters figure always; the wgpu scene picture with `render`.
        let s0 = self.scenario.with_seed(records[0].scenario_seed);
        let scene = fig2_scene(&s0).map_err(|source| StudyError::Plot {
            path: dir.join("fig2_coalitions.svg"),
            source,
        })?;
        out.extend(crate::study::plot::write(
            &Fig2 { scene: &scene },
            dir,
            "fig2_coalitions",
        )?);
        #[cfg(feature = "render")]
        if self.config.render {
            out.push(render_fig2(&scene, dir)?);
        }

        out.push(write_output(
            dir,
            "report.md",
            &self.report(records, &efs, &means, warning.as_deref()),
        )?);
        Ok(out)
    }
}

/// Final credits of every run: (selfish mean, cooperative mean) per run.
pub fn final_credit_means(rec: &PaperRecord) -> (f64, f64) {
    let last = rec.credits.iter().map(|c| c.round).max().unwrap_or(0);
    let pick = |selfish: bool| {
        let v: Vec<f64> = rec
            .credits
            .iter()
            .filter(|c| c.round == last && c.selfish == selfish)
            .map(|c| c.credit)
            .collect();
        summary(&v).mean
    };
    (pick(true), pick(false))
}

/// Per method and round: the mean E.F. of the coalitions formed, how many formed and covered.
fn round_points(result: &crate::rounds::RoundsResult, rounds_played: u32) -> Vec<RoundPoint> {
    let mut points = Vec::new();
    for m in METHODS {
        for round in 1..=rounds_played {
            let cs: Vec<_> = result
                .coalitions
                .iter()
                .filter(|c| c.method == m && c.round == round)
                .collect();
            let formed: Vec<_> = cs
                .iter()
                .filter(|c| c.coalition.formed && !c.coalition.alone)
                .collect();
            let ef = (!formed.is_empty()).then(|| {
                formed
                    .iter()
                    .map(|c| c.coalition.efficiency_factor)
                    .sum::<f64>()
                    / formed.len() as f64
            });
            points.push(RoundPoint {
                round,
                method: m.name().into(),
                efficiency_factor: ef,
                formed: formed.len(),
                tasks: cs.len(),
                covering: formed.iter().filter(|c| c.coalition.covers).count(),
            });
        }
    }
    points
}

/// Table 1: run 0's merge-and-split coalitions of round 1, one row per resource type.
fn table_rows(s: &Scenario, result: &crate::rounds::RoundsResult) -> Vec<TableRow> {
    let mut table = Vec::new();
    for c in result
        .coalitions
        .iter()
        .filter(|c| c.method == Method::MergeSplit && c.round == 1)
    {
        let label = PaperStudy::label(&c.coalition.members, c.coalition.task);
        for row in &c.table {
            table.push(TableRow {
                coalition: label.clone(),
                resource: s.resources()[row.resource].name.clone(),
                available: row.available,
                required: row.required,
                covers: row.covers,
                ratio: row.ratio,
                efficiency_factor: c.coalition.efficiency_factor,
            });
        }
    }
    table
}

/// The scene of Fig. 2: the first operation round of `s` under merge-and-split.
pub fn fig2_scene(s: &Scenario) -> Result<crate::scene::Scene, crate::study::plot::PlotError> {
    let mut src = crate::rounds::RoundScenes::new(s.clone(), Method::MergeSplit, 1);
    let timeline = crate::scene::collect(&mut src, 1)?;
    timeline
        .frames
        .into_iter()
        .next()
        .ok_or(crate::study::plot::PlotError::NoScene)
}

/// Fig. 2's scene picture (`fig2_scene.png`): the same round rendered offscreen by wgpu with
/// the coalition labels and the legend, for print (a perspective view beside the figure
/// proper).
#[cfg(feature = "render")]
fn render_fig2(scene: &crate::scene::Scene, dir: &Path) -> Result<PathBuf, StudyError> {
    use crate::render::{CameraPreset, DrawOptions, Framing, Gpu, Headless, Theme};
    let path = dir.join("fig2_scene.png");
    let fail = |source| StudyError::Render {
        path: path.clone(),
        source,
    };
    let gpu = Gpu::headless().map_err(fail)?;
    let options = DrawOptions {
        labels: true,
        trails: false,
        legend: true,
        theme: Theme::Print,
        ..DrawOptions::default()
    };
    let size = [1600, 900];
    let px = Headless::new(gpu, size)
        .rgba(
            scene,
            &[],
            (CameraPreset::default(), Framing::Action),
            options,
            None,
        )
        .map_err(fail)?;
    // 300 dpi like every figure: 5.33 in wide, a two-column figure.
    crate::render::write_png_at(&path, size, &px, Some(crate::study::plot::DPI)).map_err(fail)?;
    Ok(path)
}
