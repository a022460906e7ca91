//! `coreg design`: run the design pipeline and print a summary or the JSON document.
//!
//! `--out FILE` writes the JSON document with one more key, `generated_by` (carrying
//! `GENERATED_MARKER`), by which a later run recognizes the file as its own; any other
//! existing file, the scenario itself or a non-regular file is refused (`crate::output`).

use super::{load_scenario, CliError};
use crate::output::{
    check_replaceable, json_marked, render_design, write_atomically, GENERATED_MARKER,
};
use coreg_certify::synthesis::design;
use std::path::Path;
use std::process::ExitCode;

/// Runs `coreg design <scenario> [--json] [--out FILE]`.
pub fn run(scenario_path: &Path, json: bool, out: Option<&Path>) -> Result<ExitCode, CliError> {
    let scenario = load_scenario(scenario_path)?.scenario;
    if let Some(path) = out {
        check_replaceable(path, &[scenario_path.to_owned()], "--out", json_marked)?;
    }
    let result = design(&scenario)?;
    let document = crate::json::design_document(&result);
    let pretty = serde_json::to_string_pretty(&document).unwrap_or_default() + "\n";
    if let Some(path) = out {
        let mut marked = document.clone();
        if let Some(object) = marked.as_object_mut() {
            object.insert(
                "generated_by".into(),
                format!("{GENERATED_MARKER} design {}", env!("CARGO_PKG_VERSION")).into(),
            );
        }
        let text = serde_json::to_string_pretty(&marked).unwrap_or_default() + "\n";
        // Checked again right before writing: the design may have taken a while.
        check_replaceable(path, &[scenario_path.to_owned()], "--out", json_marked)?;
        write_atomically(path, text.as_bytes())?;
    }
    if json {
        print!("{pretty}");
    } else {
        print!("{}", render_design(&result));
    }
    Ok(ExitCode::SUCCESS)
}
