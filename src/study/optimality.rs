//! `covey study optimality`: merge-and-split against `exhaustive`, `closest` and `closest-prune`
//! on random one-task instances with 4 to 20 bidders: value gap to the best coalition found
//! (the optimum wherever `exhaustive` ran), E.F., coverage rate and run time. Each run is one
//! instance; its draws come from the run seed only, so `raw.csv`, `summary.csv`, `report.md` and
//! the `optimality_*` plots are the same bytes from run to run. Run times are wall-clock, measured
//! on the machine that ran the study and not reproducible: they are kept out of the run records
//! (an [`OptimalityTiming`] beside each) and written only to `timings.csv` and
//! `timings_optimality.{png,svg}`.

use super::plot::{LinePlot, Series};
use super::stats::summary;
use super::{write_csv, write_output, Study, StudyError};
use crate::game::{
    closest, closest_prune, exhaustive, merge_split, random_instance, Formed, InstanceTask, Method,
    TaskContext, EXHAUSTIVE_MAX_BIDDERS,
};
use crate::rng::{stream, Purpose};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Settings of the optimality study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalityConfig {
    /// Study seed.
    pub seed: u64,
    /// Bidder counts to sweep.
    pub bidders: Vec<usize>,
    /// Random instances per bidder count.
    pub instances: usize,
}

impl Default for OptimalityConfig {
    fn default() -> Self {
        OptimalityConfig {
            seed: 1,
            bidders: vec![4, 8, 12, 16, 20],
            instances: 20,
        }
    }
}

/// One method on one instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodPoint {
    /// Method name.
    pub method: String,
    /// `v(S)`.
    pub value: f64,
    /// Members, leader included.
    pub size: usize,
    /// E.F. of the coalition.
    pub efficiency_factor: f64,
    /// Whether it covers the task.
    pub covers: bool,
}

/// One instance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimalityRecord {
    /// Bidders (leader excluded).
    pub bidders: usize,
    /// Per method, in [`METHODS`] order (`exhaustive` absent above its limit).
    pub methods: Vec<MethodPoint>,
}

/// The wall-clock run times of one instance (not reproducible).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalityTiming {
    /// Microseconds per method, in the order of [`OptimalityRecord::methods`].
    pub time_us: Vec<f64>,
}

/// The methods compared.
pub const METHODS: [Method; 4] = [
    Method::MergeSplit,
    Method::Exhaustive,
    Method::Closest,
    Method::ClosestPrune,
];

/// The optimality study.
pub struct OptimalityStudy {
    config: OptimalityConfig,
}

impl OptimalityStudy {
    /// Checks the settings.
    pub fn new(config: OptimalityConfig) -> Result<Self, StudyError> {
        if config.bidders.is_empty() || config.instances == 0 || config.bidders.contains(&0) {
            return Err(StudyError::Invalid(
                "optimality study: give at least one bidder count ≥ 1 and one instance".into(),
            ));
        }
        Ok(OptimalityStudy { config })
    }
}

/// E.F. and coverage of candidate set `members` of `ctx` (MODEL.md §9; all types consumable).
fn coverage(ctx: &TaskContext<'_>, members: &[usize]) -> (f64, bool) {
    let nj = ctx.required.len();
    if nj == 0 {
        return (0.0, true);
    }
    let mut covers = true;
    let mut sum = 0.0;
    for j in 0..nj {
        let have: f64 = members.iter().map(|&i| ctx.amounts(i)[j]).sum();
        let ratio = if ctx.consumable[j] {
            have / ctx.tau[j]
        } else if have > 0.0 {
            1.0
        } else {
            0.0
        };
        covers &= ratio >= 1.0 - 1e-12;
        sum += ratio;
    }
    (sum / nj as f64, covers)
}

impl Study for OptimalityStudy {
    type Record = OptimalityRecord;
    type Timing = OptimalityTiming;

    fn seed(&self) -> u64 {
        self.config.seed
    }

