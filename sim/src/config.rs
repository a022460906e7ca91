//! Everything one simulation run needs, in one validated value ([`SimConfig`]).
//!
//! A config is built from a scenario's `[simulation]` section
//! ([`SimConfig::from_scenario`]) and then possibly modified (by an experiment, or a
//! test drawing random true parameters). [`SimConfig::validate`] checks every field
//! before a run and names the offending one in its error.

use crate::error::SimError;
use coreg_design::internal_model::AgentParameters;
use coreg_design::scenario::limits::{
    MAX_DWELL, MAX_HORIZON, MAX_NOISE, MAX_PLANT_STEPS, MAX_PLANT_STEPS_PER_SAMPLE, MAX_SAMPLES,
    MAX_STATE_MAGNITUDE, MIN_DWELL, MIN_SAMPLE_TIME,
};
use coreg_design::scenario::{short, Network, Scenario};

/// Default interval between recorded rows, seconds.
pub const DEFAULT_RECORD_INTERVAL: f64 = 0.01;

/// The settings of one run (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Name of the run (used in file names and tables).
    pub name: String,
    /// Position dimension n.
    pub dimension: usize,
    /// Controller sample time h, seconds.
    pub sample_time: f64,
    /// RK4 plant steps per controller sample (≥ 1).
    pub plant_steps_per_sample: usize,
    /// Simulated time, seconds (rounded to a whole number of samples).
    pub horizon: f64,
    /// Interval between recorded rows, seconds (rounded to a whole number of samples).
    pub record_interval: f64,
    /// Seed of every random draw.
    pub seed: u64,
    /// Path coefficients `a_0..a_m` (each of length n).
    pub path: Vec<Vec<f64>>,
    /// Formation offsets `r_fi`, N vectors of length n.
    pub offsets: Vec<Vec<f64>>,
    /// True parameters `γ° + Δγ` of each simulated agent.
    pub true_parameters: Vec<AgentParameters>,
    /// `p_i(0)`.
    pub initial_positions: Vec<Vec<f64>>,
    /// `v_i(0)`.
    pub initial_velocities: Vec<Vec<f64>>,
    /// Controller states η_i(0), ζ_i(0), z_i(0) drawn uniformly from `[lo, hi]`.
    pub controller_initial_range: (f64, f64),
    /// Velocity noise amplitude n_V ≥ 0.
    pub velocity_noise: f64,
    /// Relative-position noise amplitude n_P ≥ 0.
    pub relative_position_noise: f64,
    /// The communication network.
    pub network: Network,
}

