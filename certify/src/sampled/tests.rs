//! Tests of the sampled-data certification (seeded; tolerances derived in comments).

use super::necessary::{check_points, schur_bound, vertex_sample_time_bound};
use super::*;
use crate::{lmi, vertex};
use coreg_design::design::design;
use coreg_design::linalg::{expm, spectral_abscissa, spectral_radius};
use coreg_design::scenario::Scenario;

const PAPER: &str = include_str!("../../../specs/paper.toml");
const COMPARATIVE: &str = include_str!("../../../specs/comparative.toml");
const N2M3: &str = include_str!("../../../codegen/scenarios/n2m3.toml");
/// One agent on one axis along a constant path: a loop of three states.
const TINY: &str = include_str!("../../../tests/codegen/fixtures/tiny.toml");

fn design_of(text: &str) -> Design {
    design(&Scenario::from_toml_str(text).unwrap()).unwrap()
}

/// Distinct agent designs (same nominal, box and gain → same loop).
fn distinct(d: &Design) -> Vec<&AgentDesign> {
    let mut out: Vec<&AgentDesign> = Vec::new();
    for a in &d.agents {
        if !out
            .iter()
            .any(|g| g.nominal == a.nominal && g.uncertainty == a.uncertainty && g.gain == a.gain)
        {
            out.push(a);
        }
    }
    out
}

fn vertex_radius(d: &Design, a: &AgentDesign, h: f64) -> f64 {
    a.uncertainty
        .vertices()
        .iter()
        .map(|&w| spectral_radius(exact_discrete_map(d, a, w, h).as_ref()).unwrap())
        .fold(0.0, f64::max)
}

/// Γ against an independent construction: `e^{Fh}` plus composite-Simpson quadrature
/// of `∫_0^h e^{Fs} ds` (each node an `expm` of F alone, no Van Loan block). Simpson's
/// error is `h⁵/(180·n⁴)·max‖F⁴e^{Fs}‖`, below 1e-12 relative here for n = 200.
#[test]
fn exact_map_matches_quadrature() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    for (w, h) in [([1.0, -2.0, 1.0], 0.05), ([-0.3, 0.7, -0.2], 0.02)] {
        let (f, hm) = loop_matrices(&d, a, w);
        let n = 200;
        let s = f.nrows();
        let mut integral = Mat::<f64>::zeros(s, s);
        for k in 0..=n {
            let weight = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let node = expm((&f * (h * k as f64 / n as f64)).as_ref());
            integral += &node * (weight * h / (3.0 * n as f64));
        }
        let want = expm((&f * h).as_ref()) + &integral * &hm;
        let got = exact_discrete_map(&d, a, w, h);
        let err = (&got - &want).norm_l2() / want.norm_l2();
        assert!(err < 1e-10, "relative error {err:e} at w = {w:?}, h = {h}");
        // F + H is the continuous closed loop of the existing certificate.
        let m = vertex::closed_loop_at(&d, a, w);
        assert!((&(&f + &hm) - &m).norm_l2() == 0.0);
    }
}

/// As h → 0, Γ = e^{(F+H)h} + O(h²‖F‖‖H‖), so `ln ρ(Γ)/h` tends to the spectral abscissa
/// of F + H with an error of the order `h‖F‖‖H‖` (first-order estimate).
#[test]
fn small_h_radius_matches_continuous_abscissa() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let h = 1e-6;
    for w in a.uncertainty.vertices() {
        let (f, hm) = loop_matrices(&d, a, w);
        let abscissa = spectral_abscissa((&f + &hm).as_ref()).unwrap();
        let rho = spectral_radius(exact_discrete_map(&d, a, w, h).as_ref()).unwrap();
        let tol = h * f.norm_l2() * hm.norm_l2();
        assert!(
            (rho.ln() / h - abscissa).abs() <= tol,
            "{} vs {abscissa} (tol {tol})",
            rho.ln() / h
        );
    }
}

/// The paper figures from an independent computation (quoted to 3 digits, hence the
/// ±0.01 / ±1 % tolerances): worst vertex ρ 0.815 at h = 0.07, 1.15 at h = 0.08;
/// rates 3.0 1/s at h = 0.05 and 3.36 1/s at h = 0.001; h_nec ≈ 0.075 s.
#[test]
fn paper_necessary_figures() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    assert!((vertex_radius(&d, a, 0.07) - 0.815).abs() < 0.01);
    assert!((vertex_radius(&d, a, 0.08) - 1.15).abs() < 0.01);
    let opts = SampledOptions::default();
    let at = |h: f64| necessary_check(&d, a, h, &opts).unwrap();
    let c05 = at(0.05);
    assert_eq!(c05.points_checked, 8 + opts.samples);
    assert!((c05.rate_per_second - 3.0).abs() < 0.05, "{c05:?}");
    let c001 = at(0.001);
    assert!(
        (c001.rate_per_second - 3.36).abs() < 0.01 * 3.36,
        "{c001:?}"
    );
    let h_nec = necessary_sample_time_bound(&d, a, &opts).unwrap();
    eprintln!("paper h_nec = {h_nec:.5} s; at 0.05: {c05:?}");
    assert!((h_nec - 0.075).abs() < 0.0025, "{h_nec}");
    // Pinned from both sides: Schur at h_nec(1 − tol), not at h_nec(1 + 2 tol) (the
    // bisection bracket is [h_nec, h_nec/(1 − tol)]).
    let tol = opts.h_tolerance;
    assert!(at(h_nec * (1.0 - tol)).all_schur());
    assert!(at(h_nec).all_schur());
    assert!(!at(h_nec * (1.0 + 2.0 * tol)).all_schur());
}

/// At h = 0.001 the sampled certificate's rate approaches the continuous α* of the
/// common-Lyapunov certificate (≈ 3.37): the sampled loop tends to the continuous one,
/// and α ≤ min(−ln ρ/h, −abscissa) bounds it. Within 5 %: 1 % bisection tolerance of
/// the bound plus the O(h) gap of the functional.
#[test]
fn small_h_rate_approaches_continuous() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let vs = vertex::vertex_closed_loops(&d, a, &a.uncertainty);
    let cont = lmi::max_decay_rate(&vs, 1e-4, 1e-3, &Default::default()).unwrap();
    let alpha_star = cont.best.unwrap().decay_rate;
    let opts = SampledOptions::default();
    let (cert, solves) = max_certified_decay_rate(&d, a, 0.001, &opts).unwrap();
    let cert = cert.expect("certified at h = 0.001");
    eprintln!(
        "h = 0.001: sampled rate {} vs continuous α* {alpha_star} ({solves} solves)",
        cert.decay_rate
    );
    assert!(cert.margins.certifies());
    assert!(
        cert.decay_rate >= 0.95 * alpha_star,
        "{} vs {alpha_star}",
        cert.decay_rate
    );
    assert!(
        cert.decay_rate
            <= necessary_check(&d, a, 0.001, &opts)
                .unwrap()
                .rate_per_second
    );
}

