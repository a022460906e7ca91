//! Named experiments: the `[experiments]` table of a scenario, interpreted.
//!
//! Each `[experiments.NAME]` table describes one run as changes to the scenario's own
//! `[simulation]` run. Keys (all optional):
//!
//! | key | type | meaning |
//! | --- | --- | --- |
//! | `description` | string | one line for tables and figure titles |
//! | `figures` | string | the paper's figures this run mirrors, e.g. `"Figures 4–7"` |
//! | `scenario` | string | run on another scenario file instead (path relative to this file; the caller loads it), e.g. the m = 2 comparative case |
//! | `law` | `"proposed"` (default), `"continuous"`, `"baseline"`, `"baseline-sampled"` | sampled-data scheme (reference controller), its continuous-time version, the comparison law (continuous time), or the comparison law sampled with zero-order hold |
//! | `network` | `"switching"` (default), `"union"` | the scenario's schedule, or the static union of its subgraphs |
//! | `dwell` | float > 0 | replaces the switching dwell Tc |
//! | `horizon`, `record_interval` | float > 0 | seconds |
//! | `seed` | integer ≥ 0 | seed of every random draw |
//! | `plant_steps_per_sample` | integer ≥ 1 | RK4 steps per controller sample |
//! | `velocity_noise`, `relative_position_noise` | float ≥ 0 | n_V, n_P |
//! | `kp`, `kv` | float > 0 | the comparison law's gains (baseline laws only) |
//!
//! Unknown keys, wrong types and out-of-range values are errors naming the field
//! (`experiments.standard.dwell`).

use crate::baseline::{Baseline, BaselineGains};
use crate::config::SimConfig;
use crate::continuous::simulate_continuous;
use crate::distributed::{reference_controllers, Distributed};
use crate::engine::{simulate, Run};
use crate::error::SimError;
use crate::schedule::Schedule;
use coreg_design::design::Design;
use coreg_design::scenario::{Network, Scenario};
use std::collections::BTreeMap;

/// Which control law an experiment runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// The proposed scheme, sampled-data, with [`crate::controller::ReferenceController`]s.
    Proposed,
    /// The proposed scheme in continuous time ([`crate::continuous`]).
    Continuous,
    /// The comparison law ([`crate::baseline`]), applied in continuous time.
    Baseline(BaselineGains),
    /// The comparison law sampled with zero-order hold.
    BaselineSampled(BaselineGains),
}

impl Law {
    /// Short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Proposed => "proposed",
            Law::Continuous => "continuous",
            Law::Baseline(_) => "baseline",
            Law::BaselineSampled(_) => "baseline-sampled",
        }
    }
}

/// Which network an experiment runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NetworkChoice {
    /// The scenario's own (switching) network.
    Scenario,
    /// The static union of the scenario's subgraphs.
    Union,
}

/// One named experiment (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Name (file-name safe: letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The paper's figures this run mirrors.
    pub figures: String,
    /// Another scenario file to run on (relative to the file that names it).
    pub scenario: Option<String>,
    /// The control law.
    pub law: Law,
    /// The network.
    pub network: NetworkChoice,
    /// Replacement dwell.
    pub dwell: Option<f64>,
    /// Replacement horizon.
    pub horizon: Option<f64>,
    /// Replacement record interval.
    pub record_interval: Option<f64>,
    /// Replacement seed.
    pub seed: Option<u64>,
    /// Replacement plant steps per sample.
    pub plant_steps_per_sample: Option<usize>,
    /// Replacement n_V.
    pub velocity_noise: Option<f64>,
    /// Replacement n_P.
    pub relative_position_noise: Option<f64>,
}

const KEYS: [&str; 14] = [
    "description",
    "figures",
    "scenario",
    "law",
    "network",
    "dwell",
    "horizon",
    "record_interval",
    "seed",
    "plant_steps_per_sample",
    "velocity_noise",
    "relative_position_noise",
    "kp",
    "kv",
];

struct Fields<'a> {
    name: &'a str,
    table: &'a toml::Table,
}

