//! Tests of the deployed sample-time search: the swarm finding's two predicates, and the
//! certified h_max and necessary bound of the paper's scheme when the agent loop is taken
//! to allow steps the network or the swarm does not (loop reports given, not solved).

use super::*;
use crate::network::certify_part;
use crate::sampled::NecessaryCheck;
use crate::swarm::check_swarm;
use crate::swarm::SwarmOptions;
use crate::tests::{design_and_network, PAPER};

fn paper() -> (Design, Network) {
    design_and_network(PAPER)
}

/// A loop report whose only figures are `h_max` and `h_nec` (what the search reads).
fn loop_report(certified_h_max: f64, necessary_bound: f64) -> SampledLoopReport {
    SampledLoopReport {
        agent: 1,
        necessary: NecessaryCheck {
            sample_time: certified_h_max,
            worst_spectral_radius: 0.5,
            worst_w: [0.0; 3],
            worst_is_vertex: true,
            points_checked: 8,
            rate_per_second: 1.0,
        },
        necessary_bound,
        certified_h_max,
        certificate_h_max: None,
        tightness: certified_h_max / necessary_bound,
        certificate_at_h: None,
        rate_at_h: 0.0,
        solves: 0,
    }
}

/// `ρ` of the swarm's exact discrete dynamics at `h`, straight from the swarm check.
fn swarm_radius(d: &Design, net: &Network, h: f64) -> f64 {
    match check_swarm(d, net, h, &SwarmOptions::default()).expect("the swarm check") {
        SwarmOutcome::Checked(c) => c.worst_spectral_radius,
        other => panic!("h = {h}: {other:?}"),
    }
}

/// Whether the observer and the estimator meet their margins at `h`.
fn network_parts_met(d: &Design, net: &Network, h: f64) -> bool {
    [NetworkPart::Observer, NetworkPart::Estimator]
        .into_iter()
        .all(|part| {
            let opts = NetworkOptions::at_sample_time(h);
            certify_part(d, net, part, &opts)
                .expect("the network check")
                .outcome
                == PartOutcome::Met
        })
}

/// The search's figures on `net` for one design whose loop is certified to `loop_max`
/// and refuted at `loop_nec`, with the default swarm options.
fn figures(
    d: &Design,
    net: &Network,
    (loop_max, loop_nec): (f64, f64),
    net_opts: &NetworkOptions,
) -> SampleTimeFigures {
    sample_time_figures(
        d,
        net,
        &[loop_report(loop_max, loop_nec)],
        net_opts,
        &SwarmOptions::default(),
    )
    .expect("no eigenvalue failure")
}

/// The search on the static network `union` with the loop certified to `loop_max` (and
/// refuted only at 1 s), which must end on the swarm: the certified step and the
/// necessary bound, within 0.1 % of each other, after one check at the loop's bound and
/// k halvings of (0, loop_max] until the bracket's width loop_max/2^k is within 0.1 % of
/// its upper end, the necessary bound from the step it was last lowered on:
/// k = ⌈log2(loop_max/(10⁻³ h_nec))⌉.
fn bisected_on_the_union(d: &Design, union: &Network, loop_max: f64) -> (f64, f64) {
    let f = figures(
        d,
        union,
        (loop_max, 1.0),
        &NetworkOptions::at_sample_time(0.001),
    );
    let (Some((certified, Part::Swarm)), Some((necessary, Part::Swarm))) =
        (f.certified_max, f.necessary_bound)
    else {
        panic!("expected both figures limited by the swarm: {f:?}");
    };
    assert!(
        certified < necessary && necessary - certified <= 1e-3 * necessary,
        "{f:?}"
    );
    let halvings = (loop_max / (1e-3 * necessary)).log2().ceil() as usize;
    assert_eq!(f.candidates_checked, 1 + halvings, "{f:?}");
    (certified, necessary)
}

