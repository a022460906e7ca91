//! Unit tests of the swarm check.
//!
//! Tolerances. The brute-force reference integrates the plant with RK4 at
//! `h/2000`; for the paper's plant (open-loop eigenvalues ≈ 0.5 and −10.5, so
//! `|λ| dt ≤ 3e-4` at h = 0.05) the RK4 truncation error per step is ~(λ dt)^5 ≈ 1e-18
//! and rounding over 2000 substeps ~2000·ε ≈ 5e-13 of the state norm, so the step
//! matrices must agree to ~1e-12 relative; 1e-9 leaves three orders of margin. The
//! consensus family is an exact equilibrium of every S_σ, so `Φ V − V` is rounding
//! accumulated over one period (≤ 600 products of norm-O(10) matrices): ≤ 1e-9 of ‖V‖.

use super::*;
use std::time::Instant;

use crate::tests::{design_and_network, first_max, COMPARATIVE, PAPER};
use coreg_design::scenario::Edge;

fn checked(outcome: SwarmOutcome) -> SwarmCheck {
    match outcome {
        SwarmOutcome::Checked(c) => c,
        other => panic!("expected a check, got {other:?}"),
    }
}

fn random_point(d: &Design, rng: &mut SplitMix64) -> Vec<[f64; 3]> {
    d.agents
        .iter()
        .map(|a| {
            let iv = a.uncertainty.intervals();
            std::array::from_fn(|j| iv[j].lo + (iv[j].hi - iv[j].lo) * rng.uniform())
        })
        .collect()
}

/// One step of the law, written out with plain loops from the formulas of the module
/// docs (closed-form E, g and μ'φ; RK4 plant under the held input), on the flat
/// state in the documented layout.
fn brute_step(d: &Design, g: &Graph, w: &[[f64; 3]], h: f64, x: &[f64]) -> Vec<f64> {
    let (n, m) = (d.dimension, d.order);
    let k = m + 1;
    let s = 3 * n + n * k;
    let agents = d.agents.len();
    let p = |x: &[f64], i: usize, a: usize| x[i * s + a];
    let v = |x: &[f64], i: usize, a: usize| x[i * s + n + a];
    let z = |x: &[f64], i: usize, a: usize, r: usize| x[i * s + 2 * n + a * k + r];
    let zeta = |x: &[f64], i: usize, a: usize| x[i * s + 2 * n + n * k + a];
    let fact = |j: usize| (1..=j).map(|t| t as f64).product::<f64>();
    let adj = g.adjacency();
    let mut out = vec![0.0; x.len()];
    for i in 0..agents {
        let agent = &d.agents[i];
        let gam = agent.nominal.perturbed(w[i]);
        // u = K1 col(ζ, v) + K2 z.
        let mut u = vec![0.0; n];
        for (a, ua) in u.iter_mut().enumerate() {
            for b in 0..n {
                *ua += agent.gain[(a, b)] * zeta(x, i, b);
                *ua += agent.gain[(a, n + b)] * v(x, i, b);
                for r in 0..k {
                    *ua += agent.gain[(a, 2 * n + b * k + r)] * z(x, i, b, r);
                }
            }
        }
        // Plant: RK4 with the input held.
        let substeps = 2000;
        let dt = h / substeps as f64;
        for a in 0..n {
            let f = |pp: f64, vv: f64| (vv, gam.g1 * pp + gam.g2 * vv + gam.g3 * u[a]);
            let (mut pp, mut vv) = (p(x, i, a), v(x, i, a));
            for _ in 0..substeps {
                let k1 = f(pp, vv);
                let k2 = f(pp + 0.5 * dt * k1.0, vv + 0.5 * dt * k1.1);
                let k3 = f(pp + 0.5 * dt * k2.0, vv + 0.5 * dt * k2.1);
                let k4 = f(pp + dt * k3.0, vv + dt * k3.1);
                pp += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
                vv += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            }
            out[i * s + a] = pp;
            out[i * s + n + a] = vv;
        }
        // Internal model: z ← E z + g ζ, E_rc = h^{c−r}/(c−r)!, g_r = h^{m+1−r}/(m+1−r)!.
        for a in 0..n {
            for r in 0..k {
                let mut acc = h.powi((m + 1 - r) as i32) / fact(m + 1 - r) * zeta(x, i, a);
                for c in r..k {
                    acc += h.powi((c - r) as i32) / fact(c - r) * z(x, i, a, c);
                }
                out[i * s + 2 * n + a * k + r] = acc;
            }
        }
        // Estimator: μ'φ(μ'd', h) = (1 − e^{−μ'd'h})/d' (μ'h for d' = 0).
        let mut degree = 0.0;
        for j in 0..agents {
            if j != i {
                degree += adj[(i + 1, j + 1)];
            }
        }
        let mu = d.estimator_mu;
        let gain = if degree > 0.0 {
            -(-mu * degree * h).exp_m1() / degree
        } else {
            mu * h
        };
        for a in 0..n {
            let mut coupling = 0.0;
            for j in 0..agents {
                if j != i {
                    coupling += adj[(i + 1, j + 1)]
                        * (zeta(x, j, a) - zeta(x, i, a) - (p(x, j, a) - p(x, i, a)));
                }
            }
            out[i * s + 2 * n + n * k + a] = zeta(x, i, a) + h * v(x, i, a) + gain * coupling;
        }
    }
    out
}

