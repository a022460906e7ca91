//! Measurement noise and reproducibility: with the paper's noise levels the errors stay
//! bounded and the common vectors drift (Figures 14–17); runs are bit-for-bit
//! reproducible from the seed and change with it.

use super::common::{paper, run_controllers};
use super::generated;
use coreg_sim::trace::Layout;

#[test]
fn noise_keeps_the_errors_bounded_and_the_common_offset_drifts() {
    let case = paper();
    for (nv, np) in [(1.0, 0.0), (0.0, 0.1)] {
        let mut config = case.config(30.0);
        config.velocity_noise = nv;
        config.relative_position_noise = np;
        let run = run_controllers(generated::Paper::for_config(&config), &config);
        let l = *run.trace.layout();
        // The spread of e settles to a noise floor well below the formation's size (5)
        // and the 10 ms noise-free error level, …
        let worst = run.summary.metrics[2].worst_last_second;
        assert!(
            worst.is_finite() && worst < 0.5,
            "n_V = {nv}, n_P = {np}: spread of e {worst}"
        );
        // … while the common offset c is no longer constant (it wanders with the noise).
        let c: Vec<f64> = run.trace.column_vec(l.common_offset(0));
        let late: Vec<f64> = c[c.len() / 2..].to_vec();
        let range = late.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - late.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(
            range > 1e-4,
            "n_V = {nv}, n_P = {np}: c should drift, range {range:e}"
        );
    }
}

#[test]
fn runs_are_reproducible_from_the_seed() {
    let case = paper();
    let mut config = case.config(2.0);
    config.velocity_noise = 1.0;
    config.relative_position_noise = 0.1;
    let a = run_controllers(generated::Paper::for_config(&config), &config);
    let b = run_controllers(generated::Paper::for_config(&config), &config);
    assert_eq!(a.trace, b.trace);
    config.seed += 1;
    let c = run_controllers(generated::Paper::for_config(&config), &config);
    assert_ne!(
        a.trace.last().map(|r| r[Layout::ERROR_SPREAD]),
        c.trace.last().map(|r| r[Layout::ERROR_SPREAD])
    );
}
