//! The JSON front ends: `covey solve` (one formation problem in, its coalitions out) and
//! `covey beamform` (one relay-beamforming problem in, its solution out).
//!
//! Each parses and checks its input and calls the library; printing and exit codes belong to the
//! binary. Nothing here depends on physics, the mission or rendering.

pub mod beamform;
pub mod locate;
pub mod solve;

/// Keys that were renamed, old name first: still accepted, each use reported by
/// [`deprecations`].
pub const RENAMED_KEYS: &[(&str, &str)] = &[("power_max", "power_max_w")];

/// One warning per renamed key that `text` (the JSON input `file`) still uses, naming its
/// place, e.g. `p.json: uavs[2].power_max is deprecated; write power_max_w (same value, watts)`.
/// Text that is not JSON gives none (parsing it reports the error).
pub fn deprecations(text: &str, file: &str) -> Vec<String> {
    fn walk(v: &serde_json::Value, path: &str, file: &str, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let here = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    if let Some((_, new)) = RENAMED_KEYS.iter().find(|(old, _)| old == k) {
                        out.push(format!(
                            "warning: {file}: {here} is deprecated; write {new} (the same value, watts)"
                        ));
                    }
                    walk(x, &here, file, out);
                }
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{path}[{i}]"), file, out);
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Ok(v) = serde_json::from_str::<serde_json::Value>(text) {
        walk(&v, "", file, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_old_power_key_is_reported_where_it_is() {
        let w = super::deprecations(
            r#"{"uavs": [{"power_max_w": 1}, {"power_max": 2}]}"#,
            "p.json",
        );
        assert_eq!(
            w,
            ["warning: p.json: uavs[1].power_max is deprecated; write power_max_w (the same value, watts)"]
        );
        assert!(super::deprecations(r#"{"power_max_w": [1]}"#, "b.json").is_empty());
    }
}
