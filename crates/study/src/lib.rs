//! The study layer of `biped`: scenario files (robot, gait, controller,
//! uncertainty, pushes and settings, inline or by file reference), runs with
//! their metrics, CSV traces, metric tables, and the paper's reproduction
//! (comparison report and figures) and sweeps used by `biped` and
//! `cargo xtask`.
//!
//! Unlike the numeric crates this one reads and writes files; it never
//! prints.
//!
//! ```no_run
//! use biped_study::Scenario;
//! use std::path::Path;
//! let path = Path::new("fixtures/scenarios/paper-fuzzy.ron");
//! let report = Scenario::load(path)?.prepare(path)?.run(|_| {})?;
//! println!("{}", biped_study::metrics_table(&report));
//! # Ok::<(), biped_study::StudyError>(())
//! ```

pub mod batch;
pub mod claims;
mod figure_set;
pub mod figures;
pub mod maps;
pub mod output;
#[cfg(feature = "png")]
pub mod png;
pub mod reproduce;
mod scenario;
mod summary;
pub mod sweep;
mod table;
mod trace;
pub mod tune;

pub use output::{AtomicFile, write_atomic};
pub use scenario::{
    AdaptationSettings, ObserverSettings, Prepared, RunReport, Scenario, ScenarioFile, Source, StudyTags,
};
pub use summary::{CaptureSummary, LIMIT_LANDINGS, LIMIT_SHIFTS, StepSummary, Summary};
pub use table::metrics_table;
pub use trace::{TraceWriter, trace_header};

use std::path::PathBuf;

/// The most gait cycles a scenario walks ([`biped_gait::MAX_CYCLES`]).
pub const MAX_CYCLES: usize = biped_gait::MAX_CYCLES;

/// The most control samples one run takes (`cycles × gait.cycle /
/// settings.control_dt`): 1000 cycles of 3.5 s at 1 kHz. Fixed; checked
/// when a scenario (or a sweep case) is prepared, before the plan is
/// tabulated (the table holds one reference per sample). docs/cli.md.
pub const MAX_SAMPLES_PER_RUN: usize = 4_000_000;

/// Why a study step failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file could not be read or parsed, or holds an invalid value (also
    /// an invalid value of a resolved scenario, e.g. a sweep case).
    #[error(transparent)]
    Config(#[from] biped_config::ConfigError),
    /// The gait cannot be planned.
    #[error("{path}: gait plan: {source}")]
    Plan {
        /// The scenario.
        path: PathBuf,
        /// Why.
        source: biped_gait::GaitError,
    },
    /// The simulation could not start.
    #[error("{path}: simulation: {source}")]
    Sim {
        /// The scenario.
        path: PathBuf,
        /// Why.
        source: biped_sim::SimError,
    },
    /// A sweep spec is invalid or a sweep failed.
    #[error("{path}: {message}")]
    Sweep {
        /// The spec.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A run would need more work or memory than a documented limit allows.
    #[error("{}: {limit}", .path.display())]
    Limit {
        /// The scenario.
        path: PathBuf,
        /// Which limit, by how much, and what to change.
        limit: biped_core::LimitExceeded,
    },
    /// Reading an input folder failed.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A figure could not be rendered to PNG (feature `png`).
    #[error("{}: cannot render: {what}", .path.display())]
    Render {
        /// The figure.
        path: PathBuf,
        /// Why.
        what: String,
    },
    /// Writing an output failed.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}
