//! `covey beamform FILE.json`: one relay-beamforming problem in, its solution out (MODEL.md §8).
//!
//! Input (`solver` and `tolerance` optional; unknown keys are rejected):
//!
//! ```json
//! {"h_tu": [[re, im], ...], "h_ub": [[re, im], ...], "relay_noise": [σ_i², ...],
//!  "base_noise": σ², "power_max_w": [P_i, ...], "solver": "exact", "tolerance": 1e-7}
//! ```
//!
//! Output (pretty JSON, keys in this order, the same bytes for the same input):
//!
//! ```json
//! {"snr": s, "weights": [[re, im], ...], "power": [P_i used, ...], "upper_bound": t_up,
//!  "solver": "exact", "status": "solved", "bisection_steps": n, "solver_iterations": m}
//! ```
//!
//! Every number is checked while it is parsed (channel parts finite, `relay_noise` > 0,
//! `tolerance` in (0, 1), `base_noise` and `power_max_w` ≥ 0; the old key `power_max` is still accepted), so an error names the field and
//! index, what was expected and what was found, followed by serde_json's line and column just past
//! the offending value, e.g. `power_max_w[2]: expected a finite number ≥ 0, got -1 at line 5 column
//! 31`. Lengths are checked after parsing. This module parses and checks only; the binary prints
//! the error and picks the exit code.

use std::path::{Path, PathBuf};

use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{Deserializer, Error as _, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::locate::{at_text, locate};
use crate::comms::{solve, CommsError, CommsSettings, InputRange, Relay, SolverKind, Status, C64};

/// Why `covey beamform` could not answer.
#[derive(Debug, thiserror::Error)]
pub enum BeamformInputError {
    /// The file could not be read (missing, unreadable, over the size cap, not UTF-8).
    #[error("{0}")]
    Read(#[from] crate::input::InputError),
    /// Not JSON, not the expected shape, or a number out of its range; serde_json's message, which
    /// names the field and ends with the line and column.
    #[error("{0}")]
    Parse(#[from] serde_json::Error),
    /// The fields parse but do not fit together (lengths, empty vectors).
    #[error("{field}: expected {expected}, got {got}{}", at_text(.at))]
    Field {
        /// The field, e.g. `h_ub`.
        field: String,
        /// What it should have been.
        expected: String,
        /// What it was.
        got: String,
        /// Line and column of the field's value in the input, where it can be found.
        at: Option<(usize, usize)>,
    },
    /// The input is valid but the solver failed (e.g. a Clarabel status other than solved).
    #[error("beamforming failed: {0}")]
    Solve(#[from] CommsError),
    /// An error in the file `path`.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// What went wrong in it.
        source: Box<BeamformInputError>,
    },
}

/// The input document.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    #[serde(deserialize_with = "h_tu")]
    h_tu: Vec<C64>,
    #[serde(deserialize_with = "h_ub")]
    h_ub: Vec<C64>,
    #[serde(deserialize_with = "relay_noise")]
    relay_noise: Vec<f64>,
    #[serde(deserialize_with = "base_noise")]
    base_noise: f64,
    #[serde(deserialize_with = "power_max", alias = "power_max")]
    power_max_w: Vec<f64>,
    #[serde(default)]
    solver: SolverKind,
    #[serde(default = "default_tolerance", deserialize_with = "tolerance")]
    tolerance: f64,
}

fn default_tolerance() -> f64 {
    CommsSettings::default().tolerance
}

/// The output document.
#[derive(Debug, Serialize)]
struct Output {
    snr: f64,
    weights: Vec<[f64; 2]>,
    power: Vec<f64>,
    upper_bound: f64,
    solver: SolverKind,
    status: Status,
    bisection_steps: u32,
    solver_iterations: u32,
}

/// The range a number must lie in: one of the solver's [`InputRange`]s, or the tolerance.
#[derive(Clone, Copy)]
enum Range {
    Input(InputRange),
    /// Strictly between 0 and 1 (the tolerance, as `CommsSettings::check` has it).
    Fraction,
}

impl Range {
    fn expected(self) -> &'static str {
        match self {
            Range::Input(r) => r.expected(),
            Range::Fraction => "a number in (0, 1)",
        }
    }

    fn admits(self, x: f64) -> bool {
        match self {
            Range::Input(r) => r.admits(x),
            Range::Fraction => x.is_finite() && x > 0.0 && x < 1.0,
        }
    }
}

/// A JSON value its field does not take; the message names the field (serde_json adds the line
/// and column).
#[derive(Debug, thiserror::Error)]
enum BadValue {
    /// Not a number in the field's range.
    #[error("{field}: expected {expected}, got {got}")]
    Number {
        field: String,
        expected: &'static str,
        got: Value,
    },
    /// Not `[re, im]`.
    #[error(
        "{field}: expected [re, im] with two numbers, each {}, got {got}",
        InputRange::Channel.expected()
    )]
    Complex { field: String, got: Value },
    /// Not an array.
    #[error("{field}: expected an array of {what}, got {got}")]
    NotArray {
        field: String,
        what: &'static str,
        got: Value,
    },
}

