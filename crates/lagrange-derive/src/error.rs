//! Errors that point into the spec file.

use std::fmt;

/// A place in a spec file: 1-based line and column (in characters).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    pub file: String,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Something wrong with a spec: where, what, and what to do about it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    pub location: Location,
    pub message: String,
    pub help: Option<String>,
}

impl SpecError {
    /// An error at a location.
    pub fn new(location: Location, message: impl Into<String>) -> SpecError {
        SpecError {
            location,
            message: message.into(),
            help: None,
        }
    }

    /// Adds advice on how to fix the spec.
    pub fn help(mut self, help: impl Into<String>) -> SpecError {
        self.help = Some(help.into());
        self
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: error: {}", self.location, self.message)?;
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

/// Maps byte offsets of a source text to line and column.
#[derive(Debug, Clone)]
pub struct SourceMap {
    file: String,
    text: String,
    /// The byte offset at which each line starts: a location is a search, not a count of the
    /// lines before it, which made reading a spec of many definitions quadratic.
    line_starts: Vec<usize>,
}

impl SourceMap {
    /// A map over `text`, reported as `file`.
    pub fn new(file: impl Into<String>, text: impl Into<String>) -> SourceMap {
        let text = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        SourceMap {
            file: file.into(),
            text,
            line_starts,
        }
    }

    /// The source text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The file name used in locations.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The location of a byte offset.
    pub fn location(&self, offset: usize) -> Location {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let line = self.line_starts.partition_point(|&start| start <= offset);
        let line_start = self.line_starts[line - 1];
        let column = self.text[line_start..offset].chars().count() + 1;
        Location {
            file: self.file.clone(),
            line,
            column,
        }
    }

    /// The location of a position inside a string value that starts (at its opening quote)
    /// at byte `quote_offset`: `line` is 1-based and `column` 0-based within the string's content.
    pub fn location_in_string(&self, quote_offset: usize, line: usize, column: usize) -> Location {
        let rest = &self.text[quote_offset.min(self.text.len())..];
        let mut content = quote_offset
            + if rest.starts_with("\"\"\"") || rest.starts_with("'''") {
                3
            } else {
                1
            };
        // A newline right after an opening triple quote is not part of the string.
        if self.text[content.min(self.text.len())..].starts_with('\n') {
            content += 1;
        } else if self.text[content.min(self.text.len())..].starts_with("\r\n") {
            content += 2;
        }
        let start = self.location(content);
        if line <= 1 {
            Location {
                column: start.column + column,
                ..start
            }
        } else {
            Location {
                line: start.line + line - 1,
                column: column + 1,
                ..start
            }
        }
    }
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}
