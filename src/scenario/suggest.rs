//! "Did you mean …?" for a scenario name that is neither a built-in scenario nor a file
//! (issue 30): the closest built-in name, or `.toml` file beside the one asked for, by edit
//! distance.

use super::EMBEDDED;
use std::path::Path;

/// The hint for `name`, which names no built-in scenario and no readable file.
pub(super) fn hint(name: &str) -> String {
    let mut candidates: Vec<String> = EMBEDDED.iter().map(|e| e.name.to_string()).collect();
    let path = Path::new(name);
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten().take(1000) {
            let file = e.file_name().to_string_lossy().into_owned();
            if file.ends_with(".toml") {
                let shown = if dir == Path::new(".") {
                    file
                } else {
                    dir.join(file).display().to_string()
                };
                candidates.push(shown);
            }
        }
    }
    let best = candidates
        .iter()
        .map(|c| (distance(name, c), c))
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
        assert!(hint("zzzzzzzzzzzz").starts_with("a scenario is a file"));
    }
}
