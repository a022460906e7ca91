//! The checked-in generated controller crates in closed loop on their scenarios: every
//! metric converges below 1e-6 at no less than 80 % of the certified rate, nominally and
//! for random true parameters anywhere in the certified box W. The reference controller
//! (dense design matrices) is checked against the continuous-time law.

use super::common::{
    assert_converges, assert_finite_column, comparative, n2m3, paper, paper_lmi, predicted_rate,
    run_controllers, run_reference, Case, CONVERGED,
};
use super::generated;
use coreg_design::scenario::Scenario;
use coreg_sim::continuous::simulate_continuous;
use coreg_sim::engine::no_progress;
use coreg_sim::metrics::METRICS;
use coreg_sim::rng::Rng;
use coreg_sim::trace::Layout;
use coreg_sim::{Run, SimConfig};

/// Horizon of the paper case: the observer (certified 0.54 1/s) needs about 35 s to
/// bring an initial error of ~10 below 1e-6.
pub(super) const PAPER_HORIZON: f64 = 40.0;
/// Horizon of the m = 2 case (observer certified 0.37 1/s).
const COMPARATIVE_HORIZON: f64 = 60.0;
/// Length of the final stretch over which decay rates are measured.
const STRETCH: f64 = 10.0;

/// [`assert_converges`] for a run of `case`: at the rate its certificate predicts,
/// decay measured over the last [`STRETCH`] seconds, envelopes over its schedule period.
fn assert_case_converges(case: &Case, run: &Run, what: &str) {
    let rate = predicted_rate(&case.certification);
    assert_converges(run, rate, STRETCH, case.scenario.network.period(), what);
}

#[test]
fn paper_crate_converges_at_the_certified_rate() {
    let case = paper();
    let config = case.config(PAPER_HORIZON);
    let run = run_controllers(generated::Paper::for_config(&config), &config);
    assert_case_converges(case, &run, "generated/paper");
}

/// The LMI-synthesized gain (generated/paper-lmi) in closed loop: with the scenario's
/// true parameters (in W) at the rate its certificate predicts at h, and with the agents
/// at four vertices of the box s·W its synthesis certified (s = 7.81: γ3 down to 0.19,
/// the agent nearly without input) to below 1e-6 within the time the decay rate the
/// synthesis proved there (0.1 1/s, continuous loop) allows. The second run is outside
/// what the sampled-data certificate covers (W only): it checks that the discrete law
/// keeps the synthesized robustness.
#[test]
fn the_lmi_gain_converges_in_w_and_at_the_vertices_of_its_synthesized_box() {
    let case = paper_lmi();
    let run = run_controllers(
        generated::PaperLmi::for_config(&case.config(horizon_for(case))),
        &case.config(horizon_for(case)),
    );
    assert_case_converges(case, &run, "generated/paper-lmi");
    let figures = case.design.agents[0].synthesis.expect("an LMI design");
    let s = figures.box_scale;
    let w = case.design.agents[0].uncertainty;
    let mut config = case.config(((1e8f64).ln() / (0.8 * figures.decay_rate) + STRETCH).ceil());
    // Four vertices: every combination of Δγ1, Δγ2 at their ends, Δγ3 at its low end
    // (the least input gain) for three agents and its high end for one.
    config.true_parameters = [(0, 0, 0), (1, 1, 0), (0, 1, 0), (1, 0, 1)]
        .iter()
        .map(|&(a, b, c)| {
            let end =
                |i: coreg_design::scenario::Interval, hi: u8| s * if hi == 1 { i.hi } else { i.lo };
            case.design.agents[0]
                .nominal
                .perturbed([end(w.g1, a), end(w.g2, b), end(w.g3, c)])
        })
        .collect();
    // As in the n2m3 case, h/4: at these vertices the estimator's O(h²) sampling floor
    // (ζ − p, the sampled velocity against the plant's intersample motion, which grows
    // with |γ1|, |γ2| up to 12.8 and 15.6 here) was measured at 1.1–2.0e-6 with h = 1 ms,
    // at the convergence level; at h/4 it is 16 times lower.
    config.sample_time /= N2M3_SAMPLE_DIVISOR;
    let run = run_controllers(generated::PaperLmi::for_config(&config), &config);
    // Convergence, not the rate: the synthesis proves V = xᵀPx decays at 2α, so the
    // Euclidean norm over a window of length T may decay as slowly as
    // α − ln √cond(P) / T, and P is far from the identity at these vertices; the rate
    // itself is checked by eigenvalues at 10⁴ points of s·W in coreg-certify's tests.
    let what = "generated/paper-lmi at vertices of its synthesized box";
    for (m, &(name, column)) in run.summary.metrics.iter().zip(METRICS.iter()) {
        assert_finite_column(&run, column, name, what);
        assert!(
            m.final_value < CONVERGED && m.worst_last_second < CONVERGED,
            "{what}: {name} ends at {:.3e} (worst over the last second {:.3e})",
            m.final_value,
            m.worst_last_second
        );
    }
}