    fn runs(&self) -> usize {
        self.config.bidders.len() * self.config.instances
    }

    fn run(
        &self,
        index: usize,
        seed: u64,
    ) -> Result<(OptimalityRecord, Option<OptimalityTiming>), StudyError> {
        let n = self.config.bidders[index / self.config.instances];
        let mut rng = stream(seed, Purpose::TargetGenerator, &[n as u64]);
        let instance = random_instance(&mut rng, n + 1, 400.0, InstanceTask::Drawn, seed);
        let problem = instance.problem();
        let fail = |e: crate::game::GameError| StudyError::Run {
            index,
            message: e.to_string(),
        };
        let bidders: Vec<u32> = (2..=n as u32 + 1).collect();
        let ctx = TaskContext::new(&problem, instance.task(), &bidders).map_err(fail)?;
        let mut methods = Vec::new();
        let mut time_us = Vec::new();
        for m in METHODS {
            if m == Method::Exhaustive && n > EXHAUSTIVE_MAX_BIDDERS {
                continue;
            }
            let t0 = Instant::now();
            let formed: Formed = match m {
                Method::MergeSplit => merge_split(&ctx, &[]),
                Method::Exhaustive => exhaustive(&ctx, &[]),
                Method::Closest => closest(&ctx, &[]),
                Method::ClosestPrune => closest_prune(&ctx, &[]),
            }
            .map_err(fail)?;
            time_us.push(t0.elapsed().as_secs_f64() * 1e6);
            let (ef, covers) = coverage(&ctx, &formed.members);
            methods.push(MethodPoint {
                method: m.name().into(),
                value: formed.value.total,
                size: formed.members.len(),
                efficiency_factor: ef,
                covers,
            });
        }
        Ok((
            OptimalityRecord {
                bidders: n,
                methods,
            },
            Some(OptimalityTiming { time_us }),
        ))
    }

    fn finish(&self, records: &[OptimalityRecord], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let (raw, acc) = accumulate(records);
        let (sum, md) = tables(&acc);
        let mut out = vec![
            write_csv(dir, "raw.csv", &raw)?,
            write_csv(dir, "summary.csv", &sum)?,
            write_output(dir, "report.md", &md)?,
        ];
        plots(&acc, dir, &mut out)?;
        Ok(out)
    }

    fn finish_timings(
        &self,
        records: &[OptimalityRecord],
        timings: &[Option<OptimalityTiming>],
        dir: &Path,
    ) -> Result<Vec<PathBuf>, StudyError> {
        timings_outputs(records, timings, dir)
    }
}

/// The samples of one (method, bidders) cell.
#[derive(Default)]
struct Acc {
    gap: Vec<f64>,
    optimal: Vec<f64>,
    ef: Vec<f64>,
    covers: Vec<f64>,
}

/// One row of `raw.csv`: one method on one instance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RawRow {
    /// Run index.
    pub run: usize,
    /// Bidders (leader excluded).
    pub bidders: usize,
    /// Method name.
    pub method: String,
    /// `v(S)`.
    pub value: f64,
    /// Best value on the instance minus this one.
    pub value_gap: f64,
    /// The gap is 0 (to rounding).
    pub optimal: bool,
    /// Members, leader included.
    pub size: usize,
    /// E.F. of the coalition.
    pub efficiency_factor: f64,
    /// Whether it covers the task.
    pub covers: bool,
}

/// One row of `summary.csv`: one method and bidder count.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// Method name.
    pub method: String,
    /// Bidders.
    pub bidders: usize,
    /// Instances.
    pub instances: usize,
    /// Mean value gap.
    pub mean_value_gap: f64,
    /// Share of instances solved optimally.
    pub optimal_rate: f64,
    /// Mean E.F.
    pub mean_efficiency_factor: f64,
    /// 95 % CI half-width of the mean E.F. (Student's t).
    pub ef_ci95: f64,
    /// Every instance's E.F. is the same (the CI is 0 for that reason).
    pub ef_all_equal: bool,
    /// Share of instances covered.
    pub coverage_rate: f64,
}