/// Soundness: the LMI (solver + check, the necessary pre-check bypassed) never
/// certifies an h at which some vertex's Γ is not Schur; below h_nec every certificate
/// it does return passes the independent check.
#[test]
fn never_certifies_beyond_the_necessary_bound() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions::default();
    let data = LoopData::new(&d, a).unwrap();
    for h in [0.03, 0.06, 0.076, 0.08, 0.1, 0.15] {
        let out = data.solve_and_verify(h, 0.0, &opts).unwrap();
        let schur = vertex_radius(&d, a, h) < 1.0;
        if let SampledLmiOutcome::Certified(c) = &out {
            assert!(schur, "certified h = {h} where a vertex is not Schur");
            assert!(verify_sampled(&d, a, h, 0.0, &c.variables)
                .unwrap()
                .certifies());
        }
        if !schur {
            assert!(!matches!(out, SampledLmiOutcome::Certified(_)));
        }
    }
    // With the pre-check the public entry refutes without solving.
    let beyond = certify_sample_time(&d, a, 0.09, 0.0, &opts).unwrap();
    assert!(
        matches!(beyond, SampledLmiOutcome::Refuted { spectral_radius, .. } if spectral_radius >= 1.0)
    );
}

/// A corrupted certificate fails the independent check.
#[test]
fn corrupted_certificate_fails_the_check() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions::default();
    let cert = certify_sample_time(&d, a, 0.05, 0.0, &opts)
        .unwrap()
        .certificate()
        .expect("paper certified at h = 0.05");
    assert!(verify_sampled(&d, a, 0.05, 0.0, &cert.variables)
        .unwrap()
        .certifies());
    // P made indefinite along its lowest eigenvector.
    let mut bad = cert.variables.clone();
    let (evals, evecs) = {
        let evd = bad.p.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let d = evd.S().column_vector().to_owned();
        (d, evd.U().to_owned())
    };
    let s = bad.p.nrows();
    let shift = 2.0 * evals[0];
    bad.p = Mat::from_fn(s, s, |i, j| {
        bad.p[(i, j)] - shift * evecs[(i, 0)] * evecs[(j, 0)]
    });
    let m = verify_sampled(&d, a, 0.05, 0.0, &bad).unwrap();
    assert!(!m.certifies() && m.min_eig_p < 0.0, "{m:?}");
    // P perturbed in one entry (still positive definite): the LMIs break.
    let mut bad = cert.variables.clone();
    let big = 100.0 * bad.p.norm_l2();
    bad.p[(0, 0)] += big;
    let m = verify_sampled(&d, a, 0.05, 0.0, &bad).unwrap();
    assert!(!m.certifies() && m.max_lmi_eig > 0.0, "{m:?}");
}

/// The figures of the shipped scenarios (printed; the project goals asserted for the
/// paper: certified at h = 0.05 s and tightness ≥ 0.5).
#[test]
fn report_shipped_scenarios() {
    // h_max to 10 % (each bisection step is a solve): enough to pin the tightness goal.
    let opts = SampledOptions {
        h_tolerance: 0.1,
        ..SampledOptions::default()
    };
    let vertices = SampledOptions {
        samples: 0,
        h_tolerance: 1e-3,
        ..opts
    };
    for (name, text) in [
        ("paper", PAPER),
        ("comparative", COMPARATIVE),
        ("n2m3", N2M3),
    ] {
        let d = design_of(text);
        for a in distinct(&d) {
            let t = std::time::Instant::now();
            let h_nec = necessary_sample_time_bound(&d, a, &vertices).unwrap();
            let (h_max, cert, solves) = largest_certified_sample_time(&d, a, &opts).unwrap();
            let tightness = h_max / h_nec;
            eprintln!(
                "{name} agent {}: h_nec = {h_nec:.5} s (vertices), certified h_max = {h_max:.5} s, \
                 tightness {tightness:.3}; {solves} solves, {:?}",
                a.agent,
                t.elapsed()
            );
            let c = cert.unwrap_or_else(|| panic!("{name}: no certified sample time"));
            assert!(verify_sampled(&d, a, c.sample_time, 0.0, &c.variables)
                .unwrap()
                .certifies());
            assert!(
                c.sample_time <= h_nec * (1.0 + 1e-3),
                "{} > {h_nec}",
                c.sample_time
            );
            // The project's goal: the sufficient condition gives away at most half.
            assert!(tightness >= 0.5, "{name}: tightness {tightness}");
        }
    }
    // The target of the discretization: the paper scenario certified at 20 Hz.
    let d = design_of(PAPER);
    let a = &d.agents[0];
    match certify_sample_time(&d, a, 0.05, 0.0, &opts).unwrap() {
        SampledLmiOutcome::Certified(c) => {
            assert!(verify_sampled(&d, a, 0.05, 0.0, &c.variables)
                .unwrap()
                .certifies());
        }
        other => panic!("paper not certified at h = 0.05 s: {other:?}"),
    }
}

/// Clarabel (the fallback for small blocks) on one decoupled n2m3 axis block: its
/// answer at h = 0.05 s is mapped back and passes the same independent check, and it
/// agrees with the barrier method that the block is feasible there.
#[test]
fn clarabel_solves_a_small_block() {
    // The n2m3 agents on a line (n = 1) along a straight path (m = 1): one 4-state
    // block, the smallest loop there is (a 6-state block takes Clarabel a minute).
    let line = N2M3
        .replace("dimension = 2", "dimension = 1")
        .replace(
            "coefficients = [[1.0, -2.0], [2.0, 1.0], [-0.05, 0.1], [0.001, -0.002]]",
            "coefficients = [[1.0], [2.0]]",
        )
        .replace(
            "offsets = [[0.0, 0.0], [-3.0, 3.0], [-3.0, -3.0]]",
            "offsets = [[0.0], [-3.0], [3.0]]",
        )
        .replace(
            "poles = [-2.0, -2.5, -3.0, -3.5, -4.0, -4.5, -5.0, -5.5, -6.0, -6.5, -7.0, -7.5]",
            "poles = [-2.0, -2.5, -3.0, -3.5]",
        )
        .replace(
            "initial_positions = [[4.0, 4.0], [-4.0, 4.0], [0.0, -4.0]]",
            "initial_positions = [[4.0], [-4.0], [0.0]]",
        )
        .replace(
            "initial_velocities = [[0.0, 0.5], [0.5, 0.0], [0.2, 0.3]]",
            "initial_velocities = [[0.0], [0.5], [0.2]]",
        );
    let d = design_of(&line);
    let a = &d.agents[0];
    let data = LoopData::new(&d, a).unwrap();
    assert_eq!(data.blocks.len(), 1, "one axis, one block");
    assert_eq!(data.blocks[0].index.len(), 4, "n(m + 3) = 4 states");
    let b = &data.blocks[0];
    let opts = SampledOptions::default();
    let eps = opts.margin * b.margin_scale;
    let t = std::time::Instant::now();
    let eps_clarabel = sdp::CLARABEL_MARGIN.max(eps);
    let (status, vars) = sdp::solve_balanced(&b.loops, 0.05, 0.0, eps_clarabel, opts.max_iter);
    eprintln!(
        "clarabel on a {}-state block: {status:?} in {:?}",
        b.index.len(),
        t.elapsed()
    );
    assert!(status.is_solved(), "{status:?}");
    let v = sdp::to_original(&b.balancing, &vars.unwrap());
    let k = b.index.len();
    let sub = |m: &Mat<f64>| Mat::from_fn(k, k, |i, j| m[(b.index[i], b.index[j])]);
    let loops: Vec<_> = data.loops.iter().map(|(f, h)| (sub(f), sub(h))).collect();
    let m = sdp::verify_variables(&loops, 0.05, 0.0, &v).unwrap();
    assert!(m.certifies(), "{m:?}");
    assert!(matches!(
        barrier::solve(&b.loops, 0.05, 0.0, eps),
        barrier::BarrierOutcome::Feasible(_)
    ));
}

