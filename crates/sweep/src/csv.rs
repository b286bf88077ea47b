use crate::SweepError;
use crate::error::io;
use std::path::Path;

/// One CSV record with its `\n`: fields quoted (with `""` for `"`) iff they contain `,`, `"`, `\r` or `\n`.
pub(crate) fn record<S: AsRef<str>>(fields: impl IntoIterator<Item = S>) -> String {
    let mut line = String::new();
    for (i, field) in fields.into_iter().enumerate() {
        let field = field.as_ref();
        if i > 0 {
            line.push(',');
        }
        if field.contains([',', '"', '\r', '\n']) {
            line.push('"');
            line += &field.replace('"', "\"\"");
            line.push('"');
        } else {
            line += field;
        }
    }
    line.push('\n');
    line
}

/// The complete records of a CSV text.
pub(crate) struct Parsed {
    /// `(line where the record starts, fields)`.
    pub(crate) records: Vec<(usize, Vec<String>)>,
    /// Bytes up to the end of the last complete record: the rest is an interrupted write.
    pub(crate) complete_len: usize,
}

/// Parses CSV; a trailing record without its terminating `\n` (outside quotes) is left out.
pub(crate) fn parse(text: &str, path: &Path) -> Result<Parsed, SweepError> {
    let (mut records, mut fields, mut field) = (Vec::new(), Vec::new(), String::new());
    let (mut line, mut start_line, mut complete_len) = (1, 1, 0);
    let (mut in_quotes, mut quoted) = (false, false);
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        let next = chars.peek().map(|&(_, c)| c);
        if in_quotes {
            match c {
                '"' if next == Some('"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => (in_quotes, quoted) = (false, true),
                c => {
                    line += usize::from(c == '\n');
                    field.push(c);
                }
            }
            continue;
        }
        match c {
            ',' => {
                fields.push(std::mem::take(&mut field));
                quoted = false;
            }
            '\r' if next == Some('\n') => {}
            '\n' => {
                fields.push(std::mem::take(&mut field));
                records.push((start_line, std::mem::take(&mut fields)));
                (line, quoted, complete_len) = (line + 1, false, i + 1);
                start_line = line;
            }
            '"' if field.is_empty() && !quoted => in_quotes = true,
            _ if quoted => {
                return Err(SweepError::Csv {
                    path: path.into(),
                    line,
                    message: "text after a closing quote".into(),
                });
            }
            '"' => {
                return Err(SweepError::Csv {
                    path: path.into(),
                    line,
                    message: "`\"` inside an unquoted field".into(),
                });
            }
            c => field.push(c),
        }
    }
    Ok(Parsed { records, complete_len })
}

/// A results CSV: the header and the rows, as strings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// The column names.
    pub header: Vec<String>,
    /// One entry per row, one string per column.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The position of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// A parsed results CSV.
pub(crate) struct Read {
    pub(crate) table: Table,
    /// The line where each row starts.
    pub(crate) lines: Vec<usize>,
    /// Bytes up to the end of the last complete record.
    pub(crate) complete_len: usize,
}

/// Parses a CSV into header and rows, checking every row's width; `None` if it has no complete record.
pub(crate) fn read(text: &str, path: &Path) -> Result<Option<Read>, SweepError> {
    let parsed = parse(text, path)?;
    let mut records = parsed.records.into_iter();
    let Some((_, header)) = records.next() else { return Ok(None) };
    let (mut rows, mut lines) = (Vec::new(), Vec::new());
    for (line, row) in records {
        if row.len() != header.len() {
            return Err(SweepError::Csv {
                path: path.into(),
                line,
                message: format!("{} fields, but the header has {}", row.len(), header.len()),
            });
        }
        rows.push(row);
        lines.push(line);
    }
    Ok(Some(Read { table: Table { header, rows }, lines, complete_len: parsed.complete_len }))
}

/// A file's text and byte length. An incomplete UTF-8 character at the very end (a write interrupted
/// inside it) is left out of the text; invalid UTF-8 elsewhere is an error.
pub(crate) fn read_text(path: &Path) -> Result<(String, usize), SweepError> {
    let mut bytes = std::fs::read(path).map_err(io(path))?;
    let len = bytes.len();
    match std::str::from_utf8(&bytes) {
        Ok(_) => {}
        Err(e) if e.error_len().is_none() => bytes.truncate(e.valid_up_to()),
        Err(e) => {
            let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
            return Err(SweepError::Csv { path: path.into(), line, message: "not UTF-8 text".into() });
        }
    }
    Ok((String::from_utf8(bytes).unwrap_or_default(), len))
}

/// Reads a results CSV (also one still being written: an incomplete last row is left out).
pub fn read_results(path: &Path) -> Result<Table, SweepError> {
    let (text, _) = read_text(path)?;
    let read = read(&text, path)?.ok_or_else(|| SweepError::Csv {
        path: path.into(),
        line: 1,
        message: "no header (the file is empty)".into(),
    })?;
    Ok(read.table)
}
