//! Scenario errors that point at the file, line and column, with the offending line shown, and
//! the lookups that turn a field path into a place in the document (and back).
//!
//! It depends on nothing in the crate; only on `toml`'s spanned document.

use std::fmt;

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

/// Something a scenario does that is allowed but probably not meant (a fixed UAV or a target
/// outside the field). Collected by validation beside the errors, printed by the commands that
/// load a scenario as `warning: FILE:LINE:COL: field: message`; it never changes an exit code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// The file's name as given.
    pub file: String,
    /// The field, the message and where it is.
    pub issue: Issue,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let is = &self.issue;
        match &is.location {
            Some(l) => write!(f, "warning: {}:{}:{}: ", self.file, l.line, l.column)?,
            None => write!(f, "warning: {}: ", self.file)?,
        }
        if !is.field.is_empty() {
            write!(f, "{}: ", is.field)?;
        }
        f.write_str(&is.message)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read (missing, unreadable, over the size cap, not UTF-8).
    #[error("{0}")]
    Read(#[from] crate::input::InputError),
    /// The name is no built-in scenario and no file: the read error and the closest name.
    #[error("{source}; {hint}")]
    NotFound {
        /// The read error.
        source: crate::input::InputError,
        /// "did you mean `paper`?", or the built-in names.
        hint: String,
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
            ScenarioError::Read(_) | ScenarioError::NotFound { .. } => &[],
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
                let (text, caret_at, width) = excerpt(l);
                out.push_str(&format!("{num} | {text}\n"));
                out.push_str(&format!(
                    "{} | {}{}",
                    " ".repeat(num.len()),
                    " ".repeat(caret_at),
                    "^".repeat(width)
                ));
            }
            None => out.push_str(&format!("{file}: {field}{}", is.message)),
        }
    }
    out
}

/// The most characters of a source line an error shows: a long line (a generated scenario may
/// hold megabytes on one) is cut to a window around the column, marked with `…`.
const EXCERPT_CHARS: usize = 100;

/// The part of `l`'s line to show, the caret's offset in it and the caret's width.
fn excerpt(l: &Location) -> (String, usize, usize) {
    let chars = l.text.chars().count();
    let width = l.width.min(EXCERPT_CHARS / 2);
    if chars <= EXCERPT_CHARS {
        return (l.text.clone(), l.column - 1, width);
    }
    let start = (l.column - 1).saturating_sub(EXCERPT_CHARS / 4);
    let shown: String = l.text.chars().skip(start).take(EXCERPT_CHARS).collect();
    let (lead, caret) = if start > 0 {
        ("…", l.column - start)
    } else {
        ("", l.column - 1)
    };
    let tail = if start + EXCERPT_CHARS < chars {
        "…"
    } else {
        ""
    };
    (format!("{lead}{shown}{tail}"), caret, width)
}

/// Rust type names in serde's messages, in the words of a scenario author.
pub(super) fn plain_types(message: &str) -> String {
    let mut m = message.to_string();
    for (rust, plain) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a non-negative integer"),
        ("expected u32", "expected a non-negative integer"),
        ("expected usize", "expected a non-negative integer"),
        ("expected a boolean", "expected true or false"),
    ] {
        m = m.replace(rust, plain);
    }
    m
}

/// The path of the key or element whose span most tightly contains `span`. Tables declared
/// with a `[header]` span only their header, so the whole tree is searched rather than descended.
pub(super) fn path_at(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    span: std::ops::Range<usize>,
) -> FieldPath {
    use toml::de::DeValue;
    fn visit(
        v: &DeValue<'_>,
        path: &mut FieldPath,
        span: &std::ops::Range<usize>,
        best: &mut Option<(usize, FieldPath)>,
    ) {
        fn consider(
            r: std::ops::Range<usize>,
            path: &FieldPath,
            span: &std::ops::Range<usize>,
            best: &mut Option<(usize, FieldPath)>,
        ) {
            if r.start <= span.start && span.end <= r.end.max(r.start + 1) {
                let width = r.end - r.start;
                if best.as_ref().is_none_or(|(w, _)| width < *w) {
                    *best = Some((width, path.clone()));
                }
            }
        }
        if let Some(t) = v.as_table() {
            for (k, child) in t.iter() {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                consider(k.span(), path, span, best);
                consider(child.span(), path, span, best);
                visit(child.get_ref(), path, span, best);
                path.0.pop();
            }
        } else if let Some(a) = v.as_array() {
            for (i, child) in a.iter().enumerate() {
                path.0.push(Seg::Index(i));
                consider(child.span(), path, span, best);
                visit(child.get_ref(), path, span, best);
                path.0.pop();
            }
        }
    }
    let mut best = None;
    let root = DeValue::Table(doc.get_ref().clone());
    visit(&root, &mut FieldPath::default(), &span, &mut best);
    best.map(|(_, p)| p).unwrap_or_default()
}

