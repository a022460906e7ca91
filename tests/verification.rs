//! The root package's integration tests, in one binary (one module per stage):
//!
//! - [`codegen`]: the generated controller crates (staleness of the checked-in examples,
//!   equivalence with the reference controller, fresh settings, the CLI);
//! - [`simulate`]: closed-loop simulations of the generated controllers checked against
//!   the certificates, network robustness, the comparison law and noise;
//! - [`synthesis`]: LMI and LQR gains through the CLI, `coreg tradeoff`;
//! - [`firmware`]: the paper controller on an emulated Cortex-M4F (QEMU), f64 and f32,
//!   bit for bit like the host, with its instruction counts and sizes;
//! - [`hostile`]: a corpus of invalid scenarios through every subcommand;
//! - [`architecture`]: the invariants of ARCHITECTURE.md that reading the code checks.

mod architecture;
mod codegen;
mod firmware;
mod hostile;
mod simulate;
mod synthesis;
