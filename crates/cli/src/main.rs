//! `biped`: the command-line front end of the biped workspace.
//!
//! Thin by design: it parses arguments, reads files through `biped-config`,
//! calls the library crates and prints. See `docs/cli.md`.

mod batch_cmd;
mod control_cmd;
mod finite;
mod io;
mod model_cmd;
mod plan_cmd;
mod simulate_cmd;

use anyhow::Context;
use clap::{CommandFactory, Parser, Subcommand};
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// Shown after every `--help` (and documented in docs/cli.md).
const AFTER_HELP: &str = "\
Exit status: 0 success (simulate: the plan was walked), 1 bad input or runtime error,
2 usage error (unknown flag, missing or malformed argument), 3 the robot fell (simulate).

An output file given as `-` is stdout (the report then goes to stderr). Without
--robot, --gait or --controller the built-in fixtures/robot/paper.ron,
fixtures/gait/forward.ron and fixtures/control/fuzzy.ron are used, from any folder.
Resource limits and parameter bounds: docs/cli.md.";

/// The exit status of a command that ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Status {
    /// Done (simulate: the plan was walked).
    Ok,
    /// `biped simulate`: the robot fell.
    Fell,
}

/// Exit status of a fall (`biped simulate`).
const EXIT_FELL: u8 = 3;

#[derive(Parser)]
#[command(
    name = "biped",
    version,
    about = "Plan, control and simulate a planar biped (Takhmar et al. 2013)",
    after_help = AFTER_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The robot model: reports and evaluation of states.
    #[command(subcommand)]
    Model(ModelCommand),
    /// Controllers: inspect their parts.
    #[command(subcommand)]
    Control(ControlCommand),
    /// Plan a walk: joint references for a number of gait cycles.
    #[command(after_help = AFTER_HELP)]
    Plan {
        /// Robot parameter file (RON) [default: built-in fixtures/robot/paper.ron].
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Gait parameter file (RON) [default: built-in fixtures/gait/forward.ron].
        #[arg(long)]
        gait: Option<PathBuf>,
        /// Number of gait cycles (steps), 1 to 1000.
        #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
        steps: i64,
        /// Write the sampled plan as CSV here, `-` for stdout (columns in docs/cli.md).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Sampling step of the CSV and the summary [s].
        #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
        dt: f64,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Simulate a scenario (robot, gait, controller, uncertainty, pushes,
    /// settings) and print its metrics. Exit status 3 if the robot fell.
    #[command(after_help = AFTER_HELP)]
    Simulate {
        /// Scenario file (RON), e.g. fixtures/scenarios/paper-fuzzy.ron.
        scenario: PathBuf,
        /// Write every control sample as CSV here, `-` for stdout (columns in docs/metrics.md).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Keep every N-th control sample in the trace (and every sample with a contact event):
        /// an N times smaller file whose rows are the full trace's (1 to 1000000).
        #[arg(long, default_value_t = 1, allow_negative_numbers = true, requires = "trace")]
        trace_every: i64,
        /// Override the scenario's number of gait cycles (1 to 1000).
        #[arg(long, allow_negative_numbers = true)]
        cycles: Option<i64>,
        /// Print the outcome and metrics as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run a parameter sweep over a scenario (docs/sweeps.md); `biped sweep
    /// merge` joins the shards' CSVs.
    #[command(after_help = AFTER_HELP)]
    Sweep(SweepArgs),
    /// Reproduce the paper's study: run every tagged scenario, write the
    /// comparison report and the figures (docs/reproduce.md).
    #[command(after_help = AFTER_HELP)]
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "reproduce")]
        out: PathBuf,
        /// Folder of scenario files [default: fixtures/scenarios, which must exist: run at the root of a checkout].
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Folder of tuned gains (`*.provenance.ron`); `none`: the default gains only
        /// [default: fixtures/control/tuned, which must exist].
        #[arg(long)]
        tuned: Option<PathBuf>,
        /// Folder of map specs; `none`: no maps [default: fixtures/maps, which must exist].
        #[arg(long)]
        maps: Option<PathBuf>,
        /// Folder of scenarios beyond the paper (untagged), reported under "Beyond the paper";
        /// `none`: left out [default: fixtures/beyond, which must exist].
        #[arg(long)]
        beyond: Option<PathBuf>,
        /// Override every scenario's number of gait cycles (1 to 1000).
        #[arg(long, allow_negative_numbers = true)]
        cycles: Option<i64>,
        /// Figure formats, comma-separated: `svg` (always written), `png` (also a PNG beside each SVG).
        #[arg(long, value_delimiter = ',', default_value = "svg")]
        format: Vec<Format>,
    },
    /// Tune a controller's gains on a robustness set (docs/tuning.md): writes
    /// the tuned controller and its provenance where the spec says.
    #[command(after_help = AFTER_HELP)]
    Tune {
        /// Tuning spec (RON), e.g. fixtures/tuning/smc-bl.ron.
        #[arg(long)]
        spec: PathBuf,
        /// Folder of the streamed evaluations [default: <spec name>-tuning in the current folder].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Parallel jobs (results are identical whatever the number).
        #[arg(long, default_value_t = 2)]
        jobs: usize,
        /// Keep the evaluations already in the output folder.
        #[arg(long)]
        resume: bool,
    },
    /// Print a shell completion script (e.g. `biped completions bash > ~/.local/share/bash-completion/completions/biped`).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

