//! One test per spec error: the message, the help, and the exact `line:column` it points at.
//! Columns are 1-based characters; inside an expression the location is the offending token
//! within the string.

use lagrange_derive::generate_str;

/// The error a spec produces, as displayed (`t.toml:line:col: error: ...\n  help: ...`).
fn error(text: &str) -> String {
    match generate_str("t.toml", "t", text) {
        Ok(_) => panic!("the spec was accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts the location, message and help of the error of `text`, and that the text at the
/// location starts with `at` (so that the expected line and column are checked twice).
fn check(text: &str, location: &str, at: &str, message: &str, help: Option<&str>) {
    let mut expected = format!("t.toml:{location}: error: {message}");
    if let Some(help) = help {
        expected.push_str(&format!("\n  help: {help}"));
    }
    assert_eq!(error(text), expected, "spec:\n{text}");
    let (line, column) = location.split_once(':').expect("line:column");
    let (line, column): (usize, usize) = (line.parse().unwrap(), column.parse().unwrap());
    let rest: String = text
        .lines()
        .nth(line - 1)
        .expect("line in the spec")
        .chars()
        .skip(column - 1)
        .collect();
    assert!(
        rest.starts_with(at),
        "at {location} the spec reads `{rest}`, expected `{at}`"
    );
}

/// A valid one-coordinate spec, to which a test appends tables (lines 1–8).
const OSCILLATOR: &str = r#"[coordinates]
x = { doc = "position", unit = "m" }

[parameters]
m = { default = 1.0, range = "(0, inf)" }
k = { default = 2.0 }

[energy]
"#;

fn oscillator(rest: &str) -> String {
    format!("{OSCILLATOR}{rest}")
}

const DUPLICATE_HELP: &str =
    "every coordinate, velocity, parameter and definition needs its own name";

#[test]
fn the_base_spec_is_valid() {
    let text = oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"0.5*k*x.powi(2)\"\n");
    let g = generate_str("t.toml", "t", &text).expect("valid");
    assert_eq!(g.variants.len(), 1);
}

#[test]
fn toml_syntax_error() {
    // The string on line 9 is not closed: TOML reports the end of the line.
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\nV = \"0\"\n"),
        "9:25",
        "",
        "invalid basic string, expected `\"`",
        Some("see docs/spec.md for the spec format"),
    );
}

#[test]
fn unknown_field() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nU = \"0\"\n"),
        "10:1",
        "U = ",
        "unknown field `U`, expected one of `T`, `V`, `L`",
        Some("see docs/spec.md for the spec format"),
    );
}

#[test]
fn unknown_symbol_suggests_the_closest_name() {
    // `mm` is the 5th character of the string whose quote is at column 5.
    check(
        &oscillator("T = \"0.5*mm*dt(x).powi(2)\"\n"),
        "9:10",
        "mm*",
        "unknown symbol `mm`",
        Some("did you mean `m`?"),
    );
}

#[test]
fn unknown_symbol_without_a_close_name_lists_the_known_ones() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"0.5*stiffness*x.powi(2)\"\n"),
        "10:10",
        "stiffness",
        "unknown symbol `stiffness`",
        Some("known names here: k, m, x, x_dot"),
    );
}

#[test]
fn suggestion_is_deterministic_between_equally_close_names() {
    // `mc` is one edit from both `ma` and `mb`: the first in alphabetical order wins, every
    // time (the names live in a hash map, whose order changes from run to run).
    let text = r#"[coordinates]
x = {}

[parameters]
mb = { default = 1.0 }
ma = { default = 1.0 }

[energy]
T = "0.5*mc*dt(x).powi(2)"
"#;
    for _ in 0..20 {
        check(
            text,
            "9:10",
            "mc*",
            "unknown symbol `mc`",
            Some("did you mean `ma`?"),
        );
    }
}

#[test]
fn expression_syntax_error_points_at_the_bad_token() {
    // `@` is character 23 of the string.
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2) + @\"\n"),
        "9:28",
        "@",
        "not a valid expression: expected an expression",
        None,
    );
    // Two operands without an operator.
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"k x\"\n"),
        "10:8",
        "x\"",
        "not a valid expression: unexpected token",
        None,
    );
}

#[test]
fn expression_ending_early_points_at_its_end() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2) +\"\n"),
        "9:27",
        "\"",
        "not a valid expression: unexpected end of input, expected an expression",
        None,
    );
    // Inside parentheses: at the closing one.
    check(
        &oscillator("T = \"0.5*m*(dt(x).powi(2) + )*m\"\n"),
        "9:29",
        ")*m",
        "not a valid expression: unexpected end of input, expected an expression",
        None,
    );
}

