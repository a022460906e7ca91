//! The scenario file format as serde sees it: every field optional or loosely typed, so
//! that the validator (not serde) decides what is wrong and can report every problem
//! with its field path at once.

use serde::Deserialize;
use std::collections::BTreeMap;

/// Top level of a scenario TOML file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub name: Option<String>,
    pub description: Option<String>,
    pub agents: Option<RawAgents>,
    pub path: Option<RawPath>,
    pub formation: Option<RawFormation>,
    pub network: Option<RawNetwork>,
    pub observer: Option<RawGain>,
    pub estimator: Option<RawGain>,
    pub control: Option<RawControl>,
    pub simulation: Option<RawSimulation>,
    pub certification: Option<RawCertification>,
    /// Named experiments (issue 5); kept as free-form tables for the simulator.
    pub experiments: Option<BTreeMap<String, toml::Value>>,
}

/// `[agents]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAgents {
    pub count: Option<i64>,
    pub dimension: Option<i64>,
    pub nominal: Option<OneOrMany<RawParameters>>,
    pub uncertainty: Option<OneOrMany<RawBox>>,
}

/// A value given once for every agent, or as an array with one entry per agent.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany<T> {
    /// The same value for every agent.
    One(T),
    /// One value per agent.
    Many(Vec<T>),
}

/// `{ g1, g2, g3 }`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParameters {
    pub g1: Option<f64>,
    pub g2: Option<f64>,
    pub g3: Option<f64>,
}

/// `{ g1 = [lo, hi], g2 = [lo, hi], g3 = [lo, hi] }`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBox {
    pub g1: Option<Vec<f64>>,
    pub g2: Option<Vec<f64>>,
    pub g3: Option<Vec<f64>>,
}

/// `[path]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPath {
    pub coefficients: Option<Vec<Vec<f64>>>,
}

/// `[formation]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFormation {
    pub offsets: Option<Vec<Vec<f64>>>,
}

/// `[network]`: either `subgraphs` + `dwell` (switching) or `edges` (static).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNetwork {
    pub dwell: Option<f64>,
    pub subgraphs: Option<Vec<RawSubgraph>>,
    pub edges: Option<Vec<RawEdge>>,
}

/// `[[network.subgraphs]]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSubgraph {
    pub edges: Option<Vec<RawEdge>>,
}

/// An edge: `{ from = j, to = i }` (i receives from j) or `{ between = [i, j] }`
/// (undirected agent–agent link); optional `weight` (default 1).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEdge {
    pub from: Option<i64>,
    pub to: Option<i64>,
    pub between: Option<Vec<i64>>,
    pub weight: Option<f64>,
}

/// `[observer]` / `[estimator]`: `{ mu = … }`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGain {
    pub mu: Option<f64>,
}

/// A requested pole: a real number or `{ re, im }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum RawPole {
    /// A real pole.
    Real(f64),
    /// A complex pole (its conjugate must be listed too).
    Complex {
        /// Real part.
        re: f64,
        /// Imaginary part.
        im: f64,
    },
}

/// `[control]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawControl {
    pub placement: Option<String>,
    pub poles: Option<Vec<RawPole>>,
    pub gain: Option<Vec<Vec<f64>>>,
    pub sample_time: Option<f64>,
    pub pole_tolerance: Option<f64>,
    pub limits: Option<RawLimits>,
}

/// `[control.limits]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    pub max_link_weight: Option<f64>,
    pub max_path_magnitude: Option<f64>,
    pub input_saturation: Option<f64>,
}

/// `[certification]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCertification {
    pub minimum_rate: Option<f64>,
}

/// `[simulation]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    pub horizon: Option<f64>,
    pub plant_steps_per_sample: Option<i64>,
    pub seed: Option<i64>,
    pub initial_positions: Option<Vec<Vec<f64>>>,
    pub initial_velocities: Option<Vec<Vec<f64>>>,
    pub controller_initial_range: Option<Vec<f64>>,
    pub true_uncertainty: Option<Vec<Vec<f64>>>,
    pub velocity_noise: Option<f64>,
    pub relative_position_noise: Option<f64>,
}