/// A first-order loop `x' = −a x − k x_k`: one period maps `x_k` to
/// `Γ(h) = e^{−ah}(1 + k/a) − k/a`, which falls from 1 and is Schur iff Γ > −1, i.e.
/// `h < ln((k + a)/(k − a))/a` (k > a > 0), or `h < 2/k` for a = 0.
pub(super) fn first_order_loop(a: f64, k: f64) -> (Mat<f64>, Mat<f64>) {
    (Mat::from_fn(1, 1, |_, _| -a), Mat::from_fn(1, 1, |_, _| -k))
}

fn first_order_bound(a: f64, k: f64) -> f64 {
    if a == 0.0 {
        2.0 / k
    } else {
        ((k + a) / (k - a)).ln() / a
    }
}

fn scan_options(max_sample_time: f64, h_grid: usize, h_tolerance: f64) -> SampledOptions {
    SampledOptions {
        max_sample_time,
        h_grid,
        h_tolerance,
        ..SampledOptions::default()
    }
}

/// `schur_bound` returns the last passing end `lo` of a bracket that ends within the
/// relative tolerance, so the closed-form bound h* lies in `[lo, lo/(1 − tol)]`.
fn assert_bound(lo: f64, exact: f64, tol: f64) {
    assert!(
        lo <= exact && lo >= exact * (1.0 - tol),
        "bound {lo} against the exact {exact} (tolerance {tol})"
    );
}

/// The Schur bound of first-order loops in closed form, the smallest over several loops,
/// at a tight tolerance (10⁻⁹) and at the default one; a grid of 0 steps is one step.
#[test]
fn necessary_schur_bound_of_first_order_loops_is_exact() {
    let tol = 1e-9;
    for (a, k) in [(0.0, 1.0), (1.0, 3.0), (0.5, 0.9), (2.0, 40.0)] {
        let exact = first_order_bound(a, k);
        for grid in [0, 1, 7, 64] {
            let bound = schur_bound(&[first_order_loop(a, k)], &scan_options(4.0, grid, tol));
            assert_bound(bound.unwrap(), exact, tol);
        }
        let bound = schur_bound(&[first_order_loop(a, k)], &scan_options(4.0, 64, 1e-2));
        assert_bound(bound.unwrap(), exact, 1e-2);
    }
    // Several loops: the smallest bound, wherever its loop is listed.
    let loops = [
        first_order_loop(0.5, 0.9),
        first_order_loop(0.0, 1.5),
        first_order_loop(1.0, 3.0),
    ];
    let bound = schur_bound(&loops, &scan_options(4.0, 16, tol)).unwrap();
    assert_bound(bound, first_order_bound(1.0, 3.0), tol);
}

/// Two loops failing first in the same grid cell (1 s steps, both between 2 and 3 s):
/// the first listed (h* = 2.2222) is the grid's witness, but the second
/// (h* = ln(2.3/0.3) = 2.0369) fails inside the cell, so the bisection must check every
/// loop at each midpoint and change its witness.
#[test]
fn necessary_schur_bound_checks_every_loop_inside_the_cell() {
    let loops = [first_order_loop(0.0, 0.9), first_order_loop(1.0, 1.3)];
    let tol = 1e-9;
    let bound = schur_bound(&loops, &scan_options(4.0, 4, tol)).unwrap();
    assert_bound(bound, first_order_bound(1.0, 1.3), tol);
}

/// No failing grid point: the search's upper limit itself. A loop unstable at every
/// h > 0 (`x' = +x_k`, Γ = 1 + h): 0.
#[test]
fn necessary_schur_bound_ends_at_its_limits() {
    let stable = [first_order_loop(1.0, 3.0)];
    assert_eq!(
        schur_bound(&stable, &scan_options(0.5, 8, 1e-2)).unwrap(),
        0.5
    );
    let unstable = [(Mat::zeros(1, 1), Mat::from_fn(1, 1, |_, _| 1.0))];
    assert_eq!(
        schur_bound(&unstable, &scan_options(1.0, 8, 1e-2)).unwrap(),
        0.0
    );
}

/// A loop that is Schur again after its first failure has h_nec at that first failure:
/// every h below the bound is Schur. A lightly damped oscillator with sampled feedback,
/// `z' = (−σ + iω) z − k z_k` as the real loop F = [−σ ω; −ω −σ], H = −kI (σ = 0.05,
/// ω = 2, k = 1), is Schur on (0, 1.15…), not on (1.15…, 3.0…) and Schur again on
/// (3.0…, 4.4…), where e^{Fh} has turned about once. F and H commute with the rotation,
/// so the eigenvalues of Φ(h) are Γ(h) and its conjugate, Γ(h) = e^{λh}(1 − k/λ) + k/λ
/// with λ = −σ + iω: the edge is bisected here on |Γ| = 1, with no matrix exponential
/// or eigenvalue solver. The grids are finer than the failing window (1.85 s), so the
/// first failing grid point lies in it (a coarser scan cannot see a window it steps
/// over — `schur_bound`'s docs).
#[test]
fn necessary_schur_bound_is_the_first_failure_of_a_loop_stable_again_later() {
    let (sigma, omega, k) = (0.05, 2.0, 1.0);
    let modulus = |h: f64| -> f64 {
        // k/λ = k·conj(λ)/|λ|², e^{λh} = e^{−σh}(cos ωh + i sin ωh).
        let l2 = sigma * sigma + omega * omega;
        let (kr, ki) = (-k * sigma / l2, -k * omega / l2);
        let (er, ei) = (
            (-sigma * h).exp() * (omega * h).cos(),
            (-sigma * h).exp() * (omega * h).sin(),
        );
        let (ar, ai) = (1.0 - kr, -ki);
        let (gr, gi) = (er * ar - ei * ai + kr, er * ai + ei * ar + ki);
        gr.hypot(gi)
    };
    assert!(modulus(1.0) < 1.0 && modulus(2.0) > 1.0 && modulus(3.5) < 1.0);
    let (mut lo, mut hi) = (1.0, 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if modulus(mid) < 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let oscillator = (
        Mat::from_fn(2, 2, |i, j| [[-sigma, omega], [-omega, -sigma]][i][j]),
        Mat::from_fn(2, 2, |i, j| if i == j { -k } else { 0.0 }),
    );
    let tol = 1e-9;
    for grid in [7, 16, 64] {
        let bound = schur_bound(
            std::slice::from_ref(&oscillator),
            &scan_options(8.0, grid, tol),
        )
        .unwrap();
        assert_bound(bound, lo, tol);
    }
}

/// The checked points: the 8 vertices of W in their documented order, then `samples`
/// seeded points inside W, reproducible by seed.
#[test]
fn necessary_check_points_are_the_vertices_then_seeded_points_of_w() {
    let d = design_of(PAPER);
    let w = d.agents[0].uncertainty;
    let pts = check_points(&w, 50, 7);
    assert_eq!(pts.len(), 58);
    assert_eq!(pts[..8], w.vertices());
    assert!(pts[8..].iter().all(|&p| w.contains(p)));
    assert!(pts[8..].iter().all(|p| !w.vertices().contains(p)));
    assert_eq!(pts, check_points(&w, 50, 7));
    assert_ne!(pts[8..], check_points(&w, 50, 8)[8..]);
    // The first sample from SplitMix64(7): lo + u·(hi − lo) per coordinate, in order.
    let mut rng = coreg_design::rng::SplitMix64::new(7);
    let iv = w.intervals();
    for j in 0..3 {
        let u = rng.uniform();
        assert_eq!(pts[8][j], iv[j].lo + u * (iv[j].hi - iv[j].lo));
    }
}

/// `necessary_check`'s figures from an independent computation: the spectral radius of
/// each point's Γ by nalgebra's eigenvalues, the worst of them, whether it is a vertex,
/// and the rate `−ln ρ / h`; and the bound on the vertices alone is at least the bound
/// on all the points.
#[test]
fn necessary_check_reports_the_worst_point() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions {
        samples: 40,
        seed: 3,
        ..SampledOptions::default()
    };
    for h in [0.02, 0.07, 0.09] {
        let check = necessary_check(&d, a, h, &opts).unwrap();
        let radii: Vec<f64> = check_points(&a.uncertainty, 40, 3)
            .iter()
            .map(|&w| {
                let g = exact_discrete_map(&d, a, w, h);
                let g = nalgebra::DMatrix::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)]);
                g.complex_eigenvalues()
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max)
            })
            .collect();
        let (k, worst) = crate::tests::first_max(&radii);
        assert_eq!(check.points_checked, 48);
        assert_eq!(check.sample_time, h);
        assert!(
            (check.worst_spectral_radius - worst).abs() <= 1e-9,
            "{check:?} vs {worst}"
        );
        let pts = check_points(&a.uncertainty, 40, 3);
        assert_eq!(check.worst_w, pts[k]);
        assert_eq!(check.worst_is_vertex, k < 8);
        let rate = -check.worst_spectral_radius.ln() / h;
        assert_eq!(check.rate_per_second, rate);
        assert_eq!(check.all_schur(), worst < 1.0, "h = {h}");
    }
    let all = necessary_sample_time_bound(&d, a, &opts).unwrap();
    let vertices = vertex_sample_time_bound(&d, a, &opts).unwrap();
    assert!(
        vertices >= all * (1.0 - opts.h_tolerance),
        "{vertices} vs {all}"
    );
    let check = necessary_check(&d, a, all, &opts).unwrap();
    assert!(check.all_schur(), "Schur at its own bound");
}

