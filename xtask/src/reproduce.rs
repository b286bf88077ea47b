//! `cargo xtask reproduce`: the paper's study (logic in `biped_study::reproduce`).

use anyhow::Result;
use std::path::Path;

pub(crate) fn run(out: &Path, scenarios: &Path, cycles: Option<usize>) -> Result<()> {
    let started = std::time::Instant::now();
    let written = biped_study::reproduce::write_reproduction(scenarios, out, cycles)?;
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
