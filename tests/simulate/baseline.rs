//! The comparison law: it converges on the static union graph at the rate of its exact
//! error dynamics; on the switching graph its behaviour is measured and compared with
//! its error monodromy (the numbers are written to the README's results section).

use super::common::{comparative, period, CONVERGED, RATE_MARGIN};
use coreg_design::scenario::Network;
use coreg_sim::baseline::{error_monodromy_radius, Baseline, BaselineGains};
use coreg_sim::engine::{no_progress, simulate};
use coreg_sim::metrics::envelope_decay_rate;
use coreg_sim::trace::Layout;
use coreg_sim::{Run, SimConfig};

fn run_baseline(config: &SimConfig) -> Run {
    let mut law = Baseline::new(
        config.dimension,
        config.true_parameters.clone(),
        &config.offsets,
        BaselineGains::default(),
    )
    .expect("valid gains");
    simulate(config, &mut law, &mut no_progress).expect("runs")
}

#[test]
fn comparison_law_converges_on_the_static_union_graph() {
    let case = comparative();
    let mut config = case.config(45.0);
    config.network = Network::Static(case.scenario.network.union());
    let (rho, t) =
        error_monodromy_radius(&config.network, BaselineGains::default()).expect("eigenvalues");
    let predicted = -rho.ln() / t;
    assert!(predicted > 0.0);
    let run = run_baseline(&config);
    for c in [Layout::ERROR_SPREAD, Layout::FORMATION_ERROR] {
        let last = run.trace.last().expect("rows")[c];
        assert!(
            last < CONVERGED,
            "static graph: column {c} ends at {last:.3e}"
        );
        let rate = envelope_decay_rate(&run.trace, c, 30.0, 45.0, 1.0);
        assert!(
            rate >= RATE_MARGIN * predicted,
            "static graph: decays at {rate:.4}, predicted {predicted:.4}"
        );
    }
}

#[test]
fn comparison_law_on_the_switching_graph_is_measured() {
    let case = comparative();
    for dwell in [0.1, 0.3] {
        let mut config = case.config(30.0);
        if let Network::Switching { dwell: d, .. } = &mut config.network {
            *d = dwell;
        }
        let (rho, t) =
            error_monodromy_radius(&config.network, BaselineGains::default()).expect("eigenvalues");
        let predicted = -rho.ln() / t;
        let run = run_baseline(&config);
        let spread = run.summary.metrics[2].final_value;
        let p = period(&config.network);
        let rate = envelope_decay_rate(&run.trace, Layout::ERROR_SPREAD, 15.0, 30.0, p);
        eprintln!(
            "baseline, switching Tc = {dwell}: spread of e at 30 s = {spread:.4e}, measured rate {rate:.4} 1/s, \
             monodromy ρ = {rho:.4} per {t:.1} s (rate {predicted:.4} 1/s)"
        );
        // Within the paper's 30 s the formation is far from kept …
        assert!(
            spread > 1e-2,
            "Tc = {dwell}: the comparison law unexpectedly converged ({spread:.3e})"
        );
        // … and the simulator agrees with the exact error monodromy.
        assert!(
            (rate - predicted).abs() <= 0.5 * predicted.abs() + 0.02,
            "Tc = {dwell}: measured rate {rate:.4} vs monodromy {predicted:.4}"
        );
    }
}
