//! The I/O edge of the `biped` workspace: reads RON parameter files into the
//! numeric crates' typed structs, with errors a user can act on.
//!
//! A syntax or type error names the file, line and column; a value that
//! parses but is not allowed names the file, the field path, the value and
//! what is allowed (through [`biped_core::Validate`]). The numeric crates
//! never touch files; binaries and the simulator call [`load`].
//!
//! ```no_run
//! # #[derive(serde::Deserialize)] struct P { x: f64 }
//! # impl biped_core::Validate for P { fn validate(&self) -> Result<(), biped_core::ParamError> { Ok(()) } }
//! let p: P = biped_config::load("fixtures/some.ron".as_ref())?;
//! # Ok::<(), biped_config::ConfigError>(())
//! ```

use biped_core::Validate;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The largest input file read \[bytes\] (RON parameter files, scenario and
/// sweep specs, `biped model eval` states): 16 MiB. Fixed; checked from the
/// file's metadata before it is read (docs/cli.md, "Limits").
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Why a configuration file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The path is not a regular file (a folder, a FIFO, a device): reading
    /// it could block or never end, so it is refused before it is opened.
    #[error("{path}: cannot read: not a regular file ({kind})")]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        kind: &'static str,
    },
    /// The file is larger than [`MAX_INPUT_BYTES`].
    #[error(
        "{path}: cannot read: {size} bytes exceed the input limit of {limit} bytes \
         (biped_config::MAX_INPUT_BYTES, fixed at build time)"
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size \[bytes\] (at least this much).
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// RON syntax error, unknown or missing field, or wrong type.
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// A value that is not allowed.
    #[error("{}", invalid_message(.path, .field, .value, .allowed))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted field path.
        field: String,
        /// The value found.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

/// `file: field `f` = v is not allowed: must be …`; a value that is itself
/// a whole message (a nested error, or nothing) is shown alone, so that no
/// message says "is not allowed" twice.
fn invalid_message(path: &Path, field: &str, value: &str, allowed: &str) -> String {
    let path = path.display();
    // a number as a message shows it: `1e300`, not 301 digits
    let short = value.parse::<f64>().ok().filter(|_| value.len() > 12).map(biped_core::format_value);
    let value = short.as_deref().unwrap_or(value);
    if value.is_empty() {
        format!("{path}: field `{field}`: {allowed}")
    } else if value.contains(" is not allowed") || value.contains(": allowed ") {
        format!("{path}: field `{field}`: {value}")
    } else {
        format!("{path}: field `{field}` = {value} is not allowed: must be {allowed}")
    }
}

/// Parses `text` (the content of `path`) and validates it.
pub fn parse<T: DeserializeOwned + Validate>(text: &str, path: &Path) -> Result<T, ConfigError> {
    let value: T = ron::Options::default().from_str(text).map_err(|e| ConfigError::Syntax {
        path: path.to_owned(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    })?;
    value.validate().map_err(|e| ConfigError::Invalid {
        path: path.to_owned(),
        field: e.field,
        value: e.value,
        allowed: e.allowed,
    })?;
    Ok(value)
}

/// Reads a text input file: refuses anything but a regular file (a FIFO
/// without a writer would block forever) and files over
/// [`MAX_INPUT_BYTES`], both before opening or allocating.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    use std::io::Read;
    let io = |source| ConfigError::Io { path: path.to_owned(), source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ConfigError::NotAFile { path: path.to_owned(), kind: file_kind(&meta.file_type()) });
    }
    let too_large = |size| ConfigError::TooLarge { path: path.to_owned(), size, limit: MAX_INPUT_BYTES };
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_large(meta.len()));
    }
    let mut text = String::new();
    // `take` guards against a file that grows between the check and the read.
    std::fs::File::open(path).map_err(io)?.take(MAX_INPUT_BYTES + 1).read_to_string(&mut text).map_err(io)?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large(text.len() as u64));
    }
    Ok(text)
}

fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
    }
    if t.is_dir() { "a folder" } else { "not a regular file" }
}

/// Reads, parses and validates a RON file (through [`read_text`]).
pub fn load<T: DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    parse(&read_text(path)?, path)
}