#[test]
fn unbalanced_parentheses() {
    check(
        &oscillator("T = \"0.5*m*(dt(x).powi(2)\"\n"),
        "9:12",
        "(dt",
        "not a valid expression: this `(` is never closed",
        None,
    );
    check(
        &oscillator("T = \"0.5*m*dt(x)).powi(2)\"\n"),
        "9:17",
        ").powi",
        "not a valid expression: unmatched `)`",
        None,
    );
}

#[test]
fn error_in_a_multi_line_string() {
    let text = oscillator("T = \"\"\"\n0.5*m*dt(x).powi(2)\n  + mm\"\"\"\n");
    check(
        &text,
        "11:5",
        "mm",
        "unknown symbol `mm`",
        Some("did you mean `m`?"),
    );
}

#[test]
fn caret_is_not_a_power() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"0.5*k*x^2\"\n"),
        "10:13",
        "^2",
        "`^` is exclusive-or in Rust, not a power",
        Some("write `x.powi(2)` for an integer power, `x.powf(y)` otherwise"),
    );
}

#[test]
fn parameter_named_like_a_coordinate() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { default = 1.0 }
x = { default = 2.0 }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "6:1",
        "x = { default = 2.0",
        "duplicate name `x`: already a coordinate at 2:1",
        Some(DUPLICATE_HELP),
    );
}

#[test]
fn parameter_named_like_a_velocity() {
    let text = r#"[coordinates]
x = {}

[parameters]
x_dot = { default = 2.0 }

[energy]
T = "0.5*dt(x).powi(2)"
"#;
    check(
        text,
        "5:1",
        "x_dot",
        "duplicate name `x_dot`: already a velocity at 2:1",
        Some(DUPLICATE_HELP),
    );
}

#[test]
fn definition_named_like_a_parameter() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\n\n[definitions]\nk = \"2*m\"\n"),
        "12:1",
        "k = ",
        "duplicate name `k`: already a parameter at 6:1",
        Some(DUPLICATE_HELP),
    );
}

#[test]
fn reserved_name() {
    let text = r#"[coordinates]
x = {}

[parameters]
pi = { default = 3.0 }

[energy]
T = "0.5*dt(x).powi(2)"
"#;
    check(
        text,
        "5:1",
        "pi = ",
        "`pi` is reserved",
        Some("choose another name: this one already means something in expressions"),
    );
}

#[test]
fn force_on_an_unknown_coordinate() {
    let text = r#"[coordinates]
theta = {}

[energy]
T = "0.5*dt(theta).powi(2)"

[forces]
theat = "-dt(theta)"
"#;
    check(
        text,
        "8:1",
        "theat",
        "force on an unknown coordinate `theat`",
        Some("[forces] keys are coordinates: theta; did you mean `theta`?"),
    );
}

#[test]
fn coordinate_without_inertia() {
    let text = r#"[coordinates]
x = {}
y = {}

[energy]
T = "0.5*dt(x).powi(2)"
V = "y.powi(2)"
"#;
    check(
        text,
        "6:5",
        "\"0.5*dt(x)",
        "the mass matrix of `t` is singular: the coordinate `y` has no inertia",
        Some("T must contain dt(y) (or a velocity that depends on it)"),
    );
}

#[test]
fn two_coordinates_with_the_same_motion() {
    let text = r#"[coordinates]
x = {}
y = {}

[energy]
T = "0.5*(dt(x) + dt(y)).powi(2)"
"#;
    check(
        text,
        "6:5",
        "\"0.5*(dt",
        "the mass matrix of `t` is singular at the default parameters and x=0, y=0 (smallest/largest pivot 0.0e0)",
        Some(
            "two coordinates describe the same motion, a mass is zero at its default, or M vanishes at this configuration (M must be regular at q = 0 and at three other points the generator checks)",
        ),
    );
}

#[test]
fn mass_zero_at_its_default() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { default = 0.0, range = "[0, inf)" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "8:5",
        "\"0.5*m",
        "the mass matrix of `t` is singular at the default parameters and x=0 (smallest/largest pivot 0.0e0)",
        Some(
            "two coordinates describe the same motion, a mass is zero at its default, or M vanishes at this configuration (M must be regular at q = 0 and at three other points the generator checks)",
        ),
    );
}

#[test]
fn mass_matrix_that_depends_on_velocities() {
    check(
        &oscillator("T = \"m*dt(x).powi(4)\"\n"),
        "9:5",
        "\"m*dt",
        "the mass matrix entry M[x, x] depends on the velocity `x_dot`",
        Some(
            "the kinetic energy must be quadratic in the velocities (at most a linear term besides) so that M does not depend on them",
        ),
    );
}

