//! Statistics for the studies: mean, spread and the 95 % confidence interval of a sample
//! (Student's t quantile from `statrs`, any degrees of freedom), an exact Poisson interval for
//! counts (Garwood, from `statrs`' χ² distribution) and a least-squares line with the standard
//! error of its slope and R². No I/O; nothing above `std` and `statrs`.
//!
//! A sample whose replicates are all equal has a zero-width t interval: that is not a claim of
//! certainty, so [`Summary::all_equal`] says it, and the studies write that flag beside the
//! interval (a count's Poisson interval is never zero-width).

use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

/// Mean, sample standard deviation, 95 % confidence half-width, min and max of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Mean (0 for an empty sample).
    pub mean: f64,
    /// Sample standard deviation (0 below two points).
    pub sd: f64,
    /// Half-width of the 95 % confidence interval of the mean, Student's t with `n − 1` degrees
    /// of freedom (0 below two points, and 0 when [`Summary::all_equal`]).
    pub ci95: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Every value is the same (and there are at least two): `ci95` is 0 because the replicates
    /// do not vary, not because the mean is known exactly.
    pub all_equal: bool,
}

/// Student's t quantile 0.975 for `df` degrees of freedom (`df ≥ 1`; 0 for `df = 0`, where no
/// interval exists). E.g. df 1 → 12.706, df 30 → 2.042, df 31 → 2.040, df 1000 → 1.962.
pub fn t975(df: usize) -> f64 {
    if df == 0 {
        return 0.0;
    }
    // df ≥ 1 is a valid Student's t: `new` cannot fail.
    StudentsT::new(0.0, 1.0, df as f64).map_or(f64::NAN, |t| t.inverse_cdf(0.975))
}

