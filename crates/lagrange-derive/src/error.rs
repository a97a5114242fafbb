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
}

impl SourceMap {
    /// A map over `text`, reported as `file`.
    pub fn new(file: impl Into<String>, text: impl Into<String>) -> SourceMap {
        SourceMap {
            file: file.into(),
            text: text.into(),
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
        let offset = offset.min(self.text.len());
        let before = &self.text[..floor_char_boundary(&self.text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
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