#[test]
fn ignorable_coordinate_that_is_not() {
    let text = r#"[coordinates]
x = { ignorable = true }
y = {}

[energy]
T = "0.5*dt(x).powi(2) + 0.5*dt(y).powi(2)"
V = "y.powi(2) + x.sin()"
"#;
    check(
        text,
        "2:1",
        "x = { ignorable",
        "`x` is marked ignorable, but the equation of `x` depends on its position",
        Some("remove `ignorable = true`, or check T, V and the forces for this coordinate"),
    );
}

#[test]
fn default_outside_its_range() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { doc = "mass", default = -1.0, range = "(0, inf)" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "5:31",
        "-1.0",
        "the default -1 of `m` is outside its range (0, inf)",
        Some("change `default` or `range` so that the default is allowed"),
    );
}

#[test]
fn default_outside_its_range_in_a_table() {
    let text = r#"[coordinates]
x = {}

[parameters.m]
doc = "mass"
default = 0
range = "(0, inf)"

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "6:11",
        "0",
        "the default 0 of `m` is outside its range (0, inf)",
        Some("change `default` or `range` so that the default is allowed"),
    );
}

#[test]
fn bad_range_syntax() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { default = 1.0, range = "0, inf" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "5:30",
        "\"0, inf\"",
        "bad range for `m`: a range starts with `[` or `(`: write an interval such as \"[0, 1)\" or \"(0, inf)\"",
        None,
    );
}

#[test]
fn empty_range() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { default = 1.0, range = "(2, 1)" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "5:30",
        "\"(2, 1)\"",
        "bad range for `m`: the range (2, 1) is empty",
        None,
    );
}

/// The oscillator with a parameterization `unit` (its header on line 12).
fn parameterized(map: &str) -> String {
    oscillator(&format!(
        "T = \"0.5*m*dt(x).powi(2)\"\nV = \"0.5*k*x.powi(2)\"\n\n[parameterizations.unit]\nparameters = {{ w = {{ default = 1.0 }} }}\nmap = {map}\n"
    ))
}

#[test]
fn parameterized_spec_is_valid() {
    let g = generate_str(
        "t.toml",
        "t",
        &parameterized("{ m = \"1\", k = \"w.powi(2)\" }"),
    )
    .expect("valid");
    assert_eq!(g.variants.len(), 2);
}

#[test]
fn parameterization_missing_a_map_entry() {
    check(
        &parameterized("{ k = \"w.powi(2)\" }"),
        "12:1",
        "[parameterizations.unit]",
        "parameterization `unit` does not map `m`",
        Some("its [map] must give every parameter of the model as an expression"),
    );
}

#[test]
fn a_parameterization_gives_its_own_coordinate_units() {
    let text = parameterized("{ m = \"1\", k = \"w.powi(2)\" }\nunits = { x = \"\" }");
    let g = generate_str("t.toml", "t", &text).expect("valid");
    let unit = |v: usize| g.variants[v].equations.coordinates[0].unit.clone();
    assert_eq!((unit(0), unit(1)), ("m".to_string(), String::new()));
}

#[test]
fn unit_of_an_unknown_coordinate() {
    check(
        &parameterized("{ m = \"1\", k = \"w.powi(2)\" }\nunits = { xx = \"\" }"),
        "15:11",
        "xx = ",
        "unit of an unknown coordinate `xx`",
        Some("[units] keys are coordinates: x; did you mean `x`?"),
    );
}

#[test]
fn map_of_an_unknown_parameter() {
    check(
        &parameterized("{ m = \"1\", k = \"w.powi(2)\", kk = \"w\" }"),
        "14:35",
        "kk = ",
        "`kk` in the map of `unit` is not a parameter of the model",
        Some("map the model's parameters: m, k; did you mean `k`?"),
    );
}

#[test]
fn map_that_uses_a_model_parameter() {
    check(
        &parameterized("{ m = \"1\", k = \"m*w.powi(2)\" }"),
        "14:23",
        "m*w",
        "`m` cannot be used here: it is a parameter of the model; write it through the parameters of `unit`",
        None,
    );
}

#[test]
fn map_that_uses_the_state() {
    check(
        &parameterized("{ m = \"1\", k = \"dt(w)\" }"),
        "14:23",
        "dt(w)",
        "`dt` cannot be used here: parameters do not depend on time",
        None,
    );
}

#[test]
fn dt_of_an_expression_with_velocities() {
    // At the outer `dt`: its argument `dt(x)` already contains the velocity.
    check(
        &oscillator("T = \"0.5*m*dt(dt(x)).powi(2)\"\n"),
        "9:12",
        "dt(dt(x))",
        "dt() of an expression that contains the velocity `x_dot` would need accelerations, which the equations may not contain",
        None,
    );
}

