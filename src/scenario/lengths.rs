//! Fixed-length arrays written too long (issue 44, case 10): the `toml` deserializer fills a
//! `[f64; 3]` from the first three numbers of `[1, 2, 3, 4]` and drops the rest without a word,
//! so `run.json` recorded a position the user did not write. This compares every array of the
//! file as written with the same array as parsed (the typed file written back out): one that
//! lost elements is a located error at its key, whichever field it is, so a fixed-length field
//! added later is covered without a line here.

use super::error::{FieldPath, Seg};
use serde_json::Value;

/// Every array of `written` (the file as plain TOML values) longer than the same path in
/// `parsed` (the typed file serialized), as `(path, expected, got)` element counts, in document
/// order. Paths that the typed file spells differently (renamed or skipped keys) are not
/// compared.
pub(super) fn truncated(written: &Value, parsed: &Value) -> Vec<(FieldPath, usize, usize)> {
    let mut out = Vec::new();
    walk(written, parsed, &mut FieldPath::default(), &mut out);
    out
}

fn walk(w: &Value, p: &Value, path: &mut FieldPath, out: &mut Vec<(FieldPath, usize, usize)>) {
    match (w, p) {
        (Value::Object(w), Value::Object(p)) => {
            for (k, wv) in w {
                if let Some(pv) = p.get(k) {
                    path.0.push(Seg::Key(k.clone()));
                    walk(wv, pv, path, out);
                    path.0.pop();
                }
            }
        }
        (Value::Array(w), Value::Array(p)) => {
            if w.len() > p.len() {
                out.push((path.clone(), p.len(), w.len()));
                return;
            }
            for (i, (wv, pv)) in w.iter().zip(p).enumerate() {
                path.0.push(Seg::Index(i));
                walk(wv, pv, path, out);
                path.0.pop();
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_longer_array_anywhere_is_found_at_its_path() {
        let written = json!({"base": {"position": [0, 0, 10, 7]},
                             "uav": [{"id": 1}, {"position": [1, 2, 3]}, {"position": [1, 2, 3, 4, 5]}],
                             "extra": [1, 2]});
        let parsed = json!({"base": {"position": [0, 0, 10]},
                            "uav": [{"id": 1}, {"position": [1, 2, 3]}, {"position": [1, 2, 3]}]});
        let found: Vec<(String, usize, usize)> = truncated(&written, &parsed)
            .into_iter()
            .map(|(p, e, g)| (p.to_string(), e, g))
            .collect();
        assert_eq!(
            found,
            vec![
                ("base.position".to_string(), 3, 4),
                ("uav[2].position".to_string(), 3, 5)
            ]
        );
    }
}
