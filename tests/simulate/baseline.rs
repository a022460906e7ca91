//! The comparison law: it converges on the static union graph at the rate of its exact
//! error dynamics; on the switching graph its behaviour is measured and compared with
//! the exact solution of its error dynamics and with its error monodromy (the numbers are
//! written to the README's results section).

use super::common::{comparative, CONVERGED, RATE_MARGIN};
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

/// The comparison law's exact tracking errors `ε_i = p_i − r_0 − r_fi` at the recorded
/// instants of a run of `config`, and their spread `max_{i<j} |ε_i − ε_j|` (the trace's
/// [`Layout::ERROR_SPREAD`]), computed without the simulator: per axis, `(ε, ε')`
/// obeys `x' = [[0, I], [−k_p H_σ, −k_v H_σ]] x` (module docs of `coreg_sim::baseline`),
/// so between two recorded rows (Δ apart, inside one dwell) `x ← e^{M_σ Δ} x` exactly.
/// Returns the spreads and the one-period monodromy `Π_σ e^{M_σ τ}` of one axis.
fn exact_error_spread(config: &SimConfig, rows: usize) -> (Vec<f64>, faer::Mat<f64>) {
    use coreg_design::linalg::expm;
    use faer::Mat;
    let (graphs, dwell) = match &config.network {
        Network::Static(g) => (vec![g.clone()], f64::INFINITY),
        Network::Switching { subgraphs, dwell } => (subgraphs.clone(), *dwell),
    };
    let (agents, n) = (config.agents(), config.dimension);
    let delta = config.record_every() as f64 * config.sample_time;
    let per_dwell = dwell / delta;
    assert!(
        dwell.is_infinite() || (per_dwell - per_dwell.round()).abs() < 1e-9,
        "the dwell {dwell} is not a whole number of recorded rows ({delta})"
    );
    let gains = BaselineGains::default();
    let generator = |g: &coreg_design::scenario::Graph, t: f64| {
        let (_, h) = g.laplacian_and_leader_matrix();
        let m = Mat::from_fn(2 * agents, 2 * agents, |r, c| {
            t * match (r < agents, c < agents) {
                (true, true) => 0.0,
                (true, false) => f64::from(u8::from(c - agents == r)),
                (false, true) => -gains.kp * h[(r - agents, c)],
                (false, false) => -gains.kv * h[(r - agents, c - agents)],
            }
        });
        expm(m.as_ref())
    };
    let steps: Vec<Mat<f64>> = graphs.iter().map(|g| generator(g, delta)).collect();
    let mut monodromy = Mat::<f64>::identity(2 * agents, 2 * agents);
    if dwell.is_finite() {
        for g in &graphs {
            monodromy = generator(g, dwell) * &monodromy;
        }
    }
    // x per axis: ε_i(0) = p_i(0) − r_0(0) − r_fi, ε_i'(0) = v_i(0) − r_0'(0) (the path
    // is the polynomial Σ_k c_k t^k, so r_0(0) = c_0 and r_0'(0) = c_1).
    let mut x: Vec<Mat<f64>> = (0..n)
        .map(|a| {
            Mat::from_fn(2 * agents, 1, |r, _| {
                if r < agents {
                    config.initial_positions[r][a] - config.path[0][a] - config.offsets[r][a]
                } else {
                    config.initial_velocities[r - agents][a]
                        - config.path.get(1).map_or(0.0, |c| c[a])
                }
            })
        })
        .collect();
    let mut spreads = Vec::with_capacity(rows);
    for row in 0..rows {
        let mut worst: f64 = 0.0;
        for i in 0..agents {
            for j in i + 1..agents {
                let d = (0..n)
                    .map(|a| (x[a][(i, 0)] - x[a][(j, 0)]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d.is_finite(), "exact spread is not finite at row {row}");
                worst = worst.max(d);
            }
        }
        spreads.push(worst);
        let sigma = if dwell.is_finite() {
            (row as f64 / per_dwell).floor() as usize % graphs.len()
        } else {
            0
        };
        for xa in &mut x {
            *xa = &steps[sigma] * &*xa;
        }
    }
    (spreads, monodromy)
}

/// `max` of `values` over the rows with `t − window ≤ time ≤ t` (the envelope that
/// `envelope_decay_rate` uses); panics on an empty window or a non-finite value.
fn window_max(times: &[f64], values: &[f64], t: f64, window: f64) -> f64 {
    let inside: Vec<f64> = times
        .iter()
        .zip(values)
        .filter(|(s, _)| **s >= t - window - 1e-9 && **s <= t + 1e-9)
        .map(|(_, v)| *v)
        .collect();
    assert!(!inside.is_empty(), "no row in [{}, {t}]", t - window);
    assert!(
        inside.iter().all(|v| v.is_finite()),
        "non-finite value in [{}, {t}]",
        t - window
    );
    inside.into_iter().fold(0.0, f64::max)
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
        let p = config.network.period();
        let (t1, t2) = (15.0, 30.0);
        let rate = envelope_decay_rate(&run.trace, Layout::ERROR_SPREAD, t1, t2, p);
        // The exact error dynamics, propagated row by row without the simulator.
        let times = run.trace.times();
        let simulated = run.trace.column_vec(Layout::ERROR_SPREAD);
        let (exact, monodromy) = exact_error_spread(&config, times.len());
        let deviation = simulated
            .iter()
            .zip(&exact)
            .map(|(s, e)| {
                assert!(s.is_finite(), "Tc = {dwell}: simulated spread {s}");
                (s - e).abs()
            })
            .fold(0.0, f64::max);
        let exact_rate = (window_max(&times, &exact, t1, p) / window_max(&times, &exact, t2, p))
            .ln()
            / (t2 - t1);
        let multipliers =
            coreg_design::linalg::eigenvalues(monodromy.as_ref()).expect("eigenvalues");
        let radius = multipliers
            .iter()
            .map(|z| {
                assert!(z.norm().is_finite());
                z.norm()
            })
            .fold(0.0, f64::max);
        eprintln!(
            "baseline, switching Tc = {dwell}: spread of e at 30 s = {spread:.4e}, measured rate {rate:.4} 1/s, \
             monodromy ρ = {rho:.4} per {t:.1} s (rate {predicted:.4} 1/s); exact error dynamics: rate {exact_rate:.4} 1/s, \
             largest |simulated − exact| spread {deviation:.1e}"
        );
        // The simulator agrees with the exact error dynamics row by row. Its error: RK4
        // at h = 1 ms on x' = M x with ‖M‖ ≤ k_p + k_v λ_max(H_σ) + 1 ≤ 1 + 2·3 + 1 = 8
        // (one link plus a leader link: λ_max(H_σ) ≤ 3) has a local relative error
        // (‖M‖h)⁵/120 ≈ 3e-13, ≤ 1e-8 × |x| ≤ 20 over 3·10⁴ steps; the tracking error is
        // read as p − r_0 − r_f with |r_0| ≤ 2000 at 30 s, a rounding of ε·2000 ≈ 4e-13 per
        // step, ≤ 1.3e-8 if every step's rounding added up. Together below 1e-7.
        const RK4_AND_ROUNDING: f64 = 1e-7;
        assert!(
            deviation <= RK4_AND_ROUNDING,
            "Tc = {dwell}: simulated spread of e differs from the exact error dynamics by {deviation:.3e}"
        );
        // Hence the measured envelope rate is the exact dynamics' own (its window maxima
        // move by at most that much, ln a / b by ≤ Δ/a + Δ/b): the 15–30 s estimate differs
        // from the monodromy rate only by the exact solution's window effect. The leading
        // Floquet multipliers are a complex pair (angle θ per period: the envelope is
        // modulated with period 2πT/θ ≈ 24 s at Tc = 0.1, longer than the 15 s window),
        // so no bound from |ρ| alone would hold; the exact propagation gives the value.
        let (e1, e2) = (
            window_max(&times, &exact, t1, p),
            window_max(&times, &exact, t2, p),
        );
        let rate_tolerance = RK4_AND_ROUNDING * (1.0 / e1 + 1.0 / e2) / (t2 - t1);
        assert!(
            (rate - exact_rate).abs() <= rate_tolerance,
            "Tc = {dwell}: measured rate {rate:.6} vs the exact dynamics' {exact_rate:.6} (± {rate_tolerance:.1e})"
        );
        // … and the exact propagation's monodromy is the one the rate is predicted from:
        // the same product of exponentials (computed here independently), whose spectral
        // radius two eigensolver runs agree on to ~ε ‖Φ‖ κ(λ) (a well separated pair).
        assert!(
            (radius - rho).abs() <= 1e-10,
            "Tc = {dwell}: monodromy radius {rho:.14} vs the test's {radius:.14}"
        );
        // Within the paper's 30 s the formation is far from kept …
        assert!(
            spread > 1e-2,
            "Tc = {dwell}: the comparison law unexpectedly converged ({spread:.3e})"
        );
    }
}
