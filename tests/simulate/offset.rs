//! The constant offset of the pseudo-position scheme (docs/model.md §M5): the estimators
//! agree on `ζ_i − p_i → c`, the control law puts the pseudo positions on the path, so
//! every agent ends at `e_i = −c`, with `c` the mean of the initial estimator errors
//! `ζ_i(0) − p_i(0)`; a firmware that starts its estimator from an absolute fix
//! (`ζ_i(0) = p_i(0)`, through `Controller::with_state`) tracks with no offset.
//!
//! The deployed law adds one known term. Its estimator integrates the *sampled* velocity
//! (forward Euler, docs/model.md §M9) while the agent moves continuously, and the
//! coupling keeps the mean of `ζ̃ = ζ − p` (symmetric links), so the mean collects every
//! agent's sampling residual `h v_i(t_k) − (p_i(t_{k+1}) − p_i(t_k))`:
//!
//! ```text
//! c(T) = c(0) + mean_i [h Σ_{k<K} v_i(t_k) − (p_i(T) − p_i(0))]      (exact, up to the
//!                                                                   unequal-gain term)
//!      ≈ c(0) − (h/2) · mean_i (v_i(T) − v_i(0))                    (velocity linear
//!                                                                   within a sample)
//! ```
//!
//! The unequal-gain term is the mean's drift from per-agent estimator gains
//! `g_i = (1 − e^{−μ' d'_i h})/d'_i` that differ by `O(μ'² Δd' h²)`. For a path of order
//! m ≥ 2 the velocity keeps growing, so `c` drifts at `h/2` times the path's acceleration:
//! the formation stays exact, its offset from the path is not constant.

use super::common::{comparative, paper, run_controllers, Case};
use super::generated;
use coreg_sim::controller::CompensatorState;
use coreg_sim::distributed::initial_compensator_states;
use coreg_sim::trace::Layout;
use coreg_sim::{Run, SimConfig};

/// Long enough for the observer (certified 0.54 1/s) and the estimator (2.4 1/s) to
/// bring their errors of ≲ 10 below 1e-7.
const HORIZON: f64 = 40.0;

/// The last recorded value of column `c`.
fn last(run: &Run, c: usize) -> f64 {
    run.trace.last().map(|row| row[c]).unwrap_or(f64::NAN)
}

/// `mean_i (ζ_i(0) − p_i(0))`, axis `a`.
fn mean_initial_error(states: &[CompensatorState], config: &SimConfig, a: usize) -> f64 {
    let sum: f64 = states
        .iter()
        .zip(&config.initial_positions)
        .map(|(s, p)| s.zeta[a] - p[a])
        .sum();
    sum / states.len() as f64
}

/// What the deployed law predicts for the offset on one axis of a run recorded at every
/// sample (module doc).
struct Prediction {
    /// `c(0) = mean_i (ζ_i(0) − p_i(0))`.
    initial: f64,
    /// `c(0) + mean_i [h Σ_{k<K} v_i(t_k) − (p_i(T) − p_i(0))]`: the initial mean plus
    /// every sampling residual the estimators integrated (exact up to the unequal-gain
    /// term).
    exact: f64,
    /// The closed form `c(0) − (h/2) mean_i Δv_i`.
    closed: f64,
    /// `max(1, max_i |p_i(T) − p_i(0)|)`, the scale of the sums' rounding.
    travelled: f64,
}

fn predicted_offset(
    run: &Run,
    states: &[CompensatorState],
    config: &SimConfig,
    a: usize,
) -> Prediction {
    let l = *run.trace.layout();
    let h = config.sample_time;
    let samples = run.trace.rows() - 1;
    assert!(
        (run.trace.row(1)[Layout::TIME] - h).abs() <= 1e-12,
        "the run is recorded at every sample"
    );
    let initial = mean_initial_error(states, config, a);
    let (mut residual, mut mean_dv, mut travelled) = (0.0, 0.0, 1.0f64);
    for i in 0..l.agents {
        let sampled: f64 = run
            .trace
            .column(l.velocity(i, a))
            .take(samples)
            .map(|v| h * v)
            .sum();
        let moved = last(run, l.position(i, a)) - config.initial_positions[i][a];
        residual += sampled - moved;
        mean_dv += last(run, l.velocity(i, a)) - config.initial_velocities[i][a];
        travelled = travelled.max(moved.abs());
    }
    let agents = l.agents as f64;
    Prediction {
        initial,
        exact: initial + residual / agents,
        closed: initial - 0.5 * h * mean_dv / agents,
        travelled,
    }
}

