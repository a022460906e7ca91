//! `coreg certify`: design, then certify robustness over W and the network at the
//! scenario's sample time; print the verdict table (or JSON) and optionally write a
//! Markdown report. With `--experiment NAME|all` the configurations the scenario's
//! experiments run (another scenario file, the union graph, another dwell) are
//! certified too, one section each.
//!
//! The report's first line is an HTML comment carrying `GENERATED_MARKER`, by which a
//! later run recognizes the file as its own; any other existing file, a scenario file
//! the run reads or a non-regular file is refused (`crate::output`).

use super::configurations::{configurations, Configuration};
use super::{load_scenario, CliError, EXIT_CLAIM_FAILED};
use crate::output::{check_replaceable, first_line_marked, write_atomically, GENERATED_MARKER};
use coreg_certify::sdp::{SolverOptions, SolverTrace};
use coreg_certify::synthesis::design;
use coreg_certify::{certify, Certification, CertifyOptions};
use coreg_design::scenario::Scenario;
use std::path::Path;
use std::process::ExitCode;

/// The certification options a scenario asks for (its `[certification]` table); with
/// `solver_trace`, the SDP solvers' progress lines go to standard error.
pub fn options_for(scenario: &Scenario, solver_trace: bool) -> CertifyOptions {
    let defaults = CertifyOptions::default();
    CertifyOptions {
        minimum_rate: scenario.certification.minimum_rate,
        solver: SolverOptions {
            trace: solver_trace.then(|| SolverTrace::new(|line| eprintln!("{line}"))),
            ..defaults.solver.clone()
        },
        ..defaults
    }
}

/// Designs and certifies one configuration.
///
/// # Errors
/// [`CliError::Design`] or [`CliError::Certify`] when a numerical stage fails.
pub fn certify_configuration(
    c: &Configuration,
    solver_trace: bool,
) -> Result<Certification, CliError> {
    let d = design(&c.scenario)?;
    let mut cert = certify(
        &d,
        &c.scenario.network,
        &options_for(&c.scenario, solver_trace),
    )?;
    // The hash of the file the configuration comes from (an experiment's changes are
    // named in the configuration's label).
    if let Ok(bytes) = std::fs::read(&c.file) {
        cert.provenance.scenario_hash = Some(coreg_codegen::hash::fnv1a64(&bytes));
    }
    Ok(cert)
}

/// Runs `coreg certify <scenario> [--json] [--report FILE.md] [--experiment NAME|all]
/// [--solver-trace]`.
///
/// Exit status 0 only if every claim of every certified configuration passes,
/// [`EXIT_CLAIM_FAILED`] otherwise.
pub fn run(
    scenario_path: &Path,
    json: bool,
    report: Option<&Path>,
    experiment: Option<&str>,
    solver_trace: bool,
) -> Result<ExitCode, CliError> {
    let loaded = load_scenario(scenario_path)?;
    let configs = configurations(scenario_path, &loaded, experiment)?;
    let inputs: Vec<std::path::PathBuf> = configs.iter().map(|c| c.file.clone()).collect();
    if let Some(path) = report {
        check_replaceable(path, &inputs, "--report", first_line_marked)?;
    }
    let mut results = Vec::with_capacity(configs.len());
    for c in &configs {
        results.push(certify_configuration(c, solver_trace)?);
    }
    let sectioned = results.len() > 1;
    let mut markdown = format!(
        "<!-- {GENERATED_MARKER} certify {}: coreg replaces this file only while this line \
         stays first -->\n",
        env!("CARGO_PKG_VERSION")
    );
    for (c, r) in configs.iter().zip(&results) {
        if sectioned {
            markdown.push_str(&format!("<!-- configuration: {} -->\n", c.label()));
        }
        markdown.push_str(&r.to_markdown());
        markdown.push('\n');
    }
    if let Some(path) = report {
        check_replaceable(path, &inputs, "--report", first_line_marked)?;
        write_atomically(path, markdown.as_bytes())?;
    }
    if json {
        let value = if sectioned {
            serde_json::json!({
                "configurations": configs.iter().zip(&results).map(|(c, r)| serde_json::json!({
                    "label": c.label(),
                    "file": c.file.display().to_string(),
                    "experiments": c.experiments,
                    "certification": crate::json::certification_document(r),
                })).collect::<Vec<_>>()
            })
        } else {
            crate::json::certification_document(&results[0])
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
    } else {
        for (c, r) in configs.iter().zip(&results) {
            if sectioned {
                println!("== {} ==", c.label());
            }
            print!("{}", r.to_text());
            if sectioned {
                println!();
            }
        }
        if experiment.is_none() {
            // A note only: the scenario's own verdict stands even if an experiment's
            // configuration cannot be loaded (say, its scenario file is missing).
            match configurations(scenario_path, &loaded, Some("all")) {
                Ok(others) => {
                    let names: Vec<String> = others
                        .iter()
                        .skip(1)
                        .flat_map(|c| c.experiments.iter().cloned())
                        .collect();
                    if !names.is_empty() {
                        println!(
                            "\nnot certified by this run: the configuration(s) of experiment(s) {} \
                             (another network, dwell or scenario); certify them with --experiment all",
                            names.join(", ")
                        );
                    }
                }
                Err(e) => println!(
                    "\nnote: the experiments' configurations could not be listed ({e}); \
                     `--experiment all` would report it as an error"
                ),
            }
        }
    }
    Ok(if results.iter().all(Certification::all_pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_CLAIM_FAILED)
    })
}
