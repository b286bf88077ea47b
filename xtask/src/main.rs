//! `cargo xtask`: developer workflows of the biped workspace.
//!
//! Thin by design (matklad's cargo-xtask pattern): each task is a module,
//! and the numerics live in the library crates.

mod ci;
mod reproduce;
mod sweep;
mod tune;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Workflows of the biped workspace")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Run what CI runs: format check, clippy with warnings denied, the tests.
    Ci,
    /// Reproduce the paper's study: run every tagged scenario, write the
    /// comparison report and the figures.
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "target/reproduce")]
        out: PathBuf,
        /// Folder of scenario files.
        #[arg(long, default_value = "fixtures/scenarios")]
        scenarios: PathBuf,
        /// Folder of tuned gains (`*.provenance.ron` beside the tuned
        /// controllers): each study scenario whose controller was tuned also
        /// runs with the tuned gains. `none`: the default gains only.
        #[arg(long, default_value = "fixtures/control/tuned")]
        tuned: PathBuf,
        /// Folder of map specs (sweep specs run in full, summarised in the
        /// report). `none`: no maps.
        #[arg(long, default_value = "fixtures/maps")]
        maps: PathBuf,
        /// Folder of scenarios beyond the paper (untagged, e.g. the robust
        /// walking layer's), run and reported under "Beyond the paper".
        /// `none`: left out.
        #[arg(long, default_value = "fixtures/beyond")]
        beyond: PathBuf,
        /// Override every scenario's number of gait cycles.
        #[arg(long)]
        cycles: Option<usize>,
        /// Figure formats, comma-separated: `svg` (always written), `png`
        /// (also a PNG beside each SVG, fonts embedded).
        #[arg(long, value_delimiter = ',', default_value = "svg")]
        format: Vec<reproduce::Format>,
    },
    /// Run a parameter sweep (see docs/sweeps.md).
    Sweep(SweepArgs),
    /// Tune a controller's gains on a robustness set (see docs/tuning.md):
    /// writes the tuned controller and its provenance where the spec says.
    Tune {
        /// Tuning spec (RON), e.g. fixtures/tuning/smc-bl.ron.
        #[arg(long)]
        spec: PathBuf,
        /// Folder of the streamed evaluations (default target/tuning/<spec name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Parallel jobs (results are identical whatever the number).
        #[arg(long, default_value_t = 2)]
        jobs: usize,
        /// Keep the evaluations already in the output folder.
        #[arg(long)]
        resume: bool,
    },
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// Sweep spec (RON), e.g. fixtures/sweeps/uncertainty.ron.
    #[arg(long)]
    spec: Option<PathBuf>,
    /// Results CSV (default target/sweeps/<spec name>.csv).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Parallel jobs (results are identical whatever the number).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Skip cases already in the output file.
    #[arg(long)]
    resume: bool,
    /// Run only shard i of N (`i/N`, 0-based); `auto` or `auto/N`: from
    /// SLURM_ARRAY_TASK_ID/COUNT or JOB_COMPLETION_INDEX (docs/sweeps.md).
    #[arg(long)]
    shard: Option<biped_study::batch::ShardChoice>,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join shard CSVs, checking that no case is missing or duplicated.
    Merge {
        /// Sweep spec the shards ran.
        #[arg(long)]
        spec: PathBuf,
        /// Merged CSV.
        #[arg(long)]
        out: PathBuf,
        /// Shard CSVs.
        inputs: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Ci => ci::run(),
        Task::Reproduce { out, scenarios, tuned, maps, beyond, cycles, format } => {
            fn given(p: &Path) -> Option<&Path> {
                (p.as_os_str() != "none").then_some(p)
            }
            let extras = biped_study::reproduce::Extras {
                tuned: given(&tuned),
                maps: given(&maps),
                beyond: given(&beyond),
            };
            reproduce::run(&out, &scenarios, extras, cycles, format.contains(&reproduce::Format::Png))
        }
        Task::Sweep(SweepArgs { merge: Some(SweepCommand::Merge { spec, out, inputs }), .. }) => {
            sweep::merge(&spec, &out, &inputs)
        }
        Task::Sweep(SweepArgs { spec: Some(spec), out, jobs, resume, shard, .. }) => {
            sweep::run(&spec, out, jobs, resume, shard)
        }
        Task::Tune { spec, out, jobs, resume } => tune::run(&spec, out, jobs, resume),
        Task::Sweep(_) => Err(anyhow::anyhow!("sweep: give --spec FILE (or the `merge` subcommand)")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // each cause once (an OS error is not repeated by its context)
            eprintln!("error: {}", biped_config::error_message(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}
