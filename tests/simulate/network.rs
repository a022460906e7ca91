//! Robustness to the network: a random jointly connected schedule (random dwell times,
//! random link drops) converges at no less than 80 % of *its own* certified rate, and a
//! schedule that never connects one agent (Assumption 1 broken) leaves that agent's
//! observer and tracking errors growing while the others converge.

use super::common::{assert_converges, paper, run_controllers, CONVERGED};
use super::generated;
use coreg_certify::network::certify_network;
use coreg_design::scenario::{Graph, Network};
use coreg_sim::rng::Rng;
use coreg_sim::schedule::{random_periodic_network, RandomScheduleOptions};
use coreg_sim::trace::Layout;

/// The certified rate of the paper design's sampled-data loop at its sample time
/// (network-independent); panics if any design lacks one, so a missing certificate can
/// never drop out of the predicted rate.
fn loop_rate() -> f64 {
    let c = &paper().certification;
    assert!(!c.sampled.is_empty(), "no sampled-data loop report");
    c.sampled
        .iter()
        .map(|r| {
            r.certificate_at_h
                .as_ref()
                .unwrap_or_else(|| panic!("agent {}: no certified loop rate at h", r.agent))
                .decay_rate
        })
        .inspect(|&rate| assert!(rate > 0.0 && rate.is_finite(), "loop rate {rate}"))
        .fold(f64::INFINITY, f64::min)
}

/// The certified rate of a network part at the design's sample time (the discrete
/// monodromy of the deployed law); panics if there is none.
fn discrete_rate(part: &coreg_certify::network::PartCertificate) -> f64 {
    part.discrete
        .floquet()
        .unwrap_or_else(|| panic!("no discrete monodromy: {:?}", part.discrete))
        .floquet
        .rate_per_second
}

#[test]
fn random_jointly_connected_schedule_converges_at_its_certified_rate() {
    let case = paper();
    let options = RandomScheduleOptions {
        base_dwell: 0.05,
        max_multiple: 4,
        drop_probability: 0.3,
        rounds: 2,
    };
    for seed in [11u64, 12, 13] {
        let network = random_periodic_network(
            case.scenario.network.subgraphs(),
            &options,
            &mut Rng::new(seed),
        );
        let report = certify_network(&case.design, &network).expect("eigenvalues converge");
        assert!(
            report.assumption_1() && report.assumption_2(),
            "seed {seed}: random schedule lost joint connectivity"
        );
        let rate = discrete_rate(&report.observer_certificate)
            .min(discrete_rate(&report.estimator_certificate))
            .min(loop_rate());
        assert!(
            rate > 0.0,
            "seed {seed}: certificate predicts no convergence"
        );
        let p = network.period();
        // Long enough for the certified rate to bring errors of ~30 to ~1e-8.
        let horizon = (24.0 / rate).clamp(30.0, 200.0) + 2.0 * p;
        let mut config = case.config(horizon);
        config.network = network;
        let run = run_controllers(generated::Paper::for_config(&config), &config);
        let stretch = (3.0 * p).max(10.0);
        assert_converges(
            &run,
            rate,
            stretch,
            p,
            &format!("random schedule, seed {seed} (period {p:.2} s, certified {rate:.3} 1/s)"),
        );
    }
}

#[test]
fn an_agent_that_is_never_connected_does_not_converge() {
    let case = paper();
    let isolated = 4;
    let subgraphs: Vec<Graph> = case
        .scenario
        .network
        .subgraphs()
        .iter()
        .map(|g| Graph {
            agents: g.agents,
            edges: g
                .edges
                .iter()
                .copied()
                .filter(|e| e.from != isolated && e.to != isolated)
                .collect(),
        })
        .collect();
    let network = Network::Switching {
        subgraphs,
        dwell: 0.1,
    };
    let report = certify_network(&case.design, &network).expect("eigenvalues converge");
    assert_eq!(
        report.unreachable_agents,
        vec![isolated],
        "Assumption 1 must be reported broken"
    );
    assert!(
        !report.observer.converges(),
        "the observer monodromy cannot contract"
    );
    let mut config = case.config(40.0);
    config.network = network;
    let run = run_controllers(generated::Paper::for_config(&config), &config);
    let l = *run.trace.layout();
    let last = run.trace.last().expect("rows");
    let observer_error = |row: &[f64], i: usize| {
        (0..l.n)
            .map(|a| (row[l.path_estimate(i, a).unwrap_or(0)] - row[l.path(a)]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    for i in 0..3 {
        assert!(
            observer_error(last, i) < CONVERGED,
            "connected agent {} should still converge",
            i + 1
        );
    }
    // The isolated agent's observer runs open loop: its error grows linearly (m = 1).
    let mid = run.trace.row(run.trace.rows() / 2);
    let (e_mid, e_end) = (
        observer_error(mid, isolated - 1),
        observer_error(last, isolated - 1),
    );
    assert!(
        e_end > 1.0 && e_end > e_mid,
        "isolated agent's observer error: {e_mid} at mid-run, {e_end} at the end"
    );
    assert!(
        last[Layout::ERROR_SPREAD] > 1.0,
        "the formation cannot be kept: spread of e = {}",
        last[Layout::ERROR_SPREAD]
    );
}
