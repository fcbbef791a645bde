//! Where a field sits in a JSON text: the line and column of the value at a path such as
//! `uavs[2].resources[1]`, for the checks that run after serde has parsed the whole document
//! (lengths, ids, cross-references) and so cannot take serde's position.
//!
//! A small scanner of its own: serde_json keeps no spans, and the document has already been
//! parsed once, so this walks only as far as the path needs and gives up (`None`) on anything it
//! does not expect instead of guessing.

/// The 1-based line and column of the first character of the value at `path` in `text`, or of the
/// deepest enclosing value that exists (a missing key points at its object). `None` when the text
/// is not the JSON the path expects.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let steps = parse_path(path)?;
    let mut s = Scanner {
        bytes: text.as_bytes(),
        pos: 0,
    };
    s.skip_ws();
    for step in &steps {
        let start = s.pos;
        let found = match step {
            Step::Key(k) => s.enter_key(k),
            Step::Index(i) => s.enter_index(*i),
        };
        match found {
            Some(true) => {}
            Some(false) => {
                s.pos = start;
                break;
            }
            None => return None,
        }
    }
    Some(line_col(text, s.pos))
}

/// ` at line L column C` for a located error, nothing for an unlocated one.
pub(crate) fn at_text(at: &Option<(usize, usize)>) -> String {
    at.map_or(String::new(), |(l, c)| format!(" at line {l} column {c}"))
}

/// One step of a path: `.key` or `[index]`.
enum Step {
    Key(String),
    Index(usize),
}

/// `a.b[3].c` into steps; `None` for anything else.
fn parse_path(path: &str) -> Option<Vec<Step>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !key.is_empty() {
            steps.push(Step::Key(key.to_string()));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            steps.push(Step::Index(r[..end].parse().ok()?));
            rest = &r[end + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(steps)
}

/// The 1-based line and column (in characters) of byte offset `pos`.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

struct Scanner<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Scanner<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.pos += 1;
        }
    }

    fn eat(&mut self, b: u8) -> Option<()> {
        self.skip_ws();
        (self.peek() == Some(b)).then(|| self.pos += 1)
    }

    /// Reads a string at the cursor (after its opening quote is checked), returning its raw text.
    fn string(&mut self) -> Option<&str> {
        self.eat(b'"')?;
        let start = self.pos;
        while let Some(b) = self.peek() {
            match b {
                b'"' => {
                    let s = std::str::from_utf8(&self.bytes[start..self.pos]).ok()?;
                    self.pos += 1;
                    return Some(s);
                }
                b'\\' => self.pos += 2,
                _ => self.pos += 1,
            }
        }
        None
    }

    /// Skips one value of any kind, iteratively (nesting depth is no stack risk).
    fn skip_value(&mut self) -> Option<()> {
        self.skip_ws();
        let mut depth = 0usize;
        loop {
            match self.peek()? {
                b'"' => {
                    self.string()?;
                }
                b'{' | b'[' => {
                    depth += 1;
                    self.pos += 1;
                }
                b'}' | b']' => {
                    depth = depth.checked_sub(1)?;
                    self.pos += 1;
                }
                b',' | b':' if depth > 0 => self.pos += 1,
                b' ' | b'\t' | b'\n' | b'\r' => self.pos += 1,
                _ => {
                    while !matches!(
                        self.peek(),
                        None | Some(b',' | b'}' | b']' | b' ' | b'\t' | b'\n' | b'\r')
                    ) {
                        self.pos += 1;
                    }
                }
            }
            if depth == 0 {
                self.skip_ws();
                return Some(());
            }
        }
    }

    /// Moves the cursor to the value of `key` in the object at the cursor: `Some(true)` found,
    /// `Some(false)` no such key (cursor restored by the caller), `None` not an object.
    fn enter_key(&mut self, key: &str) -> Option<bool> {
        self.eat(b'{')?;
        self.skip_ws();
        if self.peek() == Some(b'}') {
            return Some(false);
        }
        loop {
            let k = self.string()?.to_string();
            self.eat(b':')?;
            self.skip_ws();
            if k == key {
                return Some(true);
            }
            self.skip_value()?;
            match self.peek()? {
                b',' => self.pos += 1,
                b'}' => return Some(false),
                _ => return None,
            }
        }
    }

    /// Moves the cursor to element `index` of the array at the cursor, as [`Self::enter_key`].
    fn enter_index(&mut self, index: usize) -> Option<bool> {
        self.eat(b'[')?;
        self.skip_ws();
        if self.peek() == Some(b']') {
            return Some(false);
        }
        for _ in 0..index {
            self.skip_value()?;
            match self.peek()? {
                b',' => self.pos += 1,
                b']' => return Some(false),
                _ => return None,
            }
        }
        self.skip_ws();
        Some(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = r#"{
  "resources": ["a", "b"],
  "uavs": [
    {"id": 1, "resources": [1, 2]},
    {"id": 2, "resources": [3, "x"], "s": "q\"}"}
  ],
  "game": {"alpha1": 1}
}"#;

    #[test]
    fn finds_nested_values() {
        assert_eq!(locate(DOC, "uavs[1].resources[1]"), Some((5, 32)));
        assert_eq!(locate(DOC, "uavs[0].id"), Some((4, 12)));
        assert_eq!(locate(DOC, "game.alpha1"), Some((7, 22)));
        assert_eq!(locate(DOC, "uavs"), Some((3, 11)));
    }

    #[test]
    fn a_missing_step_points_at_its_parent() {
        // No `credit` key: the object of uavs[1]; no element 5: the array.
        assert_eq!(locate(DOC, "uavs[1].credit"), Some((5, 5)));
        assert_eq!(locate(DOC, "uavs[5].id"), Some((3, 11)));
    }

    #[test]
    fn gives_up_on_what_it_does_not_expect() {
        assert_eq!(locate(DOC, "resources.x"), None);
        assert_eq!(locate("[1,", "[2]"), None);
        assert_eq!(locate(DOC, "uavs[x]"), None);
    }
}
