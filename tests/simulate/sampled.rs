//! The sampled-data certificate against the deployed law at its sample time.
//!
//! For the paper, comparative and n2m3 scenarios the certificate's largest certified
//! sample time h_max is taken from `coreg certify`, and at h = 0.5·h_max, 0.9·h_max and
//! h_max (each rounded down to a step that divides the dwell, as the network part of
//! the certificate requires):
//! - every claim passes when the scenario is certified at that h;
//! - the exact discrete closed loop of each agent design is Schur stable at every vertex
//!   and at 10⁴ seeded points of W (the necessary side, checked independently of the
//!   LMI);
//! - simulations with every true agent at a vertex of W (the 8 vertices, plus one run
//!   with the agents at different vertices) decay at no less than 80 % of the
//!   certified rate at that h, down to the sampling floor.
//!
//! And the bound is real: at 1.5 × the necessary bound some vertex simulation diverges.
//!
//! "Down to the sampling floor": at a sample time of tens of milliseconds the scheme
//! converges to an O(h²) neighbourhood, not to zero (docs/model.md §M8.6), so the decay
//! is measured on the stretch that ends where a metric's envelope first comes within
//! [`FLOOR_FACTOR`] of its final level, and every metric must end at least
//! [`REDUCTION`] times below its initial level.

use super::common::{certify_rates, envelope, Case, FLOOR_FACTOR, RATE_MARGIN, ROUND_OFF};
use super::common::{comparative, n2m3, paper, run_reference};
use coreg_certify::sampled::{necessary_check, SampledOptions};
use coreg_certify::synthesis::design;
use coreg_certify::Certification;
use coreg_design::design::Design;
use coreg_design::scenario::{Network, Scenario};
use coreg_sim::metrics::{envelope_decay_rate, METRICS};
use coreg_sim::{Run, SimConfig};

/// Every metric must end at least this many times below its peak over the first
/// schedule period (the floor at h_max is ~1e-4 of the initial errors on the paper case).
const REDUCTION: f64 = 100.0;
/// Plant integration step of the simulations (RK4 under the held input), seconds: fine
/// against the fastest closed-loop pole (−12 1/s): h·|λ| = 0.012.
const PLANT_STEP: f64 = 1e-3;
/// Longest horizon a run may ask for, seconds.
const MAX_HORIZON: f64 = 120.0;

/// The scenario re-designed and certified at sample time `h`.
fn at_sample_time(case: &Case, h: f64) -> (Scenario, Design, Certification) {
    let mut scenario = case.scenario.clone();
    scenario.control.sample_time = h;
    let d = design(&scenario).expect("the shipped scenario designs at any h");
    let c = certify_rates(&d, &scenario.network);
    (scenario, d, c)
}

/// The largest step ≤ `h` that divides the dwell (`h` itself on a static network).
fn commensurate_floor(h: f64, network: &Network) -> f64 {
    match network {
        Network::Static(_) => h,
        Network::Switching { dwell, .. } => dwell / (dwell / h * (1.0 - 1e-12)).ceil(),
    }
}

/// The certified h_max and the necessary bound of a certification.
fn bounds(c: &Certification, what: &str) -> (f64, f64) {
    let h_max = c
        .deployment
        .certified_sample_time_max
        .unwrap_or_else(|| panic!("{what}: no certified sample time"))
        .0;
    let h_nec = c
        .deployment
        .necessary_sample_time_bound
        .unwrap_or_else(|| panic!("{what}: no necessary sample-time bound"))
        .0;
    (h_max, h_nec)
}

/// The certified rate at the certification's sample time (min over the parts).
fn certified_rate(c: &Certification, what: &str) -> f64 {
    let (rate, part) = c
        .deployment
        .predicted_rate
        .unwrap_or_else(|| panic!("{what}: the certificate predicts no rate"));
    assert!(
        rate > 0.0,
        "{what}: certified rate {rate} ({})",
        part.as_str()
    );
    rate
}

/// The scenario's `[simulation]` run at sample time `h` with agent i's true deviation
/// `w[i]`, for `horizon` seconds.
fn config_at(scenario: &Scenario, d: &Design, w: &[[f64; 3]], horizon: f64) -> SimConfig {
    let mut c = SimConfig::from_scenario(scenario).expect("scenario has [simulation]");
    let h = scenario.control.sample_time;
    c.sample_time = h;
    c.plant_steps_per_sample = (h / PLANT_STEP).ceil().max(1.0) as usize;
    c.horizon = horizon;
    c.record_interval = h.max(0.01);
    c.true_parameters = d
        .agents
        .iter()
        .zip(w)
        .map(|(a, &w)| a.nominal.perturbed(w))
        .collect();
    c
}

/// The true deviations of the vertex runs: all agents at each of the 8 vertices, then
/// agent i at vertex `(3 i) mod 8` (different vertices).
fn vertex_assignments(d: &Design) -> Vec<Vec<[f64; 3]>> {
    let mut out: Vec<Vec<[f64; 3]>> = (0..8)
        .map(|k| {
            d.agents
                .iter()
                .map(|a| a.uncertainty.vertices()[k])
                .collect()
        })
        .collect();
    out.push(
        d.agents
            .iter()
            .enumerate()
            .map(|(i, a)| a.uncertainty.vertices()[(3 * i) % 8])
            .collect(),
    );
    out
}

