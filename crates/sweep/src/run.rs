use crate::csv::{read, read_text, record};
use crate::error::io;
use crate::spec::canonical;
use crate::{Case, Shard, SweepError};
use serde_json::Value;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Condvar, Mutex, PoisonError};

/// The status of a case that ran to the end; any other status counts as failed.
pub const COMPLETED: &str = "completed";

/// What one case gave.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// [`COMPLETED`], or e.g. `fell: tipping at 0.71 s`, `error: infeasible plan: …`.
    pub status: String,
    /// One value per result column; NaN where there is none.
    pub values: Vec<f64>,
}

impl CaseResult {
    /// A completed case.
    pub fn completed(values: Vec<f64>) -> Self {
        CaseResult { status: COMPLETED.into(), values }
    }

    /// A failed case with `status` and no values (NaN in each of `columns` result columns).
    pub fn failed(status: impl Into<String>, columns: usize) -> Self {
        CaseResult { status: status.into(), values: vec![f64::NAN; columns] }
    }
}

/// How to run a sweep.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads, at least 1.
    pub jobs: usize,
    /// Keep the rows of an existing output file and run only the cases it lacks.
    pub resume: bool,
    /// Run only this shard's cases.
    pub shard: Option<Shard>,
    /// Headers of the parameter columns, one per case parameter (e.g. [`crate::SweepSpec::param_columns`]);
    /// `None`: the parameter paths.
    pub param_columns: Option<Vec<String>>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { jobs: 1, resume: false, shard: None, param_columns: None }
    }
}

/// Counts of a run so far (reported after each case's row is written), or of a whole run or merge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Progress {
    /// Cases run (rows written) by this call.
    pub done: usize,
    /// Of those, cases whose status is not [`COMPLETED`].
    pub failed: usize,
    /// Cases of the shard already in the file (resume), not run again.
    pub skipped: usize,
    /// Cases of the shard (all cases without a shard).
    pub total: usize,
}

/// The totals of a run or merge.
pub type Summary = Progress;

fn param_cell(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) if n.is_f64() => n.as_f64().map_or_else(|| n.to_string(), |x| x.to_string()),
        v => canonical(v).to_string(),
    }
}

fn row(case: &Case, result: &CaseResult) -> String {
    let params = case.params.iter().map(|(_, v)| param_cell(v));
    let values = result.values.iter().map(f64::to_string);
    record(
        [case.index.to_string(), case.id.clone()]
            .into_iter()
            .chain(params)
            .chain([result.status.clone()])
            .chain(values),
    )
}

/// Cases by id, checking ids are unique and every case has `n_params` parameters.
fn index_cases(cases: &[Case], n_params: usize) -> Result<HashMap<&str, &Case>, SweepError> {
    let mut by_id = HashMap::with_capacity(cases.len());
    for case in cases {
        if case.params.len() != n_params {
            return Err(SweepError::Invalid {
                field: format!("case {} parameters", case.index),
                value: case.params.len().to_string(),
                allowed: format!("every case has the same {n_params} parameters"),
            });
        }
        if let Some(first) = by_id.insert(case.id.as_str(), case) {
            return Err(SweepError::DuplicateCase {
                first: first.index,
                second: case.index,
                id: case.id.clone(),
                params: crate::canonical_params(&case.params),
            });
        }
    }
    Ok(by_id)
}

struct State {
    file: File,
    /// Next position of `todo` to hand out.
    next: usize,
    /// Rows of `todo` written so far.
    written: usize,
    /// Finished rows waiting for their predecessors: `(line, failed)` by position.
    pending: BTreeMap<usize, (String, bool)>,
    progress: Progress,
    stop: bool,
    /// The first error, by position.
    error: Option<(usize, SweepError)>,
}

impl State {
    fn fail(&mut self, at: usize, e: SweepError) {
        self.stop = true;
        if self.error.as_ref().is_none_or(|&(k, _)| at < k) {
            self.error = Some((at, e));
        }
    }
}

