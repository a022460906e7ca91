//! Measurement noise and reproducibility: with the paper's noise levels the common offset
//! c diffuses at the rate the estimator's noise injection predicts and the spread of e
//! settles at the disagreement's noise floor (Figures 14–17); runs are bit-for-bit
//! reproducible from the seed and change with it.

use super::common::{paper, run_controllers};
use super::generated;
use coreg_sim::trace::Layout;

/// The noise the estimator update `ζ_i ← ζ_i + h v_i^meas + μ' φ_i Σ_j a_ij (ζ_j − ζ_i − p_ji^meas)`
/// (docs/model.md §M9) injects into `ζ̃_i = ζ_i − p_i` at one sample, per axis: the
/// variances of the independent per-agent terms. Velocity noise `U(−n_V, n_V)` (variance
/// n_V²/3) enters as `h n_V,i`; relative-position noise `U(−n_P, n_P)`, one draw per
/// incoming agent link, as `−μ' φ_i a_ij n_P,ij` (the leader link carries no ζ).
fn injected_variances(
    l_sigma: &faer::Mat<f64>,
    mu: f64,
    h: f64,
    nv: f64,
    np: f64,
) -> (Vec<f64>, Vec<f64>) {
    let agents = l_sigma.nrows();
    let phi: Vec<f64> = (0..agents)
        .map(|i| {
            let c = mu * l_sigma[(i, i)];
            if c > 0.0 {
                (1.0 - (-c * h).exp()) / c
            } else {
                h
            }
        })
        .collect();
    let q = (0..agents)
        .map(|i| {
            let links: f64 = (0..agents)
                .filter(|&j| j != i)
                .map(|j| l_sigma[(i, j)].powi(2))
                .sum();
            h * h * nv * nv / 3.0 + (mu * phi[i]).powi(2) * links * np * np / 3.0
        })
        .collect();
    (phi, q)
}

/// Per axis: the diffusion `D` of the common offset `c = mean_i ζ̃_i` (variance per
/// second) and the stationary variance of the worst pair's disagreement `ζ̃_i − ζ̃_j`,
/// from the estimator's exact discrete error dynamics `ζ̃ ← (I − μ' diag(φ) L_σ) ζ̃ + w`
/// with the covariance of w from [`injected_variances`] (the covariance recursion
/// `P ← A P Aᵀ + Q`, run over `settle` seconds from P = 0 and read over the last period).
fn estimator_noise_statistics(config: &coreg_sim::SimConfig, mu: f64, settle: f64) -> (f64, f64) {
    use coreg_design::scenario::Network;
    use faer::Mat;
    let h = config.sample_time;
    let (graphs, dwell) = match &config.network {
        Network::Static(g) => (vec![g.clone()], f64::INFINITY),
        Network::Switching { subgraphs, dwell } => (subgraphs.clone(), *dwell),
    };
    let agents = config.agents();
    let steps: Vec<(Mat<f64>, Vec<f64>)> = graphs
        .iter()
        .map(|g| {
            let (l, _) = g.laplacian_and_leader_matrix();
            let (phi, q) = injected_variances(
                &l,
                mu,
                h,
                config.velocity_noise,
                config.relative_position_noise,
            );
            let a = Mat::from_fn(agents, agents, |i, j| {
                f64::from(u8::from(i == j)) - mu * phi[i] * l[(i, j)]
            });
            (a, q)
        })
        .collect();
    let per_dwell = (dwell / h).round();
    let samples = (settle / h).round() as usize;
    let period = if dwell.is_finite() {
        (per_dwell as usize) * graphs.len()
    } else {
        1
    };
    let mut p = Mat::<f64>::zeros(agents, agents);
    let (mut mean_injected, mut worst_pair) = (0.0, 0.0f64);
    for k in 0..samples {
        let sigma = if dwell.is_finite() {
            (k as f64 / per_dwell).floor() as usize % graphs.len()
        } else {
            0
        };
        let (a, q) = &steps[sigma];
        p = a * &p * a.transpose();
        for i in 0..agents {
            p[(i, i)] += q[i];
        }
        if k + period >= samples {
            // The mean is preserved by A (unit row sums; single-edge subgraphs, or equal φ
            // at both ends of a link, make the column sums 1 too), so c's increment per
            // sample is mean_i w_i, variance Σ_i q_i / N².
            mean_injected += q.iter().sum::<f64>() / (agents * agents) as f64;
            for i in 0..agents {
                for j in i + 1..agents {
                    worst_pair = worst_pair.max(p[(i, i)] + p[(j, j)] - 2.0 * p[(i, j)]);
                }
            }
        }
    }
    (mean_injected / (period as f64 * h), worst_pair)
}