/// Checks the prediction on every axis of `run`; returns the largest `|c(0)|` (so a
/// caller can require an offset worth seeing) and the largest `|e_c + c|`.
fn check_offset(run: &Run, states: &[CompensatorState], config: &SimConfig) -> (f64, f64) {
    let l = *run.trace.layout();
    let steps = (run.trace.rows() - 1) as f64;
    let (mut largest, mut floor) = (0.0f64, 0.0f64);
    for a in 0..l.n {
        let c = last(run, l.common_offset(a));
        let Prediction {
            initial,
            exact,
            closed,
            travelled,
        } = predicted_offset(run, states, config, a);
        // The sum of K = T/h terms of size ≤ h·|v| and the simulator's own K steps each
        // round by ≤ 2ε of the distance travelled: 4εK of it bounds both. (The
        // unequal-gain term is below that on these networks: measured residuals are
        // ≤ 6e-13 against bounds of ~1e-8.)
        let round_off = 4.0 * f64::EPSILON * steps * travelled;
        assert!(
            (c - exact).abs() <= round_off,
            "axis {a}: c = {c}, c(0) + integrated sampling residuals = {exact}"
        );
        // The README's closed form neglects the trapezoid term (h²/12)∫|v''|, which the
        // start-up transient (inputs of hundreds) makes a few per cent of the sampling
        // term here (measured 1.6–4.8 %); it does not grow with T.
        assert!(
            (c - closed).abs() <= 0.1 * (closed - initial).abs(),
            "axis {a}: c = {c}, closed form c(0) − (h/2)·mean Δv = {closed}"
        );
        largest = largest.max(initial.abs());
        floor = floor.max((last(run, l.common_error(a)) + c).abs());
    }
    (largest, floor)
}

fn seeded(case: &Case) -> (SimConfig, Vec<CompensatorState>) {
    let mut config = case.config(HORIZON);
    config.record_interval = config.sample_time;
    let states = initial_compensator_states(&config);
    (config, states)
}

fn absolute_fix(case: &Case) -> (SimConfig, Vec<CompensatorState>) {
    let (config, mut states) = seeded(case);
    for (s, p) in states.iter_mut().zip(&config.initial_positions) {
        s.zeta.clone_from(p);
    }
    (config, states)
}

#[test]
fn every_agent_ends_minus_the_mean_initial_estimator_error_from_the_path() {
    let (config, states) = seeded(paper());
    let run = run_controllers(
        generated::Paper::with_states(&config, states.clone()),
        &config,
    );
    let (largest, floor) = check_offset(&run, &states, &config);
    // The seeded start has an offset 100× the sampling term (h · |Δv| ≈ 2e-3).
    assert!(
        largest > 0.2,
        "the seeded start has an offset to see ({largest})"
    );
    // The disagreement has decayed by e^{−2.4·40}; e_i → −c holds to the O(h²)
    // sampling floor of the formation error (≲ 1e-6, README).
    assert!(floor <= 1e-6, "max |e_c + c| = {floor}");
    assert!(last(&run, Layout::TRACKING_ERROR) > 0.2);
}

#[test]
fn an_absolute_fix_at_start_leaves_only_the_sampling_term() {
    let (config, states) = absolute_fix(paper());
    let run = run_controllers(
        generated::Paper::with_states(&config, states.clone()),
        &config,
    );
    let (_, floor) = check_offset(&run, &states, &config);
    assert!(floor <= 1e-6, "max |e_c + c| = {floor}");
    // What is left is (h/2)·|mean Δv| ≤ 1e-3 · 2 m/s / 2: the formation sits within
    // millimetres of the path.
    let e = last(&run, Layout::TRACKING_ERROR);
    assert!(e <= 2e-3, "max |e_i| = {e}");
}

#[test]
fn on_an_accelerating_path_the_offset_follows_the_velocity() {
    // Comparative case (m = 2): the path's velocity grows to ≈ 80 m/s at T = 40 s, and
    // c with it (to ≈ 0.04 m·(h/1e-3)). On this path e_c + c has a larger sampling floor
    // (measured 8e-6), which is not what this test is about.
    let (config, states) = absolute_fix(comparative());
    let run = run_controllers(
        generated::Comparative::with_states(&config, states.clone()),
        &config,
    );
    let _ = check_offset(&run, &states, &config);
}
