//! Bad scenario input is rejected with an error, never a panic, and the error says where and what:
//! for each kind of mistake (unknown field, wrong type, bad amount, unknown resource name, wrong
//! vector length, duplicate ids, empty fleet, out-of-range setting, misplaced `withholding`,
//! unknown leader, fixed position on a template, TOML syntax, inverted range) the issue names the
//! field and what was expected, its line and column point at the offending text, and the rendered
//! error starts `bad.toml:LINE:COL:` (STYLE.md "Scenario files"). Several problems in one file are
//! all reported. Expected lines and columns are counted by hand beside each case.

use covey::scenario::{self, Issue, Scenario, ScenarioError};

/// Lines 1–7 of every case; the case's own text starts on line 8.
const HEAD: &str = "\
[scenario]
name = \"bad\"

[[resource]]
name = \"r1\"
[[resource]]
name = \"r2\"
";

/// A valid fleet of one, as lines 8–11 when it follows `HEAD`: a blank line, `[[uav]]`, `id = 1`,
/// `resources = [1, 1]`.
const UAV: &str = "\n[[uav]]\nid = 1\nresources = [1, 1]\n";

/// Parses `src` as `bad.toml`, turning a panic into a test failure that shows the input.
fn parse(src: &str) -> Result<Scenario, ScenarioError> {
    std::panic::catch_unwind(|| scenario::parse(src, "bad.toml"))
        .unwrap_or_else(|_| panic!("scenario::parse panicked on:\n{src}"))
}

/// The error `src` must give.
fn error(src: &str) -> ScenarioError {
    match parse(src) {
        Ok(_) => panic!("expected an error for:\n{src}"),
        Err(e) => e,
    }
}

/// The one issue of `e` for `field` ("" for a TOML syntax error, which belongs to no field).
fn issue<'a>(e: &'a ScenarioError, field: &str) -> &'a Issue {
    let found: Vec<&Issue> = e.issues().iter().filter(|i| i.field == field).collect();
    assert_eq!(
        found.len(),
        1,
        "expected one issue for `{field}`, got:\n{e}\n{:?}",
        e.issues()
    );
    found[0]
}

/// Asserts `i` is at `line`:`column`, its message holds every one of `words`, and `e` renders
/// the `bad.toml:LINE:COL:` header for it.
fn assert_issue(e: &ScenarioError, i: &Issue, line: usize, column: usize, words: &[&str]) {
    let loc = i
        .location
        .as_ref()
        .unwrap_or_else(|| panic!("no location for {i:?}\n{e}"));
    assert_eq!(
        (loc.line, loc.column),
        (line, column),
        "location of {i:?}\n{e}"
    );
    for w in words {
        assert!(
            i.message.contains(w),
            "message {:?} lacks {w:?}\n{e}",
            i.message
        );
    }
    let shown = e.to_string();
    let field = if i.field.is_empty() {
        String::new()
    } else {
        format!("{}: ", i.field)
    };
    let header = format!("bad.toml:{line}:{column}: {field}{}", i.message);
    assert!(
        shown.lines().any(|l| l == header),
        "no line {header:?} in:\n{shown}"
    );
    if e.issues().len() == 1 {
        assert!(
            shown.starts_with(&format!("bad.toml:{line}:{column}:")),
            "{shown}"
        );
        // The source line and a caret under the offending text follow the header.
        let lines: Vec<&str> = shown.lines().collect();
        assert_eq!(lines[1], format!("{line} | {}", loc.text));
        let caret = lines[2].split_once(" | ").expect("a caret line").1;
        assert_eq!(
            caret,
            format!("{}{}", " ".repeat(column - 1), "^".repeat(loc.width))
        );
    }
}

/// Asserts the one issue of `e` for `field` is at `line`:`column` and names every one of `words`
/// (see [`assert_issue`]).
fn assert_field(e: &ScenarioError, field: &str, line: usize, column: usize, words: &[&str]) {
    assert_issue(e, issue(e, field), line, column, words);
}

/// The error `src` must give, with its one issue for `field` as [`assert_field`] checks it.
fn expect_issue(
    src: &str,
    field: &str,
    line: usize,
    column: usize,
    words: &[&str],
) -> ScenarioError {
    let e = error(src);
    assert_field(&e, field, line, column, words);
    e
}