#[test]
fn acceleration_in_the_lagrangian() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2) + x*x_ddot\"\n"),
        "9:30",
        "x_ddot",
        "`x_ddot` cannot be used here: accelerations may not appear in a Lagrangian or in generalized forces",
        None,
    );
}

#[test]
fn definition_used_before_it_is_defined() {
    let text = r#"[coordinates]
x = {}

[definitions]
a = "2*b"
b = "x"

[energy]
T = "0.5*dt(x).powi(2)"
V = "a"
"#;
    check(
        text,
        "5:8",
        "b\"",
        "`b` cannot be used here: it is defined further down; move its definition above this use",
        None,
    );
}

#[test]
fn unknown_function() {
    let help =
        "available: sin, cos, tan, exp, ln, sqrt, powi, powf, recip, dt (as `x.sin()` or `sin(x)`)";
    // As a method: at the method name.
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"k*x.sine()\"\n"),
        "10:10",
        "sine()",
        "unknown function `sine`",
        Some(help),
    );
    // As a free function: at its name.
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"k*sine(x)\"\n"),
        "10:8",
        "sine(x)",
        "unknown function `sine`",
        Some(help),
    );
}

#[test]
fn powi_with_a_symbolic_exponent() {
    check(
        &oscillator("T = \"0.5*m*dt(x).powi(2)\"\nV = \"x.powi(k)\"\n"),
        "10:13",
        "k)",
        "`powi` needs an integer literal exponent",
        Some("use `powf` for a non-integer or symbolic exponent"),
    );
}

#[test]
fn unknown_default_parameterization() {
    let text = format!(
        "[model]\ndefault = \"unti\"\n\n{}",
        parameterized("{ m = \"1\", k = \"w.powi(2)\" }")
    );
    check(
        &text,
        "2:11",
        "\"unti\"",
        "`default = \"unti\"` names no parameterization",
        Some("parameterizations of this spec: unit; did you mean `unit`?"),
    );
}

#[test]
fn default_without_parameterizations() {
    let text = format!(
        "[model]\ndefault = \"nondimensional\"\n\n{}",
        oscillator("T = \"0.5*m*dt(x).powi(2)\"\n")
    );
    check(
        &text,
        "2:11",
        "\"nondimensional\"",
        "`default = \"nondimensional\"` names no parameterization",
        Some("parameterizations of this spec: none"),
    );
}

#[test]
fn parameter_without_a_default() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { doc = "mass" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "5:5",
        "{ doc",
        "missing field `default`",
        Some("see docs/spec.md for the spec format"),
    );
}

#[test]
fn default_of_the_wrong_type() {
    let text = r#"[coordinates]
x = {}

[parameters]
m = { default = "one" }

[energy]
T = "0.5*m*dt(x).powi(2)"
"#;
    check(
        text,
        "5:17",
        "\"one\"",
        "invalid type: string \"one\", expected f64",
        Some("see docs/spec.md for the spec format"),
    );
}

#[test]
fn empty_expression() {
    check(
        &oscillator("T = \"  \"\n"),
        "9:6",
        "  \"",
        "empty expression",
        Some("write an expression such as `0.5*m*dt(x).powi(2)`"),
    );
}

#[test]
fn potential_without_kinetic_energy() {
    check(
        &oscillator("V = \"0.5*k*x.powi(2)\"\n"),
        "8:1",
        "[energy]",
        "[energy] has V but no T",
        Some("give the kinetic energy T (and V), or the Lagrangian L"),
    );
}

#[test]
fn from_base_of_an_unknown_parameter() {
    let text = format!(
        "{}from_base = {{ w = \"(k/m).sqrt()\", ww = \"k\" }}\n",
        parameterized("{ m = \"1\", k = \"w.powi(2)\" }")
    );
    check(
        &text,
        "15:35",
        "ww = ",
        "`ww` in [from_base] of `unit` is not one of its parameters",
        Some("[from_base] gives each of w from the model's parameters; did you mean `w`?"),
    );
}

#[test]
fn from_base_with_an_unknown_symbol() {
    let text = format!(
        "{}from_base = {{ w = \"(k/mass).sqrt()\" }}\n",
        parameterized("{ m = \"1\", k = \"w.powi(2)\" }")
    );
    check(
        &text,
        "15:23",
        "mass",
        "unknown symbol `mass`",
        Some("known names here: k, m"),
    );
}

#[test]
fn from_base_converts_base_parameters() {
    let text = format!(
        "{}from_base = {{ w = \"(k/m).sqrt()\" }}\n",
        parameterized("{ m = \"1\", k = \"w.powi(2)\" }")
    );
    let g = generate_str("t.toml", "t", &text).expect("valid");
    let source = &g.variants[1].functions;
    assert!(source.contains("pub fn from_base"), "{source}");
    assert!(source.contains("(_base_k / _base_m).sqrt()"), "{source}");
}