fn apply(a: &Mat<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|r| (0..a.ncols()).map(|c| a[(r, c)] * x[c]).sum())
        .collect()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |acc, y| acc.max(y.abs()))
}

fn max_diff(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .fold(0.0, |acc, (a, b)| acc.max((a - b).abs()))
}

/// `network` with link weights other than 1 (0.5, 1, 1.5, 2, 2.5, … in edge order), so
/// that a weight multiplied and one divided are told apart.
fn reweighted(network: &Network) -> Network {
    let reweight = |g: &Graph| Graph {
        agents: g.agents,
        edges: g
            .edges
            .iter()
            .enumerate()
            .map(|(k, e)| Edge {
                weight: 0.5 * (1 + k % 5) as f64,
                ..*e
            })
            .collect(),
    };
    match network {
        Network::Static(g) => Network::Static(reweight(g)),
        Network::Switching { subgraphs, dwell } => Network::Switching {
            subgraphs: subgraphs.iter().map(reweight).collect(),
            dwell: *dwell,
        },
    }
}

/// The step matrices and the monodromy against an RK4 simulation of the agents (module
/// docs' tolerances), on the paper's and the comparative scenario, with their own link
/// weights (all 1) and with weights 0.5–2.5.
#[test]
fn step_matrices_and_monodromy_match_a_brute_force_simulation() {
    let mut rng = SplitMix64(20_221_477);
    for (text, weighted) in [(PAPER, false), (COMPARATIVE, false), (PAPER, true)] {
        let (d, net) = design_and_network(text);
        let net = if weighted { reweighted(&net) } else { net };
        let h = 0.05;
        let w = random_point(&d, &mut rng);
        let size = d.agents.len() * Layout::new(&d).size();
        let x0: Vec<f64> = (0..size).map(|_| 2.0 * rng.uniform() - 1.0).collect();
        let subgraphs = net.subgraphs();
        let q = 2; // τ/h = 0.1/0.05
        let mut brute = x0.clone();
        for step in 0..q * subgraphs.len() {
            let g = &subgraphs[step / q];
            let s = swarm_step_matrix(&d, g, &w, h).unwrap();
            let via_matrix = apply(&s, &brute);
            let next = brute_step(&d, g, &w, h, &brute);
            let err = max_diff(&via_matrix, &next);
            assert!(
                err <= 1e-9 * (1.0 + max_abs(&next)),
                "{} step {step}: S_σ X off the brute-force step by {err:e}",
                d.scenario_name
            );
            brute = next;
        }
        let phi = swarm_monodromy(&d, &net, &w, h).unwrap().unwrap();
        let via_phi = apply(&phi, &x0);
        let err = max_diff(&via_phi, &brute);
        assert!(
            err <= 1e-9 * (1.0 + max_abs(&brute)),
            "{}: Φ X0 off the brute-force period by {err:e}",
            d.scenario_name
        );
    }
}

