//! The checker and the clock: a `[[target]]` whose `time_s`, or a `[target_generator]` whose
//! window, is at or after `mission.duration_s` never appears in a mission (it ends first), so
//! each is a warning located at the key that sets the time, naming `mission.duration_s`.
//!
//! A run given `--until` ends elsewhere; these warnings are about the scenario's own
//! `mission.duration_s`. Reads only the parsed file; never the mission.

use super::file::{ScenarioFile, TargetGenerator};
use super::problems::{num, Problems};
use super::FieldPath;

/// `mission.duration_s` when it is valid (its own check reports it otherwise): where a mission
/// ends.
fn end_s(f: &ScenarioFile) -> Option<f64> {
    let d = f.mission.duration_s;
    (d.is_finite() && d > 0.0).then_some(d)
}

/// Every target of `f` that appears at or after `mission.duration_s`: each `[[target]]`, then
/// the generator's (whose first id is `first_generated`).
pub(super) fn check(p: &mut Problems, f: &ScenarioFile, first_generated: Option<u64>) {
    let Some(d) = end_s(f) else {
        return;
    };
    for (n, t) in f.target.iter().enumerate() {
        if t.time_s.is_finite() && t.time_s >= d {
            p.warn(
                FieldPath::key("target").i(n).k("time_s"),
                format!(
                    "target {} appears at {} s, at or after mission.duration_s = {} s: it will \
                     never appear in a mission; raise mission.duration_s above {} s",
                    t.id,
                    num(t.time_s),
                    num(d),
                    num(t.time_s)
                ),
            );
        }
    }
    if let (Some(g), Some(first)) = (&f.target_generator, first_generated) {
        generated(p, g, first, d);
    }
}

/// The generator's targets at or after `d` ([`TargetGenerator::time_s`], as `build` makes
/// them). All of them is a warning at `start_s`; its last ones, at `interval_s`.
fn generated(p: &mut Problems, g: &TargetGenerator, first: u64, d: f64) {
    let valid = |x: f64| x.is_finite() && x >= 0.0;
    if g.count == 0 || !valid(g.start_s) || !valid(g.interval_s) {
        return;
    }
    let gp = FieldPath::key("target_generator");
    let at = |n: u32| g.time_s(n);
    let last = at(g.count - 1);
    if at(0) >= d {
        p.warn(
            gp.k("start_s"),
            format!(
                "the generator's {} targets appear from {} s, at or after mission.duration_s = \
                 {} s: none will appear in a mission; {} or lower start_s",
                g.count,
                num(at(0)),
                num(d),
                raise_above(last)
            ),
        );
        return;
    }
    if last < d {
        return;
    }
    // The first at or after `d`: from the quotient (a count is compared, never expanded: the
    // limits are checked after this), then stepped to the formula's own rounding.
    let mut lost = ((d - g.start_s) / g.interval_s)
        .ceil()
        .min(f64::from(g.count)) as u32;
    while lost > 0 && at(lost - 1) >= d {
        lost -= 1;
    }
    while lost < g.count && at(lost) < d {
        lost += 1;
    }
    let (a, b) = (first + u64::from(lost), first + u64::from(g.count) - 1);
    let ids = if a == b {
        format!("target {a}")
    } else {
        format!("targets {a} to {b}")
    };
    p.warn(
        gp.k("interval_s"),
        format!(
            "the generator's last {} of {} targets ({ids}) appear from {} s, at or after \
             mission.duration_s = {} s: they will never appear in a mission; {}, or lower \
             interval_s or count",
            g.count - lost,
            g.count,
            num(at(lost)),
            num(d),
            raise_above(last)
        ),
    );
}

/// "raise mission.duration_s above LAST s", or, where the last time overflowed the float range,
/// that no duration reaches it (never "above inf s", issue 44).
fn raise_above(last: f64) -> String {
    if last.is_finite() {
        format!("raise mission.duration_s above {} s", num(last))
    } else {
        "no mission.duration_s reaches the last (its time is past the largest number)".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::file::{ResourceVector, TargetSpec};

    fn file() -> ScenarioFile {
        let mut f = ScenarioFile::new("clock", 1);
        f.mission.duration_s = 600.0;
        f
    }

    fn messages(f: &ScenarioFile, first: Option<u64>) -> Vec<(String, String)> {
        let mut p = Problems::default();
        check(&mut p, f, first);
        assert!(p.errors.is_empty());
        p.warnings
            .into_iter()
            .map(|w| (w.path.to_string(), w.message))
            .collect()
    }

    #[test]
    fn a_target_at_or_after_the_duration_is_a_warning_at_its_time() {
        let mut f = file();
        for (id, t) in [(1, 599.9), (2, 600.0), (3, 700.0)] {
            let mut spec = TargetSpec::new(id, ResourceVector::fixed(&[1.0]));
            spec.time_s = t;
            f.target.push(spec);
        }
        let w = messages(&f, None);
        assert_eq!(w.len(), 2, "{w:?}");
        assert_eq!(w[0].0, "target[1].time_s");
        assert!(w[0]
            .1
            .starts_with("target 2 appears at 600 s, at or after mission.duration_s = 600 s"));
        assert_eq!(w[1].0, "target[2].time_s");
        assert!(
            w[1].1.contains("raise mission.duration_s above 700 s"),
            "{}",
            w[1].1
        );
    }

    #[test]
    fn a_generator_names_the_targets_the_clock_cuts_off() {
        let mut f = file();
        // Targets at 0, 150, 300, 450, 600, 750: ids 10..=15, the last two lost (600 is "at").
        let mut g = TargetGenerator::new(6, ResourceVector::fixed(&[1.0]));
        g.interval_s = 150.0;
        f.target_generator = Some(g.clone());
        let w = messages(&f, Some(10));
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].0, "target_generator.interval_s");
        assert!(
            w[0].1.starts_with(
                "the generator's last 2 of 6 targets (targets 14 to 15) appear from 600 s"
            ),
            "{}",
            w[0].1
        );
        // Every one at or after the end: at `start_s`.
        g.start_s = 600.0;
        f.target_generator = Some(g.clone());
        let w = messages(&f, Some(10));
        assert_eq!(w[0].0, "target_generator.start_s");
        assert!(w[0]
            .1
            .starts_with("the generator's 6 targets appear from 600 s"));
        // All before it: nothing.
        g.start_s = 0.0;
        g.interval_s = 100.0;
        f.target_generator = Some(g);
        assert!(messages(&f, Some(10)).is_empty());
    }
}
