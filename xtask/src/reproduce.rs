//! `cargo xtask reproduce`: the paper's study (`biped_study::batch::reproduce`,
//! shared with `biped reproduce`), written atomically: a failed or killed
//! run leaves the previous report, CSVs and figures as they were.

use anyhow::Result;
use std::path::Path;

/// A figure format of `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Format {
    /// SVG (always written).
    Svg,
    /// PNG beside each SVG.
    Png,
}

pub(crate) fn run(
    out: &Path,
    scenarios: &Path,
    extras: biped_study::reproduce::Extras<'_>,
    cycles: Option<usize>,
    png: bool,
) -> Result<()> {
    let started = std::time::Instant::now();
    let written = biped_study::batch::reproduce(out, scenarios, extras, cycles, png)?;
    for f in &written {
        eprintln!("wrote {}", f.display());
    }
    eprintln!(
        "reproduction done in {:.1} s; open {}",
        started.elapsed().as_secs_f64(),
        out.join("report.md").display()
    );
    Ok(())
}
