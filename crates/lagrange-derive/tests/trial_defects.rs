//! The defects an outside trial found in the generator, one test each: colliding file names
//! (D1), a base name that is not an identifier (D14), chained definitions past the nesting
//! limit (D15), expressions whose derivatives blow up (D16) and a spec named like the
//! registry (D17). Each error is checked with its message and its `file:line:column`.

use lagrange_derive::{SpecError, generate_dir, generate_str};
use std::path::{Path, PathBuf};

/// A fresh, empty folder under the system's temporary folder, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let path =
            std::env::temp_dir().join(format!("lagrange-derive-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }

    fn write(&self, file: &str, text: &str) {
        std::fs::write(self.0.join(file), text).unwrap();
    }

    fn read(&self, file: &str) -> String {
        std::fs::read_to_string(self.0.join(file))
            .unwrap_or_else(|e| panic!("{}: {e}", self.0.join(file).display()))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Generates the specs in `specs` into `out` as the build script does.
fn generate(specs: &TempDir, out: &TempDir) -> Result<(), SpecError> {
    generate_dir(&specs.0, &out.0, "crate::model", &specs.0).map(|_| ())
}

/// The error of a spec, as displayed (`t.toml:line:col: error: ...\n  help: ...`).
fn error(text: &str) -> String {
    match generate_str("t.toml", "t", text) {
        Ok(_) => panic!("the spec was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The 1-based line of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines().position(|l| l.starts_with(start)).unwrap() + 1
}

/// An oscillator, V = ½kx², with a parameterization `alt` (m = 1, k = w²).
const OSC: &str = r#"[coordinates]
x = {}

[parameters]
m = { default = 1.0, range = "(0, inf)" }
k = { default = 4.0 }

[energy]
T = "0.5*m*dt(x).powi(2)"
V = "0.5*k*x.powi(2)"

[parameterizations.alt.parameters]
w = { default = 2.0 }

[parameterizations.alt.map]
m = "1"
k = "w.powi(2)"
"#;

/// A quartic oscillator, V = ¼·w·x⁴.
const OSC_ALT: &str = r#"[coordinates]
x = {}

[parameters]
w = { default = 2.0 }

[energy]
T = "0.5*dt(x).powi(2)"
V = "0.25*w*x.powi(4)"
"#;

#[test]
fn d1_generated_file_names_never_collide() {
    // `osc.alt` (a variant) and `osc__alt` (a spec) once both went to `osc__alt.rs`.
    let (specs, out) = (TempDir::new("d1-specs"), TempDir::new("d1-out"));
    specs.write("osc.toml", OSC);
    specs.write("osc__alt.toml", OSC_ALT);
    generate(&specs, &out).unwrap();
    let registry = out.read("models.rs");
    let variant = out.read(&included(&registry, "osc.alt", "equations"));
    let quartic = out.read(&included(&registry, "osc__alt", "equations"));
    assert!(variant.contains("w^2*x"), "{variant}");
    assert!(quartic.contains("w*x^3"), "{quartic}");
    assert_eq!(
        included(&registry, "osc.alt", "source"),
        "models/osc.alt.rs"
    );
    assert_eq!(
        included(&registry, "osc__alt", "source"),
        "models/osc__alt.rs"
    );

    // Names that differ only in case would share files where the file system ignores case.
    let (specs, out) = (TempDir::new("d1-case-specs"), TempDir::new("d1-case-out"));
    specs.write("Osc.toml", OSC_ALT);
    specs.write("osc.toml", OSC);
    if std::fs::read_dir(&specs.0).unwrap().count() < 2 {
        return; // this file system ignores case: the two files are one
    }
    let e = generate(&specs, &out).unwrap_err().to_string();
    let first = specs.0.join("Osc.toml");
    let second = specs.0.join("osc.toml");
    let expected = format!(
        "{}:1:1: error: the model `osc` of this spec has the name of one from {} (`Osc`: the names differ only in case, which some file systems ignore)\n  help: rename one of the two spec files",
        shown(&specs.0, &second),
        shown(&specs.0, &first)
    );
    assert_eq!(e, expected);
}

/// The file, relative to the output folder, that the registry includes as the `field`
/// (`source` or `equations`) of the model `model`.
fn included(registry: &str, model: &str, field: &str) -> String {
    // Without white space, which depends on how the formatter breaks lines.
    let registry: String = registry.split_whitespace().collect();
    let info = registry
        .split("info:")
        .find(|info| info.contains(&format!("name:\"{model}\",")))
        .unwrap_or_else(|| panic!("no model `{model}` in the registry:\n{registry}"));
    let start = format!("{field}:include_str!(concat!(env!(\"OUT_DIR\"),\"/");
    let path = &info[info.find(&start).expect("the field") + start.len()..];
    path[..path.find('"').unwrap()].to_string()
}

/// A spec file as messages show it: relative to the spec folder (the `display_root`).
fn shown(root: &Path, file: &Path) -> String {
    file.strip_prefix(root).unwrap().display().to_string()
}

#[test]
fn d14_base_must_be_an_identifier() {
    for (base, message) in [
        ("my base", "`my base` is not a valid name"),
        ("type", "`type` is not a valid name"),
        ("gen", "`gen` is not a valid name"),
    ] {
        let text = OSC.replace(
            "[coordinates]",
            &format!("[model]\nbase = \"{base}\"\n\n[coordinates]"),
        );
        assert_eq!(
            error(&text),
            format!(
                "t.toml:2:8: error: {message}\n  help: names start with a letter and contain letters, digits and `_` (not a Rust keyword)"
            )
        );
    }
    // Every other name that becomes an identifier of the generated code is checked too.
    let text = OSC.replace("k = { default = 4.0 }", "NQ = { default = 4.0 }");
    assert_eq!(
        error(&text),
        "t.toml:6:1: error: `NQ` is reserved\n  help: choose another name: the generated code already uses this one"
    );
}

/// `count` definitions, each the sine of the previous one, the first `sin(first)`, and
/// `V = k*d{count-1}*x.powi(2)`.
fn chained(first: &str, count: usize) -> String {
    let mut text = String::from(
        "[coordinates]\nx = {}\n\n[parameters]\nk = { default = 2.0 }\n\n[definitions]\n",
    );
    text.push_str(&format!("d0 = \"sin({first})\"\n"));
    for i in 1..count {
        text.push_str(&format!("d{i} = \"sin(d{})\"\n", i - 1));
    }
    text.push_str(&format!(
        "\n[energy]\nT = \"0.5*dt(x).powi(2)\"\nV = \"k*d{}*x.powi(2)\"\n",
        count - 1
    ));
    text
}

#[test]
fn d15_chained_definitions_are_limited() {
    // `d0 = sin(x)` is 2 deep and each definition one more: `d999` is the first past 1000,
    // reported at its `sin`, before any derivation.
    let text = chained("x", 5_000);
    let line = line_of(&text, "d999 = \"sin(");
    assert_eq!(
        error(&text),
        format!(
            "t.toml:{line}:9: error: the expression is nested 1001 operations deep here with its definitions substituted, more than 1000\n  help: a chain of definitions that each apply a function to the previous one nests one level per definition: shorten the chain"
        )
    );
    // Method calls nest as deep within one expression: the 1000th `sin` is the first past.
    let text = OSC.replace("0.5*k*x.powi(2)", &format!("x{}", ".sin()".repeat(1_000)));
    let e = error(&text);
    assert!(
        e.starts_with("t.toml:10:6002: error: the expression is nested 1001 operations deep"),
        "{e}"
    );
    assert_eq!(text.lines().nth(9).unwrap()[6001..], *"sin()\"");

    // At the limit the chain builds, and every recursion of the generator (parsing,
    // differentiation, printing, emission) goes 1000 deep without overflowing the stack.
    // Here the chain is of the parameter, so that its derivatives stay small.
    let text = chained("k", 997);
    let generated = generate_str("t.toml", "t", &text).unwrap_or_else(|e| panic!("{e}"));
    let functions = &generated.variants[0].functions;
    syn::parse_file(functions).expect("the generated code is valid Rust");
}

/// The trial's blow-up: V with a product of `n` cosines of the two coordinates.
fn blowup(n: usize) -> String {
    let product: Vec<String> = (1..=n).map(|i| format!("cos({i}*theta - phi)")).collect();
    format!(
        r#"[coordinates]
theta = {{}}
phi = {{}}

[parameters]
m = {{ default = 1.0, range = "(0, inf)" }}
k = {{ default = 2.0 }}

[energy]
T = "0.5*m*(dt(theta).powi(2) + dt(phi).powi(2))"
V = "0.5*k*theta.powi(2) + 0.5*k*phi.powi(2) + k*{}"
"#,
        product.join("*")
    )
}

const GROWTH_HELP: &str = "\n  help: the product rule turns a product of n factors that depend on the coordinates into n products of n factors, and the equations and their Jacobians differentiate it up to three times: use fewer such factors (a sum grows far less than a product), or split the model";

#[test]
fn d16_expression_blowup_fails_fast() {
    // 30 factors build (11 s with rustc, the trial found).
    generate_str("t.toml", "t", &blowup(30)).unwrap_or_else(|e| panic!("{e}"));
    // 100 factors would be 5 MB of Rust: the simplified derivatives (their terms multiplied
    // out) pass the graph's budget before the equations reach the budget of generated code.
    assert_eq!(
        error(&blowup(100)),
        format!(
            "t.toml:11:5: error: the derivatives of this expression grew past the generator's budget (2000000 nodes and operands) while deriving the Jacobian row of `theta` of `t`{GROWTH_HELP}"
        )
    );
    // More: the derivation stops at a budget (of the generated code, or of the graph itself,
    // whichever is reached first), long before memory, at the expression that grew.
    for n in [400, 900] {
        let e = error(&blowup(n));
        assert!(e.starts_with("t.toml:11:5: error: the "), "{e}");
        assert!(e.contains("grew past the generator's budget"), "{e}");
        assert!(e.ends_with(GROWTH_HELP), "{e}");
    }
    // Printing the equations writes shared subexpressions out each time: exponentially
    // long here (2^40 sines), it is cut.
    let mut text = String::from("[coordinates]\nx = {}\n\n[definitions]\nd0 = \"x.sin()\"\n");
    for i in 1..40 {
        text.push_str(&format!("d{i} = \"d{0}.sin() + d{0}.cos()\"\n", i - 1));
    }
    text.push_str("\n[energy]\nT = \"0.5*dt(x).powi(2)\"\nV = \"d39\"\n");
    let generated = generate_str("t.toml", "t", &text).unwrap_or_else(|e| panic!("{e}"));
    let equations = &generated.variants[0].equations_text;
    assert!(equations.len() < 1_000_000, "{} bytes", equations.len());
    assert!(equations.contains("(cut: the expression is longer than this)"));
}

#[test]
fn d17_spec_named_models_does_not_clobber_the_registry() {
    let (specs, out) = (TempDir::new("d17-specs"), TempDir::new("d17-out"));
    specs.write("models.toml", OSC_ALT);
    specs.write("osc.toml", OSC);
    generate(&specs, &out).unwrap();
    let registry = out.read("models.rs");
    assert!(registry.contains("pub static MODELS"), "{registry}");
    let functions = out.read(&included(&registry, "models", "source"));
    assert!(functions.contains("pub fn mass_forcing"), "{functions}");
}

#[test]
fn a_spec_whose_file_names_are_too_long_fails_at_the_spec_before_anything_is_written() {
    // A 240-character spec name: its own file fits the 255 bytes of a file name, the
    // generated `NAME.equations.json` does not; the build said `models:0:0: cannot write`.
    let (specs, out) = (TempDir::new("long-specs"), TempDir::new("long-out"));
    let name = "a".repeat(240);
    specs.write(&format!("{name}.toml"), OSC);
    let e = generate(&specs, &out).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{name}.toml:1:1: error: the generated file `{name}."
        )),
        "{e}"
    );
    assert!(
        e.contains("file systems allow 255") && e.contains("help: shorten"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(&out.0).unwrap().count(),
        0,
        "nothing is written"
    );
}
