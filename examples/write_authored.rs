//! Writes the authored scenarios (`covey::study::authored`) as TOML files, one per seed, into
//! a folder: what a first-time author's files look like (`cargo run --example write_authored --
//! DIR 1 12`; `… DIR 1 12 large` writes the harder set, `authored_large`).

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "authored".to_string()));
    let first: u64 = args
        .next()
        .map_or(1, |s| s.parse().expect("the first seed"));
    let last: u64 = args
        .next()
        .map_or(first + 11, |s| s.parse().expect("the last seed"));
    let large = match args.next().as_deref() {
        None | Some("small") => false,
        Some("large") => true,
        Some(other) => panic!("the set is small or large, not {other}"),
    };
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for seed in first..=last {
        let f = if large {
            covey::study::authored::authored_large(seed)
        } else {
            covey::study::authored::authored(seed)
        };
        let path = dir.join(format!("{}.toml", f.scenario.name));
        // As an author writes it: no [game], [comms], [physics] or [mission] section (they are
        // all at their defaults in an authored scenario).
        let full = toml::to_string(&f).unwrap_or_else(|e| panic!("{e}"));
        let mut text = String::new();
        let mut skipping = false;
        for line in full.lines() {
            if line.starts_with('[') {
                skipping = ["[game]", "[comms]", "[physics]", "[mission]"].contains(&line);
            }
            if !skipping {
                text.push_str(line);
                text.push('\n');
            }
        }
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!("{}", path.display());
    }
}