/// A horizon long enough for the case's certified rate to bring the
/// initial errors (≲ 10²) below 1e-6 with a measurable stretch before the end.
fn horizon_for(case: &Case) -> f64 {
    let rate = predicted_rate(&case.certification);
    ((1e8f64).ln() / rate + STRETCH).ceil()
}

/// The n = 2, m = 3 case runs at h/4 for the same reason as the m = 2 case: at
/// h = 1 ms the estimator's O(h²) sampling floor on the cubic path is about 1e-6 at the
/// end of the run (measured 0.9–1.0e-6), right at the convergence level; at h/4 it is
/// 16 times lower.
const N2M3_SAMPLE_DIVISOR: f64 = 4.0;

/// The config of the n2m3 case's run (horizon from its certificate, h/4).
pub(super) fn n2m3_config(case: &Case) -> SimConfig {
    let mut config = case.config(horizon_for(case));
    config.sample_time /= N2M3_SAMPLE_DIVISOR;
    config
}

#[test]
fn n2m3_crate_converges_at_the_certified_rate() {
    let case = n2m3();
    let config = n2m3_config(case);
    let run = run_controllers(generated::N2m3::for_config(&config), &config);
    assert_case_converges(case, &run, "generated/n2m3");
}

/// The m = 2 case runs at h/8: at the design's h = 1 ms the sampled-data estimator's
/// O(h²) floor (∝ |r_0'|, which grows linearly on this path) is about 1e-5 at 60 s,
/// above the 1e-6 level (see `sampling_floor_scales_with_h_squared` and
/// the README's results section); at h/8 it is 64 times lower. The law is the same (dt is a
/// run-time argument of every controller).
const COMPARATIVE_SAMPLE_DIVISOR: f64 = 8.0;

/// The config of the comparative case's run (60 s, h/8).
pub(super) fn comparative_config(case: &Case) -> SimConfig {
    let mut config = case.config(COMPARATIVE_HORIZON);
    config.sample_time /= COMPARATIVE_SAMPLE_DIVISOR;
    config
}

#[test]
fn comparative_crate_converges_at_the_certified_rate() {
    let case = comparative();
    let config = comparative_config(case);
    let run = run_controllers(generated::Comparative::for_config(&config), &config);
    assert_case_converges(case, &run, "generated/comparative (m = 2)");
}

/// A uniformly random point of each agent's box W.
fn random_truth(
    scenario: &Scenario,
    rng: &mut Rng,
) -> Vec<coreg_design::internal_model::AgentParameters> {
    scenario
        .agents
        .iter()
        .map(|a| {
            let w = a.uncertainty.intervals().map(|i| rng.uniform(i.lo, i.hi));
            assert!(a.uncertainty.contains(w));
            a.nominal.perturbed(w)
        })
        .collect()
}

/// Runs `case` for each seed with true parameters drawn uniformly in W, driving the
/// controllers `controllers` builds, and checks convergence at the certified rate.
fn converges_for_random_truths<C: coreg_sim::controller::AgentController>(
    case: &Case,
    seeds: std::ops::RangeInclusive<u64>,
    base: SimConfig,
    controllers: impl Fn(&SimConfig) -> Vec<C>,
    label: &str,
) {
    for seed in seeds {
        let mut rng = Rng::new(seed);
        let mut config = base.clone();
        config.true_parameters = random_truth(&case.scenario, &mut rng);
        config.seed = seed;
        let run = run_controllers(controllers(&config), &config);
        assert_case_converges(case, &run, &format!("{label}, random Δγ, seed {seed}"));
    }
}

#[test]
fn random_true_parameters_in_the_certified_box_converge_at_the_certified_rate() {
    let case = paper();
    let config = case.config(PAPER_HORIZON);
    converges_for_random_truths(
        case,
        1..=4,
        config,
        generated::Paper::for_config,
        "generated/paper",
    );
    let case = n2m3();
    let config = n2m3_config(case);
    converges_for_random_truths(
        case,
        5..=6,
        config,
        generated::N2m3::for_config,
        "generated/n2m3",
    );
}

/// The largest absolute difference between the agents' positions in two runs of the
/// same config, over their common rows (panics on a non-finite position).
fn worst_position_difference(a: &Run, b: &Run) -> f64 {
    let l = *a.trace.layout();
    let mut worst: f64 = 0.0;
    for r in 0..a.trace.rows().min(b.trace.rows()) {
        for i in 0..l.agents {
            for axis in 0..l.n {
                let c = l.position(i, axis);
                let d = (a.trace.row(r)[c] - b.trace.row(r)[c]).abs();
                assert!(d.is_finite(), "non-finite position at row {r}");
                worst = worst.max(d);
            }
        }
    }
    worst
}

