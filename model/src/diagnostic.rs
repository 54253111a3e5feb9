//! Errors that point into a source file: file, line, column, what is wrong
//! and how to fix it.

use std::fmt;
use std::fs::File;
use std::io::{self, Read};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Largest mechanism or modal-data file read: 64 MiB.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Why a file could not be read as source text.
#[derive(Debug)]
pub enum ReadError {
    Io(io::Error),
    /// Longer than `limit` bytes (or endless).
    TooLarge {
        limit: u64,
    },
    /// Not UTF-8: the error located at the first invalid byte.
    NotUtf8(Diagnostic),
}

impl ReadError {
    /// How to fix it.
    pub fn help(&self) -> &'static str {
        match self {
            ReadError::Io(_) => "check the path; it is relative to the current directory",
            ReadError::TooLarge { .. } => {
                "mechanism and modal files are at most 64 MiB: check that this is the right file"
            }
            ReadError::NotUtf8(_) => "save the file as UTF-8",
        }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "{e}"),
            ReadError::TooLarge { limit } if limit % (1 << 20) == 0 => {
                write!(f, "it is larger than {} MiB, the largest file read", limit >> 20)
            }
            ReadError::TooLarge { limit } => {
                write!(f, "it is larger than {limit} bytes, the largest file read")
            }
            ReadError::NotUtf8(d) => write!(f, "{}", d.message),
        }
    }
}

/// A source text together with the path it was read from.
#[derive(Debug, Clone)]
pub struct Source {
    pub path: PathBuf,
    pub text: String,
    /// Byte offsets of the line starts, computed at the first `locate`, so
    /// that locating every entity of a large file stays linear.
    line_starts: std::sync::OnceLock<Vec<usize>>,
}

