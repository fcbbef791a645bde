//! The paper study's `report.md`: the paper's numbers beside covey's, where covey differs and
//! why, and the figures' captions.

use super::{final_credit_means, selfish_figures, PaperRecord, PaperStudy, TableRow, TRUST_MODES};
use crate::study::stats::{summary, Summary};
use std::collections::BTreeMap;
use std::fmt::Write as _;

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
        let (covering, formed, tasks) = records
            .iter()
            .flat_map(|r| r.rounds.iter())
            .filter(|p| p.method == "merge-split")
            .fold((0, 0, 0), |(c, f, t), p| {
                (c + p.covering, f + p.formed, t + p.tasks)
            });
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

    pub(super) fn report(
        &self,
        records: &[PaperRecord],
        efs: &[(String, f64)],
        means: &BTreeMap<String, BTreeMap<u32, f64>>,
        warning: Option<&str>,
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
        if let Some(w) = warning {
            let _ = writeln!(r, "{w}\n");
        }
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
             below `trust_min = 0.55`, and it no longer leads and is planned at nothing (on \
             probation: it can earn its way back, MODEL.md §7b as docs/readings.md reads it; \
             `expect` also plans with each UAV's expected delivery). With `off` \
             (the paper) leaders keep taking selfish UAVs in; with `filter` and `expect` the \
             share falls under 1 % once each selfish UAV has been observed (one on probation \
             may still ride along, planned at nothing)."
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
             of `S1`, available `R` against required `τ` per resource.{}",
            records[0].scenario_seed,
            if self.config.render && cfg!(feature = "render") {
                " `fig2_scene.png` is the same round in perspective, rendered for print by \
                 covey's renderer (`covey render --mode rounds --at 1 --theme print`)."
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
             `filter` and `expect`. `fig4_rescale` shows what the min–max rescale does to (a): \
             (a) again beside (b) the same followers' credit never rescaled (the start plus \
             every ΔC_i, `raw_credit` in `fig4_credits.csv`): the cooperative followers' \
             grows steadily, the selfish followers' stays where it started, and the rescale \
             pins the lowest (the selfish) at 0 and the highest at C every round, so \
             the cooperative followers' rescaled credit settles where they stand between the \
             two instead of rising."
        );
        let _ = writeln!(
            r,
            "\nFiles: `table1.md`, `table1.csv`, `fig2_coalitions{{,_wide}}.{{svg,png}}`, \
             `fig3_efficiency{{,_wide}}.{{svg,png}}`, `fig3_efficiency.csv`, `fig3_paired.csv`, \
             `fig4_credits{{,_wide}}.{{svg,png}}`, `fig4_rescale{{,_wide}}.{{svg,png}}`, \
             `fig4_credits.csv`, `fig4_selfish_share.csv`{}.",
            if self.config.render && cfg!(feature = "render") {
                ", `fig2_scene.png`"
            } else {
                " (no `fig2_scene.png`: `--no-render` or built without the `render` feature)"
            }
        );
        r
    }
}