/// The decoupled blocks are the connected components of the union of the loops'
/// sparsity patterns (F and H, every vertex), each listed in increasing state order,
/// the blocks in the order of their first state.
#[test]
fn loop_components_are_the_connected_blocks_of_every_vertex() {
    let s = 5;
    let entry = |i: usize, j: usize| Mat::from_fn(s, s, move |r, c| f64::from((r, c) == (i, j)));
    let zero = Mat::<f64>::zeros(s, s);
    // F couples 0 → 3, H couples 4 → 1 at one vertex; the other couples 3 → 2.
    let loops = [
        (entry(0, 3), entry(4, 1)),
        (zero.clone(), zero.clone()),
        (entry(3, 2), zero.clone()),
    ];
    assert_eq!(components(&loops, s), vec![vec![0, 2, 3], vec![1, 4]]);
    assert_eq!(
        components(&loops[1..2], s),
        (0..s).map(|i| vec![i]).collect::<Vec<_>>()
    );
    // A diagonal entry couples nothing; every off-diagonal entry couples both ways.
    assert_eq!(
        components(&[(entry(2, 2), entry(4, 0))], s),
        vec![vec![0, 4], vec![1], vec![2], vec![3]]
    );
    assert_eq!(components(&[], 3), vec![vec![0], vec![1], vec![2]]);
}

/// With per-axis placement (the n2m3 scenario: n = 2, m = 3) each agent's loop
/// decouples into its n axis blocks of m + 3 states (those of `axis_permutation`); the
/// paper's robust gain couples the axes, so its loop is one block.
#[test]
fn a_per_axis_loop_decouples_into_its_axis_blocks() {
    let d = design_of(N2M3);
    let (n, k) = (d.dimension, d.order + 3);
    let perm = coreg_design::place::axis_permutation(n, d.order);
    for agent in &d.agents {
        let data = LoopData::new(&d, agent).unwrap();
        assert_eq!(data.blocks.len(), n);
        for (axis, block) in data.blocks.iter().enumerate() {
            let mut want: Vec<usize> = perm[axis * k..(axis + 1) * k].to_vec();
            want.sort_unstable();
            assert_eq!(block.index, want, "axis {axis}");
        }
    }
    let paper = design_of(PAPER);
    let data = LoopData::new(&paper, &paper.agents[0]).unwrap();
    assert_eq!(data.blocks.len(), 1);
    assert_eq!(
        data.blocks[0].index,
        (0..paper.dimension * (paper.order + 3)).collect::<Vec<_>>()
    );
}

/// Input the certificate cannot mean is `InvalidData` (no solve), and a rate no vertex
/// allows is refuted by the worst vertex's exact map before any solve: at h = 0.05 the
/// paper's vertices allow about 3 1/s, so α = 10 (e^{−αh} = 0.61) is refuted with the
/// worst vertex radius, recomputed here.
#[test]
fn the_sampled_lmi_refuses_invalid_data_and_refutes_a_rate_no_vertex_allows() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions::default();
    let invalid = SampledLmiOutcome::SolverFailed {
        status: SdpStatus::InvalidData,
    };
    for (h, alpha) in [
        (0.0, 0.0),
        (-0.05, 0.0),
        (f64::NAN, 0.0),
        (f64::INFINITY, 0.0),
        (0.05, -0.1),
        (0.05, f64::NAN),
        (0.05, f64::INFINITY),
    ] {
        assert_eq!(
            certify_sample_time(&d, a, h, alpha, &opts).unwrap(),
            invalid,
            "h = {h}, α = {alpha}"
        );
    }
    let worst = vertex_radius(&d, a, 0.05);
    assert!(worst > (-10.0_f64 * 0.05).exp() && worst < 1.0, "{worst}");
    match certify_sample_time(&d, a, 0.05, 10.0, &opts).unwrap() {
        SampledLmiOutcome::Refuted { spectral_radius, w } => {
            assert!(
                (spectral_radius - worst).abs() <= 1e-12,
                "{spectral_radius} vs {worst}"
            );
            assert!(a.uncertainty.vertices().contains(&w));
            let at_w = spectral_radius_of(&exact_discrete_map(&d, a, w, 0.05));
            assert!((at_w - worst).abs() <= 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert!(certify_sample_time(&d, a, 0.05, 10.0, &opts)
        .unwrap()
        .certificate()
        .is_none());
}

fn spectral_radius_of(m: &Mat<f64>) -> f64 {
    spectral_radius(m.as_ref()).unwrap()
}

/// The rate bound at h is the smaller of the vertices' discrete rate `−ln ρ/h` and the
/// continuous vertex bound `−max abscissa(F + H)`: the first at h = 0.05 (≈ 3 1/s
/// against ≈ 3.4), the second as h → 0.
#[test]
fn the_rate_bound_is_the_smaller_of_the_discrete_and_continuous_bounds() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let data = LoopData::new(&d, a).unwrap();
    let continuous = a
        .uncertainty
        .vertices()
        .iter()
        .map(|&w| {
            let (f, hm) = loop_matrices(&d, a, w);
            -spectral_abscissa((&f + &hm).as_ref()).unwrap()
        })
        .fold(f64::INFINITY, f64::min);
    for h in [0.05, 0.02, 1e-4] {
        let discrete = -vertex_radius(&d, a, h).ln() / h;
        let want = discrete.min(continuous);
        let got = data.rate_bound(h).unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "h = {h}: {got} vs {want}"
        );
    }
    assert!(-vertex_radius(&d, a, 0.05).ln() / 0.05 < continuous);
}

