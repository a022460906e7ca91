//! What the simulation engine drives each sample: a [`SampledLaw`] computes every
//! agent's held input from what it is allowed to see.
//!
//! The engine hands a law the *true* state of the swarm and the active subgraph in a
//! [`SampleContext`]; the law decides what its agents measure. The proposed scheme
//! ([`crate::distributed::Distributed`]) passes on only relative positions, own
//! velocities and messages of the current subgraph (with optional noise); the
//! comparison law ([`crate::baseline::Baseline`]) uses absolute positions and velocities,
//! as the paper assumes for it.

use crate::error::SimError;
use crate::schedule::CompiledGraph;

/// The state of the world at sample instant `t_k`, as the engine knows it.
#[derive(Debug, Clone, Copy)]
pub struct SampleContext<'a> {
    /// Sample index k.
    pub sample: usize,
    /// `t_k = k h`, seconds.
    pub time: f64,
    /// Controller sample time h.
    pub sample_time: f64,
    /// Index of the active subgraph.
    pub graph_index: usize,
    /// The active subgraph.
    pub graph: &'a CompiledGraph,
    /// True positions, agent-major (N·n).
    pub positions: &'a [f64],
    /// True velocities, agent-major (N·n).
    pub velocities: &'a [f64],
    /// `r_0(t_k)`.
    pub path: &'a [f64],
    /// `r_0'(t_k)`.
    pub path_velocity: &'a [f64],
    /// `r_0''(t_k)`.
    pub path_acceleration: &'a [f64],
}

/// A sampled-data control law for the whole swarm.
pub trait SampledLaw {
    /// Whether the law has path estimates `r_i` and pseudo positions `ζ_i` to record.
    fn has_estimates(&self) -> bool;

    /// Writes the current `r_i` and `ζ_i` of every agent (agent-major, N·n each); only
    /// called when [`SampledLaw::has_estimates`] is true.
    fn estimates_into(&self, path_estimates: &mut [f64], pseudo_positions: &mut [f64]);

    /// One sample: writes every agent's input (agent-major, N·n), held until the next
    /// sample, and advances the law's internal state by one sample time.
    ///
    /// # Errors
    /// [`SimError::Controller`] if an agent's controller rejects the sample.
    fn sample(&mut self, ctx: &SampleContext<'_>, controls: &mut [f64]) -> Result<(), SimError>;

    /// Whether the law is a memoryless state feedback to be applied in continuous time:
    /// the engine then calls [`SampledLaw::sample`] at every RK4 stage (with the stage's
    /// state and time; the graph stays the sample's) instead of holding the input over
    /// the sample. Default: `false` (sampled-data, zero-order hold).
    fn continuous_feedback(&self) -> bool {
        false
    }
}
