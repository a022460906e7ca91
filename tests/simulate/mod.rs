//! Closed-loop verification by simulation: the certified rates are checked against
//! what the simulated closed loop actually does.
//!
//! Every threshold comes from a certificate computed in the test by
//! `coreg_certify::certify` — the predicted rate is
//! `min(observer Floquet rate, estimator Floquet rate, certified decay rate α*)` — or,
//! for the comparison law, from its exact error monodromy; the only fixed numbers are the
//! convergence level 1e-6 and the 80 % rate margin of the brief.
//!
//! - [`common`]: scenarios, cached designs and certificates, the convergence check;
//! - [`generated`]: the checked-in generated crates behind the simulator's controller
//!   interface;
//! - [`closed_loop`]: the generated crates on their scenarios (paper, comparative,
//!   n2m3), nominal and with random true parameters in W; the reference controller
//!   against the continuous-time law;
//! - [`c_closed_loop`]: the generated C controllers (loaded from a library compiled at
//!   test time) in the paper's closed loop, bit for bit like the Rust crate;
//! - [`network`]: a random jointly connected schedule, and one breaking Assumption 1;
//! - [`baseline`]: the comparison law on the static and the switching graph;
//! - [`noise`]: bounded errors under measurement noise; reproducibility;
//! - [`offset`]: the constant offset `e_i → −c` and its removal by an absolute fix;
//! - [`precision`]: the f32 crates in closed loop beside the f64 ones, their floors;
//! - [`sampled`]: the sampled-data certificate at 0.5, 0.9 and 1 × its certified sample
//!   time (exact discrete maps at 10⁴ points, vertex simulations at the certified rate),
//!   and a diverging vertex simulation at 1.5 × the necessary bound.

mod baseline;
mod c_closed_loop;
mod closed_loop;
mod common;
mod generated;
mod network;
mod noise;
mod offset;
mod precision;
mod sampled;
