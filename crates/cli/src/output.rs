//! Output formats shared by the commands.

use crate::numbers::ColumnScales;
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

pub use bifurcation::text::{number, push_number};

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

/// Renders rows as aligned columns for people (numbers rounded, [`crate::numbers`]); the
/// first row is the header, and every column holds one kind of quantity.
pub fn table(rows: &[Vec<String>]) -> String {
    table_of_kinds(rows, &[rows.len().saturating_sub(1)])
}

/// Renders rows as aligned columns for people, the first row the header, the others in
/// groups of `kinds[k]` rows of one kind each (the states, then each derived quantity, ...):
/// a number is noise only next to the numbers of its own kind in its column. Rows past the
/// groups are a kind each.
pub fn table_of_kinds(rows: &[Vec<String>], kinds: &[usize]) -> String {
    let Some((header, body)) = rows.split_first() else {
        return String::new();
    };
    let mut shown = vec![header.clone()];
    let mut rest = body;
    let mut sizes = kinds.iter().copied();
    while !rest.is_empty() {
        let (group, after) = rest.split_at(sizes.next().unwrap_or(1).clamp(1, rest.len()));
        let mut scales = ColumnScales::default();
        group.iter().for_each(|r| scales.add(r));
        shown.extend(group.iter().map(|r| scales.shown(r)));
        rest = after;
    }
    let rows = shown;
    let mut widths = Vec::new();
    rows.iter().for_each(|r| widen(&mut widths, r));
    let mut out = String::new();
    for row in &rows {
        aligned_line(&mut out, row, &widths);
    }
    out
}

/// Widens the columns `widths` to hold `row`.
fn widen(widths: &mut Vec<usize>, row: &[String]) {
    for (c, cell) in row.iter().enumerate() {
        let w = cell.chars().count();
        match widths.get_mut(c) {
            Some(width) => *width = (*width).max(w),
            None => widths.push(w),
        }
    }
}

/// Appends `row` to `text` as one line of columns `widths` wide, two spaces apart.
fn aligned_line(text: &mut String, row: &[String], widths: &[usize]) {
    let start = text.len();
    for (c, cell) in row.iter().enumerate() {
        if c > 0 {
            text.push_str("  ");
        }
        text.push_str(cell);
        let pad = widths[c].saturating_sub(cell.chars().count());
        text.extend(std::iter::repeat_n(' ', pad));
    }
    let end = start + text[start..].trim_end().len();
    text.truncate(end);
    text.push('\n');
}

/// The text a table keeps in memory between measuring its columns and writing them; past
/// it the rows are made a second time instead.
const KEPT_TABLE_BYTES: usize = 1 << 26;

/// Writes rows of numbers, the header first, as CSV or as aligned columns for people,
/// without holding them all: `rows` is called once for CSV (each number written straight
/// into the output, no `String` of its own), and for a table once to measure the numbers'
/// columns, kept for writing if they are small, and called twice more otherwise (to
/// measure the widths, and to write).
pub fn stream_rows<I: Iterator<Item = Vec<f64>>>(
    out: &mut dyn std::io::Write,
    format: Format,
    header: &[String],
    numbers: impl Fn() -> I,
) -> std::io::Result<()> {
    let mut text = String::new();
    if format == Format::Csv {
        csv_line(&mut text, header);
        for row in numbers() {
            for (c, &x) in row.iter().enumerate() {
                if c > 0 {
                    text.push(',');
                }
                push_number(&mut text, x);
            }
            text.push('\n');
            if text.len() >= 1 << 16 {
                out.write_all(text.as_bytes())?;
                text.clear();
            }
        }
        return out.write_all(text.as_bytes());
    }
    let rows = || numbers().map(|row| row.into_iter().map(number).collect::<Vec<String>>());
    let mut scales = ColumnScales::default();
    let mut kept = Some(Vec::new());
    let mut kept_bytes = 0;
    for row in rows() {
        scales.add(&row);
        kept_bytes += row.iter().map(String::len).sum::<usize>();
        if kept_bytes > KEPT_TABLE_BYTES {
            kept = None;
        }
        if let Some(kept) = &mut kept {
            kept.push(row);
        }
    }
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    let kept: Option<Vec<Vec<String>>> = kept.map(|k| k.iter().map(|r| scales.shown(r)).collect());
    match &kept {
        Some(kept) => kept.iter().for_each(|r| widen(&mut widths, r)),
        None => rows().for_each(|r| widen(&mut widths, &scales.shown(&r))),
    }
    let mut write = |row: &[String]| -> std::io::Result<()> {
        aligned_line(&mut text, row, &widths);
        if text.len() >= 1 << 16 {
            out.write_all(text.as_bytes())?;
            text.clear();
        }
        Ok(())
    };
    write(header)?;
    match kept {
        Some(kept) => kept.iter().try_for_each(|row| write(row))?,
        None => rows().try_for_each(|row| write(&scales.shown(&row)))?,
    }
    out.write_all(text.as_bytes())
}

/// Appends one CSV line to `text`, quoting cells that need it.
fn csv_line(text: &mut String, row: &[String]) {
    for (c, cell) in row.iter().enumerate() {
        if c > 0 {
            text.push(',');
        }
        if cell.contains([',', '"', '\n']) {
            text.push('"');
            text.push_str(&cell.replace('"', "\"\""));
            text.push('"');
        } else {
            text.push_str(cell);
        }
    }
    text.push('\n');
}

/// Renders rows as CSV, quoting cells that need it.
pub fn csv(rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    for row in rows {
        csv_line(&mut out, row);
    }
    out
}

/// Pretty JSON with a final newline.
pub fn json(value: &serde_json::Value) -> String {
    json_of(value)
}

/// Pretty JSON of a result serialized directly (no `Value` tree), with a final newline.
pub fn json_of(value: &impl serde::Serialize) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("results serialize to JSON");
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

/// Rows as CSV, or as aligned columns in groups of rows of one kind ([`table_of_kinds`]).
pub fn rows_of_kinds(rows: &[Vec<String>], kinds: &[usize], format: Format) -> String {
    if format == Format::Csv {
        csv(rows)
    } else {
        table_of_kinds(rows, kinds)
    }
}