#[test]
fn unknown_field_at_top_level() {
    // Line 1 is the unknown key (top-level keys come before the first table), HEAD follows.
    let src = format!("colour = \"red\"\n{HEAD}{UAV}");
    expect_issue(
        &src,
        "colour",
        1,
        1,
        &["unknown field `colour`", "expected", "`scenario`", "`uav`"],
    );
}

#[test]
fn unknown_field_in_game() {
    // Line 8 `[game]`, line 9 the misspelt key.
    let src = format!("{HEAD}[game]\nalpah1 = 0.3\n{UAV}");
    expect_issue(
        &src,
        "game.alpah1",
        9,
        1,
        &["unknown field `alpah1`", "expected", "`alpha1`"],
    );
}

#[test]
fn unknown_field_in_uav() {
    // Lines 8 blank, 9 `[[uav]]`, 10 id, 11 resources, 12 the unknown key.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, 1]\nspeed = 3\n");
    expect_issue(
        &src,
        "uav[0].speed",
        12,
        1,
        &["unknown field `speed`", "expected", "`speed_mps`"],
    );
}

#[test]
fn unknown_field_in_an_inline_motion_table() {
    // Lines 8–11 UAV, 12 blank, 13 `[[target]]`, 14 id, 15 requirement, 16 motion; `speed` at
    // column 38 of `motion = { kind = "constant_velocity", speed = 2 }`.
    let src = format!(
        "{HEAD}{UAV}\n[[target]]\nid = 1\nrequirement = [1, 1]\nmotion = {{ kind = \"constant_velocity\", speed = 2 }}\n"
    );
    let e = error(&src);
    let i = issue(&e, "target[0].motion");
    let loc = i.location.as_ref().expect("a location");
    assert_eq!(loc.line, 16, "{e}");
    assert!(
        i.message.contains("speed") || i.message.contains("velocity_mps"),
        "{e}"
    );
}

#[test]
fn wrong_type_is_located() {
    // Line 9 `alpha1 = "high"`; the value starts at column 10.
    let src = format!("{HEAD}[game]\nalpha1 = \"high\"\n{UAV}");
    let e = error(&src);
    assert_eq!(e.issues().len(), 1, "{e}");
    let i = &e.issues()[0];
    assert_issue(&e, i, 9, 10, &["invalid type", "string", "expected"]);
}

/// The headline of a type error names the setting (`game.alpha1`), not just the value's type:
/// a reader should not have to find the key in the echoed source line.
#[test]
fn wrong_type_names_the_field() {
    let src = format!("{HEAD}[game]\nalpha1 = \"high\"\n{UAV}");
    let e = error(&src);
    let shown = e.to_string();
    let headline = shown.lines().next().unwrap();
    assert!(
        headline.contains("alpha1"),
        "the headline does not name the field: {headline:?}\n{shown}"
    );
}

#[test]
fn wrong_type_of_an_amount() {
    // Line 11 `resources = [1, "x"]`; `"x"` at column 17.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, \"x\"]\n");
    expect_issue(
        &src,
        "uav[0].resources[1]",
        11,
        17,
        &["expected a number or a [min, max] range"],
    );
}

#[test]
fn negative_amount_in_a_resource_vector() {
    // Line 11 `resources = [1, -1]`; `-1` at column 17.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, -1]\n");
    expect_issue(
        &src,
        "uav[0].resources[1]",
        11,
        17,
        &["expected 0 or a number in [1e-12, 1e12]", "-1"],
    );
}

#[test]
fn negative_amount_in_a_named_vector() {
    // Line 11 `resources = { r2 = -0.5 }`; `-0.5` at column 20.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = {{ r2 = -0.5 }}\n");
    expect_issue(
        &src,
        "uav[0].resources.r2",
        11,
        20,
        &["[1e-12, 1e12]", "-0.5"],
    );
}

#[test]
fn nan_amount() {
    // `nan` is a valid TOML float. Line 11 `resources = [nan, 1]`; `nan` at column 14.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [nan, 1]\n");
    expect_issue(
        &src,
        "uav[0].resources[0]",
        11,
        14,
        &["[1e-12, 1e12]", "NaN"],
    );
}

#[test]
fn infinite_requirement() {
    // Lines 12 blank, 13 `[[target]]`, 14 id, 15 `requirement = [inf, 1]`; `inf` at column 16.
    let src = format!("{HEAD}{UAV}\n[[target]]\nid = 1\nrequirement = [inf, 1]\n");
    expect_issue(
        &src,
        "target[0].requirement[0]",
        15,
        16,
        &["[1e-12, 1e12]", "inf"],
    );
}