/// Reads `value` as a number in `range`, or says what is wrong with `field`.
fn number(field: &str, value: &Value, range: Range) -> Result<f64, BadValue> {
    match value.as_f64() {
        Some(x) if range.admits(x) => Ok(x),
        _ => Err(BadValue::Number {
            field: field.into(),
            expected: range.expected(),
            got: value.clone(),
        }),
    }
}

/// Reads `value` as `[re, im]`.
fn complex(field: &str, value: &Value) -> Result<C64, BadValue> {
    match value.as_array().map(Vec::as_slice) {
        Some([re, im]) => Ok(C64::new(
            number(
                &format!("{field}[0]"),
                re,
                Range::Input(InputRange::Channel),
            )?,
            number(
                &format!("{field}[1]"),
                im,
                Range::Input(InputRange::Channel),
            )?,
        )),
        _ => Err(BadValue::Complex {
            field: field.into(),
            got: value.clone(),
        }),
    }
}

/// Checks one JSON value while serde_json is still inside it, so that an error's line and column
/// point just past the offending value (or array element) rather than at the end of the document.
/// Arrays are checked element by element with `element`; anything else goes to `scalar`.
struct Checked<'a, T> {
    field: &'a str,
    scalar: Check<'a, T>,
    element: Option<Check<'a, T>>,
}

/// Reads a JSON value at the named place (e.g. `power_max[2]`) into a `T`, or says why not.
type Check<'a, T> = &'a dyn Fn(&str, &Value) -> Result<T, BadValue>;

/// What `Checked` produces: one value, or one per array element.
enum Parsed<T> {
    One(T),
    Many(Vec<T>),
}

impl<'de, T> Visitor<'de> for Checked<'_, T> {
    type Value = Parsed<T>;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "a JSON value for {}", self.field)
    }

    fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
        self.one(Value::Bool(v))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
        self.one(Value::from(v))
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.one(Value::from(v))
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
        self.one(Value::from(v))
    }

    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
        self.one(Value::from(v))
    }

    fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
        self.one(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let Some(element) = self.element else {
            let value = Value::deserialize(SeqAccessDeserializer::new(seq))?;
            return self.one(value);
        };
        let mut out = Vec::new();
        while let Some(value) = seq.next_element::<Value>()? {
            let at = format!("{}[{}]", self.field, out.len());
            out.push(element(&at, &value).map_err(A::Error::custom)?);
        }
        Ok(Parsed::Many(out))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        let value = Value::deserialize(MapAccessDeserializer::new(map))?;
        self.one(value)
    }
}

impl<T> Checked<'_, T> {
    fn one<E: serde::de::Error>(self, value: Value) -> Result<Parsed<T>, E> {
        (self.scalar)(self.field, &value)
            .map(Parsed::One)
            .map_err(E::custom)
    }
}

fn scalar<'de, D: Deserializer<'de>>(d: D, field: &str, range: Range) -> Result<f64, D::Error> {
    let scalar = |at: &str, v: &Value| number(at, v, range);
    match d.deserialize_any(Checked {
        field,
        scalar: &scalar,
        element: None,
    })? {
        Parsed::One(x) => Ok(x),
        Parsed::Many(_) => unreachable!("no element check was given"),
    }
}

/// An array of `T`, each element read by `element`.
fn array<'de, D: Deserializer<'de>, T>(
    d: D,
    field: &str,
    what: &'static str,
    element: Check<'_, T>,
) -> Result<Vec<T>, D::Error> {
    let not_array = |at: &str, v: &Value| {
        Err(BadValue::NotArray {
            field: at.into(),
            what,
            got: v.clone(),
        })
    };
    match d.deserialize_any(Checked {
        field,
        scalar: &not_array,
        element: Some(element),
    })? {
        Parsed::Many(values) => Ok(values),
        Parsed::One(_) => unreachable!("the scalar check always fails"),
    }
}

fn real_vec<'de, D: Deserializer<'de>>(
    d: D,
    field: &str,
    range: Range,
) -> Result<Vec<f64>, D::Error> {
    array(d, field, "numbers", &|at, v| number(at, v, range))
}

fn complex_vec<'de, D: Deserializer<'de>>(d: D, field: &str) -> Result<Vec<C64>, D::Error> {
    array(d, field, "[re, im] pairs", &complex)
}

fn h_tu<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<C64>, D::Error> {
    complex_vec(d, "h_tu")
}

fn h_ub<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<C64>, D::Error> {
    complex_vec(d, "h_ub")
}

fn relay_noise<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    real_vec(d, "relay_noise", Range::Input(InputRange::Noise))
}

