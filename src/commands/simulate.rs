//! `coreg simulate`: run a scenario's simulation or its named experiments, write one CSV
//! per run, the SVG figures and `summary.md` into the output directory, and print the
//! summary table.
//!
//! Every file is written atomically (temporary file + rename), so an error never leaves a
//! half-written file. The output directory keeps a manifest (`crate::output::OutputDir`)
//! of the files coreg wrote there: any other existing file of the same name, a scenario
//! file the run reads or a non-regular file is refused before any simulation runs, and
//! checked again (all of them) before anything is written. File names are the runs'
//! names through `crate::output::file_stem` (so a scenario named `../x` writes `_.._x.csv`
//! inside the directory); two runs whose file names would collide are refused. A progress bar is drawn on stderr for runs that take longer than a
//! second, only when stderr is a terminal.

use super::certify::certify_configuration;
use super::configurations::{add_distinct, configuration_of, Configuration};
use super::{load_scenario, CliError, LoadedScenario};
use crate::output::{file_stem, OutputDir};
use coreg_certify::synthesis::design;
use coreg_certify::{CertifyError, Verdict};
use coreg_design::design::Design;
use coreg_design::scenario::{Network, Scenario};
use coreg_sim::experiment::{Experiment, NetworkChoice};
use coreg_sim::output::{csv, figures, summary};
use coreg_sim::Run;
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Progress bar on stderr: silent unless stderr is a terminal and the run has taken
/// more than a second.
struct Progress {
    label: String,
    enabled: bool,
    started: Instant,
    drawn: bool,
}

impl Progress {
    fn new(label: &str) -> Self {
        Self {
            label: label.to_string(),
            enabled: std::io::stderr().is_terminal(),
            started: Instant::now(),
            drawn: false,
        }
    }

    fn update(&mut self, fraction: f64) {
        if !self.enabled || (!self.drawn && self.started.elapsed() < Duration::from_secs(1)) {
            return;
        }
        self.drawn = true;
        let width = 40;
        let filled = ((fraction.clamp(0.0, 1.0)) * width as f64) as usize;
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r{:<24} [{}{}] {:>3.0}%",
            self.label,
            "#".repeat(filled),
            ".".repeat(width - filled),
            fraction * 100.0
        );
        let _ = err.flush();
    }

    fn finish(&self) {
        if self.drawn {
            eprintln!();
        }
    }
}

fn network_name(e: &Experiment, scenario: &Scenario) -> String {
    match (e.network, &scenario.network) {
        (NetworkChoice::Union, _) | (_, Network::Static(_)) => "static union".into(),
        (NetworkChoice::Scenario, Network::Switching { dwell, .. }) => {
            format!("switching, Tc = {} s", e.dwell.unwrap_or(*dwell))
        }
    }
}

/// Certifies each distinct configuration the runs use (only runs of the deployed
/// sampled-data law) and prints one warning line on stderr per configuration that does
/// not pass, naming its runs and the claims that did not pass. Nothing is refused: a
/// simulation of an uncertified configuration is a legitimate experiment, but never a
/// silent one. Returns the certified rate (1/s) of each run whose configuration passes.
fn warn_uncertified(
    scenario_path: &Path,
    scenario: &Scenario,
    experiments: &[Experiment],
) -> Result<BTreeMap<String, f64>, CliError> {
    let mut rates = BTreeMap::new();
    let mut distinct: Vec<Configuration> = Vec::new();
    for e in experiments {
        if let Some(c) = configuration_of(scenario_path, scenario, e)? {
            add_distinct(&mut distinct, c);
        }
    }
    for c in &distinct {
        let cert = match certify_configuration(c, false) {
            Ok(cert) => cert,
            // Too large to certify is a warning here (the run itself has its own budget).
            Err(CliError::Certify(CertifyError::Budget(b))) => {
                eprintln!(
                    "warning: run `{}` uses a configuration too large to certify ({}): {b}",
                    c.experiments.join("`, `"),
                    c.label()
                );
                continue;
            }
            Err(e) => return Err(e),
        };
        let failed: Vec<String> = cert
            .claims
            .iter()
            .filter(|x| x.verdict != Verdict::Pass)
            .map(|x| format!("{} {}", x.verdict.as_str(), x.name))
            .collect();
        if !failed.is_empty() {
            eprintln!(
                "warning: run `{}` uses a configuration that is not certified ({}): {}",
                c.experiments.join("`, `"),
                c.label(),
                failed.join("; ")
            );
        } else if let Some((rate, _)) = cert.deployment.predicted_rate {
            for name in &c.experiments {
                rates.insert(name.clone(), rate);
            }
        }
    }
    Ok(rates)
}

