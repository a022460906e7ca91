//! Resource budget of a simulation run: the trace's memory and the loop's work,
//! estimated from the sizes of a [`SimConfig`] before anything is allocated.
//!
//! The trace holds `rows × width` numbers, `rows = ⌊samples / record_every⌋ + 2` (one
//! row every `record_every` samples, plus the final row and one spare) and
//! `width = 6 + 3n + N·(5n or 3n)` ([`Layout::width`]); it is preallocated to exactly
//! that, never to the horizon. The loop's work is `samples × (plant + law)` with
//! `plant_steps_per_sample` RK4 steps per sample (4 law evaluations per step for a
//! continuous-feedback law), plus the metrics of every recorded row.
//! [`check`] refuses a run above [`TRACE_LIMIT_BYTES`] or [`WORK_LIMIT_OPERATIONS`]
//! with [`SimError::Budget`], naming the figure, the limit and the setting to change.

use crate::config::SimConfig;
use crate::error::SimError;
use crate::trace::Layout;

/// Largest trace a run may record: 2 GiB.
pub const TRACE_LIMIT_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// Largest work a run may need: 1e12 elementary operations (about five minutes on one
/// core of the 2-core build machine, which runs the paper's standard case — 3e4
/// samples of 4 agents, ≈ 6e7 operations by this count — in about 20 ms).
pub const WORK_LIMIT_OPERATIONS: f64 = 1e12;

/// Fixed cost of one sample besides the agents (path, schedule, bookkeeping).
const SAMPLE_OVERHEAD: f64 = 200.0;
/// Operations of one RK4 step of one axis of one agent.
const RK4_PER_AXIS: f64 = 40.0;

/// Memory and work of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEstimate {
    /// Rows the trace will hold.
    pub rows: usize,
    /// Numbers per row.
    pub width: usize,
    /// Bytes of the trace (`rows × width × 8`).
    pub trace_bytes: f64,
    /// Controller samples.
    pub samples: usize,
    /// Elementary operations of the whole loop.
    pub operations: f64,
}

/// Rows a run of `config` records: one every `record_every` samples from sample 0,
/// the final row, and one spare.
pub fn trace_rows(config: &SimConfig) -> usize {
    config.samples() / config.record_every() + 2
}

/// The estimate for `config` driven by a law with (`estimates`) or without path
/// estimates, evaluated once per sample or, for a `continuous_feedback` law, at every
/// RK4 stage.
pub fn estimate(config: &SimConfig, estimates: bool, continuous_feedback: bool) -> RunEstimate {
    let (n, agents) = (config.dimension, config.agents());
    let layout = Layout {
        n,
        agents,
        estimates,
    };
    let rows = trace_rows(config);
    let width = layout.width();
    let samples = config.samples();
    let steps = config.plant_steps_per_sample as f64;
    let states = (n * (config.order() + 1)) as f64;
    // One agent's controller step: the products of its law (e^{Ξh}, e^{𝒢1 h}: nk²
    // each; the coupling, gains and Π: a few nk·n), with its messages.
    let law_per_agent = 2.0 * (2.0 * states * states + 6.0 * states * n as f64) + 50.0;
    let law_calls = if continuous_feedback {
        4.0 * steps
    } else {
        1.0
    };
    let per_sample = SAMPLE_OVERHEAD
        + agents as f64 * (law_calls * law_per_agent + steps * n as f64 * RK4_PER_AXIS);
    // Metrics per recorded row: the spreads are pairwise (bounded by N² pairs).
    let metrics_per_row = 3.0 * (agents as f64).powi(2) * n as f64 + width as f64;
    RunEstimate {
        rows,
        width,
        trace_bytes: 8.0 * rows as f64 * width as f64,
        samples,
        operations: samples as f64 * per_sample + rows as f64 * metrics_per_row,
    }
}

/// `1.5 GB`, `60 GB`, … (decimal units, two significant digits).
pub fn bytes_in_words(bytes: f64) -> String {
    let units = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")];
    for (scale, unit) in units {
        if bytes >= scale {
            let x = bytes / scale;
            return if x >= 10.0 {
                format!("{x:.0} {unit}")
            } else {
                format!("{x:.1} {unit}")
            };
        }
    }
    format!("{bytes:.0} B")
}

