//! The one-way rule of `src/lib.rs`: each top-level module of the library imports only modules
//! of lower layers. The layer table is read from lib.rs's own doc comment (the lines
//! `//! | N | module, module | ... |`), so the documented layers and the checked ones cannot drift
//! apart; every `crate::x` path in a module's files (in `use` lines and inline) must name a
//! module of a lower layer than its own. Also guards the house's size rules: no source file over
//! 700 lines.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// `module → layer` from the table in lib.rs's doc comment.
fn layers() -> BTreeMap<String, u32> {
    let lib = std::fs::read_to_string(src().join("lib.rs")).expect("reading src/lib.rs");
    let mut out = BTreeMap::new();
    for line in lib.lines().filter_map(|l| l.strip_prefix("//! |")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let Some(Ok(layer)) = cells.first().map(|c| c.parse::<u32>()) else {
            continue;
        };
        for m in cells[1].split(',').map(|m| m.trim().trim_matches('`')) {
            assert!(
                out.insert(m.to_string(), layer).is_none(),
                "lib.rs lists `{m}` in two layers"
            );
        }
    }
    assert!(
        out.len() > 5,
        "no layer table found in src/lib.rs's doc comment"
    );
    out
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("reading a source folder") {
        let p = e.expect("a folder entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The library module a file under `src/` belongs to (`None` for lib.rs and the binary).
fn module_of(file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src()).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    match first.as_str() {
        "lib.rs" | "bin" | "main.rs" => None,
        f => Some(f.trim_end_matches(".rs").to_string()),
    }
}

/// The modules a file names through `crate::`, with the line numbers.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(k) = rest.find("crate::") {
            let after = &rest[k + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push((n + 1, name));
            }
            rest = after;
        }
    }
    out
}

