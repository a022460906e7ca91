//! The simulator's error type.

use coreg_design::design::DesignError;

/// Why a simulation could not be set up or run to the end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The scenario has no `[simulation]` section.
    #[error("scenario `{scenario}` has no [simulation] section: nothing to simulate")]
    MissingSimulation {
        /// Scenario name.
        scenario: String,
    },
    /// A setting is missing or out of range.
    #[error("{field}: {reason}")]
    Config {
        /// Dotted path of the offending field (e.g. `experiments.standard.law`).
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// The run would need more memory or work than the budget allows
    /// ([`crate::budget`]); checked before anything is allocated.
    #[error("{field}: {reason}")]
    Budget {
        /// The setting to change (e.g. `simulation.record_interval`).
        field: String,
        /// The figure, the limit and what to change.
        reason: String,
    },
    /// A controller refused a sample.
    #[error("agent {agent} rejected the sample at t = {time} s: {reason}")]
    Controller {
        /// Agent number (1-based).
        agent: usize,
        /// Simulated time of the sample, seconds.
        time: f64,
        /// The controller's reason.
        reason: String,
    },
    /// The closed loop produced a non-finite state.
    #[error("the simulation diverged at t = {time} s: {what} is not finite")]
    Diverged {
        /// Simulated time, seconds.
        time: f64,
        /// Which quantity.
        what: String,
    },
    /// The design an experiment needs could not be computed.
    #[error("design failed: {0}")]
    Design(#[from] DesignError),
}

impl SimError {
    /// A [`SimError::Config`] for `field`.
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        SimError::Config {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
