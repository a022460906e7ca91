//! `coreg certify`: design, then certify robustness over W and the network; print the
//! verdict table (or JSON) and optionally write a Markdown report.

use super::{load_scenario, CliError, EXIT_CLAIM_FAILED};
use crate::output::write_atomically;
use coreg_design::certify::{certify, CertifyOptions, Verdict};
use coreg_design::design::design;
use std::path::Path;
use std::process::ExitCode;

/// Runs `coreg certify <scenario> [--json] [--report FILE.md]`.
///
/// Exit status 0 only if every claim passes, [`EXIT_CLAIM_FAILED`] otherwise.
pub fn run(scenario_path: &Path, json: bool, report: Option<&Path>) -> Result<ExitCode, CliError> {
    let (scenario, _) = load_scenario(scenario_path)?;
    let d = design(&scenario)?;
    let c = certify(&d, &scenario.network, &CertifyOptions::default())?;
    let markdown = c.to_markdown();
    if let Some(path) = report {
        write_atomically(path, markdown.as_bytes())?;
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&c.to_json()).unwrap_or_default()
        );
    } else {
        for claim in &c.claims {
            println!("{:<14} {}", claim.verdict.as_str(), claim.name);
            println!("{:<14} {}", "", claim.evidence);
        }
        let failed = c
            .claims
            .iter()
            .filter(|x| x.verdict != Verdict::Pass)
            .count();
        println!(
            "\n{} of {} claims pass",
            c.claims.len() - failed,
            c.claims.len()
        );
    }
    Ok(if c.all_pass() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_CLAIM_FAILED)
    })
}