#[test]
fn undeclared_resource_type_in_a_named_table() {
    // Lines 12 blank, 13 `[[target]]`, 14 id, 15 `requirement = { r1 = 1, fuel = 2 }`: the
    // offending text is the name `fuel`, which starts at column 25 (16 characters of
    // `requirement = { ` and 8 of `r1 = 1, `).
    let src = format!("{HEAD}{UAV}\n[[target]]\nid = 1\nrequirement = {{ r1 = 1, fuel = 2 }}\n");
    let e = error(&src);
    let i = issue(&e, "target[0].requirement.fuel");
    for w in ["`fuel`", "not a declared resource type", "\"r1\"", "\"r2\""] {
        assert!(i.message.contains(w), "{e}");
    }
    let loc = i.location.as_ref().expect("a location");
    assert_eq!(loc.line, 15, "{e}");
    assert_eq!(
        loc.column, 25,
        "the caret should be under the unknown name `fuel`, not its amount:\n{e}"
    );
}

#[test]
fn resource_vector_of_the_wrong_length() {
    // Line 11 `resources = [1, 1, 1]`; the list starts at column 13.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, 1, 1]\n");
    expect_issue(
        &src,
        "uav[0].resources",
        11,
        13,
        &["expected 2 amounts", "got 3"],
    );
    // Too short, in a requirement: line 15, column 15.
    let src = format!("{HEAD}{UAV}\n[[target]]\nid = 1\nrequirement = [1]\n");
    expect_issue(
        &src,
        "target[0].requirement",
        15,
        15,
        &["expected 2 amounts", "got 1"],
    );
}

#[test]
fn duplicate_uav_ids() {
    // Lines 8–11 the first UAV, 12 blank, 13 `[[uav]]`, 14 `id = 1`; the id at column 6.
    let src = format!("{HEAD}{UAV}{UAV}");
    expect_issue(&src, "uav[1].id", 14, 6, &["duplicate UAV id 1", "uav[0]"]);
}

#[test]
fn duplicate_uav_ids_through_count() {
    // uav[0] makes ids 1, 2, 3; uav[1] asks for 3. Lines 9 `[[uav]]`, 10 id, 11 count,
    // 12 resources, 13 blank, 14 `[[uav]]`, 15 `id = 3`.
    let src = format!(
        "{HEAD}\n[[uav]]\nid = 1\ncount = 3\nresources = [1, 1]\n\n[[uav]]\nid = 3\nresources = [1, 1]\n"
    );
    expect_issue(&src, "uav[1].id", 15, 6, &["duplicate UAV id 3", "uav[0]"]);
}

#[test]
fn duplicate_uav_ids_through_an_implicit_id() {
    // uav[0] is 3, uav[1] makes 1 and 2, uav[2] has no id and so gets 3. Lines 9 `[[uav]]`,
    // 10 `id = 3`, 11, 12 blank, 13 `[[uav]]`, 14, 15, 16, 17 blank, 18 `[[uav]]`: with no `id`
    // key to point at, the error points at the entry's header.
    let src = format!(
        "{HEAD}\n[[uav]]\nid = 3\nresources = [1, 1]\n\n[[uav]]\nid = 1\ncount = 2\nresources = [1, 1]\n\n[[uav]]\nresources = [1, 1]\n"
    );
    expect_issue(&src, "uav[2].id", 18, 1, &["duplicate UAV id 3", "uav[0]"]);
}

#[test]
fn duplicate_target_ids() {
    // Lines 12 blank, 13 `[[target]]`, 14, 15, 16 blank, 17 `[[target]]`, 18 `id = 1`.
    let src = format!(
        "{HEAD}{UAV}\n[[target]]\nid = 1\nrequirement = [1, 1]\n\n[[target]]\nid = 1\nrequirement = [1, 1]\n"
    );
    expect_issue(&src, "target[1].id", 18, 6, &["duplicate target id 1"]);
}

#[test]
fn empty_fleet() {
    // No [[uav]] at all: there is no text to point at, so the error has no location.
    let e = error(HEAD);
    let i = issue(&e, "uav");
    assert!(i.message.contains("at least one [[uav]]"), "{e}");
    assert_eq!(i.location, None);
    assert!(
        e.to_string()
            .starts_with("bad.toml: uav: expected at least one [[uav]]"),
        "{e}"
    );
}

