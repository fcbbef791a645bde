//! "Did you mean …?" for a scenario name that is neither a built-in scenario nor a file
//! (issue 30): the closest built-in name, or `.toml` file beside the one asked for, by edit
//! distance.

use super::EMBEDDED;
use std::path::Path;

/// The hint for `name`, which names no built-in scenario and no readable file: the closest of
/// the built-in names, the `.toml` files beside the path asked for and those under `scenarios/`
/// (and its subfolders) of the working folder, a file matched by its path, its name or its stem
/// (`swarm-1k-city` finds `scenarios/swarm-1k-city.toml`).
pub(super) fn hint(name: &str) -> String {
    // (shown, the strings it is matched by)
    let mut candidates: Vec<(String, Vec<String>)> = EMBEDDED
        .iter()
        .map(|e| (e.name.to_string(), vec![e.name.to_string()]))
        .collect();
    let path = Path::new(name);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut dirs = vec![dir.to_path_buf()];
    let shipped = Path::new("scenarios");
    if shipped.is_dir() && dir != shipped {
        dirs.push(shipped.to_path_buf());
        if let Ok(entries) = std::fs::read_dir(shipped) {
            dirs.extend(entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()));
        }
    }
    for d in &dirs {
        let Ok(entries) = std::fs::read_dir(d) else {
            continue;
        };
        for e in entries.flatten().take(1000) {
            let file = e.file_name().to_string_lossy().into_owned();
            let Some(stem) = file.strip_suffix(".toml") else {
                continue;
            };
            let shown = if d.as_path() == Path::new(".") {
                file.clone()
            } else {
                d.join(&file).display().to_string()
            };
            let keys = vec![shown.clone(), file.clone(), stem.to_string()];
            candidates.push((shown, keys));
        }
    }
    let best = candidates
        .iter()
        .map(|(shown, keys)| {
            let d = keys
                .iter()
                .map(|k| distance(name, k))
                .min()
                .unwrap_or(usize::MAX);
            (d, shown)
        })
        .min_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(b.1)));
    let built_in: Vec<&str> = EMBEDDED.iter().map(|e| e.name).collect();
    match best {
        Some((d, c)) if d <= (name.chars().count() / 3).max(2) => format!(
            "did you mean `{c}`? (built in: {}; `covey scenario list`)",
            built_in.join(", ")
        ),
        _ => format!(
            "a scenario is a file or a built-in name: {} (`covey scenario list`)",
            built_in.join(", ")
        ),
    }
}

/// Levenshtein distance over characters.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let here = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(here + 1);
            prev = here;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closest_name_is_suggested() {
        assert_eq!(distance("papr", "paper"), 1);
        assert_eq!(distance("", "abc"), 3);
        assert!(
            hint("papr").contains("did you mean `paper`?"),
            "{}",
            hint("papr")
        );
        assert!(hint("demo:trsut").contains("did you mean `demo:trust`?"));
        // Every built-in name is found from a near miss.
        for e in EMBEDDED {
            let mut typo: Vec<char> = e.name.chars().collect();
            let last = typo.len() - 1;
            typo[last] = if typo[last] == 'x' { 'y' } else { 'x' };
            let typo: String = typo.into_iter().collect();
            let want = format!("did you mean `{}`?", e.name);
            assert!(hint(&typo).contains(&want), "{typo}: {}", hint(&typo));
        }
        assert!(hint("zzzzzzzzzzzz").starts_with("a scenario is a file"));
        // A shipped file by its stem, from the repository root (cargo's working folder here).
        let h = hint("swarm-1k-city");
        assert!(
            h.contains("did you mean `scenarios/swarm-1k-city.toml`?"),
            "{h}"
        );
        let h = hint("trust.toml");
        assert!(
            h.contains("did you mean `scenarios/demos/trust.toml`?"),
            "{h}"
        );
    }
}
