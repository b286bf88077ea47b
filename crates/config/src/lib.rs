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
    #[error("{path}: field `{field}` = {value} is not allowed: must be {allowed}")]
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

/// Reads, parses and validates a RON file.
pub fn load<T: DeserializeOwned + Validate>(path: &Path) -> Result<T, ConfigError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| ConfigError::Io { path: path.to_owned(), source })?;
    parse(&text, path)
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
    fn missing_file_is_an_io_error() {
        let err = load::<Demo>(Path::new("/nonexistent/demo.ron")).unwrap_err();
        assert!(matches!(err, ConfigError::Io { .. }) && err.to_string().contains("/nonexistent/demo.ron"));
    }
}