#[test]
fn noise_keeps_the_errors_bounded_and_the_common_offset_drifts() {
    let case = paper();
    for (nv, np) in [(1.0, 0.0), (0.0, 0.1)] {
        let mut config = case.config(30.0);
        config.velocity_noise = nv;
        config.relative_position_noise = np;
        let run = run_controllers(generated::Paper::for_config(&config), &config);
        let l = *run.trace.layout();
        let (diffusion, pair_variance) =
            estimator_noise_statistics(&config, case.scenario.estimator_mu, 20.0);
        let worst = run.summary.metrics[2].worst_last_second;
        let times = run.trace.times();
        let half = times.len() / 2;
        let span = times[times.len() - 1] - times[half];
        let mut quadratic_variation = 0.0;
        let mut increments = 0usize;
        let mut ranges = Vec::new();
        for a in 0..l.n {
            let c = run.trace.column_vec(l.common_offset(a));
            let late = &c[half..];
            assert!(late.iter().all(|x| x.is_finite()), "c is not finite");
            for w in late.windows(2) {
                quadratic_variation += (w[1] - w[0]).powi(2);
                increments += 1;
            }
            let (lo, hi) = late
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            ranges.push(hi - lo);
        }
        let measured_diffusion = quadratic_variation / (l.n as f64 * span);
        let spread = run.trace.column_vec(coreg_sim::trace::Layout::ERROR_SPREAD);
        let last = &spread[spread.len() - 1000..];
        let rms = (last.iter().map(|x| x * x).sum::<f64>() / last.len() as f64).sqrt();
        // The velocity noise also reaches the plant through u = K_1 col(ζ, v^meas) + …:
        // over the sample p moves by h²/2 γ_3 K_v n more, which changes c's white
        // increment h n by the relative amount h γ_3 |K_v|/2 (its square: ≤ h γ_3 |K_v|).
        let n = l.n;
        let gain_term = case
            .design
            .agents
            .iter()
            .zip(&config.true_parameters)
            .map(|(d, g)| {
                let kv = (0..n)
                    .map(|r| (n..2 * n).map(|c| d.gain[(r, c)].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                assert!(kv.is_finite(), "velocity gain {kv}");
                kv * g.g3.abs()
            })
            .fold(0.0, f64::max);
        // (1) c is a random walk: its quadratic variation over the late half estimates D
        // with relative standard deviation √(2/n) (n independent, nearly Gaussian
        // increments, 3 axes × 1500 rows); 5σ, plus the K_v term, bound a correct run.
        let relative = 5.0 * (2.0 / increments as f64).sqrt() + config.sample_time * gain_term;
        assert!(
            (measured_diffusion / diffusion - 1.0).abs() <= relative,
            "n_V = {nv}, n_P = {np}: c diffuses at {measured_diffusion:.4e} per s, the estimator \
             predicts {diffusion:.4e} (± {:.0} %)",
            100.0 * relative
        );
        // (2) It drifts by the random walk's amount: over T = 15 s the range of a Brownian
        // motion of diffusion D is ~1.6 √(DT); below 0.2 √(DT) has probability
        // ~exp(−π²/(2·0.2²)) ≈ 1e-54, above 10 √(DT) at most 4·P(Z > 5) ≈ 1e-6.
        let scale = (diffusion * span).sqrt();
        for (a, range) in ranges.iter().enumerate() {
            assert!(
                (0.2 * scale..=10.0 * scale).contains(range),
                "n_V = {nv}, n_P = {np}: c[{a}] moves by {range:.3e} over {span:.0} s, \
                 the random walk's scale is {scale:.3e}"
            );
        }
        // (3) The spread of e settles to the noise floor of the agents' disagreement. At
        // low frequency each agent holds ζ_i on its path point, so e_i − e_j follows
        // −(ζ̃_i − ζ̃_j), whose stationary variance per axis the estimator's covariance
        // recursion gives (worst pair σ²); the spread (the worst pair's norm over 3 axes)
        // has a mean square between 3σ² and the sum over the 6 pairs, 18σ². The control
        // path adds, for velocity noise, a white acceleration γ_3 K_v n held over h
        // (intensity h (γ_3 |K_v|)² n_V²/3) filtered by the loop's two slowest poles
        // λ₁, λ₂: a position variance of at most that / (2 (λ₁ + λ₂) λ₁ λ₂) per agent and
        // axis. Over the last 10 s the mean square has a relative fluctuation of about
        // √(2/(3·5)) ≈ 0.37 (the disagreement's correlation time is ≳ 1 s): a factor 2 on
        // the rms either way covers that at > 3σ.
        let slow: Vec<f64> = {
            let mut re: Vec<f64> = case.design.agents[0]
                .achieved_poles
                .iter()
                .map(|z| -z.re)
                .collect();
            re.sort_by(f64::total_cmp);
            re
        };
        let (l1, l2) = (slow[0], slow[1]);
        assert!(l1 > 0.0, "slowest pole {l1}");
        let direct =
            config.sample_time * gain_term.powi(2) * nv * nv / 3.0 / (2.0 * (l1 + l2) * l1 * l2);
        let lower = (3.0 * pair_variance).sqrt() / 2.0;
        let upper = 2.0 * (18.0 * pair_variance + 6.0 * 2.0 * 3.0 * direct).sqrt();
        assert!(
            (lower..=upper).contains(&rms),
            "n_V = {nv}, n_P = {np}: rms spread of e over the last 10 s {rms:.3e}, \
             expected in [{lower:.3e}, {upper:.3e}]"
        );
        // The worst over the last second: at least one sample of the spread, and within
        // 5 × the rms bound (a maximum over ~100 correlated rows of a χ-like variable).
        assert!(
            worst.is_finite() && worst >= lower / 5.0 && worst <= 5.0 * upper,
            "n_V = {nv}, n_P = {np}: worst spread of e over the last second {worst:.3e}, \
             rms bounds [{lower:.3e}, {upper:.3e}]"
        );
        eprintln!(
            "noise n_V = {nv}, n_P = {np}: D {measured_diffusion:.4e} vs {diffusion:.4e}, ranges {ranges:.3?}, \
             rms spread {rms:.3e} in [{lower:.3e}, {upper:.3e}], worst {worst:.3e}"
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
