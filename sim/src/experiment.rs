//! Named experiments: the `[experiments]` table of a scenario, interpreted.
//!
//! A scenario file has two readers: `coreg-design` reads the scenario proper
//! ([`Scenario::from_toml_str`], which leaves `[experiments]` alone) and this module its
//! experiments, with the same strict reader (`coreg_input`). [`read_scenario`] runs both
//! on one text and returns every problem of the file in one list.
//!
//! Each `[experiments.NAME]` table describes one run as changes to the scenario's own
//! `[simulation]` run. Its keys ([`KEYS`]) are documented for users in the README
//! ("Experiments"), which a test keeps in step with this parser. Unknown keys, wrong
//! types and out-of-range values are errors naming the field
//! (`experiments.standard.dwell`).

use crate::baseline::{Baseline, BaselineGains};
use crate::config::SimConfig;
use crate::continuous::simulate_continuous;
use crate::distributed::{reference_controllers, Distributed};
use crate::engine::{simulate, Run};
use crate::error::SimError;
use crate::schedule::Schedule;
use coreg_design::design::Design;
use coreg_design::scenario::limits::{
    MAX_DWELL, MAX_GAIN, MAX_HORIZON, MAX_NOISE, MAX_PLANT_STEPS_PER_SAMPLE, MIN_DWELL,
};
use coreg_design::scenario::{run_size, short, Network, Scenario, ScenarioError};
use coreg_input::{out_of_range, Problems};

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

/// Every key an `[experiments.NAME]` table may hold.
pub const KEYS: [&str; 14] = [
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

/// One `[experiments.NAME]` table being read, its problems collected in `p`.
struct Fields<'a> {
    name: &'a str,
    table: &'a toml::Table,
}

impl Fields<'_> {
    fn field(&self, key: &str) -> String {
        format!("experiments.{}.{key}", self.name)
    }

    fn string(&self, p: &mut Problems, key: &str) -> Option<String> {
        let v = self.table.get(key)?;
        p.string(&self.field(key), v).map(str::to_owned)
    }

    /// A number in `(0, hi]` (`positive`) or `[0, hi]`.
    fn number(&self, p: &mut Problems, key: &str, positive: bool, hi: f64) -> Option<f64> {
        let field = self.field(key);
        let x = p.number(&field, self.table.get(key)?)?;
        if positive {
            p.positive_up_to(&field, x, hi)
        } else {
            p.non_negative_up_to(&field, x, hi)
        }
    }

    fn integer(&self, p: &mut Problems, key: &str, lo: i64, hi: i64) -> Option<i64> {
        let field = self.field(key);
        let i = p.integer(&field, self.table.get(key)?)?;
        p.integer_within(&field, i, lo, hi)
    }
}