/// Runs `cases` (those of `options.shard`) with `run_case` on `options.jobs` threads, writing one CSV row
/// per case to `out` as soon as it and all cases before it are done.
///
/// The header is `case,id,<param columns>,status,<columns>`. Rows are written in case-index order and
/// each with one `write` call, so the file's bytes do not depend on `jobs` and an interrupted run keeps
/// every row written. At most `4 * jobs` cases are dispatched ahead of the last row written, so memory
/// does not grow with the number of cases.
///
/// With `options.resume` an existing `out` must have this header; its rows are kept (an incomplete last
/// row, from an interrupted write, is cut off), their cases skipped, the rest appended. Otherwise `out`
/// is overwritten. A result of the wrong length stops the run (rows before it are still written) with
/// [`SweepError::ResultLength`]; a panic in `run_case` stops the run and is propagated.
pub fn run<F>(
    cases: &[Case],
    columns: &[String],
    out: &Path,
    options: &RunOptions,
    run_case: F,
    progress: impl Fn(&Progress) + Sync,
) -> Result<Summary, SweepError>
where
    F: Fn(&Case) -> CaseResult + Sync,
{
    if options.jobs == 0 {
        return Err(SweepError::Invalid {
            field: "jobs".into(),
            value: "0".into(),
            allowed: "at least 1 worker thread".into(),
        });
    }
    if options.jobs > crate::MAX_JOBS {
        return Err(SweepError::Invalid {
            field: "jobs".into(),
            value: options.jobs.to_string(),
            allowed: format!(
                "at most {} worker threads (biped_sweep::MAX_JOBS, fixed at build time)",
                crate::MAX_JOBS
            ),
        });
    }
    let param_columns = options.param_columns.clone().unwrap_or_else(|| {
        cases.first().map(|c| c.params.iter().map(|(p, _)| p.clone()).collect()).unwrap_or_default()
    });
    let by_id = index_cases(cases, param_columns.len())?;
    let header: Vec<String> = ["case".to_string(), "id".into()]
        .into_iter()
        .chain(param_columns)
        .chain(["status".into()])
        .chain(columns.iter().cloned())
        .collect();

    let mut done = HashSet::new();
    let existing = if options.resume {
        match read_text(out) {
            Ok((text, _)) => read(&text, out)?,
            Err(SweepError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(e),
        }
    } else {
        None
    };
    let file = match existing {
        Some(existing) => {
            if existing.table.header != header {
                return Err(SweepError::Header {
                    path: out.into(),
                    expected: record(&header).trim_end().into(),
                    found: record(&existing.table.header).trim_end().into(),
                });
            }
            for (row, &line) in existing.table.rows.iter().zip(&existing.lines) {
                let error = |message: String| SweepError::Csv { path: out.into(), line, message };
                let case = by_id.get(row[1].as_str()).ok_or_else(|| {
                    error(format!("id {} is not a case of this sweep (was the spec changed?)", row[1]))
                })?;
                if row[0] != case.index.to_string() {
                    return Err(error(format!("id {} is case {}, not {}", case.id, case.index, row[0])));
                }
                if !done.insert(case.id.as_str()) {
                    return Err(error(format!("case {} (id {}) appears twice", case.index, case.id)));
                }
            }
            let file = OpenOptions::new().append(true).open(out).map_err(io(out))?;
            file.set_len(existing.complete_len as u64).map_err(io(out))?;
            file
        }
        None => {
            let mut file = File::create(out).map_err(io(out))?;
            file.write_all(record(&header).as_bytes()).map_err(io(out))?;
            file
        }
    };

    let mut todo: Vec<&Case> =
        cases.iter().filter(|c| options.shard.is_none_or(|s| s.contains(c.index))).collect();
    let total = todo.len();
    todo.retain(|c| !done.contains(c.id.as_str()));
    todo.sort_by_key(|c| c.index);
    let progress0 = Progress { done: 0, failed: 0, skipped: total - todo.len(), total };
    if todo.is_empty() {
        return Ok(progress0);
    }

    let window = 4 * options.jobs;
    let state = Mutex::new(State {
        file,
        next: 0,
        written: 0,
        pending: BTreeMap::new(),
        progress: progress0,
        stop: false,
        error: None,
    });
    let wake = Condvar::new();
    let lock = || state.lock().unwrap_or_else(PoisonError::into_inner);
    let worker = || {
        loop {
            let k = {
                let mut s = lock();
                while !s.stop && s.next < todo.len() && s.next >= s.written + window {
                    s = wake.wait(s).unwrap_or_else(PoisonError::into_inner);
                }
                if s.stop || s.next >= todo.len() {
                    return;
                }
                s.next += 1;
                s.next - 1
            };
            let case = todo[k];
            let r = run_case(case);
            let mut guard = lock();
            let s = &mut *guard;
            if r.values.len() != columns.len() {
                let (expected, found) = (columns.len(), r.values.len());
                s.fail(
                    k,
                    SweepError::ResultLength { index: case.index, id: case.id.clone(), expected, found },
                );
            } else {
                s.pending.insert(k, (row(case, &r), r.status != COMPLETED));
                while let Some(entry) = s.pending.first_entry()
                    && *entry.key() == s.written
                {
                    let (line, failed) = entry.remove();
                    if let Err(e) = s.file.write_all(line.as_bytes()) {
                        let at = s.written;
                        s.fail(at, io(out)(e));
                        break;
                    }
                    s.written += 1;
                    s.progress.done += 1;
                    s.progress.failed += usize::from(failed);
                    progress(&s.progress);
                }
            }
            drop(guard);
            wake.notify_all();
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|e| SweepError::ThreadPool(e.to_string()))?;
    // One worker per pool thread; broadcast jobs cannot be stolen into another worker's stack.
    pool.broadcast(|_| {
        // A panic (in `run_case` or `progress`) stops the other workers, then propagates.
        if let Err(panic) = catch_unwind(AssertUnwindSafe(worker)) {
            lock().stop = true;
            wake.notify_all();
            resume_unwind(panic);
        }
    });
    let state = state.into_inner().unwrap_or_else(PoisonError::into_inner);
    match state.error {
        Some((_, e)) => Err(e),
        None => Ok(state.progress),
    }
}

/// Joins shard outputs of one sweep into `out`: the inputs must have the same header and together hold
/// each of `cases` exactly once (else [`SweepError::Merge`] lists the missing, duplicated and unknown
/// ids); rows are written sorted by case index, so the result equals a single run's output.
pub fn merge(inputs: &[PathBuf], out: &Path, cases: &[Case]) -> Result<Summary, SweepError> {
    if inputs.is_empty() {
        return Err(SweepError::Invalid {
            field: "inputs".into(),
            value: "[]".into(),
            allowed: "at least one results file".into(),
        });
    }
    let n_params = cases.first().map_or(0, |c| c.params.len());
    let by_id = index_cases(cases, n_params)?;
    let mut header: Option<(Vec<String>, &Path)> = None;
    let mut rows = BTreeMap::new();
    let (mut duplicated, mut unknown) = (Vec::new(), Vec::new());
    for path in inputs {
        let (text, len) = read_text(path)?;
        let csv_error =
            |line, message: &str| SweepError::Csv { path: path.into(), line, message: message.into() };
        let read = read(&text, path)?.ok_or_else(|| csv_error(1, "no header (the file is empty)"))?;
        if read.complete_len < len {
            let line = text[..read.complete_len].matches('\n').count() + 1;
            return Err(csv_error(line, "incomplete last row (an interrupted run): resume that shard first"));
        }
        match &header {
            None => {
                let h = &read.table.header;
                if h.len() < n_params + 3 || h[..2] != ["case", "id"] || h[n_params + 2] != "status" {
                    return Err(csv_error(1, &format!("not a results header of {n_params} parameters")));
                }
                header = Some((read.table.header.clone(), path));
            }
            Some((first, first_path)) if *first != read.table.header => {
                return Err(SweepError::Header {
                    path: path.into(),
                    expected: format!("{} (as in {})", record(first).trim_end(), first_path.display()),
                    found: record(&read.table.header).trim_end().into(),
                });
            }
            Some(_) => {}
        }
        for (row, &line) in read.table.rows.into_iter().zip(&read.lines) {
            match by_id.get(row[1].as_str()) {
                None => unknown.push(row[1].clone()),
                Some(case) if row[0] != case.index.to_string() => {
                    return Err(csv_error(
                        line,
                        &format!("id {} is case {}, not {}", case.id, case.index, row[0]),
                    ));
                }
                Some(case) if rows.contains_key(&case.index) => duplicated.push(case.id.clone()),
                Some(case) => {
                    rows.insert(case.index, row);
                }
            }
        }
    }
    let missing: Vec<String> =
        cases.iter().filter(|c| !rows.contains_key(&c.index)).map(|c| c.id.clone()).collect();
    for ids in [&mut duplicated, &mut unknown] {
        ids.sort();
        ids.dedup();
    }
    if !(missing.is_empty() && duplicated.is_empty() && unknown.is_empty()) {
        return Err(SweepError::Merge { missing, duplicated, unknown });
    }
    let header = header.map(|(h, _)| h).unwrap_or_default();
    let mut file = BufWriter::new(File::create(out).map_err(io(out))?);
    file.write_all(record(&header).as_bytes()).map_err(io(out))?;
    for row in rows.values() {
        file.write_all(record(row).as_bytes()).map_err(io(out))?;
    }
    file.flush().map_err(io(out))?;
    let failed = rows.values().filter(|r| r[n_params + 2] != COMPLETED).count();
    Ok(Summary { done: rows.len(), failed, skipped: 0, total: cases.len() })
}