/// Checks a validated `config` against the budget (see the module docs).
///
/// # Errors
/// [`SimError::Budget`] naming the trace size or the work, and the limit.
pub fn check(
    config: &SimConfig,
    estimates: bool,
    continuous_feedback: bool,
) -> Result<RunEstimate, SimError> {
    let e = estimate(config, estimates, continuous_feedback);
    if e.trace_bytes.is_nan() || e.trace_bytes > TRACE_LIMIT_BYTES {
        return Err(SimError::Budget {
            field: "simulation.record_interval".into(),
            reason: format!(
                "this run would need {} of trace ({} rows of {} numbers; limit {}); lower the horizon or raise record_interval",
                bytes_in_words(e.trace_bytes),
                e.rows,
                e.width,
                bytes_in_words(TRACE_LIMIT_BYTES)
            ),
        });
    }
    if e.operations.is_nan() || e.operations > WORK_LIMIT_OPERATIONS {
        return Err(SimError::Budget {
            field: "simulation.horizon".into(),
            reason: format!(
                "this run would need {:.1e} operations ({} samples × {} plant steps × {} agents; limit {:.0e}); lower the horizon, plant_steps_per_sample or the number of agents",
                e.operations,
                e.samples,
                config.plant_steps_per_sample,
                config.agents(),
                WORK_LIMIT_OPERATIONS
            ),
        });
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::Trace;
    use coreg_design::scenario::Scenario;

    fn paper() -> SimConfig {
        let text = include_str!("../../specs/paper.toml");
        let scenario = Scenario::from_toml_str(text).expect("paper scenario");
        SimConfig::from_scenario(&scenario).expect("paper simulation")
    }

    #[test]
    fn a_million_second_horizon_is_refused_on_its_trace() {
        // 1e6 s at h = 1 ms, a row every 10 ms: 1e8 rows of 6 + 9 + 4·15 = 75 numbers,
        // 60 GB (issue 9: the run aborted on this allocation).
        let mut c = paper();
        c.horizon = 1e6;
        let e = check(&c, true, false).expect_err("too large");
        let text = e.to_string();
        assert!(matches!(e, SimError::Budget { .. }), "{e:?}");
        assert!(text.contains("60 GB of trace"), "{text}");
        assert!(text.contains("raise record_interval"), "{text}");
    }

    #[test]
    fn simulate_refuses_the_long_horizon_before_allocating() {
        use crate::distributed::{reference_controllers, Distributed};
        use crate::engine::{no_progress, simulate};
        use crate::schedule::Schedule;
        let scenario =
            Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("paper");
        let design = coreg_design::design::design(&scenario).expect("design");
        // The longest horizon the input ranges admit (1e5 s), recorded every sample:
        // 1e8 rows of 75 numbers, 60 GB — valid input that only the budget can refuse.
        let mut c = paper();
        c.horizon = 1e5;
        c.record_interval = c.sample_time;
        let schedule = Schedule::new(&c.network, c.sample_time);
        let controllers = reference_controllers(&design, &c).expect("controllers");
        let mut law = Distributed::new(controllers, &c, &schedule).expect("law");
        let e = simulate(&c, &mut law, &mut no_progress).expect_err("refused");
        assert!(matches!(e, SimError::Budget { .. }), "{e}");
    }

    #[test]
    fn unbounded_plant_steps_are_refused_on_work() {
        // 3e4 samples × 1e5 RK4 steps × 12 axes × 40 operations = 1.4e12 > 1e12.
        let mut c = paper();
        c.plant_steps_per_sample = 100_000;
        let e = check(&c, true, false).expect_err("too much work");
        assert!(e.to_string().contains("plant steps"), "{e}");
    }

    #[test]
    fn the_paper_run_fits() {
        let e = check(&paper(), true, false).expect("fits");
        assert!(e.operations < 1e9, "{e:?}");
    }

    #[test]
    fn trace_estimate_is_the_allocation() {
        // The trace is preallocated to exactly the estimated rows × width.
        let mut c = paper();
        c.horizon = 1.0;
        let e = estimate(&c, true, false);
        let layout = Layout {
            n: c.dimension,
            agents: c.agents(),
            estimates: true,
        };
        let trace = Trace::with_capacity(layout, trace_rows(&c));
        assert_eq!(trace.capacity_bytes() as f64, e.trace_bytes);
        assert_eq!(e.rows, 1000 / 10 + 2);
        assert_eq!(e.width, layout.width());
    }

    #[test]
    fn a_coarse_record_interval_keeps_a_long_horizon_small() {
        // 1e4 s recorded every 100 s: 102 rows whatever the horizon.
        let mut c = paper();
        c.horizon = 1e4;
        c.record_interval = 100.0;
        let e = estimate(&c, true, false);
        assert_eq!(e.rows, 102);
        assert!(e.trace_bytes < 1e5, "{e:?}");
    }
}