#[test]
fn the_consensus_family_is_an_equilibrium_and_exactly_n_eigenvalues_are_one() {
    let (d, net) = design_and_network(PAPER);
    let n = d.dimension;
    let mut rng = SplitMix64(7);
    for h in [0.05, 0.001] {
        let w = random_point(&d, &mut rng);
        let family = consensus_family(&d, &w).unwrap();
        // Independent of the matrices: every column is a fixed point of the
        // brute-force step in every subgraph, and has ζ_i − p_i = e_a for all i.
        for c in 0..n {
            let xc: Vec<f64> = (0..family.nrows()).map(|r| family[(r, c)]).collect();
            for g in net.subgraphs() {
                let next = brute_step(&d, g, &w, h, &xc);
                assert!(max_diff(&next, &xc) <= 1e-9 * max_abs(&xc));
            }
        }
        let phi = swarm_monodromy(&d, &net, &w, h).unwrap().unwrap();
        let residual = (&phi * &family - &family).norm_l2();
        assert!(residual <= 1e-9 * family.norm_l2(), "Φ V − V: {residual:e}");
        // The family's eigenvalue 1 is semisimple; its rounding perturbation is
        // ~‖ΦV − V‖ ≤ 1e-9, so |λ − 1| ≤ 1e-6 counts it, and every other mode of a
        // contracting swarm stays far away.
        let ev = eigenvalues(phi.as_ref()).unwrap();
        let mut dist: Vec<f64> = ev
            .iter()
            .map(|z| (z - coreg_design::linalg::Complex::new(1.0, 0.0)).norm())
            .collect();
        dist.sort_by(f64::total_cmp);
        assert!(dist[n - 1] <= 1e-6, "h = {h}: {:?}", &dist[..n + 1]);
        assert!(
            dist[n] >= 1e-3,
            "h = {h}: a further eigenvalue near 1: {:?}",
            &dist[..n + 1]
        );
        // Brauer's deflation removes exactly those n eigenvalues.
        let (rho, _) = deflated_radius(&phi, &family).unwrap();
        let rest = radius_without_the_family(&phi, n);
        assert!(
            (rho - rest).abs() <= 1e-8,
            "deflated {rho} vs remaining {rest}"
        );
    }
}

fn dist_to_one(z: coreg_design::linalg::Complex) -> f64 {
    (z - coreg_design::linalg::Complex::new(1.0, 0.0)).norm()
}

#[test]
fn paper_swarm_converges_at_1_ms_and_50_ms_and_diverges_at_100_ms() {
    let (d, net) = design_and_network(PAPER);
    let opts = SwarmOptions::default();
    for h in [0.001, 0.05] {
        let start = Instant::now();
        let c = checked(check_swarm(&d, &net, h, &opts).unwrap());
        eprintln!(
            "paper h = {h}: ρ = {:.6}, rate = {:.4}/s over T = {} s ({} steps), {} points, residual {:.1e}, {:.3} s, worst {:?}",
            c.worst_spectral_radius,
            c.rate_per_second,
            c.period,
            c.steps_per_period,
            c.points_checked,
            c.consensus_residual,
            start.elapsed().as_secs_f64(),
            c.worst_point
        );
        assert_eq!(c.points_checked, 64);
        assert_eq!(c.consensus_modes, 3);
        assert!(c.converges(), "h = {h}: {c:?}");
    }
    let c = checked(check_swarm(&d, &net, 0.1, &opts).unwrap());
    eprintln!(
        "paper h = 0.1: ρ = {:.6}, rate = {:.4}/s, worst {:?}",
        c.worst_spectral_radius, c.rate_per_second, c.worst_point
    );
    assert!(c.worst_spectral_radius > 1.0, "{c:?}");
}

