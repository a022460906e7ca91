//! Shared fixtures: the shipped scenarios, their designs and certificates (computed
//! once per test binary), runs of the reference controller, and the convergence check.

use coreg_certify::synthesis::design;
use coreg_certify::{certify, Certification, CertifyOptions};
use coreg_design::design::Design;
use coreg_design::scenario::{Network, Scenario};
use coreg_sim::controller::AgentController;
use coreg_sim::distributed::{reference_controllers, Distributed};
use coreg_sim::engine::{no_progress, simulate};
use coreg_sim::metrics::{envelope_decay_rate, METRICS};
use coreg_sim::schedule::Schedule;
use coreg_sim::{Run, SimConfig};
use std::sync::OnceLock;

/// The convergence level every metric must end below.
pub const CONVERGED: f64 = 1e-6;
/// Fraction of the predicted rate the measured decay must reach.
pub const RATE_MARGIN: f64 = 0.8;
/// A metric whose envelope over the final window is below this is at (or near)
/// round-off level — positions reach 10²–10⁴, so f64 differences bottom out around
/// 1e-12 — and its decay rate is no longer measurable.
pub const ROUND_OFF: f64 = 1e-10;

/// A scenario with its design and certificate.
pub struct Case {
    /// The scenario.
    pub scenario: Scenario,
    /// Its design.
    pub design: Design,
    /// Its certificate (coarse search tolerances: only the rates are used here).
    pub certification: Certification,
}

impl Case {
    fn load(text: &str) -> Self {
        let scenario = Scenario::from_toml_str(text).expect("shipped scenario is valid");
        let design = design(&scenario).expect("shipped scenario designs");
        let certification = certify_rates(&design, &scenario.network);
        Self {
            scenario,
            design,
            certification,
        }
    }

    /// The config of the scenario's `[simulation]` run with another horizon.
    pub fn config(&self, horizon: f64) -> SimConfig {
        let mut c = SimConfig::from_scenario(&self.scenario).expect("scenario has [simulation]");
        c.horizon = horizon;
        c
    }
}

/// Certification with tolerances loose enough for a test: α*, s* and s_H are found to
/// a few per cent instead of 0.1 %, which changes the predicted rate by at most that.
pub fn certify_rates(design: &Design, network: &Network) -> Certification {
    let defaults = CertifyOptions::default();
    let opts = CertifyOptions {
        rate_tolerance: 0.02,
        scale_tolerance: 0.5,
        max_scale: 2.0,
        scale_grid: 4,
        // h_max to 10 % of the necessary bound (each step is an LMI solve).
        sampled: coreg_certify::sampled::SampledOptions {
            h_tolerance: 0.1,
            ..defaults.sampled
        },
        ..defaults
    };
    certify(design, network, &opts).expect("certification runs")
}

/// The paper's standard case (m = 1).
pub fn paper() -> &'static Case {
    static CASE: OnceLock<Case> = OnceLock::new();
    CASE.get_or_init(|| Case::load(include_str!("../../specs/paper.toml")))
}

/// The comparative case (m = 2).
pub fn comparative() -> &'static Case {
    static CASE: OnceLock<Case> = OnceLock::new();
    CASE.get_or_init(|| Case::load(include_str!("../../specs/comparative.toml")))
}

/// The setting the paper never used (n = 2, m = 3, two nominal models), whose
/// generated crate is `generated/n2m3`.
pub fn n2m3() -> &'static Case {
    static CASE: OnceLock<Case> = OnceLock::new();
    CASE.get_or_init(|| Case::load(include_str!("../../codegen/scenarios/n2m3.toml")))
}

/// The paper's case with the LMI-synthesized gain (`specs/paper-lmi.toml`), whose
/// generated crate is `generated/paper-lmi`.
pub fn paper_lmi() -> &'static Case {
    static CASE: OnceLock<Case> = OnceLock::new();
    CASE.get_or_init(|| Case::load(include_str!("../../specs/paper-lmi.toml")))
}

/// The rate the certificate predicts for every metric: the slowest of the parts at the
/// scenario's sample time (agent loops, observer, estimator, swarm), as the certificate
/// states it. Panics if the certificate predicts none: a missing certificate must fail
/// loudly, never drop out of a minimum.
pub fn predicted_rate(c: &Certification) -> f64 {
    let (rate, part) = c.deployment.predicted_rate.unwrap_or_else(|| {
        panic!(
            "the certificate predicts no rate (claims not passing: {:?})",
            c.deployment.failed_claims
        )
    });
    assert!(
        rate > 0.0 && rate.is_finite(),
        "predicted rate {rate} ({})",
        part.as_str()
    );
    rate
}

/// Runs the reference sampled-data controllers of `design` on `config`.
pub fn run_reference(design: &Design, config: &SimConfig) -> Run {
    let controllers = reference_controllers(design, config).expect("design fits the config");
    run_controllers(controllers, config)
}