/// Reads a scenario file whole: the scenario (by [`Scenario::from_toml_str`]) and every
/// `[experiments.NAME]` table — names, keys, types, ranges, and what can be checked
/// against the scenario itself (a `dwell` on its static network, a `[simulation]` section
/// to change, the size of the run at its sample time) for the experiments that run on it.
/// Experiments naming another `scenario` file are checked against that file only when
/// they are configured ([`Experiment::configure`]). The experiments come in name order.
///
/// Every command that reads a scenario file calls this, so a bad experiment table is
/// refused before any work is done.
///
/// # Errors
/// [`ScenarioError::TooLarge`] and [`ScenarioError::Parse`] as
/// [`Scenario::from_toml_str`] gives them; otherwise [`ScenarioError::Invalid`] with
/// every problem of the file in one list under one limit: the scenario's first, then the
/// experiments' (field paths `experiments.NAME.key`).
pub fn read_scenario(text: &str) -> Result<(Scenario, Vec<Experiment>), ScenarioError> {
    let scenario = Scenario::from_toml_str(text);
    let mut p = match &scenario {
        Ok(_) => Problems::new(),
        Err(ScenarioError::Invalid { problems }) => Problems::resume(problems.clone()),
        Err(other) => return Err(other.clone()),
    };
    // The design crate has parsed this text, so it is TOML within the size limit.
    let root: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Parse {
            message: e.to_string(),
        })?;
    let mut experiments = Vec::new();
    if let Some(table) = root
        .get("experiments")
        .and_then(|v| p.table("experiments", v))
    {
        for (name, value) in table {
            if let Some(e) = Experiment::read(&mut p, name, value) {
                experiments.push(e);
            }
        }
    }
    match scenario {
        Ok(scenario) => {
            for e in experiments.iter().filter(|e| e.scenario.is_none()) {
                e.check_against(&mut p, &scenario);
            }
            if p.is_empty() {
                Ok((scenario, experiments))
            } else {
                Err(ScenarioError::Invalid {
                    problems: p.into_vec(),
                })
            }
        }
        Err(_) => Err(ScenarioError::Invalid {
            problems: p.into_vec(),
        }),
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

    /// Reads one experiment table, recording every problem in `p`; `None` if it has one.
    fn read(p: &mut Problems, name: &str, value: &toml::Value) -> Option<Self> {
        let here = format!("experiments.{name}");
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            || name.starts_with('.')
        {
            p.push(
                here.as_str(),
                "names must use only letters, digits, '-', '_' and '.' (they become file names)",
            );
            return None;
        }
        let table = p.table(&here, value)?;
        let before = p.len();
        let f = Fields { name, table };
        p.known_keys(&here, table, &KEYS);
        let default = BaselineGains::default();
        let kp = f.number(p, "kp", true, MAX_GAIN);
        let kv = f.number(p, "kv", true, MAX_GAIN);
        let gains = BaselineGains {
            kp: kp.unwrap_or(default.kp),
            kv: kv.unwrap_or(default.kv),
        };
        let law = match f.string(p, "law").as_deref() {
            None => (!table.contains_key("law")).then_some(Law::Proposed),
            Some("proposed") => Some(Law::Proposed),
            Some("continuous") => Some(Law::Continuous),
            Some("baseline") => Some(Law::Baseline(gains)),
            Some("baseline-sampled") => Some(Law::BaselineSampled(gains)),
            Some(other) => {
                p.push(
                    f.field("law"),
                    format!(
                        "must be \"proposed\", \"continuous\", \"baseline\" or \"baseline-sampled\", got {other:?}"
                    ),
                );
                None
            }
        };
        if let Some(law) = law {
            if !matches!(law, Law::Baseline(_) | Law::BaselineSampled(_)) {
                for key in ["kp", "kv"] {
                    if table.contains_key(key) {
                        p.push(
                            f.field(key),
                            "gains kp/kv only apply to law = \"baseline\" or \"baseline-sampled\"",
                        );
                    }
                }
            }
        }
        let network = match f.string(p, "network").as_deref() {
            None => (!table.contains_key("network")).then_some(NetworkChoice::Scenario),
            Some("switching") => Some(NetworkChoice::Scenario),
            Some("union") => Some(NetworkChoice::Union),
            Some(other) => {
                p.push(
                    f.field("network"),
                    format!("must be \"switching\" or \"union\", got {other:?}"),
                );
                None
            }
        };
        let scenario = f.string(p, "scenario");
        if scenario.as_deref().is_some_and(|s| s.trim().is_empty()) {
            p.push(f.field("scenario"), "must name a scenario file, got \"\"");
        }
        let dwell = f.number(p, "dwell", true, MAX_DWELL);
        if let Some(d) = dwell.filter(|&d| d < MIN_DWELL) {
            p.push(
                f.field("dwell"),
                out_of_range(
                    d,
                    &format!("[{}, {}] s", short(MIN_DWELL), short(MAX_DWELL)),
                ),
            );
        }
        // Every field is read (and its problems recorded) before any is required.
        let description = f.string(p, "description").unwrap_or_default();
        let figures = f.string(p, "figures").unwrap_or_default();
        let horizon = f.number(p, "horizon", true, MAX_HORIZON);
        let record_interval = f.number(p, "record_interval", true, MAX_HORIZON);
        let seed = f.integer(p, "seed", 0, i64::MAX).map(|s| s as u64);
        let plant_steps_per_sample = f
            .integer(p, "plant_steps_per_sample", 1, MAX_PLANT_STEPS_PER_SAMPLE)
            .map(|s| s as usize);
        let velocity_noise = f.number(p, "velocity_noise", false, MAX_NOISE);
        let relative_position_noise = f.number(p, "relative_position_noise", false, MAX_NOISE);
        let experiment = Self {
            name: name.to_string(),
            description,
            figures,
            scenario,
            law: law?,
            network: network?,
            dwell,
            horizon,
            record_interval,
            seed,
            plant_steps_per_sample,
            velocity_noise,
            relative_position_noise,
        };
        let failed = p.len() > before;
        (!failed).then_some(experiment)
    }

    /// The checks of this experiment against the scenario it runs on: `dwell` needs a
    /// switching network, the run must have a `[simulation]` section and fit the size
    /// limits at the scenario's sample time.
    fn check_against(&self, p: &mut Problems, scenario: &Scenario) {
        let here = format!("experiments.{}", self.name);
        if self.dwell.is_some()
            && (self.network == NetworkChoice::Union
                || matches!(scenario.network, Network::Static(_)))
        {
            p.push(
                format!("{here}.dwell"),
                "only applies to a switching network (this run's network is static)",
            );
        }
        let Some(sim) = &scenario.simulation else {
            p.push(
                here,
                format!(
                    "runs scenario `{}`, which has no [simulation] section",
                    scenario.name
                ),
            );
            return;
        };
        let horizon = self.horizon.unwrap_or(sim.horizon);
        let steps = self
            .plant_steps_per_sample
            .unwrap_or(sim.plant_steps_per_sample);
        run_size(p, &here, horizon, scenario.control.sample_time, steps);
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

#[cfg(test)]
mod tests {
    //! The `[experiments.*]` tables are read as strictly as the rest of the scenario.

    use super::*;
    use coreg_design::scenario::Problem;

    const PAPER: &str = include_str!("../../specs/paper.toml");

    /// The paper scenario with `extra` appended (new `[experiments.*]` tables).
    fn problems_with(extra: &str) -> Vec<Problem> {
        match read_scenario(&format!("{PAPER}\n{extra}\n")) {
            Err(ScenarioError::Invalid { problems }) => problems,
            other => panic!("expected experiment problems, got {other:?}"),
        }
    }

    fn assert_problem(problems: &[Problem], field: &str, reason_part: &str) {
        assert!(
            problems
                .iter()
                .any(|p| p.field == field && p.reason.contains(reason_part)),
            "expected `{field}: …{reason_part}…` among {problems:#?}"
        );
    }

    #[test]
    fn the_paper_experiments_validate() {
        let (scenario, all) = read_scenario(PAPER).unwrap();
        assert_eq!(scenario, Scenario::from_toml_str(PAPER).unwrap());
        let names: Vec<&str> = all.iter().map(|e| e.name.as_str()).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        assert_eq!(names, sorted, "experiments come in name order");
        assert_eq!(names.len(), 10);
        assert!(names.contains(&"standard"), "{names:?}");
    }

    /// The README's experiments table names every key this parser reads, and no other.
    #[test]
    fn the_readme_documents_exactly_the_keys_read() {
        let readme = include_str!("../../README.md");
        let start = readme
            .find("### Experiments")
            .expect("README has an Experiments section");
        let section = &readme[start..];
        let end = section[4..].find("\n#").map_or(section.len(), |e| e + 4);
        let documented: Vec<&str> = section[..end]
            .lines()
            .filter(|l| l.starts_with("| `"))
            .flat_map(|l| l.split('|').nth(1).unwrap_or("").split(','))
            .map(|k| k.trim().trim_matches('`'))
            .collect();
        let mut want = KEYS.to_vec();
        let mut got = documented.clone();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(
            got, want,
            "README experiments table vs sim::experiment::KEYS"
        );
    }

    #[test]
    fn unknown_keys_are_named_with_the_known_ones() {
        let ps = problems_with("[experiments.typo]\ndwel = 0.2\n");
        assert_problem(
            &ps,
            "experiments.typo.dwel",
            "unknown key (expected one of description, figures, scenario, law",
        );
    }

    #[test]
    fn wrong_types_name_the_field_and_what_was_expected() {
        let ps = problems_with(
            "[experiments.types]\ndwell = \"fast\"\nseed = 1.5\nlaw = 3\nfigures = [1]\n",
        );
        assert_problem(
            &ps,
            "experiments.types.dwell",
            "expected a number, found the string \"fast\"",
        );
        assert_problem(
            &ps,
            "experiments.types.seed",
            "expected an integer, found the number 1.5",
        );
        assert_problem(
            &ps,
            "experiments.types.law",
            "expected a string, found the integer 3",
        );
        assert_problem(
            &ps,
            "experiments.types.figures",
            "expected a string, found the array [1]",
        );
    }

    #[test]
    fn out_of_range_values_report_the_supported_range() {
        let ps = problems_with(
            "[experiments.ranges]\nhorizon = 1e9\nplant_steps_per_sample = 100000\nseed = -1\n\
             dwell = 1e300\nvelocity_noise = -1.0\n",
        );
        assert_problem(
            &ps,
            "experiments.ranges.horizon",
            "got 1e9, supported range (0, 1e5]",
        );
        assert_problem(
            &ps,
            "experiments.ranges.plant_steps_per_sample",
            "got 100000, supported range 1..=1000",
        );
        assert_problem(
            &ps,
            "experiments.ranges.seed",
            "got -1, supported range 0..=",
        );
        assert_problem(
            &ps,
            "experiments.ranges.dwell",
            "got 1e300, supported range (0, 1e4]",
        );
        assert_problem(
            &ps,
            "experiments.ranges.velocity_noise",
            "must be ≥ 0, got -1",
        );
        // A run too large at the scenario's sample time (1 ms): 1e8 samples × 1000 steps.
        let ps =
            problems_with("[experiments.long]\nhorizon = 1e5\nplant_steps_per_sample = 1000\n");
        assert_problem(
            &ps,
            "experiments.long.plant_steps_per_sample",
            "makes 1e11 plant steps (1e8 samples × 1000), at most 1e9 are supported",
        );
    }

    #[test]
    fn every_problem_of_every_experiment_is_reported_at_once() {
        let ps = problems_with(
            "[experiments.a]\nlaw = \"fastest\"\nkp = 2.0\n[experiments.b]\nnetwork = \"mesh\"\n\
             [experiments.c]\nnetwork = \"union\"\ndwell = 0.2\n",
        );
        assert_problem(
            &ps,
            "experiments.a.law",
            "must be \"proposed\", \"continuous\"",
        );
        assert_problem(
            &ps,
            "experiments.b.network",
            "must be \"switching\" or \"union\", got \"mesh\"",
        );
        assert_problem(
            &ps,
            "experiments.c.dwell",
            "only applies to a switching network",
        );
        let ps = problems_with("[experiments.gains]\nkp = 2.0\nkv = 0.0\n");
        assert_problem(
            &ps,
            "experiments.gains.kp",
            "only apply to law = \"baseline\"",
        );
        assert_problem(&ps, "experiments.gains.kv", "must be positive, got 0");
    }

    /// The scenario's problems and the experiments' come in one list, the scenario's
    /// first; an experiment table's checks against the scenario need a valid scenario.
    #[test]
    fn one_list_holds_the_scenario_and_the_experiment_problems() {
        let text = PAPER.replacen("mu = 10.0", "mu = -10.0", 1)
            + "\n[experiments.x]\ndwell = -1.0\nhorizon = \"long\"\n";
        let ps = match read_scenario(&text) {
            Err(ScenarioError::Invalid { problems }) => problems,
            other => panic!("{other:?}"),
        };
        let fields: Vec<&str> = ps.iter().map(|p| p.field.as_str()).collect();
        assert_eq!(
            fields,
            [
                "observer.mu",
                "experiments.x.dwell",
                "experiments.x.horizon"
            ],
            "{ps:#?}"
        );
        assert_eq!(ps[1].reason, "must be positive, got -1");
        // `experiments` itself must be a table, and so must each experiment.
        let ps = match read_scenario(&PAPER.replace("[experiments.", "[experiments_gone.")) {
            Err(ScenarioError::Invalid { problems }) => problems,
            other => panic!("{other:?}"),
        };
        assert!(
            ps.iter().all(|p| p.reason.starts_with("unknown key")),
            "{ps:#?}"
        );
        let cut = PAPER.find("[experiments.").unwrap();
        let ps = match read_scenario(&format!("experiments = 3\n{}", &PAPER[..cut])) {
            Err(ScenarioError::Invalid { problems }) => problems,
            other => panic!("{other:?}"),
        };
        assert_eq!(ps.len(), 1, "{ps:#?}");
        assert_eq!(
            ps[0].to_string(),
            "experiments: expected a table, found the integer 3"
        );
        let ps = problems_with("[experiments]\nloose = 3\n");
        assert_eq!(ps.len(), 1, "{ps:#?}");
        assert_eq!(
            ps[0].to_string(),
            "experiments.loose: expected a table, found the integer 3"
        );
    }

    /// A text that is not a scenario is refused as the design crate refuses it.
    #[test]
    fn parse_errors_are_the_scenario_reader_s() {
        for text in ["x = ", "name = 1\n[[["] {
            assert_eq!(
                read_scenario(text).unwrap_err(),
                Scenario::from_toml_str(text).unwrap_err()
            );
        }
    }
}