/// A figure format of `biped reproduce --format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    /// SVG (always written).
    Svg,
    /// PNG beside each SVG.
    Png,
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// Sweep spec (RON), e.g. fixtures/sweeps/uncertainty.ron.
    #[arg(long, required = true)]
    spec: Option<PathBuf>,
    /// Results CSV [default: <spec name>.csv in the current folder].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Parallel jobs (results are identical whatever the number).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Skip cases already in the output file.
    #[arg(long)]
    resume: bool,
    /// Run only shard i of N (`i/N`, 0-based); `auto`: from SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT; `auto/N`: N shards, the index from SLURM_ARRAY_TASK_ID or
    /// JOB_COMPLETION_INDEX (docs/sweeps.md).
    #[arg(long)]
    shard: Option<biped_study::batch::ShardChoice>,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join shard CSVs into a new file, checking that no case is missing or duplicated.
    #[command(after_help = AFTER_HELP)]
    Merge {
        /// Sweep spec the shards ran.
        #[arg(long)]
        spec: PathBuf,
        /// Merged CSV (must not exist).
        #[arg(long)]
        out: PathBuf,
        /// Shard CSVs.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

#[derive(Subcommand)]
enum ControlCommand {
    /// Print the fuzzy regulator's η for values of s given in units of φ.
    #[command(after_help = AFTER_HELP)]
    Eta {
        /// Controller parameter file (RON) with a fuzzy η rule [default: built-in fixtures/control/fuzzy.ron].
        #[arg(long)]
        controller: Option<PathBuf>,
        /// Comma-separated values of s/φ.
        #[arg(
            long,
            allow_hyphen_values = true,
            value_delimiter = ',',
            default_value = "-1.5,-1,-0.5,0,0.5,1,1.5"
        )]
        s: Vec<f64>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Print a report of the robot model on a few reference poses.
    #[command(after_help = AFTER_HELP)]
    Report {
        /// Robot parameter file (RON) [default: built-in fixtures/robot/paper.ron].
        #[arg(long)]
        robot: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate kinematics and dynamics at the states of a JSON file.
    #[command(after_help = AFTER_HELP)]
    Eval {
        /// Robot parameter file (RON) [default: built-in fixtures/robot/paper.ron].
        #[arg(long)]
        robot: Option<PathBuf>,
        /// JSON array of states (see docs/cli.md).
        #[arg(long)]
        states: PathBuf,
    },
}

fn run(command: Command, out: &mut dyn Write) -> anyhow::Result<Status> {
    match command {
        Command::Simulate { scenario, trace, trace_every, cycles, json } => {
            let trace = trace.map(|t| (io::Dest::parse(t), trace_every));
            simulate_cmd::simulate(&scenario, trace, cycles, json, out)
        }
        Command::Model(ModelCommand::Report { robot, json }) => {
            model_cmd::report(robot.as_deref(), json, out).map(|()| Status::Ok)
        }
        Command::Model(ModelCommand::Eval { robot, states }) => {
            model_cmd::eval(robot.as_deref(), &states, out).map(|()| Status::Ok)
        }
        Command::Control(ControlCommand::Eta { controller, s, json }) => {
            control_cmd::eta(controller.as_deref(), &s, json, out).map(|()| Status::Ok)
        }
        Command::Plan { robot, gait, steps, out: csv, dt, json } => {
            let args = plan_cmd::PlanArgs {
                robot: robot.as_deref(),
                gait: gait.as_deref(),
                steps,
                out: csv.map(io::Dest::parse),
                dt,
                json,
            };
            plan_cmd::plan(&args, out).map(|()| Status::Ok)
        }
        Command::Sweep(SweepArgs { merge: Some(SweepCommand::Merge { spec, out, inputs }), .. }) => {
            batch_cmd::merge(&spec, &out, &inputs).map(|()| Status::Ok)
        }
        Command::Sweep(SweepArgs { spec, out, jobs, resume, shard, .. }) => {
            // (clap requires --spec without the `merge` subcommand)
            let spec = spec.context("sweep: give --spec FILE (or the `merge` subcommand)")?;
            batch_cmd::sweep(&spec, out, jobs, resume, shard).map(|()| Status::Ok)
        }
        Command::Reproduce { out, scenarios, tuned, maps, beyond, cycles, format } => {
            let png = format.contains(&Format::Png);
            let args = batch_cmd::ReproduceArgs { out, scenarios, tuned, maps, beyond, cycles, png };
            batch_cmd::reproduce(args).map(|()| Status::Ok)
        }
        Command::Tune { spec, out, jobs, resume } => {
            batch_cmd::tune(&spec, out, jobs, resume).map(|()| Status::Ok)
        }
        Command::Completions { shell } => {
            // into a buffer first: clap_complete panics on a failed write, and a
            // closed stdout (`biped completions zsh | head -1`) must end quietly
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "biped", &mut script);
            out.write_all(&script)?;
            Ok(Status::Ok)
        }
    }
}