#[test]
fn figures_and_sample_time_bounds_of_paper_and_comparative() {
    let opts = SwarmOptions::default();
    for text in [PAPER, COMPARATIVE] {
        let (d, net) = design_and_network(text);
        for h in [0.001, 0.01, 0.05] {
            let start = Instant::now();
            let c = checked(check_swarm(&d, &net, h, &opts).unwrap());
            eprintln!(
                "{} h = {h}: ρ = {:.6}, rate = {:.4}/s ({:.3} s)",
                d.scenario_name,
                c.worst_spectral_radius,
                c.rate_per_second,
                start.elapsed().as_secs_f64()
            );
            assert!(c.worst_spectral_radius.is_finite());
        }
        let start = Instant::now();
        let bound = swarm_sample_time_bound(
            &d,
            &net,
            &SampleTimeSearch::DwellDivisors { max_divisor: 100 },
            &opts,
        )
        .unwrap();
        eprintln!(
            "{}: necessary bound h = {:?} (ρ = {:?}); failed above: {:?} ({:.3} s)",
            d.scenario_name,
            bound.sample_time,
            bound.check.as_ref().map(|c| c.worst_spectral_radius),
            bound
                .failed
                .iter()
                .map(|c| (c.sample_time, c.worst_spectral_radius))
                .collect::<Vec<_>>(),
            start.elapsed().as_secs_f64()
        );
        assert!(bound.sample_time.is_some());
    }
}

#[test]
fn points_follow_the_options() {
    let (d, _) = design_and_network(PAPER);
    let pts = swarm_points(&d, &SwarmOptions::default());
    assert_eq!(pts.len(), 64);
    let verts = d.agents[0].uncertainty.vertices();
    for (k, p) in pts.iter().take(8).enumerate() {
        assert!(p.iter().all(|w| *w == verts[k]));
    }
    for p in &pts[8..36] {
        assert!(p.iter().all(|w| verts.contains(w)));
    }
    // The random points are uniform inside the box: strictly inside every interval
    // (an end has probability 0), not at a corner.
    for p in &pts[36..] {
        for (agent, w) in d.agents.iter().zip(p) {
            let iv = agent.uncertainty.intervals();
            assert!(
                (0..3).all(|j| iv[j].lo < w[j] && w[j] < iv[j].hi),
                "{w:?} is not strictly inside the box"
            );
        }
    }
    assert_eq!(pts, swarm_points(&d, &SwarmOptions::default()));
    assert_eq!(
        swarm_points(&d, &SwarmOptions { points: 3, seed: 1 }).len(),
        3
    );
    let one = swarm_points(&d, &SwarmOptions { points: 0, seed: 1 });
    assert_eq!(one.len(), 1);
}

#[test]
fn incommensurate_static_and_invalid_inputs() {
    let (d, net) = design_and_network(PAPER);
    let opts = SwarmOptions { points: 4, seed: 1 };
    assert!(matches!(
        check_swarm(&d, &net, 0.03, &opts).unwrap(),
        SwarmOutcome::NotCommensurate { .. }
    ));
    assert!(swarm_monodromy(&d, &net, &[[0.0; 3]; 4], 0.03)
        .unwrap()
        .is_none());
    assert!(matches!(
        check_swarm(&d, &net, 0.0, &opts),
        Err(SwarmError::InvalidSampleTime { .. })
    ));
    assert!(matches!(
        swarm_monodromy(&d, &net, &[[0.0; 3]; 3], 0.01),
        Err(SwarmError::PointSize {
            expected: 4,
            got: 3
        })
    ));
    // The static union: one step is the period.
    let union = Network::Static(net.union());
    let c = checked(check_swarm(&d, &union, 0.01, &opts).unwrap());
    assert_eq!((c.period, c.steps_per_period), (0.01, 1));
    assert!(c.converges(), "{c:?}");
    assert!(matches!(
        swarm_sample_time_bound(
            &d,
            &union,
            &SampleTimeSearch::DwellDivisors { max_divisor: 3 },
            &opts
        ),
        Err(SwarmError::NoDwell)
    ));
    let bound = swarm_sample_time_bound(
        &d,
        &net,
        &SampleTimeSearch::Candidates(vec![0.03, 0.1, f64::NAN, 0.07, 0.05]),
        &opts,
    )
    .unwrap();
    // Largest first: 0.1 fails, 0.07 is skipped, 0.05 passes (0.03 is never tried).
    assert_eq!(bound.not_commensurate, vec![0.07]);
    assert_eq!(bound.failed.len(), 1);
    assert_eq!(bound.sample_time, Some(0.05));
}