/// The loop data of scalar loops `x' = −a x − k x_k`, one per (a, k), as vertices.
fn scalar_data(loops: &[(f64, f64)]) -> LoopData {
    LoopData::from_loops(
        loops.iter().map(|&(a, _)| [a, 0.0, 0.0]).collect(),
        loops.iter().map(|&(a, k)| first_order_loop(a, k)).collect(),
    )
    .unwrap()
}

/// Whether the LMI (solve and check) certifies the data at (h, α).
fn certifies_at(data: &LoopData, h: f64, alpha: f64) -> bool {
    certificate_at(data, h, alpha).is_some()
}

/// The LMI's certificate at `(h, α)` with the default options, if it certifies.
fn certificate_at(data: &LoopData, h: f64, alpha: f64) -> Option<SampledCertificate> {
    data.certify(h, alpha, &SampledOptions::default())
        .unwrap()
        .certificate()
}

/// The largest of `points` the LMI certifies, after checking that its decisions are
/// monotone on them (certified below some point, not above): the scan the bisections
/// must agree with.
fn scanned_limit(points: &[f64], certified: impl Fn(f64) -> bool) -> f64 {
    let decisions: Vec<bool> = points.iter().map(|&p| certified(p)).collect();
    let first_fail = decisions.iter().position(|&d| !d).unwrap_or(points.len());
    assert!(
        decisions[first_fail..].iter().all(|&d| !d),
        "non-monotone decisions {decisions:?}"
    );
    assert!(first_fail > 0, "nothing certified on {points:?}");
    points[first_fail - 1]
}

/// The h and α searches on scalar loops end where a scan of the same decisions
/// (50 and 40 points) puts the limit, to their tolerances, with a certificate that
/// verifies at the figures reported: `x' = −x_k` (h_nec = 2; the LMI reaches 1.98),
/// `x' = −x − 0.5x_k` (Schur at every h, so the search's upper end 1 itself) and
/// `x' = −x − 3x_k` (h_nec = ln 2). The rate never exceeds the bound at h, and the
/// solve counts are at least one and at most the bisection's steps.
#[test]
fn the_searches_agree_with_a_scan_of_the_lmis_decisions() {
    let opts = SampledOptions::default();
    let tol = opts.h_tolerance;
    for (a, k, hi) in [
        (0.0, 1.0, 2.0),
        (1.0, 0.5, 1.0),
        (1.0, 3.0, first_order_bound(1.0, 3.0)),
    ] {
        let data = scalar_data(&[(a, k)]);
        let (h_max, cert, solves) = largest_h(&data, hi, &opts).unwrap();
        let cert = cert.expect("a certified sample time");
        assert_eq!(cert.sample_time, h_max);
        assert_eq!(cert.decay_rate, 0.0);
        assert!(data
            .verify(h_max, 0.0, &cert.variables)
            .unwrap()
            .certifies());
        assert_eq!(
            cert.margins,
            data.verify(h_max, 0.0, &cert.variables).unwrap()
        );
        assert!(h_max <= hi, "{h_max} beyond {hi}");
        let grid: Vec<f64> = (1..=50).map(|i| hi * f64::from(i) / 50.0).collect();
        let scanned = scanned_limit(&grid, |h| certifies_at(&data, h, 0.0));
        assert!(
            h_max >= scanned * (1.0 - tol),
            "a = {a}, k = {k}: {h_max} against the scan's {scanned}"
        );
        assert!((1..=9).contains(&solves), "{solves} solves");
        for h in [0.05, 0.2, 0.5 * h_max] {
            let bound = data.rate_bound(h).unwrap();
            let (cert, solves, tolerance) = rate_search_against_a_scan(&data, h, &opts);
            let rate = cert.decay_rate;
            assert_eq!(cert.sample_time, h);
            assert!(rate <= bound, "{rate} above the bound {bound}");
            assert!(data.verify(h, rate, &cert.variables).unwrap().certifies());
            assert_refused_a_tolerance_above(&data, h, rate, tolerance);
            assert!((1..=10).contains(&solves), "{solves} solves");
        }
    }
}

/// The bisection's bracket: two tolerances above the rate found, the LMI refuses (unless
/// that is beyond the rate bound, where nothing is certified).
fn assert_refused_a_tolerance_above(data: &LoopData, h: f64, rate: f64, tolerance: f64) {
    let above = rate + 2.0 * tolerance;
    if above < data.rate_bound(h).unwrap() {
        assert!(
            !certifies_at(data, h, above),
            "h = {h}: the LMI still certifies {above}, above the rate {rate} found"
        );
    }
}

/// The certificate's variables were pushed to the largest rate they verify: a tolerance
/// above its rate they no longer do.
fn assert_stretched(data: &LoopData, h: f64, cert: &SampledCertificate, tolerance: f64) {
    let above = cert.decay_rate + 1.01 * tolerance;
    assert!(
        !data.verify(h, above, &cert.variables).unwrap().certifies(),
        "h = {h}: the variables of rate {} verify {above} too",
        cert.decay_rate
    );
}

/// The rate search at h, checked against a scan of the LMI's decisions at 41 points of
/// `[0, bound]`: within `rate_tolerance · bound` of the scan, its variables verifying no
/// further than a tolerance above its rate, its margins those of its variables. Returns
/// the certificate, the solves and the tolerance.
fn rate_search_against_a_scan(
    data: &LoopData,
    h: f64,
    opts: &SampledOptions,
) -> (SampledCertificate, usize, f64) {
    let bound = data.rate_bound(h).unwrap();
    let (cert, solves) = max_rate(data, h, opts).unwrap();
    let cert = cert.expect("a certified rate");
    let rate = cert.decay_rate;
    let grid: Vec<f64> = (0..=40).map(|i| bound * f64::from(i) / 40.0).collect();
    let scanned = scanned_limit(&grid, |alpha| certifies_at(data, h, alpha));
    let tolerance = opts.rate_tolerance * bound;
    assert!(
        rate >= scanned - tolerance,
        "h = {h}: {rate} against {scanned}"
    );
    assert_stretched(data, h, &cert, tolerance);
    assert_eq!(cert.margins, data.verify(h, rate, &cert.variables).unwrap());
    (cert, solves, tolerance)
}

