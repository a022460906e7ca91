//! Tests of the code-generation stage (`coreg codegen`, `coreg-codegen`, `generated/`).
//!
//! - [`staleness`]: regenerating every checked-in example reproduces `generated/` byte
//!   for byte, and every example is `rustfmt --check` clean;
//! - [`equivalence`]: the compiled example crates step exactly like
//!   `coreg_sim::controller::ReferenceController` (to 1e-12 relative);
//! - [`c_backend`]: the C99 files compile under a strict warning set, call no library
//!   function, and step bit for bit like the Rust crates (f64 and f32);
//! - [`single_precision`]: the `f32` crates within a derived bound of the f64 reference
//!   over random step sequences, and no `f64` in their code;
//! - [`mission`]: the path polynomial and the switching schedule every crate records
//!   equal the scenario's and the simulator's, sample by sample;
//! - [`fresh`]: a random new (n, m) setting generates a crate whose own tests pass, and a
//!   crate builds for a bare-metal target when one is installed;
//! - [`cli`]: `coreg codegen` end to end, including its refusal to overwrite files it did
//!   not generate;
//! - [`output_safety`]: no command replaces a file it did not write, an input or a
//!   non-regular file; names stay inside `--out`; a killed crate update leaves the old
//!   or the new crate;
//! - [`readme`]: the usage snippet of `codegen/README.md` is the compiled example.

mod c_backend;
mod cli;
mod equivalence;
mod fresh;
mod mission;
mod output_safety;
mod readme;
mod single_precision;
mod staleness;
pub mod support;