/// The spectrum of Φ itself with the n eigenvalues nearest 1 removed: the deflated
/// radius computed without Brauer's deflation (nalgebra's Schur iteration does not
/// converge on these monodromies, so faer's general eigensolver, on Φ rather than on
/// `Φ − QQᵀ`).
fn radius_without_the_family(phi: &Mat<f64>, n: usize) -> f64 {
    let ev = eigenvalues(phi.as_ref()).unwrap();
    let mut order: Vec<usize> = (0..ev.len()).collect();
    order.sort_by(|&a, &b| dist_to_one(ev[a]).total_cmp(&dist_to_one(ev[b])));
    order[n..].iter().map(|&k| ev[k].norm()).fold(0.0, f64::max)
}

/// The check's figures from an independent computation at every point it evaluates:
/// Φ from the public monodromy, the radius without the n consensus eigenvalues taken
/// from Φ's own spectrum, the worst of them and where, the rate `−ln ρ / T` over the period
/// T = K τ, the steps per period K τ/h, the counts; the residual is the largest
/// `‖ΦQ − Q‖_F`, rounding-sized and positive. (The two radii are the same eigenvalues
/// of two matrices that differ by the deflation: 1e-8.)
#[test]
fn the_check_reports_the_worst_of_its_points_from_an_independent_computation() {
    let (d, net) = design_and_network(PAPER);
    let opts = SwarmOptions { points: 6, seed: 5 };
    let (tau, k) = (0.1, net.subgraphs().len());
    for h in [0.05, 0.1] {
        let c = checked(check_swarm(&d, &net, h, &opts).unwrap());
        let points = swarm_points(&d, &opts);
        let radii: Vec<f64> = points
            .iter()
            .map(|w| {
                let phi = swarm_monodromy(&d, &net, w, h).unwrap().unwrap();
                radius_without_the_family(&phi, d.dimension)
            })
            .collect();
        let (worst_k, worst) = first_max(&radii);
        assert!(
            (c.worst_spectral_radius - worst).abs() <= 1e-8,
            "h = {h}: {} vs {worst}",
            c.worst_spectral_radius
        );
        assert_eq!(c.worst_point, points[worst_k]);
        assert_eq!(c.sample_time, h);
        assert!((c.period - k as f64 * tau).abs() <= 1e-15);
        assert_eq!(c.steps_per_period, k * (tau / h).round() as usize);
        assert_eq!(c.rate_per_second, -c.worst_spectral_radius.ln() / c.period);
        assert_eq!((c.points_checked, c.consensus_modes), (6, d.dimension));
        assert!(c.consensus_residual > 0.0 && c.consensus_residual <= 1e-9);
        assert_eq!(c.converges(), worst < 1.0);
    }
}

/// `a^q` by repeated squaring is the q-fold product, for every q up to 9 (all bit
/// patterns of four bits); entries of norm ≤ 1, so 1e-13 covers the rounding.
#[test]
fn power_is_the_repeated_product() {
    let mut rng = SplitMix64(3);
    let a = Mat::from_fn(5, 5, |_, _| 0.4 * (rng.uniform() - 0.5));
    let mut product = a.clone();
    for q in 1..=9 {
        let err = (&power(&a, q) - &product).norm_l2();
        assert!(err <= 1e-13, "q = {q}: {err:e}");
        product = &a * &product;
    }
}

/// With five steps per dwell (h = 0.02) the monodromy is `S_{K−1}^5 ⋯ S_0^5`, the step
/// matrices multiplied out one by one in the schedule's order.
#[test]
fn the_monodromy_is_the_product_of_the_steps_in_schedule_order() {
    let (d, net) = design_and_network(PAPER);
    let mut rng = SplitMix64(11);
    let w = random_point(&d, &mut rng);
    let h = 0.02;
    let phi = swarm_monodromy(&d, &net, &w, h).unwrap().unwrap();
    let size = phi.nrows();
    let mut want = Mat::<f64>::identity(size, size);
    for g in net.subgraphs() {
        let s = swarm_step_matrix(&d, g, &w, h).unwrap();
        for _ in 0..5 {
            want = &s * &want;
        }
    }
    let err = (&phi - &want).norm_l2();
    assert!(err <= 1e-9 * want.norm_l2(), "{err:e}");
}

