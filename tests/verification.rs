//! The root integration-test binary: end-to-end verification of the toolkit.
//!
//! - [`simulate`]: closed-loop simulations checked against the certificates.

mod simulate;