/// Observed orders of a quantity `f(h) = C h^p (1 + a h + O(h²))` measured at h, h/2
/// and h/4: `p₁ = log₂ f(h)/f(h/2)`, `p₂ = log₂ f(h/2)/f(h/4)` and the Richardson
/// extrapolation `2 p₂ − p₁ = p + O(h²)`.
fn observed_orders(at_h: f64, at_half: f64, at_quarter: f64) -> (f64, f64, f64) {
    for f in [at_h, at_half, at_quarter] {
        assert!(f.is_finite() && f > 0.0, "measured value {f}");
    }
    let (p1, p2) = ((at_h / at_half).log2(), (at_half / at_quarter).log2());
    (p1, p2, 2.0 * p2 - p1)
}

#[test]
fn continuous_reference_converges_and_agrees_with_the_sampled_one() {
    let case = paper();
    let config = case.config(PAPER_HORIZON);
    let continuous = simulate_continuous(&config, &case.design, &mut no_progress).expect("runs");
    assert_case_converges(case, &continuous, "paper, continuous");
    let differences: Vec<f64> = [1.0, 2.0, 4.0]
        .iter()
        .map(|divisor| {
            let mut c = config.clone();
            c.sample_time /= divisor;
            let sampled = run_reference(&case.design, &c);
            if *divisor == 1.0 {
                assert!(sampled
                    .trace
                    .last()
                    .is_some_and(|r| r[Layout::ERROR_SPREAD] < CONVERGED));
            }
            worst_position_difference(&sampled, &continuous)
        })
        .collect();
    // The sampled law is the continuous one plus O(h) perturbations: the zero-order hold
    // (u held over a sample differs from u(t) by −(t − t_k) u̇, mean −h/2 u̇: a delay of
    // h/2), and the observer's and estimator's neighbour terms held over the step
    // (docs/model.md §M9: O(h) globally). So the worst position difference is
    // d(h) = C h (1 + a h + O(h²)), the next term one order higher. Measured at h, h/2
    // and h/4, the observed orders p₁, p₂ differ from 1 by a h/(2 ln 2) and a h/(4 ln 2),
    // and Richardson's 2 p₂ − p₁ cancels that term: it is 1 + O(h²), and in the
    // asymptotic range its error is smaller than the cancelled term |p₁ − p₂|. A law
    // whose error were O(h²) (or O(1), a wrong hold) gives an order of 2 (or 0), far
    // outside; the first-order term must also shrink from h to h/2 (predicted: by 2).
    let (p1, p2, order) = observed_orders(differences[0], differences[1], differences[2]);
    assert!(
        (order - 1.0).abs() <= (p1 - p2).abs() && (p2 - 1.0).abs() < (p1 - 1.0).abs(),
        "sampled − continuous positions {differences:?} at h, h/2, h/4: observed orders \
         {p1:.5}, {p2:.5}, extrapolated {order:.6} (expected 1 ± {:.2e})",
        (p1 - p2).abs()
    );
}

#[test]
fn sampling_floor_scales_with_h_squared() {
    // The sampled estimator integrates v(t_k) while the plant moves by
    // ∫v = h v_k − γ_i1 v h³/12 + … per sample (intersample acceleration ripple under
    // the held input); the γ_i1 differences leave a disagreement floor ∝ h².
    let case = paper();
    let floor = |divisor: f64| {
        let mut config = case.config(PAPER_HORIZON);
        config.sample_time /= divisor;
        let run = run_reference(&case.design, &config);
        let name = "spread of ζ − p";
        let &(_, column) = METRICS.iter().find(|(n, _)| *n == name).expect("metric");
        assert_finite_column(&run, column, name, "paper, reference");
        run.summary.metric(name).expect("metric").worst_last_second
    };
    // Per sample the residual is O(h³), accumulated over 1/h samples per second and
    // balanced by the loop's contraction: a floor f(h) = C h² (1 + a h + O(h²)) (the next
    // term of the per-sample expansion is O(h⁴)). As in
    // `continuous_reference_converges_and_agrees_with_the_sampled_one`, the Richardson
    // extrapolation of the observed orders at h, h/2, h/4 is 2 + O(h²), within the
    // cancelled term |p₁ − p₂| of 2, and the first-order correction shrinks. An h¹ or h³
    // law gives an extrapolated order of 1 or 3.
    let (f1, f2, f4) = (floor(1.0), floor(2.0), floor(4.0));
    let (p1, p2, order) = observed_orders(f1, f2, f4);
    assert!(
        (order - 2.0).abs() <= (p1 - p2).abs() && (p2 - 2.0).abs() < (p1 - 2.0).abs(),
        "floor {f1:.3e}, {f2:.3e}, {f4:.3e} at h, h/2, h/4: observed orders {p1:.5}, {p2:.5}, \
         extrapolated {order:.6} (expected 2 ± {:.2e})",
        (p1 - p2).abs()
    );
}
