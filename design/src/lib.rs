//! `coreg-design`: every numerical step of the coreg design pipeline.
//!
//! This crate implements the design stage of the distributed robust path-tracking scheme
//! of Gao, Li, Cai & Gu, "Distributed Path Tracking for Autonomous Underwater Vehicles
//! Based on Pseudo Position Feedback", J. Mar. Sci. Eng. 2022, 10, 1477. Equation numbers
//! in the docs are the paper's; `docs/model.md` restates the mathematics (§M1–§M11).
//!
//! Module map (data flows top to bottom):
//! - [`scenario`]: the TOML scenario file, parsed and validated (every problem reported
//!   with its field path, by `coreg-input`'s strict reader); its `[experiments]` tables
//!   are the simulator's and are not read here;
//! - [`exosystem`]: the virtual leader ξ, π, Ξ, Π and its initial state (eqs. 5–7);
//! - [`care`]: a general continuous-time algebraic Riccati solver (used for χ, eq. 10);
//! - [`internal_model`]: G1, G2, 𝒢1, 𝒢2 and the augmented nominal plant (eqs. 24–26);
//! - [`place`]: pole placement, per-axis single-input and robust MIMO (KNV);
//! - [`lqr`]: the linear-quadratic regulator of the augmented plant (on [`care`]);
//! - [`gain_synthesis`]: the interface through which an LMI synthesizer (in
//!   `coreg-certify`, the crate that solves SDPs) supplies a robust gain;
//! - [`design`]: the pipeline scenario → [`Design`], the result every later stage
//!   (certification in `coreg-certify`, codegen, simulation) consumes;
//! - [`discrete`]: the sampled-data law's constants ([`discrete::ControllerTables`]), the
//!   single definition the generated code and the reference controller implement;
//! - [`rounding`]: how much a control law loses in a shorter floating-point type (the
//!   figure behind refusing `f32` for an ill-conditioned gain);
//! - [`linalg`]: small dense helpers (Kronecker products, eigenvalues, `expm`);
//! - [`rng`]: the workspace's one seeded random stream.
//!
//! The entry points are re-exported at the root: [`Scenario`], [`design()`], [`Design`].
//!
//! Invariant: this crate does no file I/O. It parses scenario *text*, and returns data;
//! reading and writing files is the CLI's job.

pub mod care;
pub mod design;
pub mod discrete;
pub mod exosystem;
pub mod gain_synthesis;
pub mod internal_model;
pub mod linalg;
pub mod lqr;
pub mod place;
pub mod rng;
pub mod rounding;
pub mod scenario;

pub use design::{design, design_with, AgentDesign, Design, DesignError};
pub use scenario::{Scenario, ScenarioError};
