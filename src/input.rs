//! Errors in input files, with the file, line, column and field they are
//! about, and the values that are allowed there.

use std::fmt;
use std::ops::Range;

/// A problem in an input file (scene or experiment).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The file, as the user named it (or `<embedded: name>`).
    pub file: String,
    /// 1-based line, 0 when the problem concerns the whole file.
    pub line: usize,
    /// 1-based column, 0 when unknown.
    pub column: usize,
    /// The field (dotted path or key name) the problem is in.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// What would be accepted, when that can be said.
    pub allowed: Option<String>,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if self.line > 0 {
            write!(f, ":{}:{}", self.line, self.column.max(1))?;
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        write!(f, ": {}", self.message)?;
        if let Some(a) = &self.allowed {
            write!(f, "\n  allowed: {a}")?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}

/// Maps byte offsets in a source text to lines and columns.
#[derive(Clone, Copy, Debug)]
pub struct Source<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl<'a> Source<'a> {
    /// A source with its display name.
    pub fn new(file: &'a str, text: &'a str) -> Self {
        Source { file, text }
    }

    /// 1-based (line, column) of byte `offset`, counting columns in
    /// characters.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = self.text[start..offset].chars().count() + 1;
        (line, column)
    }

    /// An error at `span`.
    pub fn error(
        &self,
        span: Option<Range<usize>>,
        field: &str,
        message: impl Into<String>,
        allowed: Option<String>,
    ) -> InputError {
        let (line, column) = span.map_or((0, 0), |s| self.line_col(s.start));
        InputError {
            file: self.file.to_string(),
            line,
            column,
            field: field.to_string(),
            message: message.into(),
            allowed,
        }
    }

    /// Converts a TOML syntax or type error, naming the key on the
    /// offending line when the parser did not.
    pub fn from_toml(&self, e: &toml::de::Error) -> InputError {
        let span = e.span();
        let message = e.message().trim().to_string();
        let field = span
            .clone()
            .map(|s| self.key_at(s.start))
            .unwrap_or_default();
        let allowed = message
            .split_once("expected one of ")
            .map(|(_, rest)| rest.replace('`', ""));
        self.error(span, &field, message, allowed)
    }

    /// The key of the `key = value` pair, or the table header, on the line
    /// holding `offset`.
    fn key_at(&self, offset: usize) -> String {
        let offset = offset.min(self.text.len());
        let start = self.text[..offset].rfind('\n').map_or(0, |i| i + 1);
        let end = self.text[offset..]
            .find('\n')
            .map_or(self.text.len(), |i| offset + i);
        let line = self.text[start..end].trim();
        if line.starts_with('[') {
            return line
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
        }
        // The key whose value holds the offset: the last `key =` before it.
        let upto = &self.text[start..offset];
        match upto.rfind('=') {
            Some(eq) => {
                let before = &upto[..eq];
                let key_start = before.rfind(['{', ',']).map_or(0, |i| i + 1);
                before[key_start..].trim().to_string()
            }
            None => line.split('=').next().unwrap_or("").trim().to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        let s = Source::new("f.toml", "a = 1\nbb = 2\n");
        assert_eq!(s.line_col(0), (1, 1));
        assert_eq!(s.line_col(6), (2, 1));
        assert_eq!(s.line_col(11), (2, 6));
    }

    #[test]
    fn key_of_inline_table_value() {
        let s = Source::new("f.toml", "x = { a = 1, b = \"z\" }\n");
        assert_eq!(s.key_at(17), "b");
    }
}