impl Source {
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        Source {
            path: path.into(),
            text: text.into(),
            line_starts: std::sync::OnceLock::new(),
        }
    }

    /// Reads a file of at most [`MAX_FILE_BYTES`]; an unreadable or too
    /// large file becomes a diagnostic without a location, invalid UTF-8 one
    /// at the first bad byte.
    pub fn read(path: &Path) -> Result<Self, Diagnostic> {
        Self::read_limited(path, MAX_FILE_BYTES).map_err(|e| match e {
            ReadError::NotUtf8(d) => d,
            e => Diagnostic::without_location(path, format!("cannot read the file: {e}")).with_help(e.help()),
        })
    }

    /// Reads at most `limit` bytes of UTF-8 text. Reading stops one byte
    /// past the limit, so special files that never end (`/dev/zero`) fail too.
    pub fn read_limited(path: &Path, limit: u64) -> Result<Self, ReadError> {
        // Opening a named pipe blocks until a writer comes, maybe never.
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if std::fs::metadata(path).is_ok_and(|m| m.file_type().is_fifo()) {
                return Err(ReadError::Io(std::io::Error::other(
                    "it is a named pipe (FIFO), which may never open or end; save the text to a regular file",
                )));
            }
        }
        let file = File::open(path).map_err(ReadError::Io)?;
        let mut bytes = Vec::new();
        file.take(limit.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(ReadError::Io)?;
        if bytes.len() as u64 > limit {
            return Err(ReadError::TooLarge { limit });
        }
        String::from_utf8(bytes)
            .map(|text| Source::new(path, text))
            .map_err(|e| {
                let offset = e.utf8_error().valid_up_to();
                let byte = e.as_bytes()[offset];
                // The lossy text has the same bytes before `offset`, so the
                // location and the shown line prefix are the file's.
                let lossy = Source::new(path, String::from_utf8_lossy(e.as_bytes()).into_owned());
                let Location { line, column } = lossy.locate(offset);
                let d = lossy.error(
                    offset..offset + 1,
                    format!("the file is not UTF-8 text: byte {byte:#04x} at byte offset {offset} (line {line}, column {column})"),
                );
                ReadError::NotUtf8(d.with_help("save the file as UTF-8 (mechanism and modal files are UTF-8 TOML)"))
            })
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn locate(&self, offset: usize) -> Location {
        let offset = floor_char_boundary(&self.text, offset.min(self.text.len()));
        let starts = self.line_starts.get_or_init(|| {
            std::iter::once(0)
                .chain(self.text.match_indices('\n').map(|(i, _)| i + 1))
                .collect()
        });
        // The last line start at or before the offset.
        let line = starts.partition_point(|&s| s <= offset);
        let line_start = starts[line - 1];
        let column = self.text[line_start..offset].chars().count() + 1;
        Location { line, column }
    }

    /// An error at a byte span of this source.
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> Diagnostic {
        let location = self.locate(span.start);
        let line_text = self.text.lines().nth(location.line - 1).unwrap_or("");
        let span_chars = self
            .text
            .get(span.clone())
            .map_or(1, |s| s.lines().next().unwrap_or("").chars().count().max(1));
        Diagnostic {
            file: self.path.clone(),
            location: Some(location),
            message: message.into(),
            help: None,
            note: None,
            snippet: Some(Box::new(Snippet::new(line_text, location.column - 1, span_chars))),
        }
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// 1-based line and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

/// Longest source line shown whole; longer lines show a window of this
/// many characters around the error.
const SNIPPET_CHARS: usize = 100;

/// The offending line (or a window of it) and where the carets go.
#[derive(Debug, Clone, PartialEq)]
struct Snippet {
    /// The text shown, with `…` where the line was cut.
    text: String,
    /// Characters of `text` before the first caret.
    pad: usize,
    /// Number of carets.
    width: usize,
    /// Set when the line was cut: the 1-based column of the first caret.
    column: Option<usize>,
}

impl Snippet {
    /// `col` is the 0-based character column of the span, `width` its length.
    fn new(line: &str, col: usize, width: usize) -> Self {
        let len = line.chars().count();
        if len <= SNIPPET_CHARS {
            return Snippet {
                text: line.to_string(),
                pad: col,
                width,
                column: None,
            };
        }
        // A window starting a little before the column.
        let start = col
            .saturating_sub(SNIPPET_CHARS / 4)
            .min(len.saturating_sub(SNIPPET_CHARS));
        let end = (start + SNIPPET_CHARS).min(len);
        let mut text: String = line.chars().skip(start).take(end - start).collect();
        let mut pad = col - start;
        if start > 0 {
            text.insert(0, '…');
            pad += 1;
        }
        if end < len {
            text.push('…');
        }
        Snippet {
            text,
            pad,
            width: width.clamp(1, end.saturating_sub(col).max(1)),
            column: Some(col + 1),
        }
    }
}

/// One error in a mechanism or modal-data file.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub file: PathBuf,
    /// `None` when the problem concerns the file as a whole (e.g. unreadable).
    pub location: Option<Location>,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub help: Option<String>,
    /// Context: e.g. which body read the modal file the error is in.
    pub note: Option<Box<str>>,
    snippet: Option<Box<Snippet>>,
}

impl Diagnostic {
    pub fn without_location(file: &Path, message: impl Into<String>) -> Self {
        Diagnostic {
            file: file.to_path_buf(),
            location: None,
            message: message.into(),
            help: None,
            note: None,
            snippet: None,
        }
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into().into_boxed_str());
        self
    }

    /// `file:line:column: message` on one line, as compilers print it.
    pub fn short(&self) -> String {
        match self.location {
            Some(l) => format!(
                "{}:{}:{}: {}",
                self.file.display(),
                l.line,
                l.column,
                self.message
            ),
            None => format!("{}: {}", self.file.display(), self.message),
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        match self.location {
            Some(l) => writeln!(f, "  --> {}:{}:{}", self.file.display(), l.line, l.column)?,
            None => writeln!(f, "  --> {}", self.file.display())?,
        }
        if let (Some(l), Some(s)) = (self.location, &self.snippet) {
            let gutter = l.line.to_string().len();
            writeln!(f, "{:gutter$} |", "")?;
            writeln!(f, "{} | {}", l.line, s.text)?;
            write!(f, "{:gutter$} | {}{}", "", " ".repeat(s.pad), "^".repeat(s.width))?;
            match s.column {
                Some(c) => writeln!(f, " (column {c}; the line is cut to fit)")?,
                None => writeln!(f)?,
            }
        }
        if let Some(note) = &self.note {
            writeln!(f, "  = note: {note}")?;
        }
        if let Some(help) = &self.help {
            writeln!(f, "  = help: {help}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

/// Every error found in one load, in the order they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.0 {
            writeln!(f, "{d}")?;
        }
        let n = self.0.len();
        write!(f, "{n} error{}", if n == 1 { "" } else { "s" })
    }
}

impl std::error::Error for Diagnostics {}

impl From<Diagnostic> for Diagnostics {
    fn from(d: Diagnostic) -> Self {
        Diagnostics(vec![d])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_lines_and_unicode_columns() {
        let s = Source::new("m.toml", "a = 1\nname = \"é\" # x\n");
        assert_eq!(s.locate(0), Location { line: 1, column: 1 });
        // `#` is the 12th character of line 2 although 'é' takes two bytes.
        let off = s.text.find('#').unwrap();
        assert_eq!(s.locate(off), Location { line: 2, column: 12 });
    }

    #[test]
    fn renders_caret_under_span() {
        let s = Source::new("m.toml", "axis = [0, 0, 2]\n");
        let d = s.error(7..16, "not a unit vector").with_help("normalize it");
        let text = d.to_string();
        assert!(text.contains("--> m.toml:1:8"), "{text}");
        assert!(text.contains("       ^^^^^^^^^"), "{text}");
        assert!(text.contains("= help: normalize it"), "{text}");
        assert_eq!(d.short(), "m.toml:1:8: not a unit vector");
    }

    #[test]
    fn long_lines_show_a_window_around_the_column() {
        let line = format!("name = \"p\"{}x = 1", " ".repeat(70_000));
        let s = Source::new("m.toml", format!("{line}\n"));
        let at = line.find('x').unwrap();
        let text = s.error(at..at + 1, "unexpected key").to_string();
        assert!(text.contains("--> m.toml:1:70011"), "{text}");
        assert!(text.contains("| …") && text.contains("x = 1"), "{text}");
        assert!(
            text.contains("^ (column 70011; the line is cut to fit)"),
            "{text}"
        );
        assert!(text.len() < 400, "{} bytes:\n{text}", text.len());
        // The caret sits under the `x`.
        let lines: Vec<&str> = text.lines().collect();
        let (src, caret) = (lines[3], lines[4]);
        let col = |l: &str, c: char| l.chars().position(|x| x == c).unwrap();
        assert_eq!(col(src, 'x'), col(caret, '^'), "{text}");
    }

    #[test]
    fn a_long_span_is_cut_with_its_line() {
        let line = format!("a = [{}]", "1, ".repeat(1000));
        let s = Source::new("m.toml", line.clone());
        let text = s.error(4..line.len(), "too long").to_string();
        let caret = text.lines().nth(4).unwrap();
        assert!(caret.matches('^').count() <= SNIPPET_CHARS, "{text}");
        assert!(text.lines().nth(3).unwrap().ends_with('…'), "{text}");
    }
}
