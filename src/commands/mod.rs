//! One module per subcommand, plus the error type they share.

pub mod certify;
pub mod codegen;
pub mod compare;
pub mod configurations;
pub mod design;
pub mod simulate;
pub mod tradeoff;

use coreg_certify::CertifyError;
use coreg_codegen::write::WriteError;
use coreg_codegen::CodegenError;
use coreg_design::design::DesignError;
use coreg_design::scenario::{Network, Scenario, ScenarioError};
use coreg_sim::experiment::Experiment;
use coreg_sim::SimError;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Exit status when a certification claim fails or is not certified.
pub const EXIT_CLAIM_FAILED: u8 = 1;
/// Exit status for bad input (unreadable file, invalid scenario, bad arguments).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status when a numerical stage fails.
pub const EXIT_NUMERICAL: u8 = 3;

/// Failure of a subcommand, mapped to an exit status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The scenario is invalid.
    #[error("{path}: {source}")]
    Scenario {
        /// The scenario file.
        path: PathBuf,
        /// What is wrong with it.
        source: ScenarioError,
    },
    /// The design could not be computed.
    #[error("design failed: {0}")]
    Design(#[from] DesignError),
    /// Certification could not run to the end.
    #[error("{0}")]
    Certify(#[from] CertifyError),
    /// Code generation failed.
    #[error("codegen: {0}")]
    Codegen(#[from] CodegenError),
    /// The generated crate could not be written.
    #[error("codegen: {0}")]
    CodegenWrite(#[from] WriteError),
    /// The LMI synthesis of a trade-off found no gain.
    #[error("trade-off: {0}")]
    Synthesis(#[from] coreg_design::gain_synthesis::SynthesisFailure),
    /// Robustness figures could not be computed.
    #[error("robustness figures: {0}")]
    Eigen(#[from] coreg_design::linalg::EigenError),
    /// A simulation could not be set up or run to the end.
    #[error("simulation: {0}")]
    Simulation(#[from] SimError),
    /// The command line asks for something that does not exist.
    #[error("{0}")]
    Usage(String),
    /// An output would replace something coreg did not write, an input, or a
    /// non-regular file (see `crate::output`).
    #[error("refusing to write {path}: {reason}")]
    Refused {
        /// The output path.
        path: PathBuf,
        /// Why it is refused.
        reason: String,
    },
}

impl CliError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(match self {
            CliError::Read { .. } | CliError::Scenario { .. } => EXIT_BAD_INPUT,
            CliError::Write { .. } => EXIT_BAD_INPUT,
            // A problem too large to process is the input's fault, not a numerical failure.
            CliError::Certify(CertifyError::Budget(_)) => EXIT_BAD_INPUT,
            CliError::Design(_)
            | CliError::Certify(_)
            | CliError::Synthesis(_)
            | CliError::Eigen(_) => EXIT_NUMERICAL,
            CliError::Codegen(e) => match e {
                CodegenError::InvalidCrateName { .. }
                | CodegenError::Scenario(_)
                | CodegenError::Certify(CertifyError::Budget(_)) => EXIT_BAD_INPUT,
                CodegenError::Uncertified { .. } => EXIT_CLAIM_FAILED,
                _ => EXIT_NUMERICAL,
            },
            CliError::CodegenWrite(_) => EXIT_BAD_INPUT,
            CliError::Usage(_) | CliError::Refused { .. } => EXIT_BAD_INPUT,
            CliError::Simulation(e) => match e {
                SimError::MissingSimulation { .. }
                | SimError::Config { .. }
                | SimError::Budget { .. } => EXIT_BAD_INPUT,
                _ => EXIT_NUMERICAL,
            },
        })
    }
}

/// A scenario file, read and validated whole.
pub struct LoadedScenario {
    /// The scenario proper.
    pub scenario: Scenario,
    /// Its `[experiments.*]` runs, in name order.
    pub experiments: Vec<Experiment>,
    /// The file's text (hashed into generated crates).
    pub text: String,
}

/// Reads and validates a scenario file, its experiment tables included: every
/// subcommand refuses a bad one before doing any work.
pub fn load_scenario(path: &Path) -> Result<LoadedScenario, CliError> {
    // Never read more than the supported maximum (plus one byte, to tell a file that is
    // too long), whatever the file is: a huge file or an endless stream is refused.
    let limit = coreg_design::scenario::limits::MAX_SCENARIO_BYTES;
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(limit as u64 + 1).read_to_string(&mut text))
        .map_err(|source| CliError::Read {
            path: path.to_owned(),
            source,
        })?;
    let (scenario, experiments) =
        coreg_sim::experiment::read_scenario(&text).map_err(|source| CliError::Scenario {
            path: path.to_owned(),
            source,
        })?;
    Ok(LoadedScenario {
        scenario,
        experiments,
        text,
    })
}

/// A network in words: `switching, 6 subgraphs, Tc = 0.1 s` or `static`.
pub fn network_text(network: &Network) -> String {
    match network {
        Network::Static(_) => "static network".to_owned(),
        Network::Switching { subgraphs, dwell } => {
            format!("switching, {} subgraphs, Tc = {dwell} s", subgraphs.len())
        }
    }
}
