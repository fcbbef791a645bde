//! The report's warning when the trust arms' completion intervals are too wide to tell the arms
//! apart (the rule of [`crate::study::stats::unresolved`], shared with the sweep).

use crate::study::stats::{seeds_to_resolve, unresolved, Summary};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// At most this many unresolved comparisons are listed; the rest are counted.
const LISTED: usize = 6;

/// One comparison of the arms: a point of the study but its trust arm (the fleet's, q's, m's,
/// the refuel setting's and the fraction's indices: the order the tables list them in).
pub(super) type Comparison = [usize; 5];

/// The warning paragraph, or an empty string when every comparison's arms are told apart.
/// `arms`: each point's comparison, how the warning names it, and its completion summary over
/// the replicates.
pub(super) fn wide_intervals(
    seeds: usize,
    arms: impl IntoIterator<Item = (Comparison, String, Summary)>,
) -> String {
    let mut groups: BTreeMap<Comparison, (String, Vec<(f64, f64)>)> = BTreeMap::new();
    for (at, name, s) in arms {
        if s.n > 1 {
            let g = groups.entry(at).or_insert_with(|| (name, Vec::new()));
            g.1.push((s.mean, s.ci95));
        }
    }
    let wide: Vec<(&str, f64, f64)> = groups
        .values()
        .filter_map(|(name, pts)| {
            unresolved(pts).map(|(half, spread)| (name.as_str(), half, spread))
        })
        // Arms with the same mean (a fleet without selfish UAVs plays the same in every arm)
        // tie: there is no difference for more seeds to resolve.
        .filter(|w| w.2 > 0.0)
        .collect();
    if wide.is_empty() {
        return String::new();
    }
    let mut r = format!(
        "**Too few seeds to tell the arms apart.** With {seeds} seeds the arms' completion \
         intervals are wider than the differences between them in {} of {} comparisons (the mean \
         95 % half-width at least half the spread of the arms' means):\n\n",
        wide.len(),
        groups.len()
    );
    for (name, half, spread) in wide.iter().take(LISTED) {
        let more = match seeds_to_resolve(seeds, 2.0 * half, *spread) {
            Some(n) => format!("about {n} seeds would tell them apart (`--seeds {n}`)"),
            None => "the arms do not differ enough for any number of seeds".to_string(),
        };
        let _ = writeln!(
            r,
            "- {name}: ± {half:.3} against a spread of {spread:.3}; {more}"
        );
    }
    if wide.len() > LISTED {
        let _ = writeln!(r, "- and {} more", wide.len() - LISTED);
    }
    r.push_str(
        "\nThe replicates are paired (every arm plays the same seeds), so comparing the arms \
         seed by seed in `raw.csv` can do with fewer.\n\n",
    );
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::stats::summary;

    #[test]
    fn arms_told_apart_say_nothing_and_overlapping_arms_are_listed_with_seeds() {
        let apart = [
            ([0, 0, 0, 0, 0], summary(&[0.50, 0.52, 0.51])),
            ([0, 0, 0, 0, 0], summary(&[0.90, 0.91, 0.92])),
        ];
        let named = |v: &[(Comparison, Summary)]| {
            v.iter()
                .map(|(at, s)| (*at, format!("fleet {}", at[4]), *s))
                .collect::<Vec<_>>()
        };
        assert_eq!(wide_intervals(3, named(&apart)), "");
        let close = [
            ([0, 0, 0, 0, 1], summary(&[0.40, 0.70, 0.55])),
            ([0, 0, 0, 0, 1], summary(&[0.45, 0.75, 0.60])),
        ];
        let all: Vec<_> = apart.iter().chain(close.iter()).copied().collect();
        let w = wide_intervals(3, named(&all));
        assert!(w.contains("in 1 of 2 comparisons"), "{w}");
        assert!(w.contains("- fleet 1: ±"), "{w}");
        assert!(!w.contains("fleet 0"), "{w}");
        assert!(w.contains("`--seeds "), "{w}");
        // Arms that tie (a fleet without selfish UAVs) have nothing for seeds to resolve.
        let tie = [
            ([0, 0, 0, 0, 2], summary(&[0.40, 0.70, 0.55])),
            ([0, 0, 0, 0, 2], summary(&[0.40, 0.70, 0.55])),
        ];
        assert_eq!(wide_intervals(3, named(&tie)), "");
        // A single replicate has no interval: nothing to compare.
        let one = [([0; 5], summary(&[0.4])), ([0; 5], summary(&[0.6]))];
        assert_eq!(wide_intervals(1, named(&one)), "");
    }
}