/// Every metric of `run` falls [`REDUCTION`] times below its first-period peak and
/// decays at ≥ [`RATE_MARGIN`] × `predicted` on its stretch above the floor.
fn assert_decays(run: &Run, predicted: f64, window: f64, what: &str) {
    let t_end = run.summary.horizon;
    let times = run.trace.times();
    for &(name, column) in METRICS.iter() {
        let start = envelope(run, column, window, window);
        let final_level = envelope(run, column, t_end, window);
        assert!(
            final_level.is_finite() && final_level * REDUCTION <= start.max(ROUND_OFF),
            "{what}: {name} goes from {start:.3e} to {final_level:.3e}, not {REDUCTION} times lower"
        );
        if final_level < ROUND_OFF {
            continue;
        }
        let t2 = times
            .iter()
            .copied()
            .filter(|&t| t >= 2.0 * window)
            .find(|&t| envelope(run, column, t, window) <= FLOOR_FACTOR * final_level)
            .unwrap_or(t_end);
        let t1 = window;
        assert!(
            t2 > t1 + window,
            "{what}: {name} reaches its floor at {t2:.2} s, no stretch to measure"
        );
        let rate = envelope_decay_rate(&run.trace, column, t1, t2, window);
        assert!(
            rate >= RATE_MARGIN * predicted,
            "{what}: {name} decays at {rate:.4} 1/s over [{t1:.2}, {t2:.2}] s, below {RATE_MARGIN} × the certified {predicted:.4} 1/s"
        );
    }
}

fn sound_at_and_below_h_max(case: &Case, label: &str) {
    let base = &case.certification;
    let (h_max, h_nec) = bounds(base, label);
    eprintln!(
        "{label}: certified h_max = {h_max:.5} s, necessary bound {h_nec:.5} s, tightness {:.3}",
        h_max / h_nec
    );
    let mut checked = Vec::new();
    for fraction in [0.5, 0.9, 1.0] {
        let h = commensurate_floor(fraction * h_max, &case.scenario.network);
        if checked.contains(&h.to_bits()) {
            continue;
        }
        checked.push(h.to_bits());
        let what = format!("{label} at h = {h:.5} s ({fraction} h_max)");
        let (scenario, d, c) = at_sample_time(case, h);
        let failed: Vec<&str> = c
            .claims
            .iter()
            .filter(|x| x.verdict != coreg_certify::Verdict::Pass)
            .map(|x| x.name.as_str())
            .collect();
        assert!(failed.is_empty(), "{what}: claims do not pass: {failed:?}");
        let opts = SampledOptions::default();
        for agent in &d.agents {
            let n = necessary_check(&d, agent, h, &opts).expect("eigenvalues converge");
            assert!(
                n.points_checked >= 10_000 && n.all_schur(),
                "{what}: agent {} has ρ = {} at w = {:?} ({} points)",
                agent.agent,
                n.worst_spectral_radius,
                n.worst_w,
                n.points_checked
            );
        }
        let rate = certified_rate(&c, &what);
        let window = scenario.network.period().max(h);
        let horizon = ((1e8f64).ln() / (RATE_MARGIN * rate) + 4.0 * window).min(MAX_HORIZON);
        for w in vertex_assignments(&d) {
            let run = run_reference(&d, &config_at(&scenario, &d, &w, horizon));
            assert_decays(&run, rate, window, &format!("{what}, true Δγ {w:?}"));
        }
    }
}

#[test]
fn paper_is_sound_at_and_below_its_certified_sample_time() {
    sound_at_and_below_h_max(paper(), "paper");
}

#[test]
fn comparative_is_sound_at_and_below_its_certified_sample_time() {
    sound_at_and_below_h_max(comparative(), "comparative");
}

#[test]
fn n2m3_is_sound_at_and_below_its_certified_sample_time() {
    sound_at_and_below_h_max(n2m3(), "n2m3");
}

#[test]
fn beyond_the_necessary_bound_some_vertex_diverges() {
    for (case, label) in [
        (paper(), "paper"),
        (comparative(), "comparative"),
        (n2m3(), "n2m3"),
    ] {
        let (_, h_nec) = bounds(&case.certification, label);
        let h = 1.5 * h_nec;
        let mut scenario = case.scenario.clone();
        scenario.control.sample_time = h;
        let d = design(&scenario).expect("designs");
        let diverged = vertex_assignments(&d).iter().any(|w| {
            let run = run_reference(&d, &config_at(&scenario, &d, w, 30.0));
            let formation = run
                .summary
                .metrics
                .iter()
                .find(|m| m.name == "formation error")
                .map_or(f64::NAN, |m| m.final_value);
            let start = envelope(&run, METRICS[3].1, 1.0, 1.0);
            !(formation.is_finite() && formation < 10.0 * start)
        });
        assert!(
            diverged,
            "{label}: at 1.5 × the necessary bound (h = {h:.4} s) every vertex run still converges: the bound is not real"
        );
    }
}
