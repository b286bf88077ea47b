//! A generic, deterministic parameter-sweep engine over any serde document.
//!
//! A [`SweepSpec`] (read from RON) names a base document and axes: a path into the document and the
//! values it takes. [`SweepSpec::cases`] expands them (product or zip) into [`Case`]s with stable ids,
//! [`apply`] sets a case's values in a copy of the base document, and [`run`] runs a closure per case on
//! a thread pool, streaming one CSV row per case in case order (resumable, shardable; [`merge`] joins
//! shards). The crate knows nothing of robots; `cargo xtask sweep` is built on it. Format and usage:
//! `docs/sweeps.md`.
//!
//! ```
//! use biped_sweep::{CaseResult, RunOptions, SweepSpec, apply};
//!
//! #[derive(serde::Serialize, serde::Deserialize)]
//! struct Doc { gain: f64, steps: Vec<u32> }
//!
//! let spec = SweepSpec::from_ron(
//!     r#"(base: "doc.ron", combine: product, axes: [
//!         (path: "gain", name: "k", values: linspace(0.0, 1.0, 3)),
//!         (path: "steps[1]", values: list([10, 20])),
//!     ])"#,
//! )?;
//! let cases = spec.cases()?;
//! assert_eq!(cases.len(), 6);
//! let base = Doc { gain: 2.0, steps: vec![1, 2] };
//! let out = std::env::temp_dir().join(format!("biped-sweep-doctest-{}.csv", std::process::id()));
//! let options = RunOptions { param_columns: Some(spec.param_columns()), ..RunOptions::default() };
//! let summary = biped_sweep::run(&cases, &["cost".into()], &out, &options, |case| {
//!     match apply(&base, case) {
//!         Ok(doc) => CaseResult::completed(vec![doc.gain * f64::from(doc.steps[1])]),
//!         Err(e) => CaseResult::failed(format!("error: {e}"), 1),
//!     }
//! }, |_| {})?;
//! assert_eq!((summary.done, summary.failed), (6, 0));
//! let table = biped_sweep::read_results(&out)?;
//! assert_eq!(table.header, ["case", "id", "k", "steps[1]", "status", "cost"]);
//! assert_eq!(table.rows[5][5], "20");
//! # std::fs::remove_file(&out).ok();
//! # Ok::<(), biped_sweep::SweepError>(())
//! ```

/// The most cases a sweep expands to (the product of the axis lengths, or
/// one axis's length): fixed, checked before any value is generated
/// (docs/cli.md, "Limits"). Larger studies are split into several specs.
pub const MAX_CASES: usize = 1_000_000;

/// The most worker threads of a run (`RunOptions::jobs`): fixed.
pub const MAX_JOBS: usize = 1024;

mod apply;
mod csv;
mod error;
mod run;
mod spec;

pub use apply::{apply, value_at};
pub use csv::{Table, read_results};
pub use error::SweepError;
pub use run::{COMPLETED, CaseResult, Progress, RunOptions, Summary, merge, run};
pub use spec::{Axis, Case, Combine, Shard, SweepSpec, Values, canonical_params, case_id, fnv1a_hex};