/// Refuses two output files whose names are equal, ignoring case (as on case-insensitive
/// file systems).
fn refuse_collisions(out: &Path, names: &[String]) -> Result<(), CliError> {
    let mut seen: BTreeMap<String, &str> = BTreeMap::new();
    for name in names {
        if let Some(first) = seen.insert(name.to_ascii_lowercase(), name) {
            return Err(CliError::Refused {
                path: out.join(name),
                reason: format!(
                    "two outputs of this run would have the same file name ({first} and {name}, \
                     after making names file-name safe); rename a run"
                ),
            });
        }
    }
    Ok(())
}

/// Runs `coreg simulate <scenario> [--experiment NAME|all] --out DIR`.
///
/// Without `--experiment` the scenario's `[simulation]` section is run as is.
pub fn run(
    scenario_path: &Path,
    experiment: Option<&str>,
    out: &Path,
) -> Result<ExitCode, CliError> {
    let LoadedScenario {
        scenario,
        experiments: all,
        ..
    } = load_scenario(scenario_path)?;
    let experiments = match experiment {
        None => vec![Experiment::plain(&scenario)],
        Some(name) => {
            if name == "all" {
                if all.is_empty() {
                    return Err(CliError::Usage(format!(
                        "{} defines no [experiments]; run without --experiment",
                        scenario_path.display()
                    )));
                }
                all
            } else {
                let names: Vec<String> = all.iter().map(|e| e.name.clone()).collect();
                let found: Vec<Experiment> = all.into_iter().filter(|e| e.name == name).collect();
                if found.is_empty() {
                    return Err(CliError::Usage(format!(
                        "no experiment `{name}` in {}; available: {}",
                        scenario_path.display(),
                        if names.is_empty() {
                            "none".into()
                        } else {
                            names.join(", ")
                        }
                    )));
                }
                found
            }
        }
    };
    let base_dir = scenario_path.parent().unwrap_or(Path::new("."));
    let stems: Vec<String> = experiments.iter().map(|e| file_stem(&e.name)).collect();
    for (e, stem) in experiments.iter().zip(&stems) {
        if *stem != e.name {
            eprintln!(
                "note: run {:?} is written under the file name {stem}.csv (names become file \
                 names: only letters, digits, '-', '_' and '.' are kept)",
                e.name
            );
        }
    }
    let mut inputs = vec![scenario_path.to_owned()];
    inputs.extend(
        experiments
            .iter()
            .filter_map(|e| e.scenario.as_ref().map(|rel| base_dir.join(rel))),
    );
    let mut out_dir = OutputDir::open(out, inputs)?;
    // Fail fast, before the (long) certification and simulations, on the names known now.
    let mut known: Vec<String> = stems.iter().map(|s| format!("{s}.csv")).collect();
    known.push("summary.md".into());
    refuse_collisions(out, &known)?;
    for name in &known {
        out_dir.check(name)?;
    }
    let certified_rates = warn_uncertified(scenario_path, &scenario, &experiments)?;
    let mut cache: BTreeMap<PathBuf, (Scenario, Design)> = BTreeMap::new();
    let mut runs: Vec<(Experiment, String, Run, f64)> = Vec::new();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for (e, stem) in experiments.into_iter().zip(&stems) {
        let key = match &e.scenario {
            None => scenario_path.to_owned(),
            Some(rel) => base_dir.join(rel),
        };
        if !cache.contains_key(&key) {
            let s = if key == scenario_path {
                scenario.clone()
            } else {
                load_scenario(&key)?.scenario
            };
            let d = design(&s)?;
            cache.insert(key.clone(), (s, d));
        }
        let Some((s, d)) = cache.get(&key) else {
            continue;
        };
        let mut progress = Progress::new(&e.name);
        let result = e.run(s, d, &mut |f| progress.update(f));
        progress.finish();
        let run = result?;
        let label = if e.figures.is_empty() {
            e.name.clone()
        } else {
            format!("{} ({})", e.name, e.figures)
        };
        files.push((format!("{stem}.csv"), csv::to_csv(&run.trace).into_bytes()));
        let certified_rate = certified_rates.get(&e.name).copied();
        for (fig, svg) in figures::figures(&run, &label, &s.offsets, certified_rate) {
            files.push((format!("{stem}-{}.svg", file_stem(&fig)), svg.into_bytes()));
        }
        let network = network_name(&e, s);
        let period = e.network_of(&s.network)?.period();
        runs.push((e, network, run, period));
    }
    let entries: Vec<summary::Entry<'_>> = runs
        .iter()
        .map(|(e, network, run, period)| summary::Entry {
            name: &e.name,
            law: e.law.name(),
            network,
            figures: &e.figures,
            run,
            certified_rate: certified_rates.get(&e.name).copied(),
            period: *period,
        })
        .collect();
    let md = format!(
        "# Simulation summary: {}\n\n{}",
        scenario_path.display(),
        summary::markdown(&entries)
    );
    files.push(("summary.md".into(), md.into_bytes()));
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    refuse_collisions(out, &names)?;
    out_dir.write_all(&files)?;
    print!("{}", summary::plain(&entries));
    println!("wrote {} run(s) to {}", entries.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