/// τ/h is accepted within the relative tolerance 10⁻⁹ and refused beyond it, and a
/// sample time above the dwell (τ/h < 1/2 rounds to 0) has no schedule; a static
/// network is one step of period h.
#[test]
fn the_schedule_needs_an_integer_number_of_steps_per_dwell() {
    let (_, net) = design_and_network(PAPER);
    let tau = 0.1;
    let k = net.subgraphs().len();
    let (graphs, q, period) = schedule(&net, tau / 4.0).unwrap();
    assert_eq!((graphs.len(), q, period), (k, 4, tau * k as f64));
    assert!(schedule(&net, tau / 4.0 / (1.0 + 0.5e-9)).is_some());
    assert!(schedule(&net, tau / 4.0 / (1.0 + 2e-9)).is_none());
    assert!(schedule(&net, tau / (1.0 - 0.5e-9)).is_some());
    assert!(schedule(&net, 0.3).is_none());
    assert!(schedule(&net, 2.5 * tau).is_none());
    let union = Network::Static(net.union());
    let (graphs, q, period) = schedule(&union, 0.07).unwrap();
    assert_eq!((graphs.len(), q, period), (1, 1, 0.07));
}

/// The dwell divisors are tried as τ/q, q = 1, 2, …, largest first, to the first that
/// passes; a candidate list is cleaned (invalid values dropped, duplicates tried once).
#[test]
fn the_sample_time_search_tries_its_candidates_largest_first() {
    let (d, net) = design_and_network(PAPER);
    let opts = SwarmOptions { points: 2, seed: 1 };
    let divisors = |max_divisor| {
        swarm_sample_time_bound(
            &d,
            &net,
            &SampleTimeSearch::DwellDivisors { max_divisor },
            &opts,
        )
        .unwrap()
    };
    let bound = divisors(3);
    assert_eq!(bound.sample_time, Some(0.05));
    assert_eq!(bound.check.as_ref().map(|c| c.sample_time), Some(0.05));
    let failed: Vec<f64> = bound.failed.iter().map(|c| c.sample_time).collect();
    assert_eq!(failed, vec![0.1]);
    let only = divisors(1);
    assert_eq!((only.sample_time, only.check.is_none()), (None, true));
    assert_eq!(only.failed.len(), 1);
    assert_eq!(
        divisors(0).failed.len() + divisors(0).not_commensurate.len(),
        0
    );
    let listed = swarm_sample_time_bound(
        &d,
        &net,
        &SampleTimeSearch::Candidates(vec![0.05, 0.1, -0.1, 0.1, f64::INFINITY, 0.0]),
        &opts,
    )
    .unwrap();
    assert_eq!(listed.sample_time, Some(0.05));
    assert_eq!(listed.failed.len(), 1, "0.1 is tried once");
    assert!(listed.not_commensurate.is_empty());
    // When every positive candidate fails, the invalid ones are still never tried.
    let failing = swarm_sample_time_bound(
        &d,
        &net,
        &SampleTimeSearch::Candidates(vec![0.1, 0.0, -0.1, f64::NAN]),
        &opts,
    )
    .unwrap();
    assert_eq!(failing.sample_time, None);
    let failed: Vec<f64> = failing.failed.iter().map(|c| c.sample_time).collect();
    assert_eq!(failed, vec![0.1]);
    assert!(failing.not_commensurate.is_empty());
}

/// Gaussian elimination with partial pivoting: a system that needs a row swap, a
/// singular one, a pivot at the `n ε max|m|` threshold, and non-finite data.
#[test]
fn small_systems_are_solved_with_pivoting_or_refused() {
    assert_eq!(
        solve_small(vec![vec![0.0, 1.0], vec![1.0, 0.0]], vec![2.0, 3.0]),
        Some(vec![3.0, 2.0])
    );
    assert_eq!(
        solve_small(
            vec![
                vec![1.0, 2.0, 0.0],
                vec![4.0, 0.0, 0.0],
                vec![0.0, 0.0, 2.0]
            ],
            vec![5.0, 4.0, 1.0]
        ),
        Some(vec![1.0, 2.0, 0.5])
    );
    assert_eq!(
        solve_small(vec![vec![1.0, 2.0], vec![2.0, 4.0]], vec![1.0, 1.0]),
        None
    );
    let tiny = 2.0 * f64::EPSILON;
    assert_eq!(
        solve_small(vec![vec![1.0, 0.0], vec![0.0, tiny]], vec![1.0, 1.0]),
        None
    );
    assert!(solve_small(vec![vec![1.0, 0.0], vec![0.0, 2.0 * tiny]], vec![1.0, 1.0]).is_some());
    // The singularity threshold n·ε·max|m| scales with the largest entry: at 4 it is 8ε.
    let scaled = 4.0 * tiny;
    assert_eq!(
        solve_small(vec![vec![4.0, 0.0], vec![0.0, scaled]], vec![1.0, 1.0]),
        None
    );
    assert!(solve_small(
        vec![vec![4.0, 0.0], vec![0.0, 2.0 * scaled]],
        vec![1.0, 1.0]
    )
    .is_some());
    assert_eq!(solve_small(vec![vec![f64::NAN]], vec![1.0]), None);
    assert_eq!(solve_small(vec![vec![1e-300]], vec![1e300]), None);
}

