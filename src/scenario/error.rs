//! Scenario errors that point at the file, line and column, with the offending line shown.

use std::fmt;
use std::path::PathBuf;

/// One step of a path into a scenario document, e.g. `uav[2].resources[1]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
    /// A marker after a key: the problem is the key's name, so point at the key, not its value.
    Name,
}

/// A path into a scenario document.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FieldPath(pub Vec<Seg>);

impl FieldPath {
    /// The path of a top-level key.
    pub fn key(k: &str) -> Self {
        FieldPath(vec![Seg::Key(k.into())])
    }
    /// This path extended by a key.
    pub fn k(&self, k: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.into()));
        p
    }
    /// This path, marked as being about the last key's name.
    pub fn name(&self) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Name);
        p
    }
    /// This path extended by an index.
    pub fn i(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if n == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
                Seg::Name => {}
            }
        }
        Ok(())
    }
}

/// Where in the file something is: 1-based line and column, and the line's text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// The text of that line.
    pub text: String,
    /// How many characters to underline.
    pub width: usize,
}

impl Location {
    /// The location of byte range `span` in `source`.
    pub fn of(source: &str, span: std::ops::Range<usize>) -> Self {
        let start = span.start.min(source.len());
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let end = span.end.clamp(start, line_end);
        let width = source[start..end].chars().count().max(1);
        Location {
            line,
            column,
            text: source[line_start..line_end]
                .trim_end_matches('\r')
                .to_string(),
            width,
        }
    }
}

/// One problem found in a scenario.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Issue {
    /// The field, e.g. `uav[2].resources[1]` (empty for a syntax error).
    pub field: String,
    /// What was expected, and what was found where that helps.
    pub message: String,
    /// Where it is, when known.
    pub location: Option<Location>,
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        error: std::io::Error,
    },
    /// The file is not valid TOML, or does not fit the scenario format, or fails validation.
    #[error("{}", render(file, issues))]
    Invalid {
        /// The file's name as given.
        file: String,
        /// Every problem found (at least one).
        issues: Vec<Issue>,
    },
}

impl ScenarioError {
    /// The problems, for tests and tools.
    pub fn issues(&self) -> &[Issue] {
        match self {
            ScenarioError::Io { .. } => &[],
            ScenarioError::Invalid { issues, .. } => issues,
        }
    }
}

fn render(file: &str, issues: &[Issue]) -> String {
    let mut out = String::new();
    for (n, is) in issues.iter().enumerate() {
        if n > 0 {
            out.push('\n');
        }
        let field = if is.field.is_empty() {
            String::new()
        } else {
            format!("{}: ", is.field)
        };
        match &is.location {
            Some(l) => {
                out.push_str(&format!(
                    "{file}:{}:{}: {field}{}\n",
                    l.line, l.column, is.message
                ));
                let num = l.line.to_string();
                out.push_str(&format!("{num} | {}\n", l.text));
                out.push_str(&format!(
                    "{} | {}{}",
                    " ".repeat(num.len()),
                    " ".repeat(l.column - 1),
                    "^".repeat(l.width)
                ));
            }
            None => out.push_str(&format!("{file}: {field}{}", is.message)),
        }
    }
    out
}