#[test]
fn out_of_range_weights() {
    // Line 9 `alpha1 = 0`, line 10 `alpha4 = -1`; values at column 10.
    let src = format!("{HEAD}[game]\nalpha1 = 0\nalpha4 = -1\n{UAV}");
    let e = error(&src);
    assert_eq!(e.issues().len(), 2, "{e}");
    assert_field(
        &e,
        "game.alpha1",
        9,
        10,
        &["expected a number in (0, 1e12]"],
    );
    assert_field(
        &e,
        "game.alpha4",
        10,
        10,
        &["expected a number in [0, 1e12]"],
    );
    assert!(
        e.to_string().starts_with("bad.toml:9:10: game.alpha1:"),
        "{e}"
    );
}

#[test]
fn withholding_on_a_cooperative_uav() {
    // Line 12 `withholding = 0.5`; the value at column 15.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, 1]\nwithholding = 0.5\n");
    expect_issue(
        &src,
        "uav[0].withholding",
        12,
        15,
        &["selfish", "cooperative"],
    );
}

#[test]
fn withholding_above_one() {
    // Line 12 behaviour, line 13 `withholding = 1.5`.
    let src = format!(
        "{HEAD}\n[[uav]]\nid = 1\nresources = [1, 1]\nbehaviour = \"selfish\"\nwithholding = 1.5\n"
    );
    expect_issue(
        &src,
        "uav[0].withholding",
        13,
        15,
        &["expected a fraction in (0, 1]", "1.5"],
    );
}

#[test]
fn unknown_behaviour() {
    // Line 12 `behaviour = "greedy"`; the value at column 13.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [1, 1]\nbehaviour = \"greedy\"\n");
    expect_issue(
        &src,
        "uav[0].behaviour",
        12,
        13,
        &["`greedy`", "`cooperative`", "`selfish`"],
    );
}

#[test]
fn leader_not_in_the_fleet() {
    // Lines 13 `[[target]]`, 14 id, 15 `leader = 9`; the value at column 10.
    let src = format!("{HEAD}{UAV}\n[[target]]\nid = 1\nleader = 9\nrequirement = [1, 1]\n");
    expect_issue(
        &src,
        "target[0].leader",
        15,
        10,
        &["expected the id of a UAV in the fleet", "9"],
    );
}

#[test]
fn fixed_position_with_count_above_one() {
    // Lines 9 `[[uav]]`, 10 id, 11 `count = 2`, 12 `position = [0, 0, 100]` (value at column 12).
    let src =
        format!("{HEAD}\n[[uav]]\nid = 1\ncount = 2\nposition = [0, 0, 100]\nresources = [1, 1]\n");
    expect_issue(&src, "uav[0].position", 12, 12, &["count = 1", "count = 2"]);
}

#[test]
fn toml_syntax_error() {
    // Line 8 `[game` lacks its `]`: reported just after `[game`, at column 6.
    let src = format!("{HEAD}[game\nalpha1 = 0.3\n{UAV}");
    expect_issue(&src, "", 8, 6, &["expected `]`"]);
}

#[test]
fn range_with_min_above_max() {
    // Line 11 `resources = [[2, 1], 1]`; the range at column 14.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nresources = [[2, 1], 1]\n");
    expect_issue(
        &src,
        "uav[0].resources[0]",
        11,
        14,
        &["min ≤ max", "[2, 1]"],
    );
    // The same in a once-per-run draw: line 11 `speed_mps = [12, 8]`, column 13.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\nspeed_mps = [12, 8]\nresources = [1, 1]\n");
    expect_issue(&src, "uav[0].speed_mps", 11, 13, &["min ≤ max", "[12, 8]"]);
}

#[test]
fn missing_required_field() {
    // `[[uav]]` at line 9 without `resources`.
    let src = format!("{HEAD}\n[[uav]]\nid = 1\n");
    let e = error(&src);
    let i = issue(&e, "uav");
    assert!(i.message.contains("missing field `resources`"), "{e}");
    assert_eq!(i.location.as_ref().map(|l| l.line), Some(9), "{e}");
}

