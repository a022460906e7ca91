//! The root package's integration tests, in one binary; each stage of the toolkit adds a
//! module.
//!
//! - [`codegen`]: the generated controller crates (staleness of the checked-in examples,
//!   equivalence with the reference controller, fresh settings, the CLI).

mod codegen;
