//! `biped simulate`: run a scenario, print its metrics, optionally trace it.

use crate::Status;
use crate::finite;
use crate::io::{Dest, Sink};
use crate::plan_cmd::cycles_flag;
use anyhow::{Context, Result};
use biped_study::{RunReport, Scenario, TraceWriter, metrics_table};
use std::io::{BufWriter, Write};
use std::path::Path;

/// Every number of the report finite; if not, the error says how the run ended.
fn checked(path: &Path, report: &RunReport) -> Result<()> {
    finite::check("report", report)
        .with_context(|| format!("{}: the run ended ({})", path.display(), report.outcome))
}

pub(crate) fn simulate(
    path: &Path,
    trace: Option<Dest>,
    cycles: Option<i64>,
    as_json: bool,
    stdout: &mut dyn Write,
) -> Result<Status> {
    let mut scenario = Scenario::load(path)?;
    if let Some(c) = cycles {
        scenario.cycles = cycles_flag("--cycles", c)?;
    }
    // checks every limit (cycles, samples per run) before planning
    let prepared = scenario.prepare(path)?;
    let report = match &trace {
        Some(dest) => {
            let cannot = || format!("{}: cannot write", dest.label());
            // a temporary beside the target: it becomes the trace only once
            // the run has finished and the trace is flushed (dropped, it is removed)
            let sink = Sink::open(dest, &mut *stdout)?;
            let mut w = TraceWriter::new(BufWriter::new(sink)).with_context(cannot)?;
            let mut failed = None;
            let report = prepared.run(|s| {
                if failed.is_none()
                    && let Err(e) = w.push(s)
                {
                    failed = Some(e);
                }
            })?;
            if let Some(e) = failed {
                return Err(e).with_context(cannot);
            }
            let sink = w
                .finish()
                .with_context(cannot)?
                .into_inner()
                .map_err(|e| e.into_error())
                .with_context(cannot)?;
            checked(path, &report)?;
            sink.finish().with_context(cannot)?;
            report
        }
        None => prepared.run(|_| {})?,
    };
    checked(path, &report)?;
    // with `--trace -` the trace is stdout and the report goes to stderr
    let mut stderr = std::io::stderr().lock();
    let out: &mut dyn Write = if trace == Some(Dest::Stdout) { &mut stderr } else { stdout };
    if as_json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        write!(out, "{}", metrics_table(&report))?;
    }
    Ok(if report.outcome == biped_sim::Outcome::Completed { Status::Ok } else { Status::Fell })
}
