//! A small strict JSON Schema checker for the subset `docs/events.schema.json` uses: `type`
//! (one name or a list), `properties`, `required`, `additionalProperties: false`, `const`,
//! `enum`, `items`, `minItems`, `maxItems`, `minimum`, `oneOf` and `$ref` to `#/$defs/…`.
//! Any other keyword in the schema is an error, so the checker can never pass a document by
//! ignoring a rule it does not know. (The `jsonschema` crate would do this in full; see the
//! README's "Outputs" section for why it is not a dev-dependency.)

use serde_json::Value;

/// Keywords that only annotate.
const ANNOTATIONS: &[&str] = &["$schema", "title", "description", "$defs"];

/// Checks `doc` against `schema` (whose `$defs` resolve `$ref`s), returning the first
/// violation with its JSON path.
pub fn check(schema: &Value, doc: &Value) -> Result<(), String> {
    at(schema, schema, doc, "$")
}

fn resolve<'a>(root: &'a Value, r: &str) -> Result<&'a Value, String> {
    let name = r
        .strip_prefix("#/$defs/")
        .ok_or_else(|| format!("unsupported $ref {r}"))?;
    root["$defs"]
        .get(name)
        .ok_or_else(|| format!("$ref {r} names no definition"))
}

fn type_ok(t: &str, v: &Value) -> Result<bool, String> {
    Ok(match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        // serde_json keeps `1.0` a float: an integer is written without a point.
        "integer" => v.is_u64() || v.is_i64(),
        other => return Err(format!("unsupported type {other}")),
    })
}

fn at(root: &Value, s: &Value, v: &Value, path: &str) -> Result<(), String> {
    let s = s
        .as_object()
        .ok_or_else(|| format!("schema at {path} is not an object"))?;
    for (k, rule) in s {
        match k.as_str() {
            k if ANNOTATIONS.contains(&k) => {}
            "$ref" => at(root, resolve(root, rule.as_str().unwrap_or(""))?, v, path)?,
            "type" => {
                let names: Vec<&str> = match rule {
                    Value::String(t) => vec![t.as_str()],
                    Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
                    _ => return Err(format!("bad type rule at {path}")),
                };
                let mut ok = false;
                for t in &names {
                    ok |= type_ok(t, v)?;
                }
                if !ok {
                    return Err(format!("{path}: expected {names:?}, got {v}"));
                }
            }
            "const" => {
                if v != rule {
                    return Err(format!("{path}: expected {rule}, got {v}"));
                }
            }
            "enum" => {
                if !rule.as_array().is_some_and(|a| a.contains(v)) {
                    return Err(format!("{path}: expected one of {rule}, got {v}"));
                }
            }
            "minimum" => {
                if let (Some(x), Some(m)) = (v.as_f64(), rule.as_f64()) {
                    if x < m {
                        return Err(format!("{path}: expected ≥ {m}, got {x}"));
                    }
                }
            }
            "properties" => {
                if let Some(o) = v.as_object() {
                    for (name, sub) in rule.as_object().into_iter().flatten() {
                        if let Some(x) = o.get(name) {
                            at(root, sub, x, &format!("{path}.{name}"))?;
                        }
                    }
                }
            }
            "required" => {
                if let Some(o) = v.as_object() {
                    for name in rule.as_array().into_iter().flatten() {
                        let name = name.as_str().unwrap_or("");
                        if !o.contains_key(name) {
                            return Err(format!("{path}: missing {name}"));
                        }
                    }
                }
            }
            "additionalProperties" => {
                if rule != &Value::Bool(false) {
                    return Err(format!(
                        "only additionalProperties: false is supported ({path})"
                    ));
                }
                if let Some(o) = v.as_object() {
                    let known = &s["properties"];
                    for name in o.keys() {
                        if known.get(name).is_none() {
                            return Err(format!("{path}: unexpected field {name}"));
                        }
                    }
                }
            }
            "items" => {
                for (i, x) in v.as_array().into_iter().flatten().enumerate() {
                    at(root, rule, x, &format!("{path}[{i}]"))?;
                }
            }
            "minItems" | "maxItems" => {
                if let (Some(a), Some(n)) = (v.as_array(), rule.as_u64()) {
                    let len = a.len() as u64;
                    if (k == "minItems" && len < n) || (k == "maxItems" && len > n) {
                        return Err(format!("{path}: {k} {n}, got {len} items"));
                    }
                }
            }
            "oneOf" => {
                let subs = rule.as_array().ok_or("oneOf is not a list")?;
                let mut matched = 0;
                let mut nearest = String::new();
                for sub in subs {
                    match at(root, sub, v, path) {
                        Ok(()) => matched += 1,
                        // The branch whose `kind` matched says best what is wrong.
                        Err(e) if sub["properties"]["kind"]["const"] == v["kind"] => nearest = e,
                        Err(_) => {}
                    }
                }
                if matched != 1 {
                    return Err(format!(
                        "{path}: matches {matched} of oneOf's branches, not exactly one {nearest}"
                    ));
                }
            }
            other => return Err(format!("unsupported schema keyword {other} at {path}")),
        }
    }
    Ok(())
}
