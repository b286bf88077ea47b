//! `biped simulate`: run a scenario, print its metrics, optionally trace it.

use crate::Status;
use crate::finite;
use crate::io::{Dest, Sink};
use crate::plan_cmd::cycles_flag;
use anyhow::{Context, Result};
use biped_study::{RunReport, Scenario, TraceWriter, metrics_table};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Every number of the report finite; if not, the error says how the run ended.
fn checked(path: &Path, report: &RunReport) -> Result<()> {
    finite::check("report", report)
        .with_context(|| format!("{}: the run ended ({})", path.display(), report.outcome))
}

/// The sidecar of a trace file: `<trace>.json` (`run.csv` → `run.csv.json`).
fn sidecar_path(trace: &Path) -> PathBuf {
    let mut name = trace.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".json");
    trace.with_file_name(name)
}

/// Writes `<trace>.json` beside a trace written to a regular file (not
/// beside a device or FIFO such as `/dev/null`): the crate version, the
/// command's inputs and the resolved scenario the trace is a run of
/// (every file reference read, every default filled in, `--cycles`
/// applied; its `settings` are the simulation settings used).
fn write_sidecar(
    trace: &Path,
    scenario_file: &Path,
    cycles: Option<i64>,
    every: usize,
    scenario: &Scenario,
) -> Result<()> {
    if !std::fs::metadata(trace).is_ok_and(|m| m.is_file()) {
        return Ok(());
    }
    let doc = serde_json::json!({
        "biped": { "crate": env!("CARGO_PKG_NAME"), "version": env!("CARGO_PKG_VERSION") },
        "command": {
            "scenario": scenario_file.display().to_string(),
            "cycles": cycles,
            "trace": trace.file_name().map(|n| n.to_string_lossy().into_owned()),
            "trace_every": every,
        },
        "scenario": scenario,
    });
    let sidecar = sidecar_path(trace);
    let text = serde_json::to_string_pretty(&doc)? + "\n";
    biped_study::write_atomic(&sidecar, text.as_bytes())?;
    Ok(())
}

/// The most samples `--trace-every` may skip between rows.
const MAX_TRACE_EVERY: i64 = 1_000_000;

pub(crate) fn simulate(
    path: &Path,
    trace: Option<(Dest, i64)>,
    cycles: Option<i64>,
    as_json: bool,
    stdout: &mut dyn Write,
) -> Result<Status> {
    let mut scenario = Scenario::load(path)?;
    if let Some(c) = cycles {
        scenario.cycles = cycles_flag("--cycles", c)?;
    }
    let every = match &trace {
        Some((_, n)) if !(1..=MAX_TRACE_EVERY).contains(n) => {
            anyhow::bail!("--trace-every = {n}: allowed an integer from 1 to {MAX_TRACE_EVERY}")
        }
        Some((_, n)) => usize::try_from(*n).unwrap_or(1),
        None => 1,
    };
    let trace = trace.map(|(d, _)| d);
    // checks every limit (cycles, samples per run) before planning
    let prepared = scenario.prepare(path)?;
    let report = match &trace {
        Some(dest) => {
            let cannot = || format!("{}: cannot write", dest.label());
            // a temporary beside the target: it becomes the trace only once
            // the run has finished and the trace is flushed (dropped, it is removed)
            let sink = Sink::open(dest, &mut *stdout)?;
            let mut w = TraceWriter::new(BufWriter::new(sink)).with_context(cannot)?.every(every);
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
            if let Dest::File(file) = dest {
                write_sidecar(file, path, cycles, every, prepared.scenario())?;
            }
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
        if let Some(bound) = biped_study::CaptureSummary::describe(&prepared) {
            writeln!(out, "{bound}")?;
        }
    }
    Ok(if report.outcome == biped_sim::Outcome::Completed { Status::Ok } else { Status::Fell })
}