#[test]
fn a_swarm_finding_converges_or_is_refuted_only_when_checked() {
    let (d, net) = paper();
    let opts = SwarmOptions::default();
    // The paper's swarm contracts at 50 ms and diverges at 100 ms (ρ read directly).
    assert!(swarm_radius(&d, &net, 0.05) < 1.0);
    assert!(swarm_radius(&d, &net, 0.1) > 1.0);
    let at = |h: f64| swarm_finding(&d, &net, h, &opts).expect("no eigenvalue failure");
    let (contracts, diverges) = (at(0.05), at(0.1));
    assert!(
        contracts.converges() && !contracts.refuted(),
        "{contracts:?}"
    );
    assert!(!diverges.converges() && diverges.refuted(), "{diverges:?}");
    // 30 ms does not divide the 0.1 s dwell: no check, so neither verdict.
    let not_commensurate = at(0.03);
    assert_eq!(not_commensurate, SwarmFinding::NotCommensurate);
    for finding in [
        not_commensurate,
        SwarmFinding::NotApplicable("γ3 = 0".into()),
    ] {
        assert!(!finding.converges() && !finding.refuted(), "{finding:?}");
    }
}

#[test]
fn the_swarm_limits_the_step_when_the_loop_allows_the_whole_dwell() {
    // The loop is taken to be certified up to the dwell (0.1 s) and refuted only at 1 s.
    // Candidates are 0.1/q. At q = 1 the network parts pass but the swarm diverges; at
    // q = 2 everything passes: certified 50 ms, limited by the swarm, which is refuted
    // at 100 ms (below the loop's 1 s).
    let (d, net) = paper();
    for h in [0.1, 0.05] {
        assert!(network_parts_met(&d, &net, h), "h = {h}");
    }
    assert!(swarm_radius(&d, &net, 0.1) > 1.0 && swarm_radius(&d, &net, 0.05) < 1.0);
    let net_opts = NetworkOptions::at_sample_time(0.001);
    let with_loop =
        |loop_max: f64, loop_nec: f64| figures(&d, &net, (loop_max, loop_nec), &net_opts);
    let f = with_loop(0.1, 1.0);
    assert_eq!(f.certified_max, Some((0.05, Part::Swarm)), "{f:?}");
    assert_eq!(f.necessary_bound, Some((0.1, Part::Swarm)), "{f:?}");
    assert_eq!(f.candidates_checked, 2);
    // Each candidate is checked at its own step, whatever sample time the network
    // options carry (0.5 s divides no dwell of 0.1 s: checked there, nothing would pass).
    let elsewhere = figures(&d, &net, (0.1, 1.0), &NetworkOptions::at_sample_time(0.5));
    assert_eq!(elsewhere, f);
    // A loop refuted at 100 ms too: the tie is named after the loop, found first.
    let f = with_loop(0.1, 0.1);
    assert_eq!(f.necessary_bound, Some((0.1, Part::AgentLoop)), "{f:?}");
    // A loop refuted at 70 ms: that is the necessary bound, below the swarm's 100 ms.
    let f = with_loop(0.1, 0.07);
    assert_eq!(f.certified_max, Some((0.05, Part::Swarm)), "{f:?}");
    assert_eq!(f.necessary_bound, Some((0.07, Part::AgentLoop)), "{f:?}");
    // A loop certified to 40 ms: the first candidate within it is 0.1/3, certified and
    // limited by the loop; the scan of the candidates above it (0.1, 0.05) finds the
    // swarm's refutation at 0.1.
    assert!(network_parts_met(&d, &net, 0.1 / 3.0) && swarm_radius(&d, &net, 0.1 / 3.0) < 1.0);
    let f = with_loop(0.04, 1.0);
    assert_eq!(f.certified_max, Some((0.1 / 3.0, Part::AgentLoop)), "{f:?}");
    assert_eq!(f.necessary_bound, Some((0.1, Part::Swarm)), "{f:?}");
    assert_eq!(f.candidates_checked, 3);
}

#[test]
fn on_a_static_network_the_step_is_bisected_between_a_passing_and_a_diverging_swarm() {
    // The union of the paper's subgraphs as a static network, the loop certified to
    // 0.1 s: the swarm diverges there, so the search bisects (0, 0.1] to 0.1 % and
    // reports a certified step at which the swarm contracts and a necessary bound just
    // above it at which it diverges, both checked here directly.
    let (d, net) = paper();
    let union = Network::Static(net.union());
    let (certified, necessary) = bisected_on_the_union(&d, &union, 0.1);
    assert!(network_parts_met(&d, &union, certified));
    assert!(swarm_radius(&d, &union, certified) < 1.0, "{certified}");
    assert!(swarm_radius(&d, &union, necessary) >= 1.0, "{necessary}");
    assert!(swarm_radius(&d, &union, 0.1) > 1.0);
}