/// An error and its causes on one line, each text once: a cause whose text
/// the message already holds (an OS error repeated by its context) is left
/// out, and a cause that holds the whole message so far replaces it. What
/// the binaries print after `error: `.
#[must_use]
pub fn error_message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = String::new();
    let mut cause = Some(e);
    while let Some(c) = cause {
        let text = c.to_string();
        if msg.is_empty() || text.contains(&msg) {
            msg = text;
        } else if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        cause = c.source();
    }
    msg
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::{ParamError, check_positive};

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Demo {
        length: f64,
    }

    impl Validate for Demo {
        fn validate(&self) -> Result<(), ParamError> {
            check_positive("length", self.length)
        }
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let err = parse::<Demo>("(\n  length: 1.0,,\n)", Path::new("demo.ron")).unwrap_err();
        match &err {
            ConfigError::Syntax { line, column, .. } => assert_eq!((*line, *column), (2, 15)),
            other => panic!("{other}"),
        }
        assert!(err.to_string().starts_with("demo.ron:2:15: "), "{err}");
    }

    #[test]
    fn unknown_field_is_a_located_error() {
        let err = parse::<Demo>("(lenght: 1.0)", Path::new("demo.ron")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("demo.ron:1:") && msg.contains("lenght"), "{msg}");
    }

    #[test]
    fn invalid_value_names_file_field_value_and_rule() {
        let err = parse::<Demo>("(length: -2.5)", Path::new("demo.ron")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "demo.ron: field `length` = -2.5 is not allowed: must be a finite value > 0"
        );
    }

    #[test]
    fn folders_fifos_and_huge_files_are_refused_before_reading() {
        let dir = std::env::temp_dir().join(format!("biped-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let err = read_text(&dir).unwrap_err();
        assert!(matches!(err, ConfigError::NotAFile { kind: "a folder", .. }), "{err}");
        #[cfg(unix)]
        {
            let fifo = dir.join("fifo.ron");
            let _ = std::fs::remove_file(&fifo);
            let made = std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
            if made {
                // would block forever if opened: refused from its metadata
                let err = load::<Demo>(&fifo).unwrap_err();
                assert!(err.to_string().contains("not a regular file (a FIFO)"), "{err}");
            }
        }
        let big = dir.join("big.ron");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_INPUT_BYTES + 1).unwrap();
        let err = read_text(&big).unwrap_err();
        assert!(err.to_string().contains("16777217 bytes exceed the input limit of 16777216 bytes"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn each_cause_is_printed_once() {
        let os = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory (os error 2)");
        let e = ConfigError::Io { path: "x.ron".into(), source: os };
        assert_eq!(error_message(&e), "x.ron: cannot read: No such file or directory (os error 2)");
    }

    #[test]
    fn long_numbers_are_shown_short() {
        let e = ConfigError::Invalid {
            path: "c.ron".into(),
            field: "lambda[0]".into(),
            value: (-1e300f64).to_string(),
            allowed: "a finite value > 0".into(),
        };
        assert_eq!(
            e.to_string(),
            "c.ron: field `lambda[0]` = -1e300 is not allowed: must be a finite value > 0"
        );
    }

    #[test]
    fn nested_messages_are_not_repeated() {
        let e = ConfigError::Invalid {
            path: "c.ron".into(),
            field: "eta_rule.sets".into(),
            value: "parameter `b` = -0.6 is not allowed; expected a number >= 0".into(),
            allowed: "a valid set of memberships".into(),
        };
        assert_eq!(
            e.to_string(),
            "c.ron: field `eta_rule.sets`: parameter `b` = -0.6 is not allowed; expected a number >= 0"
        );
        let e = ConfigError::Invalid {
            path: "s.ron".into(),
            field: "controller".into(),
            value: String::new(),
            allowed: "fuzzy regulator: no sets".into(),
        };
        assert_eq!(e.to_string(), "s.ron: field `controller`: fuzzy regulator: no sets");
    }

    #[test]
    fn missing_file_is_an_io_error() {
        let err = load::<Demo>(Path::new("/nonexistent/demo.ron")).unwrap_err();
        assert!(matches!(err, ConfigError::Io { .. }) && err.to_string().contains("/nonexistent/demo.ron"));
    }
}
