//! `cargo xtask reproduce`: the paper's study (logic in `biped_study::reproduce`).
//!
//! Written atomically: the study writes into a hidden staging folder inside
//! `--out`, and each file is renamed into place only after the whole study
//! has been written, so a failed or killed run leaves the previous report,
//! CSVs and figures as they were (the staging folder is removed on failure).

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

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
    // (the study reports a folder it cannot list as unwritable: say it here)
    if !scenarios.is_dir() {
        bail!("{}: cannot read: not a folder of scenario files", scenarios.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    let staging = tempfile::Builder::new()
        .prefix(".reproduce.")
        .suffix(".partial")
        .tempdir_in(out)
        .with_context(|| format!("{}: cannot create a staging folder", out.display()))?;
    let mut staged = biped_study::reproduce::write_reproduction(scenarios, extras, staging.path(), cycles)?;
    if png {
        let pngs = biped_study::png::write_pngs(&staged)?;
        staged.extend(pngs);
    }
    let mut written: Vec<PathBuf> = Vec::with_capacity(staged.len());
    for f in &staged {
        let rel = f
            .strip_prefix(staging.path())
            .with_context(|| format!("{}: outside the staging folder", f.display()))?;
        let dest = out.join(rel);
        if let Some(dir) = dest.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        }
        std::fs::rename(f, &dest).with_context(|| format!("{}: cannot write", dest.display()))?;
        written.push(dest);
    }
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
