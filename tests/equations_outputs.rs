//! The readable equations of every registered model: the LaTeX is a well-formed amsmath
//! `align` (no TeX engine is assumed here, so the test checks what makes LaTeX fail: braces
//! and `\left … \right` balanced and nested, one `&=` per row, one row per coordinate, only
//! known commands), and the JSON holds every entry of M and F.

use slosh_model::models;

/// The commands the LaTeX writer may emit.
const COMMANDS: &[&str] = &[
    "begin",
    "end",
    "left",
    "right",
    "frac",
    "sqrt",
    "sin",
    "cos",
    "tan",
    "exp",
    "ln",
    "dot",
    "ddot",
    "bar",
    "mathrm",
    "pi",
    "ldots",
    "text",
    "alpha",
    "beta",
    "gamma",
    "Gamma",
    "delta",
    "Delta",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "Theta",
    "kappa",
    "lambda",
    "Lambda",
    "mu",
    "nu",
    "xi",
    "Xi",
    "rho",
    "sigma",
    "Sigma",
    "tau",
    "phi",
    "Phi",
    "chi",
    "psi",
    "Psi",
    "omega",
    "Omega",
];

/// Checks the structure of one LaTeX text; an error says what is wrong and where.
fn well_formed(latex: &str) -> Result<(), String> {
    let mut braces = 0i64;
    let mut lefts = Vec::new();
    let chars: Vec<char> = latex.chars().collect();
    let mut k = 0;
    while k < chars.len() {
        match chars[k] {
            '{' => braces += 1,
            '}' => braces -= 1,
            '%' => {
                while k < chars.len() && chars[k] != '\n' {
                    k += 1;
                }
            }
            '\\' => {
                let start = k + 1;
                let mut end = start;
                while end < chars.len() && chars[end].is_ascii_alphabetic() {
                    end += 1;
                }
                let command: String = chars[start..end].iter().collect();
                if command.is_empty() {
                    // `\,`, `\\`, `\_` and `\ `.
                    if !matches!(chars.get(start), Some(',' | '\\' | '_' | ' ')) {
                        return Err(format!("a stray backslash at {k}"));
                    }
                    k = start + 1;
                    continue;
                }
                if !COMMANDS.contains(&command.as_str()) {
                    return Err(format!("unknown command \\{command} at {k}"));
                }
                match command.as_str() {
                    "left" => lefts.push(k),
                    "right" => {
                        lefts
                            .pop()
                            .ok_or(format!("\\right without \\left at {k}"))?;
                    }
                    _ => {}
                }
                k = end;
                continue;
            }
            _ => {}
        }
        if braces < 0 {
            return Err(format!("a closing brace without its opening one at {k}"));
        }
        k += 1;
    }
    if braces != 0 {
        return Err(format!("{braces} braces left open"));
    }
    if let Some(at) = lefts.pop() {
        return Err(format!("\\left at {at} without \\right"));
    }
    Ok(())
}

#[test]
fn the_latex_of_every_model_is_a_well_formed_align() {
    for model in models() {
        let info = model.info();
        let latex = info.equations_latex;
        well_formed(latex).unwrap_or_else(|e| panic!("{}: {e}\n{latex}", info.name));
        let body = latex
            .split_once("\\begin{align}\n")
            .and_then(|(_, rest)| rest.split_once("\n\\end{align}\n"))
            .unwrap_or_else(|| panic!("{}: no align environment", info.name))
            .0;
        let rows: Vec<&str> = body.split(" \\\\\n").collect();
        assert_eq!(rows.len(), info.nq(), "{}: rows", info.name);
        for row in rows {
            assert_eq!(row.matches("&=").count(), 1, "{}: {row}", info.name);
            well_formed(row).unwrap_or_else(|e| panic!("{}: {e} in {row}", info.name));
        }
    }
}

#[test]
fn the_latex_checker_finds_what_breaks_latex() {
    assert!(well_formed(r"\frac{a}{b}").is_ok());
    assert!(well_formed(r"\frac{a}{b").is_err());
    assert!(well_formed(r"\left(a").is_err());
    assert!(well_formed(r"a\right)").is_err());
    assert!(well_formed(r"\sinh x").is_err());
    assert!(well_formed(r"a}{").is_err());
}

#[test]
fn the_paper_model_reads_as_eqs_12_to_15() {
    let info = slosh_model::find("slosh_vehicle").unwrap().info();
    // Eq. (15) in LaTeX: the left-hand side as the writer puts it, the right-hand side's
    // three terms in any order.
    let latex = info.equations_latex;
    let row = latex
        .lines()
        .rfind(|l| l.contains("&="))
        .unwrap_or_else(|| panic!("{latex}"));
    assert!(
        row.trim_start().starts_with(r"\cos\left(\theta + \phi\right)\,\ddot{z} + \sin\left(\theta + \phi\right)\,\ddot{x} + \left(1 - \beta\,\cos\left(\phi\right)\right)\ddot{\theta} + \ddot{\phi} &= "),
        "{row}"
    );
    for term in [
        r"\beta\,\dot{\theta}^{2}\,\sin\left(\phi\right)",
        r"\lambda\,\sin\left(\theta + \phi\right)",
        r"\mathrm{cphi}\,\dot{\phi}",
    ] {
        assert!(row.contains(term), "{term} in {row}");
    }
    let json: serde_json::Value = serde_json::from_str(info.equations_json).unwrap();
    let mass = json["mass"].as_array().unwrap();
    assert_eq!(mass.len(), 4);
    assert_eq!(mass[3][3]["text"], "1");
    assert_eq!(mass[3][2]["text"], "1 - beta*cos(phi)");
    assert_eq!(json["forcing"].as_array().unwrap().len(), 4);
    assert_eq!(json["row_scale"][3], "1/eps");
}
