//! Parsers of flag values that clap calls (`value_parser = …`): each turns the text into a
//! typed value and checks it against the limit its library owner defines, so a value out of
//! range is a usage error (exit 2) naming the flag before anything is written (issues 28, 44).

use std::path::PathBuf;

/// A count of operation rounds within `scenario::limits::MAX_ROUNDS` (issue 44).
pub(crate) fn rounds_count(s: &str) -> Result<u32, String> {
    covey::scenario::limits::check_rounds(whole(s, "rounds")?).map_err(|e| e.to_string())
}

/// A whole number, the parse error saying what was expected.
fn whole<T: std::str::FromStr>(s: &str, what: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    s.trim()
        .parse()
        .map_err(|e| format!("expected a whole number of {what}, got {s:?} ({e})"))
}

/// A number, finite and > 0 (the study checks its upper bound against the rest of its
/// settings before anything is written).
pub(crate) fn positive_number(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|e| format!("expected a number, got {s:?} ({e})"))?;
    if !(x.is_finite() && x > 0.0) {
        return Err(format!("expected a finite number > 0, got {s}"));
    }
    Ok(x)
}

/// Seconds, finite and > 0, their physics steps within `scenario::limits::MAX_PHYSICS_STEPS`
/// at the default `physics.dt_s` (issue 44, case 10).
pub(crate) fn positive_seconds(s: &str) -> Result<f64, String> {
    let x = positive_number(s)?;
    covey::scenario::limits::check_until(x, covey::physics::PhysicsSettings::default().dt_s)
        .map_err(|e| e.to_string())?;
    Ok(x)
}

/// A fleet size of `study scale` within `scenario::limits::MAX_UAVS` (issue 44, case 5).
pub(crate) fn fleet_size(s: &str) -> Result<usize, String> {
    covey::study::scale::check_fleet_size(whole(s, "UAVs")?).map_err(|e| e.to_string())
}

/// A coalition size of `study collisions` within `study::collisions::MAX_RING_SIZE`.
pub(crate) fn ring_size(s: &str) -> Result<usize, String> {
    covey::study::collisions::check_size(whole(s, "members")?).map_err(|e| e.to_string())
}

/// A bidder count of `study optimality` within `study::optimality::MAX_BIDDERS`.
pub(crate) fn bidder_count(s: &str) -> Result<usize, String> {
    covey::study::optimality::check_bidders(whole(s, "bidders")?).map_err(|e| e.to_string())
}

/// A node budget of `study baselines` within `study::baselines::MAX_BOUND_NODES`.
pub(crate) fn bound_nodes(s: &str) -> Result<u64, String> {
    covey::study::baselines::check_bound_nodes(whole(s, "nodes")?).map_err(|e| e.to_string())
}

/// A picture path (`render --out`): it ends in `.png`, so that a typo such as `--out mine.toml`
/// is refused, not written as a PNG over whatever has that name (issue 44, case 7).
pub(crate) fn png_path(s: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(s);
    let png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        return Err(format!(
            "expected a PNG file name ending in .png, got {s:?}"
        ));
    }
    Ok(path)
}

/// `--out` / `--out-dir`: an output folder. Never the working directory, a parent of it or `/`:
/// an output folder is replaced whole, which would take everything below it (issue 28).
pub(crate) fn out_folder(s: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(s);
    let cwd = std::env::current_dir().and_then(std::fs::canonicalize);
    if let (Ok(target), Ok(cwd)) = (std::fs::canonicalize(&path), cwd) {
        if cwd.starts_with(&target) {
            let what = if target == cwd {
                "the working directory".to_string()
            } else {
                format!("a parent of the working directory ({})", cwd.display())
            };
            return Err(format!(
                "{} is {what}; an output folder is replaced whole, so name a folder of its own \
                 (for example {})",
                target.display(),
                target.join("out").display()
            ));
        }
    }
    Ok(path)
}