/// The rate search's tolerance is relative to the rate bound also where the bound is far
/// below 1 — `x' = −0.05x_k` (bound ≈ 0.05) at h = 0.5 and 2, and the pair `x' = −0.1x_k`,
/// `x' = −x_k` (bound ≈ 0.1) at h = 1, where the first probe is certified, and at 1.5,
/// where it is not: each is searched to 10⁻² of its bound, agrees with a scan of 40
/// points, is refused two tolerances above, and its variables verify no further.
#[test]
fn the_rate_search_is_as_fine_on_a_slow_loop() {
    let opts = SampledOptions::default();
    let slow = scalar_data(&[(0.0, 0.05)]);
    let pair = scalar_data(&[(0.0, 0.1), (0.0, 1.0)]);
    for (data, h) in [(&slow, 0.5), (&slow, 2.0), (&pair, 1.0), (&pair, 1.5)] {
        let bound = data.rate_bound(h).unwrap();
        assert!(bound > 0.04 && bound <= 0.1, "{bound}");
        let (cert, solves, tolerance) = rate_search_against_a_scan(data, h, &opts);
        let rate = cert.decay_rate;
        assert_refused_a_tolerance_above(data, h, rate, tolerance);
        // The solves counted: the probe at 0.85 × bound, the rate-0 solve if it failed,
        // and, if the rate found is beyond what that first certificate's variables
        // verify, at least one bisection solve that certified it.
        let probe = 0.85 * bound;
        let (first, before) = match data.certify(h, probe, &opts).unwrap().certificate() {
            Some(c) => (c, 1),
            None => (
                data.certify(h, 0.0, &opts).unwrap().certificate().unwrap(),
                2,
            ),
        };
        let beyond_first = !data.verify(h, rate, &first.variables).unwrap().certifies();
        assert!(
            solves >= before + usize::from(beyond_first),
            "h = {h}: {solves} solves"
        );
        if h == 1.5 {
            assert!(
                before == 2 && beyond_first,
                "the probe fails and bisection is needed"
            );
        }
    }
}

/// A coarse rate search (tolerance 5 % of the bound) ends after few solves, some with
/// no bisection at all, so its answer is what the stretches of its certificates reach:
/// each answer agrees with a scan of 40 points to its tolerance and its variables verify
/// no further.
#[test]
fn a_coarse_rate_search_keeps_what_its_stretches_reach() {
    let opts = SampledOptions {
        rate_tolerance: 0.05,
        ..SampledOptions::default()
    };
    let slow = scalar_data(&[(0.0, 0.05)]);
    let pair = scalar_data(&[(0.0, 0.1), (0.0, 1.0)]);
    let unit = scalar_data(&[(0.0, 1.0)]);
    let fast = scalar_data(&[(1.0, 3.0)]);
    for (data, h) in [
        (&slow, 0.5),
        (&slow, 2.0),
        (&pair, 1.0),
        (&pair, 1.5),
        (&unit, 0.2),
        (&fast, 0.2),
    ] {
        rate_search_against_a_scan(data, h, &opts);
    }
}

/// Nothing to certify: an unstable loop has a negative rate bound (no solve) and no
/// certified sample time (every probe refuted); the vertices `x' = −0.1x_k` and
/// `x' = −x_k` at h = 1.8 are both Schur (Γ = 1 − kh = 0.82 and −0.8) but beyond the
/// common LMI (which ends near 1.6), so the probe and the rate-0 solve both fail (two
/// solves).
#[test]
fn the_searches_report_nothing_where_nothing_is_certified() {
    let opts = SampledOptions::default();
    let unstable = scalar_data(&[(-0.5, 0.0)]);
    assert!(unstable.rate_bound(0.1).unwrap() < 0.0);
    assert_eq!(max_rate(&unstable, 0.1, &opts).unwrap(), (None, 0));
    let (h_max, cert, solves) = largest_h(&unstable, 1.0, &opts).unwrap();
    assert_eq!((h_max, cert), (0.0, None));
    assert!(solves >= 7, "{solves}: the bisection to 1 % of 1");
    let pair = scalar_data(&[(0.0, 0.1), (0.0, 1.0)]);
    assert!(pair.rate_bound(1.8).unwrap() > 0.0);
    assert_eq!(max_rate(&pair, 1.8, &opts).unwrap(), (None, 2));
}

/// `stretch` keeps the certificate's variables and rate and ends at the largest h they
/// verify, to the tolerance: they verify there and not a tolerance further (the check is
/// monotone in h for fixed variables, module docs); an upper end they verify is returned
/// exactly, and one at or below the certificate's own h returns it unchanged.
#[test]
fn stretch_ends_where_the_same_variables_stop_verifying() {
    let data = scalar_data(&[(0.0, 1.0)]);
    let cert = certificate_at(&data, 0.5, 0.0).expect("certified at h = 0.5");
    let tol = 1e-3;
    let got = data.stretch(cert.clone(), 2.0, tol).unwrap();
    let verifies = |h: f64| data.verify(h, 0.0, &cert.variables).unwrap().certifies();
    assert!(got.sample_time > 0.5 && got.sample_time < 2.0);
    assert!(verifies(got.sample_time));
    assert!(!verifies(got.sample_time / (1.0 - tol)));
    assert_eq!(got.variables, cert.variables);
    assert_eq!(got.decay_rate, cert.decay_rate);
    assert_eq!(
        got.margins,
        data.verify(got.sample_time, 0.0, &cert.variables).unwrap()
    );
    let exact = data.stretch(cert.clone(), got.sample_time, tol).unwrap();
    assert_eq!(exact.sample_time, got.sample_time);
    assert_eq!(data.stretch(cert.clone(), 0.5, tol).unwrap(), cert);
    assert_eq!(data.stretch(cert.clone(), 0.25, tol).unwrap(), cert);
}

/// The verdict on assembled variables: variables that verify are certified, normalised
/// to `λ_min(P) = 1` with the margins of the normalised variables; variables that fail
/// are a failed check when the solver claimed a solution and a solver failure otherwise.
#[test]
fn the_judgement_normalises_a_certificate_and_names_a_failed_check() {
    let data = scalar_data(&[(1.0, 0.5)]);
    let cert = certificate_at(&data, 0.2, 0.0).expect("certified");
    let p = cert.variables.p[(0, 0)];
    assert!((p - 1.0).abs() <= 1e-15, "λ_min(P) = {p}");
    assert_eq!(cert.p(), &cert.variables.p);
    let big = cert.variables.scaled(8.0);
    let SampledLmiOutcome::Certified(c) = data
        .judge(big.clone(), 0.2, 0.0, SdpStatus::BarrierFeasible)
        .unwrap()
    else {
        panic!("certified");
    };
    assert_eq!(c.variables, big.scaled(1.0 / 8.0));
    assert_eq!(c.margins, data.verify(0.2, 0.0, &c.variables).unwrap());
    assert_eq!(
        (c.sample_time, c.decay_rate, c.solver),
        (0.2, 0.0, SdpStatus::BarrierFeasible)
    );
    let wrong = cert.variables.scaled(-1.0);
    let margins = data.verify(0.2, 0.0, &wrong).unwrap();
    assert_eq!(
        data.judge(wrong.clone(), 0.2, 0.0, SdpStatus::Solved)
            .unwrap(),
        SampledLmiOutcome::CheckFailed {
            status: SdpStatus::Solved,
            margins
        }
    );
    assert_eq!(
        data.judge(wrong, 0.2, 0.0, SdpStatus::MaxIterations)
            .unwrap(),
        SampledLmiOutcome::SolverFailed {
            status: SdpStatus::MaxIterations
        }
    );
}

