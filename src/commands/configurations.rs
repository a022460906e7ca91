//! The configurations a scenario file runs: its own, and each `[experiments.NAME]`
//! variant that drives the deployed sampled-data controller on another scenario file or
//! another network (union graph, other dwell). `certify --experiment` certifies each
//! distinct one; `simulate` certifies the one it is about to run and warns if it fails.

use super::{load_scenario, CliError, LoadedScenario};
use coreg_design::scenario::Scenario;
use coreg_sim::experiment::Experiment;
use std::path::{Path, PathBuf};

/// One configuration to certify: a scenario with the network an experiment runs on.
#[derive(Debug, Clone)]
pub struct Configuration {
    /// The scenario file it comes from.
    pub file: PathBuf,
    /// The experiments that run it (empty for the scenario's own configuration).
    pub experiments: Vec<String>,
    /// The scenario with the experiment's network.
    pub scenario: Scenario,
}

impl Configuration {
    /// A one-line label: the scenario name, the experiments and the network.
    pub fn label(&self) -> String {
        let who = if self.experiments.is_empty() {
            "the scenario itself".to_owned()
        } else {
            format!("experiment(s) {}", self.experiments.join(", "))
        };
        format!(
            "{} ({}): {}, h = {} s",
            self.scenario.name,
            who,
            super::network_text(&self.scenario.network),
            self.scenario.control.sample_time
        )
    }
}

/// The scenario file an experiment runs on.
pub fn experiment_file(scenario_path: &Path, e: &Experiment) -> PathBuf {
    match &e.scenario {
        None => scenario_path.to_owned(),
        Some(rel) => scenario_path.parent().unwrap_or(Path::new(".")).join(rel),
    }
}

/// The configuration an experiment runs, or `None` if it does not drive the deployed
/// controller (comparison laws, the continuous-time law).
///
/// # Errors
/// [`CliError`] if the experiment's scenario file cannot be read or its network change
/// does not apply.
pub fn configuration_of(
    scenario_path: &Path,
    scenario: &Scenario,
    e: &Experiment,
) -> Result<Option<Configuration>, CliError> {
    if !e.runs_deployed_law() {
        return Ok(None);
    }
    let file = experiment_file(scenario_path, e);
    let mut s = if file == scenario_path {
        scenario.clone()
    } else {
        load_scenario(&file)?.scenario
    };
    s.network = e.network_of(&s.network)?;
    Ok(Some(Configuration {
        file,
        experiments: vec![e.name.clone()],
        scenario: s,
    }))
}

/// Adds `c` to `list`, or its experiments to the configuration of `list` that is the
/// same (same file, same scenario after the experiment's changes).
pub fn add_distinct(list: &mut Vec<Configuration>, c: Configuration) {
    match list
        .iter_mut()
        .find(|o| o.file == c.file && o.scenario == c.scenario)
    {
        Some(o) => o.experiments.extend(c.experiments),
        None => list.push(c),
    }
}

/// The scenario's own configuration followed by every distinct configuration of the
/// selected experiments (`None`: none; `Some("all")`: all; else the one named), in
/// experiment-name order, experiments sharing a configuration merged.
///
/// # Errors
/// [`CliError::Usage`] for an unknown experiment name; errors of [`configuration_of`].
pub fn configurations(
    scenario_path: &Path,
    loaded: &LoadedScenario,
    selection: Option<&str>,
) -> Result<Vec<Configuration>, CliError> {
    let scenario = &loaded.scenario;
    let mut out = vec![Configuration {
        file: scenario_path.to_owned(),
        experiments: Vec::new(),
        scenario: scenario.clone(),
    }];
    let Some(selection) = selection else {
        return Ok(out);
    };
    let all = &loaded.experiments;
    let chosen: Vec<&Experiment> = all
        .iter()
        .filter(|e| selection == "all" || e.name == selection)
        .collect();
    if chosen.is_empty() && selection != "all" {
        let names: Vec<&str> = all.iter().map(|e| e.name.as_str()).collect();
        return Err(CliError::Usage(format!(
            "no experiment `{selection}` in {}; available: {}",
            scenario_path.display(),
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        )));
    }
    for e in chosen {
        if let Some(c) = configuration_of(scenario_path, scenario, e)? {
            add_distinct(&mut out, c);
        }
    }
    Ok(out)
}