/// Runs `controllers` (one per agent, agent 1 first) on `config`.
pub fn run_controllers<C: AgentController>(controllers: Vec<C>, config: &SimConfig) -> Run {
    let schedule = Schedule::new(&config.network, config.sample_time);
    let mut law =
        Distributed::new(controllers, config, &schedule).expect("one controller per agent");
    simulate(config, &mut law, &mut no_progress).expect("simulation runs")
}

/// The envelope (maximum over the window `[t − window, t]`) of column `column`.
/// Panics on an empty window or a non-finite value in it: `f64::max` would drop a NaN
/// and an empty fold would return 0, both reading as "converged to round-off".
pub fn envelope(run: &Run, column: usize, t: f64, window: f64) -> f64 {
    let inside: Vec<f64> = run
        .trace
        .times()
        .iter()
        .zip(run.trace.column(column))
        .filter(|(s, _)| **s >= t - window - 1e-9 && **s <= t + 1e-9)
        .map(|(_, v)| v)
        .collect();
    assert!(
        !inside.is_empty(),
        "column {column}: no recorded row in [{}, {t}]",
        t - window
    );
    assert!(
        inside.iter().all(|v| v.is_finite()),
        "column {column}: non-finite value in [{}, {t}]",
        t - window
    );
    inside.into_iter().fold(0.0, f64::max)
}

/// Asserts that every metric of `run` ends below [`CONVERGED`] and that its final
/// stretch of decay, `stretch` seconds long, runs at no less than [`RATE_MARGIN`] ×
/// `predicted` (envelopes over windows of `period` seconds).
///
/// "Final stretch of decay": the sampled-data law converges to an O(h²) neighbourhood
/// of zero, not to zero (the estimator integrates the *sampled* velocity, while the
/// plant's intersample motion depends on each agent's true γ; see the README's results section),
/// and f64 round-off has a floor too. So the stretch ends where the envelope first comes
/// within [`FLOOR_FACTOR`] of its final level (the floor, if the metric has settled on
/// one; about ln(20)/rate seconds before the end, if it is still decaying), and a metric
/// whose final level is at round-off is exempt.
pub fn assert_converges(run: &Run, predicted: f64, stretch: f64, period: f64, what: &str) {
    assert_converges_to(run, predicted, stretch, period, &[CONVERGED; 4], what);
}

/// [`assert_converges`] with a level per metric (in [`METRICS`] order) in place of
/// [`CONVERGED`]: for runs whose floor is set by something other than f64 round-off (the
/// f32 controllers).
pub fn assert_converges_to(
    run: &Run,
    predicted: f64,
    stretch: f64,
    period: f64,
    levels: &[f64; 4],
    what: &str,
) {
    assert!(
        predicted > 0.0,
        "{what}: certificate predicts no convergence ({predicted})"
    );
    let t_end = run.summary.horizon;
    let times = run.trace.times();
    for ((m, &(name, column)), &level) in run.summary.metrics.iter().zip(METRICS.iter()).zip(levels)
    {
        assert!(
            m.final_value < level && m.worst_last_second < level,
            "{what}: {name} ends at {:.3e} (worst over the last second {:.3e}), not below {level:e}",
            m.final_value,
            m.worst_last_second
        );
        // Every recorded value is finite: the summary's maxima (and `envelope_decay_rate`)
        // fold with `f64::max`, which would pass over a NaN.
        assert_finite_column(run, column, name, what);
        let final_level = envelope(run, column, t_end, period);
        if final_level < ROUND_OFF {
            continue;
        }
        let t2 = times
            .iter()
            .copied()
            .filter(|&t| t >= period)
            .find(|&t| envelope(run, column, t, period) <= FLOOR_FACTOR * final_level)
            .unwrap_or(t_end);
        // A metric that reaches its floor early (an f32 floor, far above round-off, met
        // by a part faster than the slowest) is measured over the stretch it has, if
        // that holds at least one period of the schedule after the first.
        let t1 = (t2 - stretch).max(period);
        assert!(t2 - t1 >= period, "{what}: {name} reaches its final level after {t2:.1} s: no stretch of one period ({period} s) after the first to measure");
        let rate = envelope_decay_rate(&run.trace, column, t1, t2, period);
        // The envelopes at t1 and t2 exist and are finite (checked by `envelope`), so a
        // NaN rate fails the comparison below (NaN ≥ x is false) with the message.
        envelope(run, column, t1, period);
        assert!(
            rate >= RATE_MARGIN * predicted,
            "{what}: {name} decays at {rate:.4} 1/s over [{t1:.1}, {t2:.1}] s, below {RATE_MARGIN} × the certified {predicted:.4} 1/s"
        );
    }
}

/// Panics unless every recorded value of column `column` (metric `name`) is finite.
pub fn assert_finite_column(run: &Run, column: usize, name: &str, what: &str) {
    if let Some((t, v)) = run
        .trace
        .times()
        .iter()
        .zip(run.trace.column(column))
        .find(|(_, v)| !v.is_finite())
    {
        panic!("{what}: {name} is {v} at t = {t} s");
    }
}

/// The stretch of decay ends where the envelope is this many times its final level.
pub const FLOOR_FACTOR: f64 = 20.0;