impl Fields<'_> {
    fn field(&self, key: &str) -> String {
        format!("experiments.{}.{key}", self.name)
    }

    fn string(&self, key: &str) -> Result<Option<String>, SimError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(SimError::config(
                self.field(key),
                format!("must be a string, got {}", v.type_str()),
            )),
        }
    }

    fn float(&self, key: &str, min: f64, strict: bool) -> Result<Option<f64>, SimError> {
        let x = match self.table.get(key) {
            None => return Ok(None),
            Some(toml::Value::Float(x)) => *x,
            Some(toml::Value::Integer(i)) => *i as f64,
            Some(v) => {
                return Err(SimError::config(
                    self.field(key),
                    format!("must be a number, got {}", v.type_str()),
                ))
            }
        };
        let ok = x.is_finite() && if strict { x > min } else { x >= min };
        if ok {
            Ok(Some(x))
        } else {
            let rel = if strict { ">" } else { "≥" };
            Err(SimError::config(
                self.field(key),
                format!("must be a finite number {rel} {min}, got {x}"),
            ))
        }
    }

    fn integer(&self, key: &str, min: i64) -> Result<Option<i64>, SimError> {
        match self.table.get(key) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) if *i >= min => Ok(Some(*i)),
            Some(toml::Value::Integer(i)) => Err(SimError::config(
                self.field(key),
                format!("must be at least {min}, got {i}"),
            )),
            Some(v) => Err(SimError::config(
                self.field(key),
                format!("must be an integer, got {}", v.type_str()),
            )),
        }
    }
}

impl Experiment {
    /// The plain run of a scenario's `[simulation]` section, named after the scenario.
    pub fn plain(scenario: &Scenario) -> Self {
        Self {
            name: scenario.name.clone(),
            description: scenario.description.clone(),
            figures: String::new(),
            scenario: None,
            law: Law::Proposed,
            network: NetworkChoice::Scenario,
            dwell: None,
            horizon: None,
            record_interval: None,
            seed: None,
            plant_steps_per_sample: None,
            velocity_noise: None,
            relative_position_noise: None,
        }
    }

