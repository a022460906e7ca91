//! Shared set-up of the root package's benches: the paper scenario's design and the
//! config of its `standard` experiment (4 agents, 30 s, 1 kHz).

use coreg_design::design::{design, Design};
use coreg_sim::experiment::read_scenario;
use coreg_sim::SimConfig;

/// The design of `specs/paper.toml` and the config of its `[experiments.standard]` run.
pub fn paper_standard() -> (Design, SimConfig) {
    let (scenario, experiments) = read_scenario(include_str!("../../specs/paper.toml"))
        .expect("valid scenario");
    let design = design(&scenario).expect("design");
    let experiment = experiments
        .into_iter()
        .find(|e| e.name == "standard")
        .expect("paper.toml defines the standard experiment");
    let config = experiment.configure(&scenario).expect("valid config");
    (design, config)
}
