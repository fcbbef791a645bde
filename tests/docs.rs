//! The documentation a user reads: the README stays short and starts with first steps, every
//! relative link of the README and `docs/` leads to a file, and `docs/model.md` (the
//! specification the code follows) holds every section the code and the documents cite, and is
//! the team's `MODEL.md` word for word where that file is beside the repository.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The README and every Markdown file of `docs/`.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).expect("docs/") {
        let p = e.expect("an entry of docs/").path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    files.sort();
    files
}

#[test]
fn the_readme_is_short_and_starts_with_first_steps() {
    let text = read(&root().join("README.md"));
    let words = text.split_whitespace().count();
    assert!(
        words < 4000,
        "README.md has {words} words; move detail to docs/"
    );
    let at = text
        .lines()
        .position(|l| l.trim() == "## First steps")
        .expect("README.md has a `## First steps` heading");
    assert!(at < 60, "`## First steps` is on line {}", at + 1);
    for command in ["cargo run --release", "bash scripts/test.sh"] {
        assert!(text.contains(command), "README.md lost `{command}`");
    }
}

/// The targets of the Markdown links `[text](target)` of `text` that are relative paths.
fn relative_links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("](") {
        let rest = &text[i + 2..];
        let Some(end) = rest.find(')') else { continue };
        let target = rest[..end].split('#').next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            out.push(target.to_string());
        }
    }
    out
}

#[test]
fn every_relative_link_leads_to_a_file() {
    let mut broken = Vec::new();
    for doc in documents() {
        let dir = doc.parent().expect("a document's folder");
        for target in relative_links(&read(&doc)) {
            if !dir.join(&target).exists() {
                broken.push(format!("{}: {target}", doc.display()));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to nothing:\n{}",
        broken.join("\n")
    );
    assert_eq!(
        relative_links("[a](b.md) [c](https://x.org) [d](e.png#top) [f](#g)"),
        ["b.md", "e.png"]
    );
}

/// The sections (`7b`, `10`) that `text` cites as `MODEL.md §…`.
fn cited_sections(text: &str) -> Vec<String> {
    text.match_indices("MODEL.md §")
        .map(|(i, m)| {
            text[i + m.len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect::<String>()
        })
        .filter(|s| s.starts_with(|c: char| c.is_ascii_digit()))
        .collect()
}

/// The Rust sources under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("a source folder") {
        let p = e.expect("an entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_model_holds_every_section_cited_and_is_the_teams() {
    let model = read(&root().join("docs/model.md"));
    // Headings `## 7. Cooperation …` and `### 7b. Trust …`: their numbers.
    let sections: Vec<String> = model
        .lines()
        .filter(|l| l.starts_with("## ") || l.starts_with("### "))
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|n| n.trim_end_matches('.').to_string())
        .collect();
    let mut files = documents();
    rust_files(&root().join("src"), &mut files);
    let mut missing = Vec::new();
    for f in &files {
        for s in cited_sections(&read(f)) {
            if !sections.contains(&s) {
                missing.push(format!("{}: MODEL.md §{s}", f.display()));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "cited sections docs/model.md does not have:\n{}",
        missing.join("\n")
    );
    assert_eq!(
        cited_sections("see MODEL.md §7b, MODEL.md §10."),
        ["7b", "10"]
    );
    // Beside the repository, the team's copy is the source: docs/model.md must be it.
    let team = root().join("../shared/MODEL.md");
    match std::fs::read_to_string(&team) {
        Ok(t) => {
            assert!(
                t == model,
                "docs/model.md differs from {}: copy it over (cp ../shared/MODEL.md docs/model.md)",
                team.display()
            );
            println!("docs/model.md is {} word for word", team.display());
        }
        Err(_) => println!(
            "no {} beside this checkout: checked the cited sections only",
            team.display()
        ),
    }
}

/// The README's own scenario (`## First steps`, step 6) parses without a warning and, flown,
/// completes both its targets, as the README says.
#[test]
fn the_readmes_first_scenario_completes_both_targets() {
    let text = read(&root().join("README.md"));
    let start = text
        .find("```toml\n")
        .expect("a TOML example in the README")
        + "```toml\n".len();
    let end = start + text[start..].find("```").expect("the example ends");
    let toml: String = text[start..end]
        .lines()
        .map(|l| format!("{}\n", l.trim_start()))
        .collect();
    let s =
        covey::scenario::parse(&toml, "README.md's mine.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    let mut m = covey::mission::Mission::new(
        &s,
        covey::mission::RunOptions::default(),
        covey::mission::EventLog::discard(),
    );
    m.run(None, |_| {}).expect("the mission runs");
    let summary = m.summary();
    assert_eq!(
        (summary.completed, summary.failed),
        (2, 0),
        "{}",
        summary.text()
    );
}

/// The system packages have one home: `scripts/system-deps.sh` is the only script that runs
/// `apt-get install`, every test script that needs packages goes through it, and it refuses an
/// unknown group by name (exit 2) while the groups this machine has pass (exit 0).
#[test]
fn the_system_packages_have_one_home() {
    let scripts = root().join("scripts");
    for entry in std::fs::read_dir(&scripts).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|x| x == "sh") && !p.ends_with("system-deps.sh") {
            let text = read(&p);
            assert!(
                !text.contains("apt-get install -y -qq"),
                "{} installs packages itself; put them in scripts/system-deps.sh",
                p.display()
            );
        }
    }
    for (script, call) in [
        ("test.sh", "scripts/system-deps.sh \"${groups[@]}\""),
        ("test-python.sh", "scripts/system-deps.sh python"),
        ("test-slurm.sh", "scripts/system-deps.sh slurm"),
    ] {
        assert!(
            read(&scripts.join(script)).contains(call),
            "scripts/{script} does not call `{call}`"
        );
    }
    let run = |args: &[&str]| {
        std::process::Command::new("bash")
            .arg(scripts.join("system-deps.sh"))
            .args(args)
            .output()
            .expect("bash runs scripts/system-deps.sh")
    };
    let bad = run(&["bogus"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown group `bogus`"));
    // The build group is what this test was compiled with (cmake, libclang, g++: HiGHS).
    let build = run(&["build"]);
    assert!(
        build.status.success(),
        "{}",
        String::from_utf8_lossy(&build.stderr)
    );
}

/// Issue 49: docs/commands.md's `covey scenario list` entry names every built-in scenario.
#[test]
fn the_commands_scenario_list_entry_names_every_built_in_scenario() {
    let text = read(&root().join("docs/commands.md"));
    let line = text
        .lines()
        .find(|l| l.starts_with("| `covey scenario list` |"))
        .expect("docs/commands.md has a `covey scenario list` row");
    for e in covey::scenario::EMBEDDED {
        assert!(
            line.contains(&format!("`{}`", e.name)),
            "{} is not in: {line}",
            e.name
        );
    }
}
