//! The `f32` crates (`generated/*-f32`, `coreg codegen --precision f32`) in closed loop
//! on their scenarios, beside the `f64` crates of the same designs.
//!
//! The f32 controller is the same law with every constant rounded to the nearest `f32`
//! and every operation an `f32` operation; the simulated plants stay f64, and the values
//! crossing the controller interface are rounded to `f32` on the way in. In exact
//! arithmetic both runs are one trajectory; in f32 each metric decays with the f64 run
//! at the certified rate until it meets a floor set by f32 rounding. The tests check the
//! decay (the same rate check as the f64 crates, down to the floor) and bound the floor
//! relative to the metric's initial value; the measured floors are printed and reported
//! in the README.
//!
//! The floor's scale, from the rounding of the compensator's updates: a state entry of
//! magnitude |x| is rounded by u|x| per sample (u = 2⁻²⁴), and a loop contracting at rate
//! α per second sums about 1/(αh) samples of it, so the floor is of order
//! u |x| / (α h) — for the paper (|x| ≲ 10² on its path, α ≈ 0.5 1/s, h = 1 ms) about
//! 1e-2 in the worst, coherent case, and far lower when the roundings are uncorrelated
//! (√(1/(αh)) samples: ≈ 3e-4). The bound asserted is the target for the paper's
//! formation error, 1e-4 of its initial value.

use super::closed_loop::{comparative_config, n2m3_config, PAPER_HORIZON};
use super::common::{
    assert_converges_to, comparative, n2m3, paper, predicted_rate, run_controllers, Case,
};
use super::generated;
use coreg_sim::metrics::METRICS;
use coreg_sim::{Run, SimConfig};

/// The target: the paper's formation error with the f32 controller ends at most
/// this fraction of its initial value.
const F32_TARGET: f64 = 1e-4;
/// Length of the stretch over which the decay rate is measured (as for the f64 crates).
const STRETCH: f64 = 10.0;

/// Each metric's final level (worst over the last second) over its initial value.
fn relative_floors(run: &Run) -> Vec<(&'static str, f64)> {
    run.summary
        .metrics
        .iter()
        .zip(METRICS.iter())
        .map(|(m, &(name, column))| {
            let initial = run
                .trace
                .column(column)
                .next()
                .expect("a recorded first row");
            assert!(
                initial.is_finite() && initial > 0.0,
                "{name}: initial value {initial}"
            );
            (name, m.worst_last_second / initial)
        })
        .collect()
}

/// Runs the f32 and f64 crates of `case` on `config`; checks that the f32 run decays at
/// the certified rate down to `level` × each metric's initial value, prints both runs'
/// relative floors, and returns the f32 run's.
fn compare_precisions(
    case: &Case,
    config: &SimConfig,
    single: Run,
    double: Run,
    level: f64,
    what: &str,
) -> Vec<(&'static str, f64)> {
    let rate = predicted_rate(&case.certification);
    let period = case.scenario.network.period();
    let floors = relative_floors(&single);
    let reference = relative_floors(&double);
    for ((name, f32_floor), (_, f64_floor)) in floors.iter().zip(&reference) {
        eprintln!(
            "{what}: {name}: final / initial = {f32_floor:.3e} with f32, {f64_floor:.3e} with f64 (h = {} s, {} s)",
            config.sample_time, config.horizon
        );
    }
    let initial: Vec<f64> = METRICS
        .iter()
        .map(|&(_, column)| single.trace.column(column).next().unwrap_or(f64::NAN))
        .collect();
    let levels: [f64; 4] = core::array::from_fn(|k| level * initial[k]);
    assert_converges_to(&single, rate, STRETCH, period, &levels, what);
    floors
}

#[test]
fn the_paper_f32_crate_meets_the_target_floor() {
    let case = paper();
    let config = case.config(PAPER_HORIZON);
    let single = run_controllers(generated::PaperF32::for_config(&config), &config);
    let double = run_controllers(generated::Paper::for_config(&config), &config);
    let floors = compare_precisions(case, &config, single, double, F32_TARGET, "paper f32");
    let formation = floors
        .iter()
        .find(|(name, _)| *name == "formation error")
        .expect("formation metric");
    assert!(formation.1 <= F32_TARGET, "{formation:?}");
}

/// The m = 2 case (60 s at h/8, as its f64 crate runs): the target holds for every
/// metric.
#[test]
fn the_comparative_f32_crate_meets_the_target_floor() {
    let case = comparative();
    let config = comparative_config(case);
    let single = run_controllers(generated::ComparativeF32::for_config(&config), &config);
    let double = run_controllers(generated::Comparative::for_config(&config), &config);
    compare_precisions(case, &config, single, double, F32_TARGET, "comparative f32");
}

/// The n = 2, m = 3 case (at h/4, as its f64 crate runs): the target holds for every
/// metric.
#[test]
fn the_n2m3_f32_crate_meets_the_target_floor() {
    let case = n2m3();
    let config = n2m3_config(case);
    let single = run_controllers(generated::N2m3F32::for_config(&config), &config);
    let double = run_controllers(generated::N2m3::for_config(&config), &config);
    compare_precisions(case, &config, single, double, F32_TARGET, "n2m3 f32");
}
