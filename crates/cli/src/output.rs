//! Output formats shared by the commands.

use clap::ValueEnum;

/// How a command prints its result.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned columns for a terminal.
    #[default]
    Table,
    /// Comma-separated values.
    Csv,
    /// JSON for programs.
    Json,
}

/// A number as text: the shortest form that reads back to the same double (so CSV and
/// tables lose nothing), in scientific notation when very small or large.
pub fn number(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-4 && x.abs() < 1e6) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A complex number as `re+imi` (a real one as `re`).
pub fn complex(z: &nalgebra::Complex<f64>) -> String {
    if z.im == 0.0 {
        number(z.re)
    } else {
        format!(
            "{}{}{}i",
            number(z.re),
            if z.im < 0.0 { "-" } else { "+" },
            number(z.im.abs())
        )
    }
}

/// Renders rows as aligned columns; the first row is the header.
pub fn table(rows: &[Vec<String>]) -> String {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for row in rows {
        let line: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(c, s)| format!("{s:<width$}", width = widths[c]))
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}

/// Renders rows as CSV, quoting cells that need it.
pub fn csv(rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .map(|s| {
                if s.contains([',', '"', '\n']) {
                    format!("\"{}\"", s.replace('"', "\"\""))
                } else {
                    s.clone()
                }
            })
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// Pretty JSON with a final newline.
pub fn json(value: &serde_json::Value) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("JSON values serialize");
    s.push('\n');
    s
}

/// The text for standard output, or written to `out` (then nothing is printed).
pub fn deliver(text: String, out: Option<&std::path::Path>) -> Result<String, crate::Failure> {
    match out {
        Some(path) => {
            std::fs::write(path, &text).map_err(|e| {
                crate::Failure::input(format!("cannot write {}: {e}", path.display()))
            })?;
            Ok(String::new())
        }
        None => Ok(text),
    }
}

/// Rows as CSV, or as aligned columns for any other format.
pub fn rows(rows: &[Vec<String>], format: Format) -> String {
    if format == Format::Csv {
        csv(rows)
    } else {
        table(rows)
    }
}
