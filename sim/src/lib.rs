//! `coreg-sim`: closed-loop simulation of coreg controllers.
//!
//! - [`controller`]: the controller interface every implementation (generated crates,
//!   the reference implementations here) plugs into the simulator through, and the
//!   reference implementation of the sampled-data law on dynamic design matrices.

pub mod controller;
