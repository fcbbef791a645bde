//! The selfish study's outputs from every run's record, in index order: `raw.csv`,
//! `summary.csv`, the plots (through [`crate::study::plot`]) and `report.md`.
//!
//! The rounds (or executions) until every selfish UAV is excluded are censored where that does
//! not happen within the run (`trust = off`, `q = 0.5`, a selfish UAV never chosen): `raw.csv`
//! writes `never` with `excluded_censored = true`, and `summary.csv` gives the mean over the
//! uncensored runs only with the censored count beside it (`never` when every run is censored).

use super::super::plot::{LinePlot, Series};
use super::super::stats::{summary, Summary};
use super::super::{id_list, write_csv, write_output, StudyError};
use super::rows::{OrNever, RawRow, SummaryRow};
use super::{Point, SelfishMode, SelfishRecord, SelfishStudy};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One point's records summarised.
struct PointRow<'a> {
    point: Point,
    runs: usize,
    first: &'a SelfishRecord,
    completion: Summary,
    share: Summary,
    share_late: Summary,
    withheld: Summary,
    wasted: Summary,
    excluded: Summary,
    excluded_censored: usize,
    identified: Summary,
    identified_censored: usize,
    targets_done: Summary,
    sim_time: Summary,
}

impl<'a> PointRow<'a> {
    fn new(point: Point, runs: &'a [SelfishRecord]) -> PointRow<'a> {
        let of = |f: &dyn Fn(&SelfishRecord) -> Option<f64>| {
            summary(&runs.iter().filter_map(f).collect::<Vec<_>>())
        };
        let censored = |f: &dyn Fn(&SelfishRecord) -> Option<u32>| {
            runs.iter().filter(|r| f(r).is_none()).count()
        };
        PointRow {
            point,
            runs: runs.len(),
            first: &runs[0],
            completion: of(&|r| r.completion()),
            share: of(&|r| r.selfish_share()),
            share_late: of(&|r| r.selfish_share_late()),
            withheld: of(&|r| Some(r.withheld)),
            wasted: of(&|r| Some(r.wasted_cooperative)),
            excluded: of(&|r| r.excluded_after.map(f64::from)),
            excluded_censored: censored(&|r| r.excluded_after),
            identified: of(&|r| r.identified_after.map(f64::from)),
            identified_censored: censored(&|r| r.identified_after),
            targets_done: of(&|r| Some(f64::from(r.targets_done))),
            sim_time: of(&|r| Some(r.sim_time_s)),
        }
    }
}

/// `(mean, ci95, all_equal)` of a sample, `None`s when it is empty.
fn cells(s: &Summary) -> (Option<f64>, Option<f64>, bool) {
    if s.n == 0 {
        (None, None, false)
    } else {
        (Some(s.mean), Some(s.ci95), s.all_equal)
    }
}

/// `(mean, ci95)` of the uncensored runs, `never` when every run is censored.
fn censored_cells(s: &Summary) -> (OrNever<f64>, Option<f64>) {
    if s.n == 0 {
        (OrNever::Never, None)
    } else {
        (OrNever::Value(s.mean), Some(s.ci95))
    }
}

/// `0.62 ± 0.05` (or `n/a`).
fn pm(s: &Summary) -> String {
    if s.n == 0 {
        "n/a".into()
    } else {
        format!("{:.2} ± {:.2}", s.mean, s.ci95)
    }
}

/// Rounds to exclusion as the report prints it: the uncensored mean and the censored count.
fn excluded_text(s: &Summary, censored: usize, runs: usize) -> String {
    match (s.n, censored) {
        (0, _) => format!("never ({censored}/{runs} censored)"),
        (_, 0) => format!("{:.1} ± {:.1}", s.mean, s.ci95),
        _ => format!(
            "{:.1} ± {:.1} in {} runs; {censored}/{runs} censored",
            s.mean, s.ci95, s.n
        ),
    }
}

/// `q100` for q = 1, `q050` for q = 0.5: file-name safe.
fn q_tag(q: f64) -> String {
    format!("q{:03}", (q * 100.0).round() as u32)
}

pub(super) fn finish(
    study: &SelfishStudy,
    records: &[SelfishRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let c = &study.config;
    let mut out = vec![write_csv(dir, "raw.csv", &raw_rows(c.mode, records))?];
    let rows: Vec<PointRow> = study
        .points()
        .into_iter()
        .zip(records.chunks(c.seeds))
        .map(|(p, runs)| PointRow::new(p, runs))
        .collect();
    out.push(write_csv(dir, "summary.csv", &summary_rows(c.mode, &rows))?);
    let figures = plots(study, &rows, dir, &mut out)?;
    out.push(write_output(
        dir,
        "report.md",
        &report(study, &rows, &figures),
    )?);
    Ok(out)
}

fn raw_rows(mode: SelfishMode, records: &[SelfishRecord]) -> Vec<RawRow> {
    records
        .iter()
        .enumerate()
        .map(|(i, r)| RawRow {
            run: i,
            mode: mode.name().into(),
            fleet_name: r.fleet_name.clone(),
            fleet: r.fleet,
            fraction: r.fraction,
            selfish_count: r.selfish.len(),
            withholding: r.withholding,
            defect_after: r.defect_after,
            replenish: r.replenish,
            trust: r.trust.name().into(),
            replicate: r.replicate,
            scenario_seed: r.scenario_seed,
            selfish: id_list(&r.selfish),
            tasks: r.tasks,
            completed: r.completed,
            completion: r.completion(),
            formed: r.formed,
            formed_selfish: r.formed_selfish,
            selfish_share: r.selfish_share(),
            formed_late: r.formed_late,
            formed_late_selfish: r.formed_late_selfish,
            selfish_share_late: r.selfish_share_late(),
            withheld: r.withheld,
            wasted_cooperative: r.wasted_cooperative,
            excluded_after: r.excluded_after.into(),
            excluded_censored: r.excluded_after.is_none(),
            identified_after: r.identified_after.into(),
            identified_censored: r.identified_after.is_none(),
            targets: r.targets,
            targets_done: r.targets_done,
            sim_time_s: r.sim_time_s,
        })
        .collect()
}

fn summary_rows(mode: SelfishMode, rows: &[PointRow]) -> Vec<SummaryRow> {
    rows.iter()
        .map(|r| {
            let f = r.first;
            let (completion_mean, completion_ci95, completion_all_equal) = cells(&r.completion);
            let (selfish_share_mean, selfish_share_ci95, selfish_share_all_equal) = cells(&r.share);
            let (selfish_share_late_mean, selfish_share_late_ci95, selfish_share_late_all_equal) =
                cells(&r.share_late);
            let (withheld_mean, withheld_ci95, withheld_all_equal) = cells(&r.withheld);
            let (wasted_cooperative_mean, wasted_cooperative_ci95, wasted_cooperative_all_equal) =
                cells(&r.wasted);
            let (excluded_after_mean, excluded_after_ci95) = censored_cells(&r.excluded);
            let (identified_after_mean, identified_after_ci95) = censored_cells(&r.identified);
            let (targets_done_mean, targets_done_ci95, targets_done_all_equal) =
                cells(&r.targets_done);
            let (sim_time_s_mean, sim_time_s_ci95, sim_time_s_all_equal) = cells(&r.sim_time);
            SummaryRow {
                mode: mode.name().into(),
                fleet_name: f.fleet_name.clone(),
                fleet: f.fleet,
                fraction: f.fraction,
                selfish_count: f.selfish.len(),
                withholding: f.withholding,
                defect_after: f.defect_after,
                replenish: f.replenish,
                trust: f.trust.name().into(),
                runs: r.runs,
                completion_mean,
                completion_ci95,
                completion_all_equal,
                selfish_share_mean,
                selfish_share_ci95,
                selfish_share_all_equal,
                selfish_share_late_mean,
                selfish_share_late_ci95,
                selfish_share_late_all_equal,
                withheld_mean,
                withheld_ci95,
                withheld_all_equal,
                wasted_cooperative_mean,
                wasted_cooperative_ci95,
                wasted_cooperative_all_equal,
                excluded_after_mean,
                excluded_after_ci95,
                excluded_runs: r.excluded.n,
                excluded_censored: r.excluded_censored,
                identified_after_mean,
                identified_after_ci95,
                identified_censored: r.identified_censored,
                targets_done_mean,
                targets_done_ci95,
                targets_done_all_equal,
                sim_time_s_mean,
                sim_time_s_ci95,
                sim_time_s_all_equal,
            }
        })
        .collect()
}

/// A series drawn as the line through the means with a capped vertical 95 % CI bar at each
/// point, shifted by `dodge` in x so that bars of different series at the same x do not hide
/// each other.
fn error_bars(name: String, points: &[(f64, Summary)], dodge: f64, color: usize) -> Series {
    let mut s = Series {
        name,
        markers: true,
        color: Some(color),
        ..Default::default()
    };
    for &(x, st) in points.iter().filter(|p| p.1.n > 0) {
        let x = x + dodge;
        s.points.push((x, st.mean));
        // Both plotted quantities are shares: a bar beyond [0, 1] is cut there.
        s.errors.push((
            x,
            (st.mean - st.ci95).max(0.0),
            (st.mean + st.ci95).min(1.0),
        ));
    }
    s
}

/// One line per arm through the points `x_of` picks (a row of the arm's index gives its x, or
/// `None` when it is not on this figure), each shifted by its dodge of `step`.
fn arm_series(
    arms: &[super::Arm],
    rows: &[PointRow],
    step: f64,
    x_of: impl Fn(&PointRow) -> Option<f64>,
) -> Vec<Series> {
    let n = arms.len() as f64;
    arms.iter()
        .enumerate()
        .map(|(ti, arm)| {
            let pts: Vec<(f64, Summary)> = rows
                .iter()
                .filter(|r| r.point.trust == ti)
                .filter_map(|r| x_of(r).map(|x| (x, r.completion)))
                .collect();
            let dodge = (ti as f64 - (n - 1.0) / 2.0) * step;
            error_bars(arm.label(), &pts, dodge, ti)
        })
        .collect()
}

/// A completion figure: shares from 0 to 1 with the line at 1.
fn completion_plot(x_label: &str, y_label: &str, series: Vec<Series>) -> LinePlot {
    LinePlot {
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        reference_y: Some(1.0),
        y_range: Some((-0.04, 1.04)),
        ..Default::default()
    }
}

/// What a figure's x axis runs along, and the index it holds fixed.
#[derive(Clone, Copy)]
enum Along {
    /// The selfish fraction, at withholding `q`.
    Fraction { q: usize },
    /// The withholding, at selfish fraction `fraction`.
    Withholding { fraction: usize },
}

/// A completion figure written: its file stem, what it shows, its point and axis.
struct Figure {
    stem: String,
    title: String,
    /// (fleet, defect-after, replenish) indices.
    point: (usize, usize, usize),
    along: Along,
}

type Figures = Vec<Figure>;

fn plots(
    study: &SelfishStudy,
    rows: &[PointRow],
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<Figures, StudyError> {
    let c = &study.config;
    // Short enough to fit beside a one-column (3.5 in) figure.
    let what = match c.mode {
        SelfishMode::Rounds => "tasks completed",
        SelfishMode::Mission => "executions completed",
    };
    let arms = study.arms();
    let refuels = study.replenish_values();
    let mut figures = Vec::new();
    for (fi, plan) in study.plans.iter().enumerate() {
        let (lo, hi) = span_of(&plan.fractions);
        let step = 0.012 * if hi > lo { hi - lo } else { 1.0 };
        for (mi, &m) in c.defect_after.iter().enumerate() {
            for (ri, refuel) in refuels.iter().enumerate() {
                let tag = format!(
                    "{}{}",
                    if m > 0 {
                        format!("_m{m}")
                    } else {
                        String::new()
                    },
                    match refuel {
                        Some(true) => "_refuel",
                        Some(false) => "_norefuel",
                        None => "",
                    }
                );
                let note = format!(
                    "{}{}",
                    if m > 0 {
                        format!(", on-off after {m} executions")
                    } else {
                        String::new()
                    },
                    match refuel {
                        Some(true) => ", with refuelling",
                        Some(false) => ", without refuelling",
                        None => "",
                    }
                );
                let here = |r: &PointRow| {
                    (r.point.fleet, r.point.defect, r.point.replenish) == (fi, mi, ri)
                };
                for (qi, &q) in c.withholding.iter().enumerate() {
                    if plan.fractions.len() < 2 && c.withholding.len() >= 2 {
                        break;
                    }
                    let series = arm_series(&arms, rows, step, |r| {
                        (here(r) && r.point.withholding == qi).then_some(r.first.fraction)
                    });
                    let stem = format!("completion_{}_{}{tag}", plan.tag, q_tag(q));
                    let title = format!(
                        "Completion vs selfish fraction: {}, q = {q}{note}",
                        plan.title
                    );
                    out.extend(
                        completion_plot("selfish fraction of the fleet", what, series)
                            .write(dir, &stem)?,
                    );
                    figures.push(Figure {
                        stem,
                        title,
                        point: (fi, mi, ri),
                        along: Along::Fraction { q: qi },
                    });
                }
                if c.withholding.len() < 2 {
                    continue;
                }
                // Completion against q, one figure per selfish fraction (0 has no selfish UAV).
                let (qlo, qhi) = span_of(&c.withholding);
                let qstep = 0.012 * if qhi > qlo { qhi - qlo } else { 1.0 };
                for (fri, &fr) in plan.fractions.iter().enumerate().filter(|(_, f)| **f > 0.0) {
                    let series = arm_series(&arms, rows, qstep, |r| {
                        (here(r) && r.point.fraction == fri).then_some(r.first.withholding)
                    });
                    let stem = format!(
                        "completion_vs_q_{}_f{:03}{tag}",
                        plan.tag,
                        (fr * 1000.0).round() as u32
                    );
                    let title = format!(
                        "Completion vs withholding q: {}, selfish fraction {fr}{note}",
                        plan.title
                    );
                    out.extend(
                        completion_plot("withholding q of the selfish UAVs", what, series)
                            .write(dir, &stem)?,
                    );
                    figures.push(Figure {
                        stem,
                        title,
                        point: (fi, mi, ri),
                        along: Along::Withholding { fraction: fri },
                    });
                }
            }
        }
    }
    Ok(figures)
}

/// `(min, max)` of a list.
fn span_of(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

fn report(study: &SelfishStudy, rows: &[PointRow], figures: &Figures) -> String {
    let c = &study.config;
    let unit = c.mode.unit();
    let mut r = String::from("# Selfish UAVs and trust\n\n");
    let length = match c.mode {
        SelfishMode::Rounds => format!("{} operation rounds (rounds mode)", c.rounds),
        SelfishMode::Mission => "the physics mission of the fleet's scenario (the paper's for the \
                                 preset fleets; mission mode; each task execution is a unit)"
            .to_string(),
    };
    let _ = writeln!(
        r,
        "Each run: {length} of one fleet with a fraction of its UAVs selfish (withholding q of \
         what they commit; on-off attackers cooperate for their first m executions) and \
         `game.trust` off, filter or expect (MODEL.md §7b, §7c), or the control: the same fleet \
         without its selfish UAVs; \
         {} replicates (scenario seeds) per point, study seed {}, paired: every point of \
         replicate r plays the same seed and draws its selfish UAVs as a prefix of the same \
         permutation. Fleets: `paper`, the paper scenario (8 UAVs, 2 targets per round with \
         the fixed cooperative leaders U1, U2; the selfish UAVs are drawn among the followers \
         U3–U8); `half`, the same with 4 of them selfish; `nearest`, the paper fleet with each \
         target led by its nearest free UAV (the selfish drawn among all 8, so they may lead); \
         `50` and `50-half`, 50 UAVs with 6 targets per round, each led by its nearest free \
         UAV, all with the paper's resource and requirement ranges; or a scenario, with its \
         own selfish UAVs. Selfish UAVs: round(f · n). Means with 95 % CI half-widths (Student's t) over the replicates; \
         every run is in `raw.csv`, every point in `summary.csv`.\n",
        c.seeds, c.seed
    );
    let _ = writeln!(
        r,
        "Columns: **completion**, {}; **selfish share**, the share of formed coalitions \
         with a selfish member (leader included) after the first {} {unit}s; **withheld**, \
         resources committed but withheld by selfish members (consumable types summed, per \
         run); **wasted**, resources cooperative members spent on tasks that fell short (per \
         run); **excluded after**, {unit}s until every selfish UAV's trust is below \
         trust_min for good (with trust = filter or expect they no longer bid or lead), the \
         mean over the runs where it happened with the censored count: it never happens with \
         trust = off or for a selfish UAV that is never chosen.\n",
        match c.mode {
            SelfishMode::Rounds => "tasks completed / tasks (every task of every round)",
            SelfishMode::Mission => "executions completed / executions",
        },
        c.warmup
    );
    let mission = c.mode == SelfishMode::Mission;
    if mission {
        let _ = writeln!(
            r,
            "Mission mode: every target appears at t = 0 and may be tried again after a \
             shortfall (up to `mission.max_attempts_per_target`); the mission ends when every \
             target is done or at `mission.duration_s`. **targets done**: targets completed by \
             then; **mission end**: the simulated seconds it ran. A run with few executions \
             has no share after the warm-up (`n/a` when no run has one).\n"
        );
    }
    for (fi, plan) in study.plans.iter().enumerate() {
        let _ = writeln!(
            r,
            "## {}\n\n| q | m | fraction | selfish | arm | completion | selfish share (all) | \
             selfish share (after {} {unit}s) | withheld | wasted | excluded after ({unit}s) |{}\n\
             |---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|{}",
            plan.title,
            c.warmup,
            if mission {
                " refuel | targets done | mission end (s) |"
            } else {
                ""
            },
            if mission { "---|---:|---:|" } else { "" }
        );
        let mut mine: Vec<&PointRow> = rows.iter().filter(|x| x.point.fleet == fi).collect();
        mine.sort_by_key(|x| {
            (
                x.point.withholding,
                x.point.defect,
                x.point.replenish,
                x.point.fraction,
                x.point.trust,
            )
        });
        for x in mine {
            let f = x.first;
            let _ = write!(
                r,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                f.withholding,
                f.defect_after,
                f.fraction,
                f.selfish.len(),
                f.trust.name(),
                pm(&x.completion),
                pm(&x.share),
                pm(&x.share_late),
                pm(&x.withheld),
                pm(&x.wasted),
                excluded_text(&x.excluded, x.excluded_censored, c.seeds)
            );
            if mission {
                let _ = write!(
                    r,
                    " {} | {} of {} | {:.0} ± {:.0} |",
                    if f.replenish { "yes" } else { "no" },
                    pm(&x.targets_done),
                    f.targets,
                    x.sim_time.mean,
                    x.sim_time.ci95
                );
            }
            r.push('\n');
        }
        r.push('\n');
    }
    r += &wide_intervals(study, rows);
    r += &figure_notes(study, rows, figures);
    r
}

/// The report's warning where the trust arms' completion intervals are too wide to tell the
/// arms apart ([`super::resolve::wide_intervals`]), each point named as the tables name it.
fn wide_intervals(study: &SelfishStudy, rows: &[PointRow]) -> String {
    let c = &study.config;
    super::resolve::wide_intervals(
        c.seeds,
        rows.iter().map(|x| {
            let (p, f) = (x.point, x.first);
            let refuel = match (study.replenish_values().len() > 1, f.replenish) {
                (false, _) => "",
                (true, true) => ", refuel",
                (true, false) => ", no refuel",
            };
            let name = format!(
                "{}, q = {}, m = {}, fraction = {}{refuel}",
                study.plans[p.fleet].title, f.withholding, f.defect_after, f.fraction
            );
            let at = [p.fleet, p.withholding, p.defect, p.replenish, p.fraction];
            (at, name, x.completion)
        }),
    )
}

/// What each figure shows, with its numbers.
fn figure_notes(study: &SelfishStudy, rows: &[PointRow], figures: &Figures) -> String {
    let c = &study.config;
    let mut r = String::from("## Figures\n\n");
    let _ = writeln!(
        r,
        "Each line is one arm (a trust mode, or the fleet without its selfish UAVs), its points \
         the means at each selfish fraction (or withholding q) and its capped bars the 95 % CI \
         (cut at 0 and 1); lines are shifted a little sideways so that bars at the same x do \
         not hide each other (the fractions are {}). Each figure is `NAME.{{svg,png}}` \
         (3.5 in) and `NAME_wide.{{svg,png}}` (7.16 in), PNG at 300 dpi; the captions below \
         are the figures' titles.\n",
        join(&c.fractions)
    );
    for fig in figures {
        let _ = writeln!(r, "- **`{}.png`**: {}.", fig.stem, fig.title);
        let mine = |x: &&PointRow| (x.point.fleet, x.point.defect, x.point.replenish) == fig.point;
        let fractions = &study.plans[fig.point.0].fractions;
        let (count, label) = match fig.along {
            Along::Fraction { .. } => (fractions.len(), "f"),
            Along::Withholding { .. } => (c.withholding.len(), "q"),
        };
        for k in 0..count {
            let (value, at) = match fig.along {
                Along::Fraction { q } => (fractions[k], (k, q)),
                Along::Withholding { fraction } => (c.withholding[k], (fraction, k)),
            };
            let cells: Vec<String> = rows
                .iter()
                .filter(mine)
                .filter(|x| (x.point.fraction, x.point.withholding) == at)
                .map(|x| format!("{} {}", x.first.trust.name(), pm(&x.completion)))
                .collect();
            let _ = writeln!(r, "  - {label} = {value}: {}", cells.join("; "));
        }
    }
    let _ = writeln!(
        r,
        "\nFiles: `raw.csv` (one row per run; `excluded_after` is `never` where censored), \
         `summary.csv` (one row per point), the figures as PNG and SVG. Regenerate: \
         `covey study selfish --out DIR --fleet {} --mode {} --seeds {} --fractions {} \
         --withholding {} --trust {} --defect-after {}{}{}{}{}`.",
        c.fleets
            .iter()
            .map(|f| f.name().to_string())
            .collect::<Vec<_>>()
            .join(","),
        c.mode.name(),
        c.seeds,
        join(&c.fractions),
        join(&c.withholding),
        c.trust
            .iter()
            .map(|t| t.name())
            .collect::<Vec<_>>()
            .join(","),
        c.defect_after
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(","),
        if c.control { "" } else { " --no-control" },
        match c.mode {
            SelfishMode::Rounds => format!(" --rounds {}", c.rounds),
            SelfishMode::Mission => String::new(),
        },
        if c.replenish.is_empty() {
            String::new()
        } else {
            format!(
                " --replenish {}",
                c.replenish
                    .iter()
                    .map(bool::to_string)
                    .collect::<Vec<_>>()
                    .join(",")
            )
        },
        c.set
            .iter()
            .map(|kv| format!(" --set {kv}"))
            .collect::<String>()
    );
    r
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",")
}