/// One row of `timings.csv` (wall-clock, not reproducible).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRow {
    /// Run index.
    pub run: usize,
    /// Bidders.
    pub bidders: usize,
    /// Method name.
    pub method: String,
    /// Run time, µs.
    pub time_us: f64,
}

/// One row of `timings_summary.csv`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingSummaryRow {
    /// Method name.
    pub method: String,
    /// Bidders.
    pub bidders: usize,
    /// Instances timed.
    pub instances: usize,
    /// Mean run time, µs.
    pub mean_time_us: f64,
}

/// `raw.csv`'s rows and the samples by (method, bidders).
fn accumulate(records: &[OptimalityRecord]) -> (Vec<RawRow>, BTreeMap<(String, usize), Acc>) {
    let mut csv = Vec::new();
    let mut acc: BTreeMap<(String, usize), Acc> = BTreeMap::new();
    for (i, rec) in records.iter().enumerate() {
        let best = rec
            .methods
            .iter()
            .map(|m| m.value)
            .fold(f64::NEG_INFINITY, f64::max);
        for m in &rec.methods {
            let gap = best - m.value;
            let optimal = gap <= 1e-9 * best.abs().max(1.0);
            csv.push(RawRow {
                run: i,
                bidders: rec.bidders,
                method: m.method.clone(),
                value: m.value,
                value_gap: gap,
                optimal,
                size: m.size,
                efficiency_factor: m.efficiency_factor,
                covers: m.covers,
            });
            let a = acc.entry((m.method.clone(), rec.bidders)).or_default();
            a.gap.push(gap);
            a.optimal.push(optimal as u8 as f64);
            a.ef.push(m.efficiency_factor);
            a.covers.push(m.covers as u8 as f64);
        }
    }
    (csv, acc)
}

/// `summary.csv`'s rows and `report.md` of the cells.
fn tables(acc: &BTreeMap<(String, usize), Acc>) -> (Vec<SummaryRow>, String) {
    let mut sum = Vec::new();
    let mut md = String::from(
            "# Optimality: merge-and-split against the baselines\n\n\
             Value gap: best value found on the instance (the exhaustive optimum where it ran) minus the \
             method's. Run times are wall-clock and not reproducible, so they are not here: see \
             `timings.csv` and `timings_optimality.svg`.\n\n\
             | method | bidders | instances | mean gap | optimal | mean E.F. | covers |\n\
             |---|---:|---:|---:|---:|---:|---:|\n",
        );
    for ((m, n), a) in acc {
        let (g, o, e, c) = (
            summary(&a.gap),
            summary(&a.optimal),
            summary(&a.ef),
            summary(&a.covers),
        );
        sum.push(SummaryRow {
            method: m.clone(),
            bidders: *n,
            instances: g.n,
            mean_value_gap: g.mean,
            optimal_rate: o.mean,
            mean_efficiency_factor: e.mean,
            ef_ci95: e.ci95,
            ef_all_equal: e.all_equal,
            coverage_rate: c.mean,
        });
        let _ = writeln!(
            md,
            "| {m} | {n} | {} | {:.4} | {:.0} % | {:.3} | {:.0} % |",
            g.n,
            g.mean,
            100.0 * o.mean,
            e.mean,
            100.0 * c.mean
        );
    }
    md.push_str(
        "\n## Figures\n\nEach figure is `NAME.{svg,png}` (3.5 in) and `NAME_wide.{svg,png}` \
         (7.16 in), PNG at 300 dpi; bands are 95 % confidence intervals of the mean over the \
         instances (Student's t), left out where every instance gave the same value.\n\n\
         - **`optimality_gap`**: value gap to the best coalition found, per method, against the \
         number of bidders.\n\
         - **`optimality_ef`**: efficiency factor of the formed coalition (dashed: E.F. = 1).\n\
         - **`optimality_coverage`**: share of instances whose coalition covers the task.\n\
         - **`timings_optimality`** (wall-clock, not reproducible): log10 of the mean run time.\n",
    );
    (sum, md)
}