/// serde's "invalid length N, expected M elements in sequence" about a whole table (an
/// internally tagged entry such as `[[obstacle]]` is buffered, so the error spans the table):
/// the first array of N elements inside `span`, its path and span, and the message said as the
/// rest of covey says it (issue 44, case 10: `obstacle.size` with 4 numbers was located at the
/// `[[obstacle]]` line).
pub(super) fn wrong_length(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    span: std::ops::Range<usize>,
    message: &str,
) -> Option<(FieldPath, std::ops::Range<usize>, String)> {
    use toml::de::DeValue;
    let rest = message.strip_prefix("invalid length ")?;
    let (got, rest) = rest.split_once(", expected ")?;
    let got: usize = got.parse().ok()?;
    let expected = rest.split_whitespace().next()?.to_string();
    // The entry the error spans (a `[[table]]` entry spans only its header), then the first
    // array of `got` elements inside it.
    fn tightest<'a>(
        v: &'a toml::Spanned<DeValue<'a>>,
        path: &mut FieldPath,
        at: usize,
        best: &mut Option<(usize, FieldPath, &'a toml::Spanned<DeValue<'a>>)>,
    ) {
        let r = v.span();
        if r.start <= at && at < r.end.max(r.start + 1) {
            let width = r.end - r.start;
            if best.as_ref().is_none_or(|(w, _, _)| width < *w) {
                *best = Some((width, path.clone(), v));
            }
        }
        for_children(v.get_ref(), path, |child, path| {
            tightest(child, path, at, best)
        });
    }
    fn first_array<'a>(
        v: &'a toml::Spanned<DeValue<'a>>,
        path: &mut FieldPath,
        got: usize,
        best: &mut Option<(FieldPath, std::ops::Range<usize>)>,
    ) {
        if v.get_ref().as_array().is_some_and(|a| a.len() == got)
            && best.as_ref().is_none_or(|(_, b)| v.span().start < b.start)
        {
            *best = Some((path.clone(), v.span()));
        }
        for_children(v.get_ref(), path, |child, path| {
            first_array(child, path, got, best)
        });
    }
    fn for_children<'a>(
        v: &'a DeValue<'a>,
        path: &mut FieldPath,
        mut f: impl FnMut(&'a toml::Spanned<DeValue<'a>>, &mut FieldPath),
    ) {
        if let Some(t) = v.as_table() {
            for (k, child) in t.iter() {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                f(child, path);
                path.0.pop();
            }
        } else if let Some(a) = v.as_array() {
            for (i, child) in a.iter().enumerate() {
                path.0.push(Seg::Index(i));
                f(child, path);
                path.0.pop();
            }
        }
    }
    let root = toml::Spanned::new(0..0, DeValue::Table(doc.get_ref().clone()));
    let mut entry = None;
    tightest(&root, &mut FieldPath::default(), span.start, &mut entry);
    let (_, mut path, node) = entry?;
    let mut best = None;
    first_array(node, &mut path, got, &mut best);
    let (path, at) = best?;
    Some((path, at, format!("expected {expected} numbers, got {got}")))
}

fn seg_len(seg: &Seg) -> usize {
    match seg {
        Seg::Key(k) => k.len(),
        _ => 1,
    }
}

/// The byte span of the deepest part of `path` present in the document.
pub(super) fn locate(
    doc: &toml::Spanned<toml::de::DeTable<'_>>,
    path: &FieldPath,
) -> Option<std::ops::Range<usize>> {
    use toml::de::DeValue;
    let mut span = None;
    let mut table = Some(doc.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for (n, seg) in path.0.iter().enumerate() {
        let (key_start, next) = match seg {
            Seg::Name => continue,
            Seg::Key(k) => match table.and_then(|t| t.get_key_value(k.as_str())) {
                Some((key, v)) => (Some(key.span().start), Some(v)),
                None => (None, None),
            },
            Seg::Index(i) => (
                None,
                value.and_then(|v| v.as_array()).and_then(|a| a.get(*i)),
            ),
        };
        let Some(next) = next else { break };
        // Issues about a name (an undeclared resource type) point at the key, others at the value.
        let s = next.span();
        span = Some(match key_start {
            Some(k) if path.0.get(n + 1) == Some(&Seg::Name) => k..k + seg_len(seg),
            _ => s,
        });
        value = Some(next.get_ref());
        table = next.get_ref().as_table();
    }
    span
}
