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
mod oblique;

pub use fig2::{place_labels, uav_label, Fig2};
pub use figures::{
    fig3_figure, fig4_figure, selfish_figures, CreditRow, Fig3Row, PairedRow, ShareRow,
};
pub use oblique::Fig2Oblique;

use super::stats::{summary, Summary};
use super::{write_output, Study, StudyError};
use crate::game::{Method, TrustMode};
use crate::scenario::{self, Scenario};
use figures::{fig4, table1};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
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
        if config.seeds == 0 || config.rounds == 0 {
            return Err(StudyError::Invalid(
                "paper study: seeds and rounds must be at least 1".into(),
            ));
        }
        let scenario =
            scenario::resolve(&config.scenario).map_err(|e| StudyError::Invalid(e.to_string()))?;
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
            crate::rounds::run(&s, self.config.rounds, &METHODS).map_err(|e| StudyError::Run {
                index,
                message: e.to_string(),
            })?;
        let fail = |e: crate::game::GameError| StudyError::Run {
            index,
            message: e.to_string(),
        };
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
                    .map_err(|e| StudyError::Run {
                        index,
                        message: e.to_string(),
                    })?;
                crate::rounds::run(&t, self.config.rounds, &[Method::MergeSplit]).map_err(fail)?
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
        let mut rounds = Vec::new();
        for m in METHODS {
            for round in 1..=self.config.rounds {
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
                rounds.push(RoundPoint {
                    round,
                    method: m.name().into(),
                    efficiency_factor: ef,
                    formed: formed.len(),
                    tasks: cs.len(),
                    covering: formed.iter().filter(|c| c.coalition.covers).count(),
                });
            }
        }
        let credits = off_credits
            .iter()
            .filter(|c| c.method == Method::MergeSplit && !leaders.contains(&c.uav))
            .map(|c| CreditPoint {
                round: c.round,
                uav: c.uav,
                selfish: c.selfish,
                credit: c.credit,
            })
            .collect();
        let mut table = Vec::new();
        for c in result
            .coalitions
            .iter()
            .filter(|c| c.method == Method::MergeSplit && c.round == 1)
        {
            let label = Self::label(&c.coalition.members, c.coalition.task);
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
        let means = self.fig3(records, dir, &mut out)?;
        fig4(records, dir, &mut out)?;
        // Fig. 2: the plotters figure always; the wgpu scene picture with `render`.
        let s0 = self.scenario.with_seed(records[0].scenario_seed);
        let scene = fig2_scene(&s0).map_err(|message| StudyError::Plot {
            path: dir.join("fig2_coalitions.svg"),
            message,
        })?;
        out.extend(crate::study::plot::write(
            &Fig2 { scene: &scene },
            dir,
            "fig2_coalitions",
        )?);
        out.extend(crate::study::plot::write(
            &Fig2Oblique { scene: &scene },
            dir,
            "fig2_oblique",
        )?);
        #[cfg(feature = "render")]
        if self.config.render {
            out.push(render_fig2(&scene, dir)?);
        }

        out.push(write_output(
            dir,
            "report.md",
            &self.report(records, &efs, &means),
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

/// The figures of the report's table that are covey's own.
struct Headline {
    /// E.F. over every round and run, merge-and-split and `closest`.
    ms: Summary,
    cl: Summary,
    /// Rounds, and those where merge-and-split's mean E.F. is closer to 1.
    rounds: usize,
    rounds_lower: usize,
    /// Merge-and-split's covering and formed coalitions and its tasks.
    covering: usize,
    formed: usize,
    tasks: usize,
    /// Runs, those where the selfish end below the cooperative, and the final credits' means.
    runs: usize,
    below: usize,
    sel: Summary,
    coop: Summary,
    /// Run 0's S1 ratios R/τ, written.
    ratios: Vec<String>,
}

impl PaperStudy {
    /// The figures the report's table compares with the paper's.
    fn headline(records: &[PaperRecord], means: &BTreeMap<String, BTreeMap<u32, f64>>) -> Headline {
        let first = &records[0];
        let pooled = |m: &str| {
            let v: Vec<f64> = records
                .iter()
                .flat_map(|r| r.rounds.iter())
                .filter(|p| p.method == m)
                .filter_map(|p| p.efficiency_factor)
                .collect();
            summary(&v)
        };
        let (ms, cl) = (pooled("merge-split"), pooled("closest"));
        let ms_m = means.get("merge-split").cloned().unwrap_or_default();
        let cl_m = means.get("closest").cloned().unwrap_or_default();
        let rounds_lower = ms_m
            .iter()
            .filter(|(r, v)| {
                cl_m.get(r)
                    .is_some_and(|c| (*v - 1.0).abs() < (c - 1.0).abs())
            })
            .count();
        let covering: usize = records
            .iter()
            .flat_map(|r| r.rounds.iter())
            .filter(|p| p.method == "merge-split")
            .map(|p| p.covering)
            .sum();
        let formed: usize = records
            .iter()
            .flat_map(|r| r.rounds.iter())
            .filter(|p| p.method == "merge-split")
            .map(|p| p.formed)
            .sum();
        let tasks: usize = records
            .iter()
            .flat_map(|r| r.rounds.iter())
            .filter(|p| p.method == "merge-split")
            .map(|p| p.tasks)
            .sum();
        let credit_pairs: Vec<(f64, f64)> = records.iter().map(final_credit_means).collect();
        let below = credit_pairs.iter().filter(|(s, c)| s < c).count();
        let sel = summary(&credit_pairs.iter().map(|p| p.0).collect::<Vec<_>>());
        let coop = summary(&credit_pairs.iter().map(|p| p.1).collect::<Vec<_>>());
        let s1: Vec<&TableRow> = first
            .table
            .iter()
            .filter(|r| r.coalition.starts_with("S1{"))
            .collect();
        let ratios: Vec<String> = s1.iter().map(|r| format!("{:.2}", r.ratio)).collect();
        Headline {
            ms,
            cl,
            rounds: ms_m.len(),
            rounds_lower,
            covering,
            formed,
            tasks,
            runs: credit_pairs.len(),
            below,
            sel,
            coop,
            ratios,
        }
    }

    fn report(
        &self,
        records: &[PaperRecord],
        efs: &[(String, f64)],
        means: &BTreeMap<String, BTreeMap<u32, f64>>,
    ) -> String {
        let Headline {
            ms,
            cl,
            rounds,
            rounds_lower,
            covering,
            formed,
            tasks,
            runs,
            below,
            sel,
            coop,
            ratios,
        } = Self::headline(records, means);
        let mut r = String::new();
        let _ = writeln!(r, "# The paper's §IV beside covey's\n");
        let _ = writeln!(
            r,
            "Scenario `{}`, study seed {}, {} runs (seeds) × {} operation rounds; methods merge-and-split \
             and `closest` on the same draws. Regenerate: `covey study paper --out DIR --seeds {} --rounds {}`.\n",
            self.config.scenario,
            self.config.seed,
            records.len(),
            self.config.rounds,
            records.len(),
            self.config.rounds
        );
        let _ = writeln!(r, "| quantity | paper | covey |\n|---|---|---|");
        let _ =
            writeln!(
            r,
            "| coalitions (Fig. 2) | S1{{U1,U3,U5,U6}}, S2{{U2,U4,U7,U8}} | {} (run 0, round 1) |",
            efs.iter().map(|e| e.0.as_str()).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(
            r,
            "| Table 1: S1 ratios R/τ | 1.00, 1.03, 1.16, 1.02, 1.33 | {} |",
            ratios.join(", ")
        );
        let _ = writeln!(
            r,
            "| Table 1: E.F. of S1 | 1.11 | {} |",
            efs.first().map_or("n/a".into(), |e| format!("{:.2}", e.1))
        );
        let _ = writeln!(
            r,
            "| every coalition covers its task | yes | {covering} of {formed} formed coalitions cover ({tasks} tasks) |"
        );
        let _ = writeln!(
            r,
            "| mean E.F., merge-and-split (all rounds, runs) | 1.11 (one coalition) | {:.3} (sd {:.3}, n {}) |",
            ms.mean, ms.sd, ms.n
        );
        let _ = writeln!(
            r,
            "| mean E.F., `closest` | higher than proposed | {:.3} (sd {:.3}, n {}) |",
            cl.mean, cl.sd, cl.n
        );
        let _ = writeln!(
            r,
            "| Fig. 3: rounds where proposed is closer to 1 (mean over runs) | every round | {rounds_lower} of {rounds} |",
        );
        let _ = writeln!(
            r,
            "| Fig. 4a: selfish U5, U6 end below cooperative (trust off) | yes, well below | in {below} of {runs} runs; final credit selfish {:.3} vs cooperative {:.3} (means over runs) |",
            sel.mean,
            coop.mean
        );
        for mode in TRUST_MODES {
            let [formed, with_selfish, _] = selfish_figures(records, mode, 5);
            let [_, _, all_completed] = selfish_figures(records, mode, 0);
            let tasks = records.len() * self.config.rounds as usize * self.scenario.targets().len();
            let _ = writeln!(
                r,
                "| Fig. 4b: coalitions with a selfish member after round 5, trust {mode} | (credit filters them out) | {with_selfish} of {formed} ({:.1} %); tasks completed {all_completed} of {tasks} |",
                100.0 * with_selfish as f64 / formed.max(1) as f64,
            );
        }
        r + &self.differences(records, ms.mean)
    }

    /// The report's section on where covey differs from the paper and why.
    fn differences(&self, records: &[PaperRecord], ms_mean: f64) -> String {
        let first = &records[0];
        let mut r = String::new();
        let _ = writeln!(r, "\n## Where covey differs and why\n");
        let _ = writeln!(
            r,
            "- **Draws.** The paper does not publish its random positions, resources or requirements \
             (MODEL.md §9), so Table 1 and Fig. 2 cannot match to the digit: covey's coalitions and \
             ratios come from its own draws (run 0's seed {}). Compare the *pattern*: every \
             ratio ≥ 1 (the coalition covers) and the E.F. above 1.",
            first.scenario_seed
        );
        let _ = writeln!(
            r,
            "- **E.F. level.** covey's mean E.F. under merge-and-split is {:.2}, above the paper's \
             one example (1.11). A UAV carries 0.2–1.0 of each of five types against requirements \
             of 1–2, so the member that closes the last short type overshoots the others, and with \
             2 leaders and 6 followers there are few alternatives to choose from; the paper's \
             single coalition may be a favourable draw. The direction — merge-and-split closer to 1 \
             than `closest` — holds (rows above).",
            ms_mean
        );
        let _ = writeln!(
            r,
            "- **Resource term.** covey scores coverage with `τ/R` rather than the printed `R/τ` \
             (MODEL.md §3, \"Reading taken\"); this is what makes merge-and-split prefer a close \
             match, and so an E.F. near 1."
        );
        let _ = writeln!(
            r,
            "- **Fig. 3.** The bands are 95 % confidence intervals of the mean over the {} runs; \
             the paper shows one realisation. Panel (b) pairs the methods on each seed, which \
             is what shows the advantage: the runs' spread is mostly the draw, shared by both. \
             `closest` adds the nearest bidders without looking at what they carry, so it \
             overshoots more often.",
            records.len()
        );
        let _ = writeln!(
            r,
            "- **Fig. 4a** is the paper's credit as printed (MODEL.md §7a) with trust off: the \
             selfish followers withhold their resources (`withholding = 1.0`), their coalitions \
             fall short, the credit is updated only after completed tasks, and the min–max \
             rescale maps every UAV that gained nothing in an update to 0 — selfish or merely not \
             chosen — so a cooperative follower's credit drops to 0 whenever it sits a task out (every \
             follower's line is in `fig4_credits.csv`; the figure's mean over followers and runs \
             smooths it). The credit \
             ranks the UAVs but does not keep the selfish ones out: leaders weigh it by α1 \
             against the coverage a selfish UAV claims."
        );
        let _ = writeln!(
            r,
            "- **Fig. 4b** is what keeps them out: covey's trust (MODEL.md §7b, §7c) counts \
             what each member delivered against what it committed, and a broken promise that \
             caused a shortfall as a full failure; one fully withheld task puts a UAV at 1/3, \
             below `trust_min = 0.5`, and it neither bids nor leads again (`filter`; `expect` \
             filters the same way and also plans with each UAV's expected delivery). With `off` \
             (the paper) leaders keep taking selfish UAVs in; with `filter` and `expect` the \
             share falls to 0 once each selfish UAV has been observed."
        );
        r += &self.captions(records);
        r
    }
}

impl PaperStudy {
    /// The figures' captions (the figures carry no titles) and the list of files.
    fn captions(&self, records: &[PaperRecord]) -> String {
        let n = records.len();
        let mut r = String::from("\n## Figures\n\n");
        let _ = writeln!(
            r,
            "Each figure is written at one-column width (3.5 in, `NAME.svg`, `NAME.png`) and \
             two-column width (7.16 in, `NAME_wide.svg`, `NAME_wide.png`); PNGs at 300 dpi. \
             Bands and bars are 95 % confidence intervals of the mean over runs (Student's t, \
             n − 1 degrees of freedom); a band of no width means every run gave the same value \
             there (as the selfish followers' credit of 0 in Fig. 4a), not that the mean is \
             known exactly (`fig3_paired.csv` flags such rounds in `all_equal`).\n"
        );
        let _ = writeln!(
            r,
            "- **Fig. 2** (`fig2_coalitions`). Coalitions formed by merge-and-split in operation \
             round 1 of run 0 (scenario seed {}), seen from above. Each UAV is marked and \
             labelled `S_i{{U_j}}` when it is a member of coalition `S_i` (colour by coalition, \
             lines to its target), `U_j` when free (grey); leaders are ringed, selfish UAVs are \
             triangles; squares are targets (filled: task done; crossed: task failed), the \
             diamond is the base station and the dashed circle the field's edge. Inset: Table 1 \
             of `S1`, available `R` against required `τ` per resource. `fig2_oblique` is the \
             same round seen from the south-west, 30° above the ground, with a stem from each \
             UAV to the ground and the ground grid every 200 m (same symbols).{}",
            records[0].scenario_seed,
            if self.config.render && cfg!(feature = "render") {
                " `fig2_scene.png` is the same round rendered in perspective by covey's renderer."
            } else {
                ""
            }
        );
        let _ = writeln!(
            r,
            "- **Fig. 3** (`fig3_efficiency`). (a) Efficiency factor per operation round, \
             merge-and-split against `closest`, mean over {n} runs; the dashed line is E.F. = 1 \
             (the requirements met exactly). (b) Per-run paired difference merge-and-split − \
             `closest` on the same draws (below 0: merge-and-split has the lower E.F., which is \
             closer to 1 while both are above it); \
             numbers in `fig3_paired.csv`."
        );
        let _ = writeln!(
            r,
            "- **Fig. 4** (`fig4_credits`). (a) Cooperation credit per operation round with \
             `game.trust = \"off\"` (the paper's mechanism alone): each run's mean over its \
             cooperative and over its selfish followers, then the mean over {n} runs; selfish \
             bold and dashed; every follower's credit in every run is in `fig4_credits.csv`. (b) Share of formed coalitions holding \
             a selfish UAV per round, mean over {n} runs, trust `off` (dashed) against \
             `filter` and `expect`."
        );
        let _ = writeln!(
            r,
            "\nFiles: `table1.md`, `table1.csv`, `fig2_coalitions{{,_wide}}.{{svg,png}}`, \
             `fig2_oblique{{,_wide}}.{{svg,png}}`, \
             `fig3_efficiency{{,_wide}}.{{svg,png}}`, `fig3_efficiency.csv`, `fig3_paired.csv`, \
             `fig4_credits{{,_wide}}.{{svg,png}}`, `fig4_credits.csv`, `fig4_selfish_share.csv`{}.",
            if self.config.render && cfg!(feature = "render") {
                ", `fig2_scene.png`"
            } else {
                " (no `fig2_scene.png`: `--no-render` or built without the `render` feature)"
            }
        );
        r
    }
}

/// The scene of Fig. 2: the first operation round of `s` under merge-and-split.
pub fn fig2_scene(s: &Scenario) -> Result<crate::scene::Scene, String> {
    let mut src = crate::rounds::RoundScenes::new(s.clone(), Method::MergeSplit, 1);
    let timeline = crate::scene::collect(&mut src, 1).map_err(|e| e.to_string())?;
    timeline
        .frames
        .into_iter()
        .next()
        .ok_or_else(|| "the round produced no scene".to_string())
}

/// Fig. 2's scene picture (`fig2_scene.png`): the same round rendered offscreen by wgpu with
/// the coalition labels, a perspective view beside the figure proper.
#[cfg(feature = "render")]
fn render_fig2(scene: &crate::scene::Scene, dir: &Path) -> Result<PathBuf, StudyError> {
    use crate::render::{CameraPreset, DrawOptions, Gpu, Headless};
    let path = dir.join("fig2_scene.png");
    let fail = |message: String| StudyError::Plot {
        path: path.clone(),
        message,
    };
    let gpu = Gpu::headless().map_err(|e| fail(e.to_string()))?;
    let options = DrawOptions {
        labels: true,
        trails: false,
        ..DrawOptions::default()
    };
    Headless::new(gpu, [1280, 720])
        .png(scene, &[], CameraPreset::default(), options, &path)
        .map_err(|e| fail(e.to_string()))?;
    Ok(path)
}
