//! `coreg design`: run the design pipeline and print a summary or the JSON document.

use super::{load_scenario, CliError};
use crate::output::{render_design, write_atomically};
use coreg_design::design::design;
use std::path::Path;
use std::process::ExitCode;

/// Runs `coreg design <scenario> [--json] [--out FILE]`.
pub fn run(scenario_path: &Path, json: bool, out: Option<&Path>) -> Result<ExitCode, CliError> {
    let (scenario, _) = load_scenario(scenario_path)?;
    let result = design(&scenario)?;
    let document = result.to_json();
    let pretty = serde_json::to_string_pretty(&document).unwrap_or_default() + "\n";
    if let Some(path) = out {
        write_atomically(path, pretty.as_bytes())?;
    }
    if json {
        print!("{pretty}");
    } else {
        print!("{}", render_design(&result));
    }
    Ok(ExitCode::SUCCESS)
}
