//! `coreg`: command-line front end of the coreg toolkit.
//!
//! Subcommands: `design` (matrices and gains of a scenario), `certify` (robustness and
//! network verdicts), `codegen` (a dependency-free `no_std` controller crate), `simulate`
//! (closed-loop runs, the paper's experiments and figures). Each reads a scenario file,
//! runs the library crates, and prints or writes the result. Exit status: 0 success,
//! 1 a certification claim did not pass, 2 bad input (unreadable or invalid scenario, bad
//! arguments), 3 a numerical stage failed (e.g. pole placement impossible).

mod commands;
mod json;
mod output;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Distributed robust path-tracking controllers: design, certification, code generation.
#[derive(Debug, Parser)]
#[command(name = "coreg", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve the observer Riccati equation, build the internal model and augmented plant,
    /// and place the closed-loop poles.
    Design {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Print one JSON document instead of the readable summary.
        #[arg(long)]
        json: bool,
        /// Also write the JSON document to this file.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Certify robustness over the uncertainty box W (vertex eigenvalues and a
    /// common-Lyapunov LMI) and the network assumptions. Exit status 0 only if every
    /// claim passes, 1 if a claim fails or is not certified, 2 for bad input.
    Certify {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Print one JSON document instead of the verdict table.
        #[arg(long)]
        json: bool,
        /// Write a Markdown report to this file.
        #[arg(long, value_name = "FILE.md")]
        report: Option<PathBuf>,
        /// Also certify the configuration an experiment runs (another scenario file,
        /// network or dwell): a name from `[experiments]`, or `all`.
        #[arg(long, value_name = "NAME|all")]
        experiment: Option<String>,
        /// Print the SDP solvers' progress (barrier Newton steps, each Clarabel solve's
        /// status, iterations and time) to standard error.
        #[arg(long)]
        solver_trace: bool,
    },
    /// Design and certify the scenario and generate its controller as a dependency-free
    /// `no_std` Rust crate in DIR; refused if the controller at its sample time is not
    /// certified (unless --allow-uncertified). Files in DIR that coreg did not generate
    /// are never overwritten.
    Codegen {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Output directory of the crate (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Cargo package name (default: `coreg-controller-<scenario name>`).
        #[arg(long)]
        name: Option<String>,
        /// Make the crate its own workspace (an empty `[workspace]` table), to build it
        /// on its own inside another workspace's directory.
        #[arg(long)]
        standalone: bool,
        /// Write the crate even if the controller at its sample time is not certified
        /// (the design is always certified and the verdict recorded in the crate; exit
        /// status 1 if a claim does not pass).
        #[arg(long)]
        allow_uncertified: bool,
    },
    /// Simulate the closed loop: the scenario's `[simulation]` run, or its named
    /// `[experiments]` (`--experiment NAME` or `all`); writes one CSV per run, SVG figures
    /// and summary.md into the output directory.
    Simulate {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Experiment to run (a name from `[experiments]`, or `all`).
        #[arg(long, value_name = "NAME|all")]
        experiment: Option<String>,
        /// Output directory (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Design {
            scenario,
            json,
            out,
        } => commands::design::run(&scenario, json, out.as_deref()),
        Command::Certify {
            scenario,
            json,
            report,
            experiment,
            solver_trace,
        } => commands::certify::run(
            &scenario,
            json,
            report.as_deref(),
            experiment.as_deref(),
            solver_trace,
        ),
        Command::Codegen {
            scenario,
            out,
            name,
            standalone,
            allow_uncertified,
        } => commands::codegen::run(
            &scenario,
            &out,
            name.as_deref(),
            standalone,
            allow_uncertified,
        ),
        Command::Simulate {
            scenario,
            experiment,
            out,
        } => commands::simulate::run(&scenario, experiment.as_deref(), &out),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("coreg: {e}");
            e.exit_code()
        }
    }
}
