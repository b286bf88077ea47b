//! `biped simulate`: run a scenario, print its metrics, optionally trace it.

use anyhow::{Context, Result};
use biped_study::{Scenario, TraceWriter, metrics_table};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub(crate) fn simulate(
    path: &Path,
    trace: Option<&Path>,
    cycles: Option<usize>,
    as_json: bool,
) -> Result<bool> {
    let mut scenario = Scenario::load(path)?;
    if let Some(c) = cycles {
        if c == 0 {
            anyhow::bail!("--cycles: 0 is not allowed: must be at least 1");
        }
        scenario.cycles = c;
    }
    let prepared = scenario.prepare(path)?;
    let report = match trace {
        Some(out) => {
            let file = File::create(out).with_context(|| format!("{}: cannot create", out.display()))?;
            let mut w = TraceWriter::new(BufWriter::new(file))?;
            let mut failed = None;
            let report = prepared.run(|s| {
                if failed.is_none()
                    && let Err(e) = w.push(s)
                {
                    failed = Some(e);
                }
            })?;
            if let Some(e) = failed {
                return Err(e).with_context(|| format!("{}: cannot write", out.display()));
            }
            w.finish().with_context(|| format!("{}: cannot write", out.display()))?;
            report
        }
        None => prepared.run(|_| {})?,
    };
    if as_json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", metrics_table(&report));
    }
    Ok(report.outcome == biped_sim::Outcome::Completed)
}