/// Loops beyond `max_lmi_states` get the necessary side only: the check at h and the
/// vertex bound as `necessary_check` and `necessary_sample_time_bound` (vertices only,
/// tolerance 10⁻³) give them, no solve, no certificate, h_max and rate 0.
#[test]
fn a_loop_beyond_the_lmi_size_gets_the_necessary_side_only() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let opts = SampledOptions {
        samples: 16,
        max_lmi_states: 11,
        ..SampledOptions::default()
    };
    let report = certify_sampled_loop(&d, a, 0.05, Some(0.5), &opts).unwrap();
    assert_eq!(report.agent, a.agent);
    assert_eq!(
        report.necessary,
        necessary_check(&d, a, 0.05, &opts).unwrap()
    );
    let vertices_only = SampledOptions {
        samples: 0,
        h_tolerance: 1e-3,
        ..opts
    };
    assert_eq!(
        report.necessary_bound,
        necessary_sample_time_bound(&d, a, &vertices_only).unwrap()
    );
    assert_necessary_side_only(&report);
}

/// A loop report with the necessary side only: no solve, nothing certified.
fn assert_necessary_side_only(report: &SampledLoopReport) {
    assert_eq!(
        (
            report.certified_h_max,
            report.tightness,
            report.rate_at_h,
            report.solves
        ),
        (0.0, 0.0, 0.0, 0)
    );
    assert!(report.certificate_h_max.is_none() && report.certificate_at_h.is_none());
}

/// The pre-check refutes exactly the rates the worst vertex's exact map excludes,
/// `ρ(Γ(h)) ≥ e^{−αh}`: for `x' = −x − 0.5x_k` at h = 0.2 (Γ = 1.5e^{−0.2} − 0.5, rate
/// bound `−ln Γ / h` = 1.586) a rate 1 % below the bound is solved, not refuted, and one
/// 1 % above is refuted with the closed-form radius.
#[test]
fn the_pre_check_refutes_exactly_the_rates_the_exact_map_excludes() {
    let data = scalar_data(&[(1.0, 0.5)]);
    let opts = SampledOptions::default();
    let (h, gamma) = (0.2, 1.5 * (-0.2_f64).exp() - 0.5);
    let bound = -gamma.ln() / h;
    assert!(!matches!(
        data.certify(h, 0.99 * bound, &opts).unwrap(),
        SampledLmiOutcome::Refuted { .. }
    ));
    match data.certify(h, 1.01 * bound, &opts).unwrap() {
        SampledLmiOutcome::Refuted {
            spectral_radius, ..
        } => {
            assert!(
                (spectral_radius - gamma).abs() <= 1e-14,
                "{spectral_radius}"
            );
        }
        other => panic!("{other:?}"),
    }
}

/// A loop of three decoupled states (three scalar loops on the diagonal, one vertex) is
/// solved block by block and assembled into one certificate of the full loop (P, U, Y
/// of 3 × 3 and N of 6 × 3, block diagonal) that the check accepts.
#[test]
fn decoupled_blocks_are_assembled_into_one_certificate() {
    let diag = |d: [f64; 3]| Mat::from_fn(3, 3, |i, j| if i == j { d[i] } else { 0.0 });
    let data = LoopData::from_loops(
        vec![[0.0; 3]],
        vec![(diag([-1.0, -2.0, -0.5]), diag([-0.5, -1.0, -0.25]))],
    )
    .unwrap();
    assert_eq!(data.blocks.len(), 3);
    let cert = certificate_at(&data, 0.2, 0.0).expect("certified");
    let v = &cert.variables;
    assert_eq!((v.p.nrows(), v.u.nrows(), v.y.nrows()), (3, 3, 3));
    assert_eq!((v.n.nrows(), v.n.ncols()), (6, 3));
    assert!(data.verify(0.2, 0.0, v).unwrap().certifies());
    assert_eq!(v.p[(0, 1)], 0.0);
    // The worst status over the blocks: every block by the barrier method.
    assert_eq!(cert.solver, SdpStatus::BarrierFeasible);
}

/// A block of two states, interleaved with a scalar one (states 0 and 2 coupled, 1
/// apart): each block's variables, N's lower half included, land at the block's own rows
/// and columns of the whole loop, and the assembled variables verify.
#[test]
fn a_two_state_block_is_assembled_at_its_own_rows() {
    let f = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) | (2, 2) => -1.0,
        (0, 2) => 0.5,
        (2, 0) => -0.5,
        (1, 1) => -2.0,
        _ => 0.0,
    });
    let hm = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) | (2, 2) => -0.5,
        (2, 0) => -0.25,
        (1, 1) => -1.0,
        _ => 0.0,
    });
    let data = LoopData::from_loops(vec![[0.0; 3]], vec![(f, hm)]).unwrap();
    assert_eq!(data.blocks.len(), 2);
    let cert = certificate_at(&data, 0.2, 0.0).expect("certified");
    let v = &cert.variables;
    assert!(data.verify(0.2, 0.0, v).unwrap().certifies());
    // Nothing couples state 1 to the block {0, 2}, in any variable.
    for m in [&v.p, &v.u, &v.y] {
        assert_eq!(
            (m[(0, 1)], m[(1, 0)], m[(1, 2)], m[(2, 1)]),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert_ne!(m[(0, 2)], 0.0);
    }
    for top in [0, 3] {
        assert_eq!(
            (v.n[(top, 1)], v.n[(top + 1, 0)], v.n[(top + 1, 2)]),
            (0.0, 0.0, 0.0)
        );
        assert_ne!(v.n[(top + 2, 0)], 0.0, "N's {top}-row half couples 2 to 0");
    }
}