/// Whether the error is a closed stdout (`biped … | head -1`).
fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes on one line, each text once.
pub(crate) fn message(e: &anyhow::Error) -> String {
    biped_config::error_message(e.as_ref())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let result = run(cli.command, &mut out).and_then(|status| {
        out.flush()?;
        Ok(status)
    });
    match result {
        Ok(Status::Ok) => ExitCode::SUCCESS,
        Ok(Status::Fell) => ExitCode::from(EXIT_FELL),
        // a closed stdout ends quietly: whoever closed it wanted no more
        Err(e) if broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // a closed stderr cannot be reported either: ignore it
            let _ = writeln!(std::io::stderr(), "error: {}", message(&e));
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn causes_already_in_the_message_are_printed_once() {
        let os = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory (os error 2)");
        let e = anyhow::Error::new(biped_config::ConfigError::Io { path: "x.ron".into(), source: os });
        assert_eq!(message(&e), "x.ron: cannot read: No such file or directory (os error 2)");
        let e = anyhow::anyhow!("inner detail").context("outer");
        assert_eq!(message(&e), "outer: inner detail");
        let e = anyhow::anyhow!("gait.ron: field `x` = 1 is not allowed").context("gait.ron");
        assert_eq!(message(&e), "gait.ron: field `x` = 1 is not allowed");
    }

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }
}