    /// Parses one `[experiments.NAME]` table.
    ///
    /// # Errors
    /// [`SimError::Config`] naming the offending field.
    pub fn parse(name: &str, value: &toml::Value) -> Result<Self, SimError> {
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || name.starts_with('.')
        {
            return Err(SimError::config(
                format!("experiments.{name}"),
                "names must use only letters, digits, '-', '_' and '.' (they become file names)",
            ));
        }
        let table = value.as_table().ok_or_else(|| {
            SimError::config(
                format!("experiments.{name}"),
                format!("must be a table, got {}", value.type_str()),
            )
        })?;
        let f = Fields { name, table };
        if let Some(k) = table.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(SimError::config(
                f.field(k),
                format!("unknown key; known keys: {}", KEYS.join(", ")),
            ));
        }
        let gains = {
            let d = BaselineGains::default();
            BaselineGains {
                kp: f.float("kp", 0.0, true)?.unwrap_or(d.kp),
                kv: f.float("kv", 0.0, true)?.unwrap_or(d.kv),
            }
        };
        let law = match f.string("law")?.as_deref() {
            None | Some("proposed") => Law::Proposed,
            Some("continuous") => Law::Continuous,
            Some("baseline") => Law::Baseline(gains),
            Some("baseline-sampled") => Law::BaselineSampled(gains),
            Some(other) => {
                return Err(SimError::config(
                    f.field("law"),
                    format!(
                        "must be \"proposed\", \"continuous\", \"baseline\" or \"baseline-sampled\", got \"{other}\""
                    ),
                ))
            }
        };
        if !matches!(law, Law::Baseline(_) | Law::BaselineSampled(_))
            && (table.contains_key("kp") || table.contains_key("kv"))
        {
            return Err(SimError::config(
                f.field("kp"),
                "gains kp/kv only apply to law = \"baseline\"",
            ));
        }
        let network = match f.string("network")?.as_deref() {
            None | Some("switching") => NetworkChoice::Scenario,
            Some("union") => NetworkChoice::Union,
            Some(other) => {
                return Err(SimError::config(
                    f.field("network"),
                    format!("must be \"switching\" or \"union\", got \"{other}\""),
                ))
            }
        };
        Ok(Self {
            name: name.to_string(),
            description: f.string("description")?.unwrap_or_default(),
            figures: f.string("figures")?.unwrap_or_default(),
            scenario: f.string("scenario")?,
            law,
            network,
            dwell: f.float("dwell", 0.0, true)?,
            horizon: f.float("horizon", 0.0, true)?,
            record_interval: f.float("record_interval", 0.0, true)?,
            seed: f.integer("seed", 0)?.map(|s| s as u64),
            plant_steps_per_sample: f.integer("plant_steps_per_sample", 1)?.map(|s| s as usize),
            velocity_noise: f.float("velocity_noise", 0.0, false)?,
            relative_position_noise: f.float("relative_position_noise", 0.0, false)?,
        })
    }

    /// Parses every experiment of a scenario, in name order.
    ///
    /// # Errors
    /// [`SimError::Config`] naming the first offending field.
    pub fn parse_all(table: &BTreeMap<String, toml::Value>) -> Result<Vec<Self>, SimError> {
        table.iter().map(|(k, v)| Self::parse(k, v)).collect()
    }

    /// Whether this run drives the sampled-data controller of the scenario's design — the
    /// law `coreg certify` certifies (the comparison laws and the continuous-time law
    /// are not deployed and not certified).
    pub fn runs_deployed_law(&self) -> bool {
        matches!(self.law, Law::Proposed)
    }

    /// The network this run uses: `network` itself, its static union, or with the dwell
    /// replaced.
    ///
    /// # Errors
    /// [`SimError::Config`] for `dwell` on a static network.
    pub fn network_of(&self, network: &Network) -> Result<Network, SimError> {
        let mut out = match self.network {
            NetworkChoice::Union => Network::Static(network.union()),
            NetworkChoice::Scenario => network.clone(),
        };
        if let Some(d) = self.dwell {
            match &mut out {
                Network::Switching { dwell, .. } => *dwell = d,
                Network::Static(_) => {
                    return Err(SimError::config(
                        format!("experiments.{}.dwell", self.name),
                        "only applies to a switching network",
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The run's config: `scenario`'s `[simulation]` with this experiment's changes.
    ///
    /// # Errors
    /// [`SimError::MissingSimulation`], or [`SimError::Config`] if the result is invalid
    /// (e.g. `dwell` on a static network).
    pub fn configure(&self, scenario: &Scenario) -> Result<SimConfig, SimError> {
        let mut c = SimConfig::from_scenario(scenario)?;
        c.name = self.name.clone();
        c.network = self.network_of(&scenario.network)?;
        if let Some(x) = self.horizon {
            c.horizon = x;
        }
        if let Some(x) = self.record_interval {
            c.record_interval = x;
        }
        if let Some(x) = self.seed {
            c.seed = x;
        }
        if let Some(x) = self.plant_steps_per_sample {
            c.plant_steps_per_sample = x;
        }
        if let Some(x) = self.velocity_noise {
            c.velocity_noise = x;
        }
        if let Some(x) = self.relative_position_noise {
            c.relative_position_noise = x;
        }
        c.validate()?;
        Ok(c)
    }

    /// Runs the experiment on `scenario` (already the one named by `self.scenario`, if
    /// any) with its `design`.
    ///
    /// # Errors
    /// Whatever [`Experiment::configure`] or the simulation returns.
    pub fn run(
        &self,
        scenario: &Scenario,
        design: &Design,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Run, SimError> {
        let config = self.configure(scenario)?;
        match self.law {
            Law::Proposed => {
                let schedule = Schedule::new(&config.network, config.sample_time);
                let mut law =
                    Distributed::new(reference_controllers(design, &config)?, &config, &schedule)?;
                simulate(&config, &mut law, progress)
            }
            Law::Continuous => simulate_continuous(&config, design, progress),
            Law::Baseline(gains) => {
                let mut law = Baseline::new(
                    config.dimension,
                    config.true_parameters.clone(),
                    &config.offsets,
                    gains,
                )?;
                simulate(&config, &mut law, progress)
            }
            Law::BaselineSampled(gains) => {
                let mut law = Baseline::new(
                    config.dimension,
                    config.true_parameters.clone(),
                    &config.offsets,
                    gains,
                )?
                .sampled();
                simulate(&config, &mut law, progress)
            }
        }
    }
}
