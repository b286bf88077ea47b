use std::path::PathBuf;

/// Why a sweep could not be expanded, applied, run or merged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The spec is not valid RON or does not have the spec's shape.
    #[error("sweep spec:{line}:{column}: {message}")]
    Parse {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// A value (of the spec or of the run options) that is not allowed.
    #[error("`{field}` = {value} is not allowed: {allowed}")]
    Invalid {
        /// Where the value is, e.g. `axes[2].values`.
        field: String,
        /// The value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// Two cases have the same parameters, hence the same id.
    #[error(
        "cases {first} and {second} have the same parameters {params} (id {id}): each case must be distinct"
    )]
    DuplicateCase {
        /// The earlier case index.
        first: usize,
        /// The later case index.
        second: usize,
        /// The shared id.
        id: String,
        /// The canonical parameters.
        params: String,
    },
    /// A path is malformed or does not exist in the document.
    #[error("path `{path}`: segment `{segment}`: {reason}")]
    Path {
        /// The whole path.
        path: String,
        /// The offending segment (`key` or `[i]`).
        segment: String,
        /// What is wrong.
        reason: String,
    },
    /// The document with the case's values set no longer deserializes.
    #[error("the document does not accept the values set at {}: {message}", .paths.join(", "))]
    Mismatch {
        /// The paths set by the case.
        paths: Vec<String>,
        /// What the deserializer says.
        message: String,
    },
    /// The base document cannot be converted to JSON.
    #[error("cannot convert the base document to JSON: {0}")]
    Serialize(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A results file is malformed.
    #[error("{}:{line}: {message}", .path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line where the record starts.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A results file has another header than this sweep would write.
    #[error(
        "{}: the header does not match this sweep (were the spec or the columns changed?)\n  expected: {expected}\n  found:    {found}",
        .path.display()
    )]
    Header {
        /// The file.
        path: PathBuf,
        /// The header this sweep writes.
        expected: String,
        /// The header in the file.
        found: String,
    },
    /// The case closure returned a result of the wrong length.
    #[error("case {index} (id {id}) returned {found} values but there are {expected} result columns")]
    ResultLength {
        /// The case index.
        index: usize,
        /// The case id.
        id: String,
        /// The number of result columns.
        expected: usize,
        /// The number of values returned.
        found: usize,
    },
    /// The shard files do not hold every case exactly once.
    #[error("merge: {}", merge_message(.missing, .duplicated, .unknown))]
    Merge {
        /// Ids of cases found in no input.
        missing: Vec<String>,
        /// Ids found more than once.
        duplicated: Vec<String>,
        /// Ids in an input that are not cases of this sweep.
        unknown: Vec<String>,
    },
    /// A shard is not `i/N` with `0 ≤ i < N`.
    #[error("invalid shard `{input}`: {reason}")]
    Shard {
        /// The text given.
        input: String,
        /// What is wrong.
        reason: String,
    },
    /// The worker thread pool could not be started.
    #[error("cannot start the thread pool: {0}")]
    ThreadPool(String),
}

fn merge_message(missing: &[String], duplicated: &[String], unknown: &[String]) -> String {
    const SHOWN: usize = 20;
    let list = |what: &str, ids: &[String]| {
        let mut s = format!("{} {what}: {}", ids.len(), ids[..ids.len().min(SHOWN)].join(" "));
        if ids.len() > SHOWN {
            s += &format!(" … and {} more", ids.len() - SHOWN);
        }
        s
    };
    [("missing case ids", missing), ("duplicated ids", duplicated), ("ids not in this sweep", unknown)]
        .into_iter()
        .filter(|(_, ids)| !ids.is_empty())
        .map(|(what, ids)| list(what, ids))
        .collect::<Vec<_>>()
        .join("; ")
}

pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io { path: path.to_path_buf(), source }
}