impl SimConfig {
    /// The run described by `scenario`'s `[simulation]` section, on its own network and
    /// sample time; the true parameters are `γ°_i + Δγ_i`.
    ///
    /// # Errors
    /// [`SimError::MissingSimulation`] if the scenario has no `[simulation]` section.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, SimError> {
        let sim = scenario
            .simulation
            .as_ref()
            .ok_or_else(|| SimError::MissingSimulation {
                scenario: scenario.name.clone(),
            })?;
        Ok(Self {
            name: scenario.name.clone(),
            dimension: scenario.dimension,
            sample_time: scenario.control.sample_time,
            plant_steps_per_sample: sim.plant_steps_per_sample,
            horizon: sim.horizon,
            record_interval: DEFAULT_RECORD_INTERVAL.max(scenario.control.sample_time),
            seed: sim.seed,
            path: scenario.path.clone(),
            offsets: scenario.offsets.clone(),
            true_parameters: scenario
                .agents
                .iter()
                .zip(&sim.true_uncertainty)
                .map(|(a, w)| a.nominal.perturbed(*w))
                .collect(),
            initial_positions: sim.initial_positions.clone(),
            initial_velocities: sim.initial_velocities.clone(),
            controller_initial_range: sim.controller_initial_range,
            velocity_noise: sim.velocity_noise,
            relative_position_noise: sim.relative_position_noise,
            network: scenario.network.clone(),
        })
    }

    /// Number of agents N.
    pub fn agents(&self) -> usize {
        self.true_parameters.len()
    }

    /// Path order m.
    pub fn order(&self) -> usize {
        self.path.len().saturating_sub(1)
    }

    /// Number of controller samples in the horizon.
    pub fn samples(&self) -> usize {
        (self.horizon / self.sample_time - 1e-9).ceil().max(1.0) as usize
    }

    /// Samples between recorded rows (≥ 1).
    pub fn record_every(&self) -> usize {
        (self.record_interval / self.sample_time).round().max(1.0) as usize
    }

    /// Checks every field against the supported ranges of
    /// [`coreg_design::scenario::limits`] (the scenario validator checked the scenario's
    /// own values already; this guards configs changed by experiments or tests).
    ///
    /// # Errors
    /// [`SimError::Config`] naming the first offending field (`simulation.horizon`, …).
    pub fn validate(&self) -> Result<(), SimError> {
        let within = |field: &str, x: f64, lo: f64, hi: f64, open: bool| {
            let above = if open { x > lo } else { x >= lo };
            if x.is_finite() && above && x <= hi {
                Ok(())
            } else {
                let bracket = if open { "(" } else { "[" };
                Err(SimError::config(
                    field,
                    format!(
                        "is out of range: got {}, supported range {bracket}{}, {}]",
                        short(x),
                        short(lo),
                        short(hi)
                    ),
                ))
            }
        };
        within(
            "control.sample_time",
            self.sample_time,
            MIN_SAMPLE_TIME,
            f64::MAX,
            false,
        )?;
        within("simulation.horizon", self.horizon, 0.0, MAX_HORIZON, true)?;
        within(
            "simulation.record_interval",
            self.record_interval,
            0.0,
            MAX_HORIZON,
            true,
        )?;
        within(
            "simulation.velocity_noise",
            self.velocity_noise,
            0.0,
            MAX_NOISE,
            false,
        )?;
        within(
            "simulation.relative_position_noise",
            self.relative_position_noise,
            0.0,
            MAX_NOISE,
            false,
        )?;
        let steps = self.plant_steps_per_sample;
        if !(1..=MAX_PLANT_STEPS_PER_SAMPLE as usize).contains(&steps) {
            return Err(SimError::config(
                "simulation.plant_steps_per_sample",
                format!(
                    "is out of range: got {steps}, supported range 1..={MAX_PLANT_STEPS_PER_SAMPLE}"
                ),
            ));
        }
        let samples = (self.horizon / self.sample_time).ceil();
        if samples > MAX_SAMPLES {
            return Err(SimError::config(
                "simulation.horizon",
                format!(
                    "needs {} samples of h = {} s, at most {} are supported",
                    short(samples),
                    short(self.sample_time),
                    short(MAX_SAMPLES)
                ),
            ));
        }
        if samples * steps as f64 > MAX_PLANT_STEPS {
            return Err(SimError::config(
                "simulation.plant_steps_per_sample",
                format!(
                    "makes {} plant steps, at most {} are supported",
                    short(samples * steps as f64),
                    short(MAX_PLANT_STEPS)
                ),
            ));
        }
        let (n, agents) = (self.dimension, self.agents());
        if n == 0 || agents == 0 {
            return Err(SimError::config(
                "agents",
                "needs n ≥ 1 and at least one agent",
            ));
        }
        if self.path.is_empty() {
            return Err(SimError::config(
                "path.coefficients",
                "must list at least a_0",
            ));
        }
        let vectors = |field: &str, rows: &[Vec<f64>], count: usize| {
            if rows.len() != count {
                return Err(SimError::config(
                    field,
                    format!("must list {count} vectors, got {}", rows.len()),
                ));
            }
            for (i, r) in rows.iter().enumerate() {
                if r.len() != n {
                    return Err(SimError::config(
                        format!("{field}[{i}]"),
                        format!("must have n = {n} entries, got {}", r.len()),
                    ));
                }
                if let Some(j) = r
                    .iter()
                    .position(|x| !(x.is_finite() && x.abs() <= MAX_STATE_MAGNITUDE))
                {
                    return Err(SimError::config(
                        format!("{field}[{i}][{j}]"),
                        format!(
                            "must be finite with magnitude ≤ {}, got {}",
                            short(MAX_STATE_MAGNITUDE),
                            short(r[j])
                        ),
                    ));
                }
            }
            Ok(())
        };
        vectors("path.coefficients", &self.path, self.path.len())?;
        vectors("formation.offsets", &self.offsets, agents)?;
        vectors(
            "simulation.initial_positions",
            &self.initial_positions,
            agents,
        )?;
        vectors(
            "simulation.initial_velocities",
            &self.initial_velocities,
            agents,
        )?;
        for (i, g) in self.true_parameters.iter().enumerate() {
            if !(g.g1.is_finite() && g.g2.is_finite() && g.g3.is_finite()) {
                return Err(SimError::config(
                    format!("simulation.true_uncertainty[{i}]"),
                    "must be finite",
                ));
            }
        }
        let (lo, hi) = self.controller_initial_range;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(SimError::config(
                "simulation.controller_initial_range",
                format!(
                    "must be a finite interval [lo, hi], got [{}, {}]",
                    short(lo),
                    short(hi)
                ),
            ));
        }
        if self.network.subgraphs().iter().any(|g| g.agents != agents) {
            return Err(SimError::config(
                "network",
                format!("must be a network over {agents} agents"),
            ));
        }
        if let Network::Switching { subgraphs, dwell } = &self.network {
            within("network.dwell", *dwell, MIN_DWELL, MAX_DWELL, false)?;
            if subgraphs.is_empty() {
                return Err(SimError::config(
                    "network.subgraphs",
                    "must list at least one subgraph",
                ));
            }
        }
        Ok(())
    }
}
