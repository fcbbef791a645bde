//! The `covey` command line: parse arguments ([`args`]), call the library through one module per
//! command family, map errors to exit codes (0 success, 2 bad input, 1 anything else). Standard
//! output is written through [`out!`] and [`outln!`], which return the write error instead of
//! panicking: a closed pipe downstream (`covey … | head`) ends the command quietly with 0, as Unix
//! tools do, and a full disk exits 1 saying so.

/// `print!` that returns a [`StdoutError`] instead of panicking when standard output fails.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = std::io::stdout().lock();
        write!(o, $($arg)*)
            .and_then(|_| o.flush())
            .map_err($crate::StdoutError)
    }};
}

/// `println!` that returns a [`StdoutError`] instead of panicking when standard output fails.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let mut o = std::io::stdout().lock();
        writeln!(o, $($arg)*)
            .and_then(|_| o.flush())
            .map_err($crate::StdoutError)
    }};
}

use std::path::Path;

mod args;
#[cfg(feature = "render")]
mod frames;
mod help;
mod interrupt;
mod json;
mod network;
#[cfg(feature = "render")]
mod render;
mod rerun;
mod rounds;
mod run;
mod scenario;
mod study;
mod values;
#[cfg(feature = "render")]
mod video;

use args::{Cli, Command};
use clap::{CommandFactory as _, FromArgMatches as _};
use covey::scenario::Scenario;
use std::process::ExitCode;

/// An error that is the input's fault: exit code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Standard output could not be written: a closed pipe (exit 0, quietly) or anything else, such
/// as a full disk (exit 1).
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "writing to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// Refuses an output (`flag`: a file it writes, or a folder it replaces whole) that is an input
/// file or holds one, before anything runs (issue 44, case 7: `render mine.toml --out mine.toml`
/// replaced the scenario with a PNG). `input` is a path or a built-in scenario name (which no
/// output can overwrite).
pub fn refuse_output_over_input(input: &str, output: &Path, flag: &str) -> anyhow::Result<()> {
    let Ok(input_abs) = std::fs::canonicalize(input) else {
        return Ok(());
    };
    // The output need not exist yet: its folder does, or nothing there can be an input.
    let output_abs = std::fs::canonicalize(output).ok().or_else(|| {
        let parent = match output.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        Some(
            std::fs::canonicalize(parent)
                .ok()?
                .join(output.file_name()?),
        )
    });
    let Some(output_abs) = output_abs else {
        return Ok(());
    };
    if input_abs == output_abs || input_abs.starts_with(&output_abs) {
        let how = if input_abs == output_abs {
            "is"
        } else {
            "is a folder replaced whole that holds"
        };
        return Err(BadInput(format!(
            "{flag} {} {how} the input {input}; write the output somewhere else",
            output.display()
        ))
        .into());
    }
    Ok(())
}

/// Loads scenario `name` (`paper` for the embedded one); a bad scenario is bad input. Its
/// warnings go to standard error, one a line; they never change the exit code.
pub fn load_scenario(name: &str) -> anyhow::Result<Scenario> {
    let s = covey::scenario::resolve(name).map_err(|e| BadInput(e.to_string()))?;
    let mut err = std::io::stderr().lock();
    for w in s.warnings() {
        // A closed standard error loses the warning, never the command.
        let _ = std::io::Write::write_fmt(&mut err, format_args!("{w}\n"));
    }
    Ok(s)
}

fn dispatch(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        None => run::default_mission(),
        Some(Command::Run(a)) => run::run(a),
        Some(Command::Rerun(a)) => rerun::run(a),
        Some(Command::Scenario { defaults, action }) => scenario::run(defaults, action),
        Some(Command::Rounds(a)) => rounds::run(a),
        Some(Command::Solve {
            file,
            bound,
            bound_nodes,
        }) => json::solve(&file, bound.then_some(bound_nodes)),
        Some(Command::Beamform { file }) => json::beamform(&file),
        Some(Command::Network {
            file,
            bench,
            ns3_input,
        }) => network::run(&file, bench, ns3_input),
        Some(Command::Study(c)) => study::run(c),
        #[cfg(feature = "render")]
        Some(Command::Render(a)) => render::render(*a, None),
        #[cfg(feature = "window")]
        Some(Command::View(a)) => render::view(*a),
    }
}

/// Where `XDG_RUNTIME_DIR` is not set (CI, containers, `xvfb-run`), Mesa's Vulkan device-select
/// layer (loaded with lavapipe) still tries to connect to Wayland to find the GPU that drives the
/// screen, and libwayland prints "XDG_RUNTIME_DIR is invalid or not set" twice. Without that
/// folder there is no Wayland compositor to ask, so the layer is switched off
/// (`NODEVICE_SELECT=1`) unless the caller set it. Called first, while the process has one thread.
fn quiet_device_select_without_runtime_dir() {
    let set = |v: &str| std::env::var_os(v).is_some_and(|x| !x.is_empty());
    if !set("XDG_RUNTIME_DIR") && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

/// The error and its causes joined by `: `, leaving out a cause whose text the message already
/// holds (errors such as `"{path}: {source}"` print their source themselves, and anyhow's
/// alternate form would print it again: "X: X").
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// The longest line of an error message printed whole. Messages quote what they found (a JSON
/// string, a TOML line), and an input may hold megabytes on one line: a longer line keeps its
/// head and its tail (where serde puts the line and column) around a `…`.
const ERROR_LINE_MAX: usize = 600;

/// `text` with every line over [`ERROR_LINE_MAX`] characters cut in the middle.
fn shorten_lines(text: &str) -> String {
    text.split('\n')
        .map(|line| {
            let n = line.chars().count();
            if n <= ERROR_LINE_MAX {
                return line.to_string();
            }
            let head: String = line.chars().take(ERROR_LINE_MAX / 2).collect();
            let tail: String = line.chars().skip(n - ERROR_LINE_MAX / 4).collect();
            format!(
                "{head} … ({} characters left out) … {tail}",
                n - head.chars().count() - tail.chars().count()
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn main() -> ExitCode {
    quiet_device_select_without_runtime_dir();
    interrupt::file_size_limit_is_an_error();
    let matches = help::with_defaults(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(StdoutError(io)) = e.downcast_ref::<StdoutError>() {
                if io.kind() == std::io::ErrorKind::BrokenPipe {
                    return ExitCode::SUCCESS;
                }
            }
            if let Some(i) = e.downcast_ref::<interrupt::Interrupted>() {
                eprintln!("{i}");
                return ExitCode::from(i.exit_code());
            }
            eprintln!("error: {}", shorten_lines(&message(&e)));
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
