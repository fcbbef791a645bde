//! Issue 28, case 7 (and 9's airframe table): absurd airframes and gains are errors at
//! `scenario check`, within orders of magnitude of real airframes (docs/scenarios.md, "Limits and
//! warnings"). An airframe with `inertia_kgm2 = [1e-30, …]` or `mass_kg = 1e-300` passed and
//! every UAV hovered in place for the whole mission; `mass_kg = 1e300` and gains of 1e308 passed
//! and every UAV was disabled at the first step. A table given as `physics.airframe` says where a
//! table belongs instead of "wanted exactly 1 element".

mod common;

use common::cli::{covey, stderr};

/// `covey scenario check` of `text` written to a file: (exit code, stderr).
fn check(text: &str) -> (Option<i32>, String) {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    let out = covey(&["scenario", "check", path.to_str().unwrap()]);
    (out.status.code(), stderr(&out))
}

/// The f450's constants as a `[[uav]]` airframe table with `key` replaced by `value`.
fn f450_with(key: &str, value: &str) -> String {
    let a = covey::physics::AirframeName::F450.airframe();
    let mut t = toml::Table::try_from(a).unwrap();
    t.insert(
        key.into(),
        toml::from_str::<toml::Table>(&format!("v = {value}")).unwrap()["v"].clone(),
    );
    let mut uav = toml::Table::new();
    uav.insert(
        "resources".into(),
        toml::Value::Array(vec![toml::Value::Float(1.0)]),
    );
    uav.insert("airframe".into(), toml::Value::Table(t));
    let mut doc = toml::Table::new();
    doc.insert(
        "scenario".into(),
        toml::Value::Table(toml::from_str("name = \"absurd\"").unwrap()),
    );
    doc.insert(
        "resource".into(),
        toml::Value::Array(vec![toml::Value::Table(
            toml::from_str("name = \"fuel\"").unwrap(),
        )]),
    );
    doc.insert(
        "uav".into(),
        toml::Value::Array(vec![toml::Value::Table(uav)]),
    );
    toml::to_string(&doc).unwrap()
}

#[test]
fn absurd_airframe_constants_are_located_errors() {
    for (key, value) in [
        ("inertia_kgm2", "[1e-30, 1e-30, 1e-30]"),
        ("inertia_kgm2", "[1e-40, 0.03, 0.05]"),
        ("mass_kg", "1e-300"),
        ("mass_kg", "1e300"),
        ("max_thrust_per_rotor_n", "1e12"),
        ("arm_m", "1e-9"),
    ] {
        let (code, err) = check(&f450_with(key, value));
        assert_eq!(code, Some(2), "{key} = {value}: {err}");
        assert!(
            err.contains(&format!("uav[0].airframe.{key}")),
            "{key} = {value}: {err}"
        );
    }
    // The shipped constants themselves pass.
    let (code, err) = check(&f450_with("mass_kg", "1.5"));
    assert_eq!(code, Some(0), "{err}");
}

#[test]
fn absurd_point_model_gains_and_masses_are_located_errors() {
    let base = "[scenario]\nname = \"g\"\n[[resource]]\nname = \"fuel\"\n";
    for (section, line, path) in [
        (
            "[physics]",
            "velocity_gain = 1e308",
            "physics.velocity_gain",
        ),
        (
            "[physics]",
            "position_gain = 1e308",
            "physics.position_gain",
        ),
        ("[physics]", "uav_mass_kg = 1e308", "physics.uav_mass_kg"),
        ("[physics]", "uav_mass_kg = 1e-300", "physics.uav_mass_kg"),
    ] {
        let text = format!("{base}[[uav]]\nresources = [1.0]\n{section}\n{line}\n");
        let (code, err) = check(&text);
        assert_eq!(code, Some(2), "{line}: {err}");
        assert!(err.contains(path), "{line}: {err}");
    }
    for line in ["mass_kg = 1e308", "velocity_gain = 1e308"] {
        let text = format!("{base}[[uav]]\nresources = [1.0]\n{line}\n");
        let (code, err) = check(&text);
        assert_eq!(code, Some(2), "{line}: {err}");
        assert!(err.contains("uav[0]."), "{line}: {err}");
    }
}

#[test]
fn a_table_as_the_physics_airframe_says_where_tables_go() {
    let text =
        "[scenario]\nname = \"t\"\n[[resource]]\nname = \"fuel\"\n[[uav]]\nresources = [1.0]\n\
                [physics]\nairframe = { mass_kg = 1.0, arm_m = 0.2 }\n";
    let (code, err) = check(text);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("physics.airframe") && err.contains("[[uav]]'s airframe"),
        "{err}"
    );
    assert!(!err.contains("wanted exactly 1 element"), "{err}");
}