#[test]
fn several_problems_are_all_reported() {
    // Lines 8 `[game]`, 9 `alpha1 = 0`, 10 blank, 11 `[[uav]]`, 12 id, 13 `resources = [1, -1]`,
    // 14 behaviour, 15 `withholding = 1.5`.
    let src = format!(
        "{HEAD}[game]\nalpha1 = 0\n\n[[uav]]\nid = 1\nresources = [1, -1]\nbehaviour = \"selfish\"\nwithholding = 1.5\n"
    );
    let e = error(&src);
    assert!(e.issues().len() >= 3, "{e}");
    assert_field(&e, "game.alpha1", 9, 10, &["(0, 1e12]"]);
    assert_field(&e, "uav[0].resources[1]", 13, 17, &["[1e-12, 1e12]"]);
    assert_field(&e, "uav[0].withholding", 15, 15, &["(0, 1]"]);
    assert!(e.to_string().starts_with("bad.toml:9:10:"), "{e}");
}

/// A lone `id = 4294967295` (u32::MAX) is a fleet of one, or an error about that id; never "the
/// fleet is empty".
#[test]
fn lone_uav_with_the_largest_id() {
    let src = format!("{HEAD}\n[[uav]]\nid = 4294967295\nresources = [1, 1]\n");
    match parse(&src) {
        Ok(s) => assert_eq!(
            s.fleet().iter().map(|u| u.id).collect::<Vec<_>>(),
            [u32::MAX]
        ),
        Err(e) => {
            assert!(
                !e.to_string().contains("fleet is empty"),
                "misleading error:\n{e}"
            );
            issue(&e, "uav[0].id");
        }
    }
}

/// A second UAV at u32::MAX after a valid one is kept (or rejected by name), never a panic or a
/// silently dropped UAV.
#[test]
fn second_uav_with_the_largest_id() {
    let src = format!("{HEAD}{UAV}\n[[uav]]\nid = 4294967295\nresources = [1, 1]\n");
    match parse(&src) {
        Ok(s) => assert_eq!(
            s.fleet().iter().map(|u| u.id).collect::<Vec<_>>(),
            [1, u32::MAX]
        ),
        Err(e) => {
            issue(&e, "uav[1].id");
        }
    }
}

/// A template whose ids would run past u32::MAX is an error naming the entry.
#[test]
fn uav_template_past_the_largest_id() {
    let src = format!("{HEAD}{UAV}\n[[uav]]\nid = 4294967295\ncount = 2\nresources = [1, 1]\n");
    let e = error(&src);
    assert!(
        e.issues().iter().any(|i| i.field.starts_with("uav[1]")),
        "{e}"
    );
}

/// A target generator whose ids would run past u32::MAX is an error naming it.
#[test]
fn target_generator_past_the_largest_id() {
    let src = format!(
        "{HEAD}{UAV}\n[target_generator]\ncount = 2\nfirst_id = 4294967295\nrequirement = [1, 1]\n"
    );
    let e = error(&src);
    assert!(
        e.issues()
            .iter()
            .any(|i| i.field.starts_with("target_generator")),
        "{e}"
    );
}

/// The cases above all start from a valid file: HEAD with UAV parses.
#[test]
fn the_base_of_every_case_is_valid() {
    let s = parse(&format!("{HEAD}{UAV}")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.fleet().len(), 1);
}

/// A file saved with Windows line endings is located the same, and the echoed source line does
/// not carry the `\r`.
#[test]
fn crlf_line_endings() {
    // As `out_of_range_weights`: line 9 `alpha1 = 0`, value at column 10.
    let src = format!("{HEAD}[game]\nalpha1 = 0\n{UAV}").replace('\n', "\r\n");
    let e = error(&src);
    let loc = issue(&e, "game.alpha1")
        .location
        .clone()
        .expect("a location");
    assert_eq!((loc.line, loc.column, loc.width), (9, 10, 1), "{e}");
    assert_eq!(
        loc.text, "alpha1 = 0",
        "the source line keeps its \\r: {:?}",
        loc.text
    );
}

/// A file without `[[resource]]` says so, and each requirement's wrong length, but not also
/// that the requirement is "all zero" (issue 45's note: a cascade of a second, wrong message).
#[test]
fn no_resource_types_is_not_also_an_all_zero_requirement() {
    let e = error(
        "[scenario]\nname = \"x\"\n[field]\nradius_m = 300.0\n[[uav]]\ncount = 2\nresources = [1, 1]\n[[target]]\nid = 1\nrequirement = [1, 1]\n",
    );
    let text = e.to_string();
    assert!(
        text.contains("expected at least one [[resource]]"),
        "{text}"
    );
    assert!(text.contains("expected 0 amounts"), "{text}");
    assert!(!text.contains("all zero"), "{text}");
}