/// The orthonormal basis spans the family: `QᵀQ = I` and `Q Qᵀ V = V`; a zero column
/// stays zero. A monodromy that is not finite has an infinite radius and residual.
#[test]
fn the_consensus_basis_is_orthonormal_and_a_non_finite_monodromy_fails() {
    let (d, _) = design_and_network(PAPER);
    let mut rng = SplitMix64(9);
    let w = random_point(&d, &mut rng);
    let family = consensus_family(&d, &w).unwrap();
    let q = orthonormalize(&family);
    let n = family.ncols();
    let gram = q.transpose() * &q;
    assert!((&gram - Mat::<f64>::identity(n, n)).norm_l2() <= 1e-14);
    let projected = &q * (q.transpose() * &family);
    assert!((&projected - &family).norm_l2() <= 1e-13 * family.norm_l2());
    let zero = orthonormalize(&Mat::zeros(4, 1));
    assert_eq!(zero, Mat::<f64>::zeros(4, 1));
    let mut phi = Mat::<f64>::identity(family.nrows(), family.nrows());
    phi[(0, 0)] = f64::INFINITY;
    assert_eq!(
        deflated_radius(&phi, &family).unwrap(),
        (f64::INFINITY, f64::INFINITY)
    );
}

/// Convergence is strict contraction: a radius of exactly 1 (a marginal mode besides the
/// consensus family) does not converge; the next float below 1 does.
#[test]
fn a_radius_of_exactly_one_does_not_converge() {
    let check = |rho: f64| SwarmCheck {
        sample_time: 0.01,
        period: 0.6,
        steps_per_period: 60,
        worst_spectral_radius: rho,
        rate_per_second: -rho.ln() / 0.6,
        worst_point: vec![[0.0; 3]],
        points_checked: 1,
        consensus_modes: 3,
        consensus_residual: 0.0,
    };
    assert!(!check(1.0).converges());
    assert!(check(1.0 - f64::EPSILON / 2.0).converges());
    assert!(!check(f64::INFINITY).converges());
}

/// A network of another swarm is refused by name with both sizes, whether every subgraph
/// has the wrong size, only a later one has, or there are no subgraphs at all.
#[test]
fn a_network_of_another_size_is_refused_with_both_sizes() {
    let (d, net) = design_and_network(PAPER);
    let opts = SwarmOptions { points: 1, seed: 1 };
    let Network::Switching { subgraphs, dwell } = &net else {
        panic!("the paper's network switches");
    };
    let resized = |agents: usize| Graph {
        agents,
        edges: subgraphs[0].edges.clone(),
    };
    let mut later_wrong = subgraphs.clone();
    later_wrong[3] = resized(5);
    for (network, reported) in [
        (Network::Static(resized(3)), 3),
        (
            Network::Switching {
                subgraphs: later_wrong,
                dwell: *dwell,
            },
            4,
        ),
        (
            Network::Switching {
                subgraphs: Vec::new(),
                dwell: *dwell,
            },
            0,
        ),
    ] {
        for result in [
            check_swarm(&d, &network, 0.01, &opts).map(|_| ()),
            swarm_monodromy(&d, &network, &[[0.0; 3]; 4], 0.01).map(|_| ()),
        ] {
            match result {
                Err(SwarmError::NetworkSize { network, design }) => {
                    assert_eq!((network, design), (reported, 4));
                }
                other => panic!("{other:?}"),
            }
        }
    }
}
