//! Certifies the network of a 1,000-agent ring with three alternating subgraphs (the
//! ring's edges split into three sets of disjoint pairs, leader → agent 1 in the first)
//! with the paper's design constants (m = 1, μ = μ' = 10), dwell 0.1 s, h = 0.01 s, and
//! prints the verdicts, evidence and wall time. Measure memory with
//! `/usr/bin/time -v target/release/examples/ring_certify`.
use coreg_certify::network::{certify_network_with, ring_network, NetworkOptions};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let s = Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("valid");
    let d = design(&s).expect("design");
    let net = ring_network(n, 0.1);
    let start = Instant::now();
    let mut opts = NetworkOptions::at_sample_time(0.01);
    if let Some(w) = std::env::args().nth(2).and_then(|s| s.parse().ok()) {
        opts.max_work = w;
    }
    let r = certify_network_with(&d, &net, &opts).expect("certifies");
    let elapsed = start.elapsed();
    for c in [&r.observer_certificate, &r.estimator_certificate] {
        println!(
            "{}: {} — {}",
            c.part.as_str(),
            c.verdict().as_str(),
            c.evidence()
        );
    }
    println!(
        "N = {n}: certify_network_with took {:.3} s",
        elapsed.as_secs_f64()
    );
}
