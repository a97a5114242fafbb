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

/// Writes rows, the header first, as CSV or as aligned columns, without holding them all:
/// `rows` is called once for CSV, and twice for a table (for the widths, then the text).
pub fn stream_rows<I: Iterator<Item = Vec<String>>>(
    out: &mut dyn std::io::Write,
    format: Format,
    header: &[String],
    rows: impl Fn() -> I,
) -> std::io::Result<()> {
    if format == Format::Csv {
        out.write_all(csv(&[header.to_vec()]).as_bytes())?;
        for row in rows() {
            out.write_all(csv(&[row]).as_bytes())?;
        }
        return Ok(());
    }
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in rows() {
        for (c, cell) in row.iter().enumerate() {
            let w = cell.chars().count();
            match widths.get_mut(c) {
                Some(width) => *width = (*width).max(w),
                None => widths.push(w),
            }
        }
    }
    let line = |row: &[String]| {
        let cells: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(c, s)| format!("{s:<width$}", width = widths[c]))
            .collect();
        let mut text = cells.join("  ").trim_end().to_string();
        text.push('\n');
        text
    };
    out.write_all(line(header).as_bytes())?;
    for row in rows() {
        out.write_all(line(&row).as_bytes())?;
    }
    Ok(())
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

/// Where a command's text goes: its staged `--out` file, or standard output.
pub enum Destination<'a> {
    File(crate::files::TargetWriter<'a>),
    Stdout(&'a mut dyn std::io::Write),
}

impl Destination<'_> {
    /// The failure to report for a write error here.
    pub fn failure(&self, e: std::io::Error) -> crate::Failure {
        match self {
            Destination::File(w) => w.failure(e),
            Destination::Stdout(_) => crate::stdout_failure(e),
        }
    }

    /// Writes all of `text`.
    pub fn text(&mut self, text: &str) -> Result<(), crate::Failure> {
        std::io::Write::write_all(self, text.as_bytes()).map_err(|e| self.failure(e))
    }
}

impl std::io::Write for Destination<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        match self {
            Destination::File(w) => w.write(bytes),
            Destination::Stdout(w) => w.write(bytes),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Destination::File(w) => w.flush(),
            Destination::Stdout(w) => w.flush(),
        }
    }
}

impl crate::Io<'_> {
    /// The destination of the text: the staged file `out`, or standard output.
    pub fn destination(&mut self, out: Option<crate::files::FileId>) -> Destination<'_> {
        match out {
            Some(id) => Destination::File(self.files.writer(id)),
            None => Destination::Stdout(&mut *self.stdout),
        }
    }

    /// Writes `text` to the staged file `out`, or to standard output.
    pub fn emit(
        &mut self,
        out: Option<crate::files::FileId>,
        text: &str,
    ) -> Result<(), crate::Failure> {
        self.destination(out).text(text)
    }
}

/// Stages `--out FILE` if given.
pub fn stage_out(
    files: &mut crate::files::Files,
    out: &Option<std::path::PathBuf>,
) -> Result<Option<crate::files::FileId>, crate::Failure> {
    out.as_ref()
        .map(|path| files.stage(path, "--out"))
        .transpose()
}

/// The line that marks an incomplete result at the end of CSV and table output (a comment
/// for CSV readers: `pandas.read_csv(..., comment="#")`).
pub fn partial_line(reason: &str) -> String {
    format!("# partial: {}\n", reason.replace('\n', " "))
}

/// Rows as CSV, or as aligned columns for any other format.
pub fn rows(rows: &[Vec<String>], format: Format) -> String {
    if format == Format::Csv {
        csv(rows)
    } else {
        table(rows)
    }
}