/// The gap, E.F. and coverage plots against bidders.
fn plots(
    acc: &BTreeMap<(String, usize), Acc>,
    dir: &Path,
    out: &mut Vec<PathBuf>,
) -> Result<(), StudyError> {
    let series = |f: &dyn Fn(&Acc) -> (f64, f64)| -> Vec<Series> {
        METHODS
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let mut s = Series {
                    name: m.name().into(),
                    markers: true,
                    color: Some(i),
                    ..Default::default()
                };
                for ((mm, n), a) in acc {
                    if mm == m.name() {
                        let (y, ci) = f(a);
                        s.points.push((*n as f64, y));
                        if ci > 0.0 {
                            s.band.push((*n as f64, y - ci, y + ci));
                        }
                    }
                }
                s
            })
            .filter(|s| !s.points.is_empty())
            .collect()
    };
    let plots = [
        (
            "optimality_gap",
            "value gap to the best",
            series(&|a: &Acc| {
                let s = summary(&a.gap);
                (s.mean, s.ci95)
            }),
            None,
        ),
        (
            "optimality_ef",
            "efficiency factor",
            series(&|a: &Acc| {
                let s = summary(&a.ef);
                (s.mean, s.ci95)
            }),
            Some(1.0),
        ),
        (
            "optimality_coverage",
            "share of instances covered",
            series(&|a: &Acc| (summary(&a.covers).mean, 0.0)),
            None,
        ),
    ];
    for (stem, y, s, reference_y) in plots {
        let p = LinePlot {
            x_label: "bidders".into(),
            y_label: y.into(),
            series: s,
            reference_y,
            x_integer: true,
            ..Default::default()
        };
        out.extend(p.write(dir, stem)?);
    }
    Ok(())
}

/// `timings.csv` (every run's time per method), `timings_summary.csv` (the mean per method and
/// bidder count) and the `timings_optimality` plot: wall-clock, not reproducible. Runs whose
/// timing is missing are left out.
fn timings_outputs(
    records: &[OptimalityRecord],
    timings: &[Option<OptimalityTiming>],
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let mut csv = Vec::new();
    let mut cells: BTreeMap<(String, usize), Vec<f64>> = BTreeMap::new();
    for (i, (rec, t)) in records.iter().zip(timings).enumerate() {
        let Some(t) = t else { continue };
        for (m, us) in rec.methods.iter().zip(&t.time_us) {
            csv.push(TimingRow {
                run: i,
                bidders: rec.bidders,
                method: m.method.clone(),
                time_us: *us,
            });
            cells
                .entry((m.method.clone(), rec.bidders))
                .or_default()
                .push(*us);
        }
    }
    let sum: Vec<TimingSummaryRow> = cells
        .iter()
        .map(|((m, n), v)| {
            let s = summary(v);
            TimingSummaryRow {
                method: m.clone(),
                bidders: *n,
                instances: s.n,
                mean_time_us: s.mean,
            }
        })
        .collect();
    let mut out = vec![
        write_csv(dir, "timings.csv", &csv)?,
        write_csv(dir, "timings_summary.csv", &sum)?,
    ];
    let series: Vec<Series> = METHODS
        .iter()
        .enumerate()
        .map(|(i, m)| Series {
            name: m.name().into(),
            markers: true,
            color: Some(i),
            points: cells
                .iter()
                .filter(|((mm, _), _)| mm == m.name())
                .map(|((_, n), v)| (*n as f64, summary(v).mean.max(1e-3).log10()))
                .collect(),
            ..Default::default()
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    if !series.is_empty() {
        let p = LinePlot {
            x_label: "bidders".into(),
            y_label: "log10 run time, µs".into(),
            series,
            x_integer: true,
            ..Default::default()
        };
        out.extend(p.write(dir, "timings_optimality")?);
    }
    Ok(out)
}