/// The [`Summary`] of `xs`.
pub fn summary(xs: &[f64]) -> Summary {
    let n = xs.len();
    if n == 0 {
        return Summary {
            n,
            mean: 0.0,
            sd: 0.0,
            ci95: 0.0,
            min: 0.0,
            max: 0.0,
            all_equal: false,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        0.0
    };
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Summary {
        n,
        mean,
        sd,
        ci95: t975(n - 1) * sd / (n as f64).sqrt(),
        min,
        max,
        all_equal: n > 1 && min == max,
    }
}

/// A 95 % interval `[low, high]` around an estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The estimate (for counts: events per unit).
    pub estimate: f64,
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

/// Whether points with 95 % intervals, `(mean, half-width)` each, are too wide to tell apart:
/// `Some((mean half-width, spread of the means))` when the mean half-width is at least half the
/// spread of the means (two points are told apart when their means differ by more than both
/// half-widths); `None` when they are told apart or there are fewer than two.
pub fn unresolved(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    if points.len() < 2 {
        return None;
    }
    let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let half = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let spread = hi - lo;
    (2.0 * half > spread).then_some((half, spread))
}

/// The seeds that bring a 95 % half-width `half`, measured with `seeds`, down to `effect`
/// (half-widths shrink as 1/√n); `None` for an effect of 0 or more than 100 000 seeds.
pub fn seeds_to_resolve(seeds: usize, half: f64, effect: f64) -> Option<usize> {
    if !(effect > 0.0) || !half.is_finite() {
        return None;
    }
    let need = (seeds as f64 * (half / effect).powi(2)).ceil();
    (need <= 100_000.0).then_some(need as usize)
}

/// The exact (Garwood) 95 % interval of a Poisson rate from `events` counted over `units`
/// exposures (e.g. collisions over tasks): `[χ²(0.025; 2k)/2, χ²(0.975; 2k + 2)/2] / units`, with
/// the lower end 0 for `k = 0`. `None` when `units` is 0. Never zero-width: 0 events over 5
/// tasks gives `[0, 0.738]` per task.
pub fn poisson_rate_ci95(events: u64, units: usize) -> Option<Interval> {
    if units == 0 {
        return None;
    }
    let k = events as f64;
    let u = units as f64;
    let low = if events == 0 {
        0.0
    } else {
        chi2_quantile(0.025, 2.0 * k) / 2.0
    };
    let high = chi2_quantile(0.975, 2.0 * k + 2.0) / 2.0;
    Some(Interval {
        estimate: k / u,
        low: low / u,
        high: high / u,
    })
}

/// The Wilson score 95 % interval of a proportion, `successes` of `trials`:
/// `(p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)`, z = 1.959964. Inside [0, 1] by
/// construction (never clipped), never zero-width; `None` with no trial.
pub fn wilson_ci95(successes: u64, trials: u64) -> Option<Interval> {
    if trials == 0 {
        return None;
    }
    let z = 1.959_963_984_540_054_f64;
    let n = trials as f64;
    let p = (successes.min(trials) as f64) / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    Some(Interval {
        estimate: p,
        low: (centre - half).max(0.0),
        high: (centre + half).min(1.0),
    })
}

/// The `p` quantile of χ² with `df > 0` degrees of freedom, by bisection on `statrs`' CDF to
/// full precision (its own `inverse_cdf` stops after a few steps).
fn chi2_quantile(p: f64, df: f64) -> f64 {
    let Ok(d) = ChiSquared::new(df) else {
        return f64::NAN;
    };
    let (mut lo, mut hi) = (0.0_f64, df.max(1.0));
    while d.cdf(hi) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if d.cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A least-squares line `y = intercept + slope · x` with the standard error of its slope and R².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineFit {
    /// Points fitted.
    pub n: usize,
    /// Intercept.
    pub intercept: f64,
    /// Slope.
    pub slope: f64,
    /// Standard error of the slope, `√(SSE / (n − 2) / Sxx)` (`None` with two points: no
    /// residual degrees of freedom).
    pub slope_se: Option<f64>,
    /// Coefficient of determination `1 − SSE / SST` (1 when every y is equal and fitted exactly).
    pub r2: f64,
}

/// The least-squares [`LineFit`] of `points`; `None` with fewer than two distinct x.
pub fn fit_line(points: &[(f64, f64)]) -> Option<LineFit> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let sse: f64 = points
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let sst: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    Some(LineFit {
        n,
        intercept,
        slope,
        slope_se: (n > 2).then(|| (sse / (nf - 2.0) / sxx).sqrt()),
        r2: if sst > 0.0 { 1.0 - sse / sst } else { 1.0 },
    })
}

/// A fitted growth law `E[events per unit] = c · n^b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    /// `c`, events per unit at `n = 1`.
    pub c: f64,
    /// `b`, the exponent.
    pub b: f64,
    /// `b`'s Wald 95 % interval, where there are at least three sizes.
    pub b_ci95: Option<(f64, f64)>,
}