#[test]
fn a_bisection_names_the_part_that_fails_where_it_ends() {
    // On the static union with the loop certified to 0.5 s, the estimator is refuted at
    // 0.5 s, the first step checked; the bisection then ends between a step at which
    // everything passes and one at which the swarm diverges (while the estimator passes):
    // both figures name the swarm, not the part that failed at the start.
    let (d, net) = paper();
    let union = Network::Static(net.union());
    let at = |h: f64| {
        network_and_swarm_at(
            &d,
            &union,
            h,
            &NetworkOptions::at_sample_time(h),
            &SwarmOptions::default(),
        )
        .expect("no eigenvalue failure")
    };
    assert_eq!(at(0.5), Some((Part::Estimator, true)));
    let (certified, necessary) = bisected_on_the_union(&d, &union, 0.5);
    assert_eq!(at(certified), None, "{certified}");
    assert_eq!(at(necessary), Some((Part::Swarm, true)), "{necessary}");
}

#[test]
fn with_a_rate_no_step_meets_every_candidate_is_refuted_and_the_smallest_bounds() {
    // A minimum rate of 1000/s: the observer is refuted at every step (its radius over
    // the 0.6 s period is far above e^{−600}), so nothing is certified and the necessary
    // bound is the smallest step checked.
    let (d, net) = paper();
    let union = Network::Static(net.union());
    let net_opts = NetworkOptions {
        min_rate: 1e3,
        ..NetworkOptions::at_sample_time(0.001)
    };
    let observer = |h: f64| Some((h, Part::Observer));
    for (network, loop_max, necessary, checked) in [
        // A loop certified only to 10⁻⁷ s needs more than the 100 000 dwell divisions
        // tried, and an unbounded one gives no division to start from: either way only
        // the refutation scan runs, over the 4 largest divisions q = 99 997 … 100 000.
        (&net, 1e-7, observer(0.1 / 100_000.0), 4),
        (&net, f64::INFINITY, observer(0.1 / 100_000.0), 4),
        // A loop certified to 50 ms starts at q0 = 2: one division above it is scanned
        // for a refutation, then 16 from q0 for a certificate.
        (&net, 0.05, observer(0.1 / 17.0), 1 + 16),
        // Certified to τ/99 990: q0 = 99 990, four above it, and the certificate scan
        // stops at q = 100 000.
        (&net, 0.1 / 99_990.0, observer(0.1 / 100_000.0), 4 + 11),
        // On a static network every step of the bisection below the loop's 10 ms is
        // refuted too: its 40 halvings never certify one (the lower end stays 0), and the
        // necessary bound is the last, 10 ms / 2⁴⁰.
        (&union, 0.01, observer(0.01 / 2f64.powi(40)), 41),
        // On a static network a loop bound of 0 or ∞ gives no step to check.
        (&union, 0.0, Some((1.0, Part::AgentLoop)), 0),
        (&union, f64::INFINITY, Some((1.0, Part::AgentLoop)), 0),
    ] {
        let f = figures(&d, network, (loop_max, 1.0), &net_opts);
        assert_eq!(f.certified_max, None, "{loop_max}: {f:?}");
        assert_eq!(f.necessary_bound, necessary, "{loop_max}: {f:?}");
        assert_eq!(f.candidates_checked, checked, "{loop_max}: {f:?}");
    }
}

#[test]
fn a_loop_bound_that_is_zero_or_infinite_is_no_necessary_bound() {
    // On the static union at 10 ms everything passes: certified there, and with no
    // refutation the loop's own bound is the necessary one — unless it is 0 or ∞, which
    // bound nothing.
    let (d, net) = paper();
    let union = Network::Static(net.union());
    let net_opts = NetworkOptions::at_sample_time(0.001);
    for (loop_nec, necessary) in [
        (0.3, Some((0.3, Part::AgentLoop))),
        (f64::INFINITY, None),
        (0.0, None),
    ] {
        let f = figures(&d, &union, (0.01, loop_nec), &net_opts);
        assert_eq!(f.certified_max, Some((0.01, Part::AgentLoop)), "{f:?}");
        assert_eq!(f.necessary_bound, necessary, "{loop_nec}: {f:?}");
        assert_eq!(f.candidates_checked, 1);
    }
}
