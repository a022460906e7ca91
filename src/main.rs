//! `coreg`: command-line front end of the coreg toolkit.
//!
//! Subcommands: `design` (matrices and gains of a scenario), `certify` (robustness and
//! network verdicts), `codegen` (a dependency-free `no_std` controller crate), `simulate`
//! (closed-loop runs, the paper's experiments and figures), `tradeoff` (the Pareto front
//! of LMI gain synthesis against the scenario's design), `compare` (the gain design
//! methods side by side). Each reads a scenario file,
//! runs the library crates, and prints or writes the result. Exit status: 0 success,
//! 1 a certification claim did not pass, 2 bad input (unreadable or invalid scenario, bad
//! arguments), 3 a numerical stage failed (e.g. pole placement impossible).

mod commands;
mod json;
mod output;

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Distributed robust path-tracking controllers: design, certification, code generation.
#[derive(Debug, Parser)]
#[command(name = "coreg", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `--precision` of `coreg codegen`.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum PrecisionArg {
    /// Single precision.
    F32,
    /// Double precision.
    F64,
}

/// `--lang` of `coreg codegen`.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum LanguageArg {
    /// A no_std Rust crate.
    Rust,
    /// C99.
    C,
}

impl From<LanguageArg> for coreg_codegen::Language {
    fn from(l: LanguageArg) -> Self {
        match l {
            LanguageArg::Rust => coreg_codegen::Language::Rust,
            LanguageArg::C => coreg_codegen::Language::C,
        }
    }
}

impl From<PrecisionArg> for coreg_codegen::Precision {
    fn from(p: PrecisionArg) -> Self {
        match p {
            PrecisionArg::F32 => coreg_codegen::Precision::F32,
            PrecisionArg::F64 => coreg_codegen::Precision::F64,
        }
    }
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
        /// on its own inside another workspace's directory (Rust crates; C sources have
        /// no manifest, so it changes nothing for `--lang c`).
        #[arg(long)]
        standalone: bool,
        /// Write the crate even if the controller at its sample time is not certified
        /// (the design is always certified and the verdict recorded in the crate; exit
        /// status 1 if a claim does not pass).
        #[arg(long)]
        allow_uncertified: bool,
        /// Floating-point type of the controller: f64 (the design's own) or f32 (for
        /// single-precision FPUs; refused for a design too ill-conditioned for it).
        #[arg(long, value_enum, default_value_t = PrecisionArg::F64)]
        precision: PrecisionArg,
        /// Language of the generated code: a no_std Rust crate, or a C99 header and
        /// source pair with a README and an example program.
        #[arg(long, value_enum, default_value_t = LanguageArg::Rust)]
        lang: LanguageArg,
    },
    /// The ways to obtain K side by side on the scenario: its own [control], the LQR
    /// (Q = I, R = I) and LMI syntheses held to its gain norm; certified α*, s*, s_H,
    /// gain size, eigenvector condition, and the [simulation] run's peak input,
    /// settling time and final errors (a Markdown table or one JSON document).
    Compare {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Print one JSON document instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// The trade-off of LMI gain synthesis for the scenario's agent models: the largest
    /// certified box s* (at a decay rate) and the fastest certified decay α* (over a box)
    /// against the gain bound ‖K‖₂, with the scenario's own design marked and whether
    /// the front dominates it.
    Tradeoff {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Number of gain bounds on the front (2..=200).
        #[arg(long, default_value_t = 20)]
        points: usize,
        /// Decay rate (1/s) of the s* front (default: the scenario's [control.lmi]
        /// decay_rate, else 0.1).
        #[arg(long)]
        decay_rate: Option<f64>,
        /// Box scale of the α* front (1 = the scenario's W).
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// Print one JSON document instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write the plot (SVG) to this file.
        #[arg(long, value_name = "FILE.svg")]
        svg: Option<PathBuf>,
        /// Also certify the largest sample time h_max of every fastest-decay gain and of
        /// the scenario's own (the sampled-data certificate: a few LMI solves per point).
        #[arg(long)]
        h_max: bool,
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
            precision,
            lang,
        } => commands::codegen::run(
            &scenario,
            &out,
            name.as_deref(),
            standalone,
            allow_uncertified,
            precision.into(),
            lang.into(),
        ),
        Command::Simulate {
            scenario,
            experiment,
            out,
        } => commands::simulate::run(&scenario, experiment.as_deref(), &out),
        Command::Compare { scenario, json } => commands::compare::run(&scenario, json),
        Command::Tradeoff {
            scenario,
            points,
            decay_rate,
            scale,
            json,
            svg,
            h_max,
        } => commands::tradeoff::run(
            &scenario,
            &commands::tradeoff::TradeoffArgs {
                points,
                decay_rate,
                scale,
                json,
                svg: svg.as_deref(),
                h_max,
            },
        ),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("coreg: {e}");
            e.exit_code()
        }
    }
}
