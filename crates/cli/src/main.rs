//! `biped`: the command-line front end of the biped workspace.
//!
//! Thin by design: it parses arguments, reads files through `biped-config`,
//! calls the library crates and prints. See `docs/cli.md`.

mod control_cmd;
mod model_cmd;
mod plan_cmd;
mod simulate_cmd;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "biped", version, about = "Plan, control and simulate a planar biped (Takhmar et al. 2013)")]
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
    Plan {
        /// Robot parameter file (RON).
        #[arg(long, default_value = "fixtures/robot/paper.ron")]
        robot: PathBuf,
        /// Gait parameter file (RON).
        #[arg(long, default_value = "fixtures/gait/forward.ron")]
        gait: PathBuf,
        /// Number of gait cycles (steps).
        #[arg(long, default_value_t = 3)]
        steps: usize,
        /// Write the sampled plan as CSV here (see docs/cli.md for the columns).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Sampling step of the CSV and the summary [s].
        #[arg(long, default_value_t = 0.005)]
        dt: f64,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Simulate a scenario (robot, gait, controller, uncertainty, pushes,
    /// settings) and print its metrics. Exit status 2 if the robot fell.
    Simulate {
        /// Scenario file (RON), e.g. fixtures/scenarios/paper-fuzzy.ron.
        scenario: PathBuf,
        /// Write every control sample as CSV here (columns in docs/metrics.md).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Override the scenario's number of gait cycles.
        #[arg(long)]
        cycles: Option<usize>,
        /// Print the outcome and metrics as JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum ControlCommand {
    /// Print the fuzzy regulator's η for values of s given in units of φ.
    Eta {
        /// Controller parameter file (RON) with a fuzzy η rule.
        #[arg(long, default_value = "fixtures/control/fuzzy.ron")]
        controller: PathBuf,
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
    Report {
        /// Robot parameter file (RON).
        #[arg(long, default_value = "fixtures/robot/paper.ron")]
        robot: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate kinematics and dynamics at the states of a JSON file.
    Eval {
        /// Robot parameter file (RON).
        #[arg(long)]
        robot: PathBuf,
        /// JSON array of states (see docs/cli.md).
        #[arg(long)]
        states: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate { scenario, trace, cycles, json } => {
            match simulate_cmd::simulate(&scenario, trace.as_deref(), cycles, json) {
                Ok(true) => Ok(()),
                Ok(false) => return ExitCode::from(2),
                Err(e) => Err(e),
            }
        }
        Command::Model(ModelCommand::Report { robot, json }) => model_cmd::report(&robot, json),
        Command::Model(ModelCommand::Eval { robot, states }) => model_cmd::eval(&robot, &states),
        Command::Control(ControlCommand::Eta { controller, s, json }) => {
            control_cmd::eta(&controller, &s, json)
        }
        Command::Plan { robot, gait, steps, out, dt, json } => {
            plan_cmd::plan(&robot, &gait, steps, out.as_deref(), dt, json)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