/// The public entry points are their searches on the agent's own loop, and the loop
/// report is assembled from its parts as documented: the necessary check at h, the
/// vertex-only bound bisected to 0.1 %, h_max below the vertex bound, the tightness, and
/// the rate at h from one solve at `min(target, 0.95 × the exact map's rate)` — or, if
/// that fails, the rate search — with every solve counted; a loop above
/// `max_lmi_states` gets the necessary side only. The tiny scenario's three-state loop
/// makes each a fraction of a second.
#[test]
fn the_entry_points_are_their_searches_on_the_agents_loop() {
    let d = design_of(TINY);
    let a = &d.agents[0];
    let opts = SampledOptions {
        samples: 20,
        h_tolerance: 5e-2,
        rate_tolerance: 5e-2,
        ..SampledOptions::default()
    };
    let data = LoopData::new(&d, a).unwrap();
    let vertex_bound = vertex_sample_time_bound(&d, a, &opts).unwrap();
    let searched_h = largest_h(&data, vertex_bound, &opts).unwrap();
    assert!(searched_h.0 > 0.0 && searched_h.1.is_some());
    assert_eq!(
        largest_certified_sample_time(&d, a, &opts).unwrap(),
        searched_h
    );
    let vertices_only = SampledOptions {
        samples: 0,
        h_tolerance: 1e-3,
        ..opts
    };
    let necessary_bound = necessary_sample_time_bound(&d, a, &vertices_only).unwrap();
    let mut branches = [false, false];
    // At h = 0.05 the one solve certifies (at the ceiling, and at a target below it); at
    // half of h_max it does not, and the rate is searched.
    for (h, targets) in [
        (0.05, &[None, Some(0.05)][..]),
        (0.5 * searched_h.0, &[None][..]),
    ] {
        assert_eq!(
            certify_sample_time(&d, a, h, 0.5, &opts).unwrap(),
            data.certify(h, 0.5, &opts).unwrap()
        );
        let cert = data.certify(h, 0.0, &opts).unwrap().certificate().unwrap();
        assert_eq!(
            verify_sampled(&d, a, h, 0.3, &cert.variables).unwrap(),
            data.verify(h, 0.3, &cert.variables).unwrap()
        );
        let searched_rate = max_rate(&data, h, &opts).unwrap();
        assert!(searched_rate.0.is_some());
        if h == 0.05 {
            assert_eq!(
                max_certified_decay_rate(&d, a, h, &opts).unwrap(),
                searched_rate
            );
        }
        for &target in targets {
            let report = certify_sampled_loop(&d, a, h, target, &opts).unwrap();
            let necessary = necessary_check(&d, a, h, &opts).unwrap();
            assert_eq!(report.agent, 1);
            assert_eq!(report.necessary, necessary);
            assert_eq!(report.necessary_bound, necessary_bound);
            assert_eq!(report.certified_h_max, searched_h.0);
            assert_eq!(report.certificate_h_max, searched_h.1);
            assert_eq!(report.tightness, searched_h.0 / necessary_bound);
            let ceiling = 0.95 * necessary.rate_per_second;
            let alpha = target.map_or(ceiling, |t| t.min(ceiling));
            match data.certify(h, alpha, &opts).unwrap().certificate() {
                Some(c) => {
                    branches[0] = true;
                    assert_eq!(report.rate_at_h, alpha);
                    assert_eq!(report.certificate_at_h, Some(c));
                    assert_eq!(report.solves, searched_h.2 + 1);
                }
                None => {
                    branches[1] = true;
                    let rate = searched_rate.0.as_ref().map(|c| c.decay_rate);
                    assert_eq!(Some(report.rate_at_h), rate);
                    assert_eq!(report.certificate_at_h, searched_rate.0);
                    assert_eq!(report.solves, searched_h.2 + 1 + searched_rate.1);
                }
            }
        }
    }
    assert_eq!(branches, [true, true], "both ways to the rate at h");
    let necessary_only = SampledOptions {
        max_lmi_states: 2,
        ..opts
    };
    let report = certify_sampled_loop(&d, a, 0.05, None, &necessary_only).unwrap();
    assert_eq!(
        report.necessary,
        necessary_check(&d, a, 0.05, &opts).unwrap()
    );
    assert_eq!(report.necessary_bound, necessary_bound);
    assert_necessary_side_only(&report);
    // The open loop (zero gain; γ1 > 0 makes the plant unstable) is Schur at no h:
    // h_nec = 0, nothing is solved or certified, and the tightness is 0, not 0/0.
    let mut open = d.clone();
    open.agents[0].gain = Mat::zeros(a.gain.nrows(), a.gain.ncols());
    let report = certify_sampled_loop(&open, &open.agents[0], 0.05, None, &opts).unwrap();
    assert!(!report.necessary.all_schur());
    assert_eq!(report.necessary_bound, 0.0);
    assert_necessary_side_only(&report);
    // Three states are not above a limit of three.
    let at_limit = SampledOptions {
        max_lmi_states: 3,
        ..opts
    };
    assert!(
        certify_sampled_loop(&d, a, 0.05, None, &at_limit)
            .unwrap()
            .certified_h_max
            > 0.0
    );
}

/// Absolute figures, which a scan of the LMI's own decisions cannot give (a conservative
/// solver agrees with its own scan): on first-order loops the functional is nearly
/// exact, so the certified h_max and rate at h = 0.05 are within 5 % of the exact
/// limits — `x' = −x_k`: h_nec = 2 and the bound ≈ 1 (certified 1.98 and 0.993 on
/// 2026-12-24); `x' = −x − 3x_k`: h_nec = ln 2 and the bound ≈ 4 (0.666 and 3.98).
#[test]
fn on_first_order_loops_the_certified_figures_are_near_the_exact_limits() {
    let opts = SampledOptions::default();
    for (a, k) in [(0.0, 1.0), (1.0, 3.0)] {
        let data = scalar_data(&[(a, k)]);
        let exact = first_order_bound(a, k);
        let (h_max, _, _) = largest_h(&data, exact, &opts).unwrap();
        assert!(
            h_max >= 0.95 * exact,
            "a = {a}, k = {k}: h_max {h_max} of {exact}"
        );
        let bound = data.rate_bound(0.05).unwrap();
        let (cert, _) = max_rate(&data, 0.05, &opts).unwrap();
        let rate = cert.expect("a certified rate").decay_rate;
        assert!(
            rate >= 0.95 * bound,
            "a = {a}, k = {k}: rate {rate} of {bound}"
        );
    }
}

/// `loop_matrices` splits the vertex closed loop `Ā + B̄K` into the part acting on the
/// current state and the held part, at the documented rows and columns: on the paper's
/// design (n = 3: the agent state is the first 2n = 6 entries) `F + H = Ā + B̄K`, F's
/// lower-left block (the internal model's input 𝒢2C) is zero and that block is held in
/// H, while F keeps Ā's upper-left A and lower-right 𝒢1 and H's other blocks are B̄K's.
#[test]
fn the_loop_is_split_into_current_and_held_parts_at_the_agent_state() {
    let d = design_of(PAPER);
    let a = &d.agents[0];
    let w = [0.5, -1.0, 0.25];
    let (f, hm) = loop_matrices(&d, a, w);
    let (abar, bbar) = coreg_design::internal_model::augmented_plant(
        3,
        1,
        a.nominal.perturbed(w),
        &d.internal_model,
    );
    let bk = &bbar * &a.gain;
    let s = abar.nrows();
    assert_eq!((s, f.nrows(), hm.nrows()), (12, 12, 12));
    let mut held_input = 0.0_f64;
    for i in 0..s {
        for j in 0..s {
            let lower_left = i >= 6 && j < 6;
            let tol = 1e-12 * (abar[(i, j)].abs() + bk[(i, j)].abs()).max(1.0);
            assert!((f[(i, j)] + hm[(i, j)] - abar[(i, j)] - bk[(i, j)]).abs() <= tol);
            if lower_left {
                assert_eq!(f[(i, j)], 0.0, "F ({i}, {j})");
                held_input = held_input.max(abar[(i, j)].abs());
            } else {
                assert_eq!(f[(i, j)], abar[(i, j)], "F ({i}, {j})");
                assert_eq!(hm[(i, j)], bk[(i, j)], "H ({i}, {j})");
            }
        }
    }
    assert!(
        held_input > 0.0,
        "the internal model's input block is not empty"
    );
}

/// Schur stability is strict: a worst radius of exactly 1 is not, the next float below is.
#[test]
fn a_worst_radius_of_exactly_one_is_not_schur() {
    let check = |rho: f64| crate::tests::vertex_check(0.1, rho);
    assert!(!check(1.0).all_schur());
    assert!(check(1.0 - f64::EPSILON / 2.0).all_schur());
    assert!(!check(f64::INFINITY).all_schur());
}