/// The Poisson regression with a log link of counts on `ln n`: `points` are `(n, units,
/// events)`, the events of `units` independent units at size `n` (each unit's count Poisson with
/// mean `c · n^b`), pooled per size, which is sufficient. Maximum likelihood by Newton's method
/// on `(ln c, b)`, so sizes with no event are fine. `None` with fewer than two sizes, no event
/// at all, or no finite maximum (every event at one extreme size); `b`'s interval needs three
/// sizes. Written here because no maintained crate of this stack fits a GLM with two parameters.
pub fn poisson_power_law(points: &[(f64, usize, u64)]) -> Option<PowerLaw> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.1 > 0 && p.0 > 0.0)
        .map(|&(n, units, events)| (n.ln(), units as f64, events as f64))
        .collect();
    let mut sizes: Vec<f64> = pts.iter().map(|p| p.0).collect();
    sizes.sort_by(f64::total_cmp);
    sizes.dedup();
    let (units, events): (f64, f64) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.1, a.1 + p.2));
    if sizes.len() < 2 || events == 0.0 {
        return None;
    }
    let (mut a, mut b) = ((events / units).ln(), 0.0);
    for _ in 0..200 {
        let (mut ua, mut ub, mut iaa, mut iab, mut ibb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(x, t, y) in &pts {
            let mu = t * (a + b * x).exp();
            ua += y - mu;
            ub += x * (y - mu);
            iaa += mu;
            iab += mu * x;
            ibb += mu * x * x;
        }
        let det = iaa * ibb - iab * iab;
        if !(det.is_finite() && det > 0.0) {
            return None;
        }
        let (da, db) = ((ibb * ua - iab * ub) / det, (iaa * ub - iab * ua) / det);
        // A step that would leave the range any real count supports: no finite maximum.
        if !(da.is_finite() && db.is_finite()) || b.abs() > 50.0 {
            return None;
        }
        a += da;
        b += db;
        if da.abs().max(db.abs()) < 1e-12 {
            let se_b = (iaa / det).sqrt();
            let b_ci95 = (sizes.len() >= 3).then(|| (b - 1.959964 * se_b, b + 1.959964 * se_b));
            return Some(PowerLaw {
                c: a.exp(),
                b,
                b_ci95,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: 8 of 10 is p̂ = 0.8, z²/n = 0.384146, centre 0.992073 / 1.384146 = 0.716740,
    /// half 1.959964 · √(0.016 + 0.0096036) / 1.384146 = 0.226585: [0.4902, 0.9433]. 10 of 10
    /// stays below 1 at the top and 0 of 10 above 0 at the bottom only by its width.
    #[test]
    fn the_wilson_interval_by_hand() {
        let w = wilson_ci95(8, 10).unwrap();
        assert!(
            (w.low - 0.4902).abs() < 1e-4 && (w.high - 0.9433).abs() < 1e-4,
            "{w:?}"
        );
        let all = wilson_ci95(10, 10).unwrap();
        assert!(
            all.high <= 1.0 && (all.low - 0.7225).abs() < 1e-4,
            "{all:?}"
        );
        let none = wilson_ci95(0, 10).unwrap();
        assert!(
            none.low >= 0.0 && (none.high - 0.2775).abs() < 1e-4,
            "{none:?}"
        );
        assert!(wilson_ci95(0, 0).is_none());
    }

    #[test]
    fn summary_by_hand() {
        // 1, 2, 3: mean 2, sd 1, ci = 4.303 · 1 / √3 = 2.484.
        let s = summary(&[1.0, 2.0, 3.0]);
        assert_eq!(s.mean, 2.0);
        assert!((s.sd - 1.0).abs() < 1e-12);
        assert!((s.ci95 - 2.4843).abs() < 1e-3);
        assert_eq!((s.min, s.max), (1.0, 3.0));
        assert!(!s.all_equal);
    }

    #[test]
    fn t_quantiles_match_the_tables_at_any_df() {
        // Printed tables: 12.706 (1), 2.042 (30), 2.040 (31), 2.021 (40), 1.984 (100);
        // the normal limit is 1.960.
        for (df, t) in [
            (1, 12.706),
            (30, 2.042),
            (31, 2.040),
            (40, 2.021),
            (100, 1.984),
        ] {
            assert!((t975(df) - t).abs() < 5e-4, "df {df}: {}", t975(df));
        }
        assert!(t975(100_000) > 1.959 && t975(100_000) < 1.961);
        assert_eq!(t975(0), 0.0);
    }

    #[test]
    fn equal_replicates_are_flagged() {
        let s = summary(&[2.0, 2.0, 2.0]);
        assert_eq!(s.ci95, 0.0);
        assert!(s.all_equal);
        assert!(
            !summary(&[2.0]).all_equal,
            "one point has no spread to speak of"
        );
    }

    #[test]
    fn garwood_intervals_by_hand() {
        // k = 0 over 1: [0, χ²(0.975; 2)/2] = [0, 3.689].
        let i = poisson_rate_ci95(0, 1).unwrap();
        assert_eq!(i.low, 0.0);
        assert!((i.high - 3.6889).abs() < 1e-4, "{i:?}");
        // k = 10 over 1: [4.795, 18.390] (Garwood 1936 tables).
        let i = poisson_rate_ci95(10, 1).unwrap();
        assert!((i.low - 4.7954).abs() < 1e-3 && (i.high - 18.3904).abs() < 1e-3);
        // Per unit: 10 over 5 tasks is the same interval divided by 5.
        let j = poisson_rate_ci95(10, 5).unwrap();
        assert!((j.estimate - 2.0).abs() < 1e-12 && (j.high * 5.0 - i.high).abs() < 1e-9);
        // 0 events over 5 tasks: not zero-width.
        assert!(poisson_rate_ci95(0, 5).unwrap().high > 0.7);
        assert!(poisson_rate_ci95(3, 0).is_none());
    }

    #[test]
    fn line_through_points() {
        let f = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).unwrap();
        assert!((f.intercept - 1.0).abs() < 1e-12 && (f.slope - 2.0).abs() < 1e-12);
        assert!((f.r2 - 1.0).abs() < 1e-12 && f.slope_se.unwrap() < 1e-12);
        assert!(fit_line(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
        assert_eq!(fit_line(&[(0.0, 0.0), (1.0, 1.0)]).unwrap().slope_se, None);
    }

    #[test]
    fn slope_error_and_r2_by_hand() {
        // (0,0), (1,2), (2,1), (3,3): mx 1.5, my 1.5, Sxx 5, Sxy 4, slope 0.8, intercept 0.3;
        // residuals −0.3, 0.9, −0.9, 0.3: SSE 1.8; SST 5; R² = 0.64;
        // se = √(1.8 / 2 / 5) = 0.42426.
        let f = fit_line(&[(0.0, 0.0), (1.0, 2.0), (2.0, 1.0), (3.0, 3.0)]).unwrap();
        assert!((f.slope - 0.8).abs() < 1e-12 && (f.intercept - 0.3).abs() < 1e-12);
        assert!((f.r2 - 0.64).abs() < 1e-12);
        assert!((f.slope_se.unwrap() - 0.42426).abs() < 1e-4);
    }

    #[test]
    fn a_power_law_is_recovered_from_exact_means_and_fails_without_events() {
        // Means exactly 0.1 · n², 100 units per size: the maximum is the truth.
        let pts: Vec<(f64, usize, u64)> = [2.0f64, 4.0, 8.0]
            .iter()
            .map(|&n| (n, 100, (10.0 * n * n).round() as u64))
            .collect();
        let f = poisson_power_law(&pts).unwrap();
        assert!(
            (f.b - 2.0).abs() < 1e-9 && (f.c - 0.1).abs() < 1e-9,
            "{f:?}"
        );
        let (lo, hi) = f.b_ci95.unwrap();
        assert!(lo < 2.0 && 2.0 < hi && hi - lo < 0.5, "{lo} {hi}");
        // Zero counts at a size are fine; two sizes give b without an interval.
        let f = poisson_power_law(&[(2.0, 10, 0), (4.0, 10, 3), (6.0, 10, 9)]).unwrap();
        assert!(f.b > 0.0 && f.b_ci95.is_some());
        assert!(poisson_power_law(&[(2.0, 10, 1), (4.0, 10, 4)])
            .unwrap()
            .b_ci95
            .is_none());
        assert_eq!(poisson_power_law(&[(2.0, 10, 0), (4.0, 10, 0)]), None);
        assert_eq!(poisson_power_law(&[(2.0, 10, 3)]), None);
        // Every event at the largest size: b runs off to infinity, no fit.
        assert_eq!(
            poisson_power_law(&[(2.0, 10, 0), (4.0, 10, 0), (8.0, 10, 5)]),
            None
        );
    }
}