#[test]
fn modules_import_only_lower_layers() {
    let layers = layers();
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files.sort();
    let mut wrong = Vec::new();
    for f in &files {
        let Some(module) = module_of(f) else { continue };
        let Some(&own) = layers.get(&module) else {
            wrong.push(format!(
                "{}: module `{module}` is not in lib.rs's layer table",
                f.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(f).expect("reading a source file");
        for (line, used) in crate_paths(&text) {
            if used == module {
                continue;
            }
            match layers.get(&used) {
                Some(&l) if l < own => {}
                Some(&l) => wrong.push(format!(
                    "{}:{line}: `{module}` (layer {own}) imports `{used}` (layer {l})",
                    f.display()
                )),
                None => wrong.push(format!(
                    "{}:{line}: `crate::{used}` is not in lib.rs's layer table",
                    f.display()
                )),
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers of src/lib.rs:\n{}",
        wrong.join("\n")
    );
}

/// The code of `line`: string and character literals emptied and a `//` comment cut, so that
/// the braces left are the code's. `in_string` carries a string literal on to the next line.
fn code_of(line: &str, in_string: &mut bool) -> String {
    let chars: Vec<char> = line.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if *in_string {
            match c {
                '\\' => i += 1,
                '"' => *in_string = false,
                _ => {}
            }
        } else if c == '"' {
            *in_string = true;
        } else if c == '/' && chars.get(i + 1) == Some(&'/') {
            break;
        } else if c == '\'' && chars.get(i + 1) == Some(&'\\') {
            // '\n', '\u{7b}': to the closing quote.
            i += 2;
            while i < chars.len() && chars[i] != '\'' {
                i += 1;
            }
        } else if c == '\'' && chars.get(i + 2) == Some(&'\'') {
            i += 2;
        } else {
            out.push(c);
        }
        i += 1;
    }
    out
}

/// The name of the function a line of code starts, if it starts one.
fn fn_name(code: &str) -> Option<&str> {
    let mut rest = code.trim_start();
    if let Some(r) = rest.strip_prefix("pub") {
        rest = match r.strip_prefix('(') {
            Some(r) => r.split_once(')')?.1,
            None => r,
        }
        .trim_start();
    }
    for q in ["const ", "async ", "unsafe "] {
        rest = rest.strip_prefix(q).unwrap_or(rest);
    }
    let name = rest.strip_prefix("fn ")?;
    let end = name.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
    Some(&name[..end])
}

/// `(line, name, lines)` of every function of `text` longer than `max` lines, from its `fn` line
/// to its closing brace.
fn long_functions(text: &str, max: usize) -> Vec<(usize, String, usize)> {
    let mut in_string = false;
    let code: Vec<String> = text.lines().map(|l| code_of(l, &mut in_string)).collect();
    let mut long = Vec::new();
    for (i, line) in code.iter().enumerate() {
        let Some(name) = fn_name(line) else { continue };
        let (mut depth, mut opened) = (0i64, false);
        for (j, c) in code[i..].iter().enumerate() {
            for ch in c.chars() {
                match ch {
                    '{' => (depth, opened) = (depth + 1, true),
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if !opened && c.trim_end().ends_with(';') {
                break;
            }
            if opened && depth <= 0 {
                if j + 1 > max {
                    long.push((i + 1, name.to_string(), j + 1));
                }
                break;
            }
        }
    }
    long
}

#[test]
fn no_function_is_over_120_lines() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("reading a source file");
        for (line, name, n) in long_functions(&text, 120) {
            long.push(format!("{}:{line}: `{name}` is {n} lines", f.display()));
        }
    }
    assert!(
        long.is_empty(),
        "functions over 120 lines (split them):\n{}",
        long.join("\n")
    );
}

#[test]
fn the_checker_measures_a_function_past_braces_in_strings() {
    let body = "    let s = \"}}{\"; let c = '}';\n".repeat(3);
    let text = format!("pub(crate) fn shown<'a>(x: &'a str) {{\n{body}}}\nfn tail();\n");
    assert_eq!(long_functions(&text, 4), [(1, "shown".to_string(), 5)]);
    assert!(long_functions(&text, 5).is_empty());
    assert_eq!(fn_name("    pub async fn run_all<T>("), Some("run_all"));
    assert_eq!(fn_name("let fnord = 1;"), None);
}

#[test]
fn every_layer_module_exists() {
    for m in layers().keys() {
        let file = src().join(format!("{m}.rs"));
        let dir = src().join(m).join("mod.rs");
        assert!(
            file.exists() || dir.exists(),
            "lib.rs's layer table names `{m}`, which has no src/{m}.rs or src/{m}/mod.rs"
        );
    }
}

#[test]
fn no_source_file_is_over_700_lines() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    rust_files(&src().join("../tests"), &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).ok()?.lines().count();
            (n > 700).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over 700 lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_checker_sees_an_upward_import() {
    // A module of layer 1 naming one of layer 2 must be caught.
    let paths = crate_paths(
        "use crate::game::Problem; // crate::study in a comment\nlet x = crate::model::Uav;",
    );
    assert_eq!(
        paths,
        vec![(1, "game".to_string()), (2, "model".to_string())]
    );
}

/// External crates confined to some layers: (crate, the library modules that may name it). clap
/// is named only in `names`, where closed sets meet the command line, behind the `cli` feature
/// (a build without default features compiles no clap, so an ungated use there fails to build).
const CONFINED: &[(&str, &[&str])] = &[
    ("wgpu", &["render", "window"]),
    ("egui", &["render", "window"]),
    ("egui_wgpu", &["render"]),
    ("winit", &["window"]),
    ("egui_winit", &["window"]),
    ("clap", &["names"]),
];

/// The confined crates a line of code names (`krate::` or `use krate`), comments left out.
fn confined_in(line: &str) -> Vec<&'static str> {
    let code = line.split("//").next().unwrap_or("");
    let word = |i: usize| {
        i == 0 || !code.as_bytes()[i - 1].is_ascii_alphanumeric() && code.as_bytes()[i - 1] != b'_'
    };
    CONFINED
        .iter()
        .map(|(k, _)| *k)
        .filter(|k| {
            let path = format!("{k}::");
            let used = format!("use {k}");
            code.match_indices(&path).any(|(i, _)| word(i)) || code.trim_start().starts_with(&used)
        })
        .collect()
}

#[test]
fn confined_crates_stay_in_their_layers() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut wrong = Vec::new();
    for f in &files {
        let Some(module) = module_of(f) else { continue };
        let text = std::fs::read_to_string(f).expect("reading a source file");
        for (n, line) in text.lines().enumerate() {
            for k in confined_in(line) {
                let allowed = CONFINED.iter().find(|c| c.0 == k).map_or(&[][..], |c| c.1);
                if !allowed.contains(&module.as_str()) {
                    wrong.push(format!("{}:{}: `{module}` names `{k}`", f.display(), n + 1));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "crates outside their layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_checker_sees_a_confined_crate() {
    assert_eq!(confined_in("#[derive(clap::ValueEnum)]"), ["clap"]);
    assert_eq!(confined_in("impl clap::ValueEnum for Method {"), ["clap"]);
    assert_eq!(confined_in("let d = wgpu::Device::new();"), ["wgpu"]);
    assert!(confined_in("// wgpu::Device in a comment").is_empty());
    assert!(confined_in("let my_wgpu::x = 1;").is_empty());
}
