//! `coreg-sim`: closed-loop simulation of coreg controllers.
//!
//! Module map:
//! - [`controller`]: the controller interface every implementation (generated crates,
//!   the reference implementations here) plugs into the simulator through, and the
//!   reference implementation of the sampled-data law on dynamic design matrices;
//! - [`config`]: the validated settings of one run ([`config::SimConfig`]);
//! - [`engine`]: the sampled-data loop ([`engine::simulate`]) driving a [`law::SampledLaw`];
//! - [`distributed`]: the proposed scheme's sensors (noise model) and network around
//!   per-agent [`controller::AgentController`]s; [`baseline`]: the comparison law;
//! - [`continuous`]: the continuous-time reference (compensator ODEs with the plant);
//! - [`plant`], [`path`], [`schedule`]: true agents (RK4), leader path, switching;
//! - [`trace`], [`metrics`]: recorded time series and convergence metrics;
//! - [`experiment`]: named experiments of a scenario's `[experiments]` table;
//! - [`output`]: CSV, SVG figures and the Markdown summary (text only; writing files is
//!   the caller's job);
//! - [`rng`]: the seeded PRNG behind every random draw;
//! - [`budget`]: the memory and work a run needs, checked before it starts.

// The per-axis loops index several arrays with the same axis index, as the equations
// they implement do; iterator chains over zipped slices would hide that.
#![allow(clippy::needless_range_loop)]

pub mod baseline;
pub mod budget;
pub mod config;
pub mod continuous;
pub mod controller;
mod dense;
pub mod distributed;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod law;
pub mod metrics;
pub mod output;
pub mod path;
pub mod plant;
pub mod rng;
pub mod schedule;
pub mod trace;

pub use config::SimConfig;
pub use engine::{simulate, Run};
pub use error::SimError;