fn power_max<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    real_vec(d, "power_max_w", Range::Input(InputRange::Power))
}

fn base_noise<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    scalar(d, "base_noise", Range::Input(InputRange::BaseNoise))
}

fn tolerance<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    scalar(d, "tolerance", Range::Fraction)
}

impl Input {
    /// The relays, once the vectors are non-empty and of one length.
    fn relays(&self) -> Result<Vec<Relay>, BeamformInputError> {
        let n = self.h_tu.len();
        let max = match self.solver {
            SolverKind::Exact => MAX_RELAYS_EXACT,
            SolverKind::Socp => MAX_RELAYS_SOCP,
        };
        if n > max {
            return Err(BeamformInputError::Field {
                field: "h_tu".into(),
                expected: format!(
                    "at most {max} relays for the {} solver (json::beamform::MAX_RELAYS_{}, a \
                     limit built into covey)",
                    self.solver.name(),
                    self.solver.name().to_uppercase()
                ),
                got: format!("{n} relays"),
                at: None,
            });
        }
        if n == 0 {
            return Err(BeamformInputError::Field {
                field: "h_tu".into(),
                expected: "at least one relay".into(),
                got: "[]".into(),
                at: None,
            });
        }
        for (field, len) in [
            ("h_ub", self.h_ub.len()),
            ("relay_noise", self.relay_noise.len()),
            ("power_max_w", self.power_max_w.len()),
        ] {
            if len != n {
                return Err(BeamformInputError::Field {
                    field: field.into(),
                    expected: format!("{n} entries, as many as h_tu"),
                    got: format!("{len}"),
                    at: None,
                });
            }
        }
        Ok((0..n)
            .map(|i| Relay {
                h_tu: self.h_tu[i],
                h_ub: self.h_ub[i],
                noise: self.relay_noise[i],
                power_max_w: self.power_max_w[i],
            })
            .collect())
    }
}

/// Most relays one `covey beamform` problem may have with the exact solver (O(n log n): a
/// million take well under a second; the limit matches the fleet's, `MAX_UAVS`).
pub const MAX_RELAYS_EXACT: usize = 100_000;
/// … and with the paper's SOCP bisection (Clarabel; ~0.16 s at 256 relays, growing about
/// linearly: 10 000 take seconds, 200 000 more than a minute).
pub const MAX_RELAYS_SOCP: usize = 10_000;

/// Solves the beamforming problem given as JSON text and returns the solution as pretty JSON.
pub fn run_json(input: &str) -> Result<String, BeamformInputError> {
    let text = input;
    let input: Input = serde_json::from_str(text)?;
    let relays = input.relays().map_err(|e| match e {
        BeamformInputError::Field {
            field,
            expected,
            got,
            ..
        } => BeamformInputError::Field {
            at: locate(text, &field),
            field,
            expected,
            got,
        },
        other => other,
    })?;
    let settings = CommsSettings {
        solver: input.solver,
        tolerance: input.tolerance,
        ..Default::default()
    };
    let b = solve(&relays, input.base_noise, &settings)?;
    // Products such as |h|² P / σ² can leave double precision although every input is finite:
    // that is the input's range, never a "solved" answer with nulls in it.
    let finite = b.snr.is_finite()
        && b.upper_bound.is_finite()
        && b.power_w.iter().all(|p| p.is_finite())
        && b.weights
            .iter()
            .all(|w| w.re.is_finite() && w.im.is_finite());
    if !finite {
        return Err(BeamformInputError::Field {
            field: "h_tu, h_ub, relay_noise, power_max_w, base_noise".into(),
            expected: "magnitudes whose products stay within double precision \
                       (|h|² · power_max_w / noise well below 1e300)"
                .into(),
            got: format!(
                "inputs for which the SNR is {} and the upper bound {}",
                b.snr, b.upper_bound
            ),
            at: None,
        });
    }
    // `x + 0.0` turns a negative zero (a zero bound of zero-channel relays) into 0: an output
    // never says `-0.0`.
    let output = Output {
        snr: b.snr + 0.0,
        weights: b.weights.iter().map(|w| [w.re + 0.0, w.im + 0.0]).collect(),
        power: b.power_w.iter().map(|p| p + 0.0).collect(),
        upper_bound: b.upper_bound + 0.0,
        solver: b.solver,
        status: b.status,
        bisection_steps: b.bisection_steps,
        solver_iterations: b.solver_iterations,
    };
    Ok(serde_json::to_string_pretty(&output)?)
}

/// [`run_json`] on the contents of the file at `path`; errors are prefixed with the path.
pub fn run_file(path: &Path) -> Result<String, BeamformInputError> {
    let text = crate::input::read_file(path)?;
    run_json(&text).map_err(|e| BeamformInputError::InFile {
        path: path.to_path_buf(),
        source: Box::new(e),
    })
}
