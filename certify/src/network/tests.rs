//! Tests of the discrete network certificate: reference radii of the paper scenario,
//! the sparse monodromy against brute-force dense products, the rigorous bound against
//! exact radii, structural failures by name, and the 1,000-agent ring.

use super::monodromy::{dwell_transition, period_monodromy, Law};
use super::radius::{exact, norm_bound, RadiusLimits};
use super::*;
use crate::report::components_text;
use crate::tests::{design_and_network, paper_with_subgraphs, COMPARATIVE, PAPER};
use coreg_design::discrete::{estimator_step_gain, observer_step_injection, transition_matrices};
use coreg_design::linalg::{expm, kron};
use coreg_design::rng::SplitMix64;
use coreg_design::scenario::Edge;
use faer::Mat;

fn discrete(d: &Design, net: &Network, part: Part, h: f64) -> DiscreteFloquet {
    let o = NetworkOptions::at_sample_time(h);
    match discrete_floquet(d, net, part, &o).expect("eigenvalues converge") {
        DiscreteOutcome::Monodromy(f) => f,
        other => panic!("no monodromy at h = {h}: {other:?}"),
    }
}

#[test]
fn paper_discrete_radii_match_the_independent_reference() {
    // Independent Python evaluation of the discrete law, printed to 4 decimals (rounding
    // ±5e-5); the brief asks for agreement to 1e-3, far above the f64 error of either
    // computation (≈ 1e-13 for these 8- and 4-state products).
    let (d, net) = design_and_network(PAPER);
    let reference = [
        (0.001, 0.7219, 0.2369),
        (0.01, 0.7216, 0.2332),
        (0.05, 0.7253, 0.2327),
        (0.1, 0.7192, 0.4477),
    ];
    for (h, obs, est) in reference {
        let o = discrete(&d, &net, Part::Observer, h);
        let e = discrete(&d, &net, Part::Estimator, h);
        assert_eq!(o.floquet.radius.method, RadiusMethod::ExactDense);
        assert!(
            (o.floquet.spectral_radius - obs).abs() <= 1e-3,
            "observer at h = {h}: {} vs {obs}",
            o.floquet.spectral_radius
        );
        assert!(
            (e.floquet.spectral_radius - est).abs() <= 1e-3,
            "estimator at h = {h}: {} vs {est}",
            e.floquet.spectral_radius
        );
        assert!((o.floquet.period - 0.6).abs() < 1e-12);
        assert_eq!(o.steps_per_dwell as f64, (0.1 / h).round());
    }
    // h → 0: the law's neighbour terms are held over a step, global error O(h). The
    // h = 0.01 reference differs from the continuous one by ≤ 4.1e-3 (estimator), so
    // C ≈ 0.41 per second and at h = 0.001 the difference is ≈ 4e-4: 1e-3 bounds it with
    // a factor 2 to spare.
    let o = discrete(&d, &net, Part::Observer, 0.001);
    let e = discrete(&d, &net, Part::Estimator, 0.001);
    let oc = observer_floquet(&d, &net).expect("converges");
    let ec = estimator_floquet(&d, &net).expect("converges");
    assert!(
        (oc.spectral_radius - 0.7219).abs() < 1e-3 && (ec.spectral_radius - 0.2373).abs() < 1e-3
    );
    assert!((o.floquet.spectral_radius - oc.spectral_radius).abs() <= 1e-3);
    assert!((e.floquet.spectral_radius - ec.spectral_radius).abs() <= 1e-3);
}

#[test]
fn paper_network_certifies_with_the_margin_stated() {
    let (d, net) = design_and_network(PAPER);
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    for c in [&r.observer_certificate, &r.estimator_certificate] {
        assert_eq!(c.verdict(), Verdict::Pass, "{}", c.evidence());
        let m = c.margin.expect("margin");
        // δ = 1 − e^{−0.01 · 0.6}.
        assert!((m.delta - (1.0 - (-0.006f64).exp())).abs() < 1e-15);
        let text = c.evidence();
        assert!(
            text.contains("δ = ") && text.contains("h = 0.001"),
            "{text}"
        );
        // Four agents: small enough for the dense eigenvalues, and the text says so.
        match &c.discrete {
            DiscreteOutcome::Monodromy(d) => {
                assert_eq!(d.floquet.radius.method, RadiusMethod::ExactDense);
            }
            other => panic!("{other:?}"),
        }
        assert!(text.contains("(exact dense eigenvalues)"), "{text}");
    }
}

#[test]
fn an_incommensurate_sample_time_is_not_certified() {
    let (d, net) = design_and_network(PAPER);
    let o = NetworkOptions::at_sample_time(0.03);
    let c = certify_part(&d, &net, Part::Observer, &o).expect("eigenvalues converge");
    assert_eq!(c.verdict(), Verdict::NotCertified);
    assert!(matches!(
        c.discrete,
        DiscreteOutcome::NotCommensurate { .. }
    ));
    assert!(c.evidence().contains("aperiodic"), "{}", c.evidence());
    let bad = NetworkOptions::at_sample_time(-1.0);
    let c = certify_part(&d, &net, Part::Estimator, &bad).expect("no eigenvalues needed");
    assert!(matches!(
        c.discrete,
        DiscreteOutcome::InvalidSampleTime { .. }
    ));
}

/// A random graph on `n` agents: leader links and agent links (mostly undirected, some
/// directed), random weights.
fn random_graph(rng: &mut SplitMix64, n: usize) -> Graph {
    let mut edges = Vec::new();
    for to in 1..=n {
        if rng.uniform() < 0.3 {
            edges.push(Edge {
                from: 0,
                to,
                weight: 0.2 + 2.0 * rng.uniform(),
            });
        }
    }
    for _ in 0..rng.below(n + 1) {
        let (a, b) = (1 + rng.below(n), 1 + rng.below(n));
        if a == b {
            continue;
        }
        let w = 0.2 + 2.0 * rng.uniform();
        edges.push(Edge {
            from: a,
            to: b,
            weight: w,
        });
        if rng.uniform() < 0.8 {
            edges.push(Edge {
                from: b,
                to: a,
                weight: w,
            });
        }
    }
    Graph { agents: n, edges }
}

/// The full dense step matrix of `part` for `g` at h, straight from the module-doc
/// formulas (adjacency and Laplacian of the scenario module).
fn brute_step(d: &Design, g: &Graph, part: Part, h: f64) -> Mat<f64> {
    let n = g.agents;
    let adj = g.adjacency();
    match part {
        Part::Observer => {
            let k = d.order + 1;
            let ell: Vec<f64> = (0..k).map(|r| d.chi[(r, 0)]).collect();
            let (e, _) = transition_matrices(d.order, h);
            let mut s = Mat::zeros(n * k, n * k);
            for i in 1..=n {
                let di: f64 = (0..=n).filter(|&j| j != i).map(|j| adj[(i, j)]).sum();
                let q = observer_step_injection(&ell, d.observer_mu, di, h);
                let b = (i - 1) * k;
                for r in 0..k {
                    for c in 0..k {
                        s[(b + r, b + c)] += e[r][c];
                    }
                    // q_i Σ_j a_ij π(η̃_j − η̃_i) − q_i a_i0 π η̃_i
                    for j in (1..=n).filter(|&j| j != i) {
                        s[(b + r, (j - 1) * k)] += adj[(i, j)] * q[r];
                        s[(b + r, b)] -= adj[(i, j)] * q[r];
                    }
                    s[(b + r, b)] -= adj[(i, 0)] * q[r];
                }
            }
            s
        }
        Part::Estimator => {
            let (l, _) = g.laplacian_and_leader_matrix();
            Mat::from_fn(n, n, |i, j| {
                let dp: f64 = l[(i, i)];
                let gi = estimator_step_gain(d.estimator_mu, dp, h);
                f64::from(u8::from(i == j)) - gi * l[(i, j)]
            })
        }
    }
}

#[test]
fn sparse_monodromy_equals_the_brute_force_dense_product() {
    let mut rng = SplitMix64(1477);
    for (text, label) in [(PAPER, "m = 1"), (COMPARATIVE, "m = 2")] {
        let (d, _) = design_and_network(text);
        for case in 0..12 {
            let n = 2 + rng.below(5);
            let k_graphs = 1 + rng.below(4);
            let steps = 1 + rng.below(6);
            let h = 0.005 + 0.1 * rng.uniform();
            let graphs: Vec<Graph> = (0..k_graphs).map(|_| random_graph(&mut rng, n)).collect();
            let refs: Vec<&Graph> = graphs.iter().collect();
            for part in [Part::Observer, Part::Estimator] {
                let size = brute_step(&d, &graphs[0], part, h).nrows();
                let mut want = Mat::<f64>::identity(size, size);
                for g in &graphs {
                    let s = brute_step(&d, g, part, h);
                    for _ in 0..steps {
                        want = &s * &want;
                    }
                }
                let got = period_monodromy(&d, &refs, part, Law::Discrete { h, steps });
                let diff = (got.m.to_dense() - &want).norm_max();
                // Both are products of the same f64 step matrices in different orders
                // (binary powering vs repeated multiplication): each differs from the
                // exact product by ≤ the tracked ∞-norm bound `got.err` resp. a similar
                // amount, so 2·err (plus 1e-15 for the zero-error case) must cover it.
                let tol = 2.0 * got.err + 1e-15 * want.norm_max().max(1.0);
                assert!(
                    diff <= tol,
                    "{label} case {case} {part:?}: dense product off by {diff:e} (tol {tol:e})"
                );
            }
        }
    }
}

/// The dense generator of `part` for `g` (continuous time, per axis), from the module-doc
/// formulas: the observer's `I_N ⊗ ξ − μ (H ⊗ ℓ e₁ᵀ)` with `H = L + diag(a_i0)`, the
/// estimator's `−μ' L`.
fn brute_generator(d: &Design, g: &Graph, part: Part) -> Mat<f64> {
    let n = g.agents;
    let (l, leader) = g.laplacian_and_leader_matrix();
    match part {
        Part::Observer => {
            let k = d.order + 1;
            let xi = &d.exosystem.xi;
            let ell_e1 = Mat::from_fn(k, k, |r, c| if c == 0 { d.chi[(r, 0)] } else { 0.0 });
            kron(Mat::<f64>::identity(n, n).as_ref(), xi.as_ref())
                - kron(leader.as_ref(), ell_e1.as_ref()) * d.observer_mu
        }
        Part::Estimator => Mat::from_fn(n, n, |i, j| -d.estimator_mu * l[(i, j)]),
    }
}

#[test]
fn the_continuous_monodromy_equals_the_dense_exponential_product() {
    // Random graphs (directed links, weights ≠ 1, triangles: no sign symmetry of a
    // bipartite union hides a wrong coupling sign) against the product of dense
    // exponentials of the full generators. expm is accurate to ≈ 1e-13 relative on these
    // small, moderately scaled generators, so 1e-10 · ‖Φ‖ leaves a wide margin.
    let mut rng = SplitMix64(2022);
    for (text, label) in [(PAPER, "m = 1"), (COMPARATIVE, "m = 2")] {
        let (d, _) = design_and_network(text);
        for case in 0..12 {
            let n = 2 + rng.below(5);
            let k_graphs = 1 + rng.below(4);
            let duration = 0.02 + 0.2 * rng.uniform();
            let graphs: Vec<Graph> = (0..k_graphs).map(|_| random_graph(&mut rng, n)).collect();
            let refs: Vec<&Graph> = graphs.iter().collect();
            for part in [Part::Observer, Part::Estimator] {
                let size = brute_generator(&d, &graphs[0], part).nrows();
                let mut want = Mat::<f64>::identity(size, size);
                for g in &graphs {
                    want = expm((brute_generator(&d, g, part) * duration).as_ref()) * &want;
                }
                let got = period_monodromy(&d, &refs, part, Law::Continuous { duration });
                let diff = (got.m.to_dense() - &want).norm_max();
                let tol = 1e-10 * want.norm_max().max(1.0);
                assert!(
                    diff <= tol,
                    "{label} case {case} {part:?}: off by {diff:e} (tol {tol:e})"
                );
            }
        }
    }
}

#[test]
fn the_sparse_bound_is_above_the_exact_radius_and_tight_for_large_p() {
    let (d, _) = design_and_network(PAPER);
    let mut rng = SplitMix64(2022);
    let limits = RadiusLimits {
        exact_max_states: 0,
        max_nonzeros: 1 << 22,
        max_work: 1 << 30,
        max_power: 1 << 20,
    };
    let mut worst_ratio = 1.0f64;
    let mut observer_ratio = 1.0f64;
    for case in 0..40 {
        let n = 2 + rng.below(6);
        let graphs: Vec<Graph> = (0..1 + rng.below(4))
            .map(|_| random_graph(&mut rng, n))
            .collect();
        let refs: Vec<&Graph> = graphs.iter().collect();
        let h = 0.01 + 0.05 * rng.uniform();
        for part in [Part::Observer, Part::Estimator] {
            let deflate = part == Part::Estimator;
            let phi = period_monodromy(&d, &refs, part, Law::Discrete { h, steps: 3 });
            let rho = exact(&phi, deflate).expect("eigenvalues").upper;
            let b = norm_bound(&phi, deflate, &limits);
            // The bound is rigorous for the exact ρ; the eigenvalue routine's own error
            // (backward stable, ≈ 1e-15 ‖Φ‖ for these ≤ 14-state matrices, amplified at
            // most to ≈ 1e-8 for defective eigenvalues ≈ √(1e-15)) is what 1e-7 allows.
            assert!(
                b.upper >= rho - 1e-7,
                "case {case} {part:?}: bound {} < ρ {rho}",
                b.upper
            );
            assert!(
                b.lower <= rho + 1e-7,
                "case {case} {part:?}: lower {} > ρ {rho}",
                b.lower
            );
            if rho > 0.5 {
                worst_ratio = worst_ratio.max(b.upper / rho);
            }
            if !deflate && rho > 0.5 && rho < 1.0 - 1e-6 {
                observer_ratio = observer_ratio.max(b.upper / rho);
            }
        }
    }
    // ‖Φ^p‖^{1/p} → ρ like C^{1/p}. Without deflation (the observer, asymptotically
    // stable cases) p reaches 2^20 and C^{1/p} − 1 ≈ ln C / 2^20 ≲ 1e-4 for C ≲ 1e40.
    // With deflation `Φ^p − 1vᵀ` is a difference of O(1) numbers: once ρ₂^p nears the
    // rounding allowance ε ≈ 1e-13 the bound stops improving at ≈ ρ₂ (C + 1)^{1/p},
    // p ≈ ln ε / ln ρ₂ (≥ 32 for ρ₂ > 0.5), so within (2C)^{1/32} ≲ 1.03 for C ≲ 1.
    assert!(
        observer_ratio < 1.0 + 1e-4,
        "observer bound / ρ up to {observer_ratio}"
    );
    assert!(worst_ratio < 1.03, "bound / ρ up to {worst_ratio}");
}

/// A dense `Φ` as a tracked sparse matrix with no error.
fn tracked(m: Mat<f64>) -> super::sparse::Tracked {
    let n = m.nrows();
    super::sparse::Tracked {
        m: super::sparse::Csr::from_blocks(n, &[((0..n).collect(), m)]),
        err: 0.0,
    }
}

#[test]
fn the_trace_lower_bound_is_tight_where_the_spectrum_is_known_exactly() {
    // Matrices whose entries are exact binary numbers and whose radius is known exactly:
    // the bounds must hold against it to the last bit (lower ≤ ρ ≤ upper) and the trace
    // bound must reach it: |tr Φ^p − c| = n' ρ^p exactly for these spectra.
    let limits = RadiusLimits {
        exact_max_states: 0,
        max_nonzeros: 1 << 20,
        max_work: 1 << 30,
        max_power: 1 << 10,
    };
    let c = 0.75;
    // c·I₃: tr Φ = 3c at p = 1.
    let scaled = Mat::from_fn(3, 3, |i, j| if i == j { c } else { 0.0 });
    // c times a rotation by 90°: eigenvalues ±ic, tr Φ = 0, tr Φ² = −2c². Only the
    // second power gives a lower bound.
    let rotation = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => c,
        (1, 0) => -c,
        _ => 0.0,
    });
    // (1 − c)/4·11ᵀ + c·I₄ (rows sum to 1), deflated: eigenvalue 1 on 1 removed, the
    // other three are c.
    let averaging = Mat::from_fn(4, 4, |i, j| (1.0 - c) / 4.0 + if i == j { c } else { 0.0 });
    // c·I₁₀₀₀ as a thousand 1 × 1 blocks: the trace's rounding allowance γ(1000)·tr Φ
    // (≈ 1000u relative) is far above the root's margin (16u), so the lower bound holds
    // against ρ = c only because that allowance is subtracted, not added.
    let blocks: Vec<(Vec<usize>, Mat<f64>)> = (0..1000)
        .map(|i| (vec![i], Mat::from_fn(1, 1, |_, _| c)))
        .collect();
    let large = super::sparse::Tracked {
        m: super::sparse::Csr::from_blocks(1000, &blocks),
        err: 0.0,
    };
    let b = norm_bound(&large, false, &limits);
    assert!(
        b.lower <= c && b.lower >= c * (1.0 - 1e-12),
        "c·I₁₀₀₀: {b:?}"
    );
    for (name, m, deflate) in [
        ("c·I", scaled, false),
        ("rotation", rotation, false),
        ("averaging", averaging, true),
    ] {
        let b = norm_bound(&tracked(m), deflate, &limits);
        assert!(b.lower <= c && b.upper >= c, "{name}: {b:?}");
        // The trace bound loses only the rounding slack: γ(n)·|diagonal| and the
        // root's 16u margin, far below 1e-13 relative.
        assert!(b.lower >= c * (1.0 - 1e-13), "{name}: {b:?}");
    }
}

#[test]
fn a_tracked_error_widens_both_bounds_and_is_reported_as_the_allowance() {
    // c·I₃ known only to within e (‖computed − exact‖_∞ ≤ e), at p = 1 only: the upper
    // bound is (c + e)(1 + 16u), the trace bound loses n·e of 3c (and its rounding), and
    // the allowance reported is e relative to the norm without it, e/c.
    let limits = RadiusLimits {
        exact_max_states: 0,
        max_nonzeros: 1 << 20,
        max_work: 1 << 30,
        max_power: 1,
    };
    let (c, e) = (0.75, 1e-3);
    let mut phi = tracked(Mat::from_fn(3, 3, |i, j| if i == j { c } else { 0.0 }));
    phi.err = e;
    let b = norm_bound(&phi, false, &limits);
    assert_eq!(b.method, RadiusMethod::NormBound { power: 1 });
    assert!((b.upper / (c + e) - 1.0).abs() <= 1e-14, "{b:?}");
    assert!((b.lower / (c - e) - 1.0).abs() <= 1e-14, "{b:?}");
    assert!((b.allowance / (e / c) - 1.0).abs() <= 1e-12, "{b:?}");
}

#[test]
fn the_squarings_follow_a_jordan_block_to_the_power_limit_and_stop_at_zero() {
    // Φ = [c 1; 0 c]: ‖Φ^p‖_∞ = c^p + p c^{p−1} exactly, so the bound at power p is
    // c (1 + p/c)^{1/p}, improving with every squaring: the power reported is the limit.
    let c = 0.5;
    let jordan = tracked(Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (i, j) if i == j => c,
        _ => 0.0,
    }));
    let at_power = |p: usize| c * (1.0 + p as f64 / c).powf(1.0 / p as f64);
    let limits = |max_power: usize, max_work: usize| RadiusLimits {
        exact_max_states: 0,
        max_nonzeros: 1 << 20,
        max_work,
        max_power,
    };
    for max_power in [4, 1 << 10] {
        let b = norm_bound(&jordan, false, &limits(max_power, 1 << 30));
        assert_eq!(b.method, RadiusMethod::NormBound { power: max_power });
        // The entries of Φ^p are exact binary numbers up to p = 2^10 (c^p, p c^{p−1}
        // and their rescalings by powers of two), so the bound is the closed form times
        // the tracked error's share, (1 + allowance)^{1/p}, and the root's margin.
        let want = at_power(max_power) * (1.0 + b.allowance).powf(1.0 / max_power as f64);
        assert!((b.upper / want - 1.0).abs() <= 1e-12, "{b:?} vs {want}");
    }
    // A work limit equal to the first product's work allows it (the limit is on work
    // beyond it).
    let work = jordan.m.product_work(&jordan.m);
    let b = norm_bound(&jordan, false, &limits(4, work));
    assert_eq!(b.method, RadiusMethod::NormBound { power: 4 }, "{b:?}");
    let b = norm_bound(&jordan, false, &limits(4, work - 1));
    assert_eq!(b.method, RadiusMethod::NormBound { power: 1 }, "{b:?}");
    // A nilpotent Φ: Φ² = 0, so the bound at p = 2 is the tracked error alone.
    let nilpotent = tracked(Mat::from_fn(
        2,
        2,
        |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 },
    ));
    let b = norm_bound(&nilpotent, false, &limits(1 << 10, 1 << 30));
    assert!(b.upper <= 1e-7 && b.lower == 0.0, "{b:?}");
}

/// Paper text with agent 4 never linked to anyone (its links redirected).
fn paper_without_agent_4() -> String {
    PAPER
        .replace(
            "edges = [{ between = [3, 4] }]",
            "edges = [{ between = [2, 3] }]",
        )
        .replace(
            "edges = [{ between = [1, 4] }]",
            "edges = [{ between = [1, 3] }]",
        )
}

#[test]
fn an_isolated_agent_fails_the_estimator_claim_by_name() {
    let (d, net) = design_and_network(&paper_without_agent_4());
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    let c = &r.estimator_certificate;
    assert_eq!(c.verdict(), Verdict::Fail);
    match &c.outcome {
        PartOutcome::Disconnected { isolated, .. } => assert_eq!(isolated, &vec![4]),
        other => panic!("{other:?}"),
    }
    assert!(
        c.evidence().contains("agent(s) 4 isolated"),
        "{}",
        c.evidence()
    );
    // Brauer's deflation keeps the second unit eigenvalue (agent 4's own row e_4ᵀ):
    // ρ = 1 up to the eigenvalue routine's rounding, continuous and discrete.
    let f = c.discrete.floquet().expect("monodromy");
    assert!(
        (f.floquet.spectral_radius - 1.0).abs() < 1e-12,
        "{}",
        f.floquet.spectral_radius
    );
    assert!((c.continuous.spectral_radius - 1.0).abs() < 1e-12);
}

#[test]
fn agents_linked_only_to_each_other_fail_the_observer_claim() {
    // Union: 0 → 1, 0 → 2, 1 — 2, 3 — 4: agents 3, 4 never hear the leader.
    let text = PAPER
        .replace(
            "edges = [{ between = [2, 3] }]",
            "edges = [{ between = [1, 2] }]",
        )
        .replace(
            "edges = [{ from = 0, to = 3 }]",
            "edges = [{ from = 0, to = 2 }]",
        )
        .replace(
            "edges = [{ between = [1, 4] }]",
            "edges = [{ between = [1, 2] }]",
        );
    let (d, net) = design_and_network(&text);
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    let c = &r.observer_certificate;
    assert_eq!(c.verdict(), Verdict::Fail);
    assert_eq!(c.outcome, PartOutcome::Unreachable { agents: vec![3, 4] });
    assert!(
        c.evidence().contains("agent(s) 3, 4 not reachable"),
        "{}",
        c.evidence()
    );
    let f = c.discrete.floquet().expect("monodromy");
    assert!(f.floquet.spectral_radius >= 1.0 - 1e-12);
}

#[test]
fn the_thousand_agent_ring_fails_on_the_rate_minimum() {
    // m = 1 and μ = μ' = 10 from the paper design (the per-axis analysis does not depend
    // on n or on the design's agent list); h = 0.01, τ = 0.1.
    let (d, _) = design_and_network(PAPER);
    let net = crate::network::ring_network(1000, 0.1);
    let r = certify_network_with(&d, &net, &NetworkOptions::at_sample_time(0.01))
        .expect("no dense eigenvalues at this size");
    assert!(r.assumption_1() && r.assumption_2());
    for c in [&r.observer_certificate, &r.estimator_certificate] {
        let f = c.discrete.floquet().expect("τ/h = 10");
        assert!(matches!(
            f.floquet.radius.method,
            RadiusMethod::NormBound { .. }
        ));
        assert!(
            matches!(c.outcome, PartOutcome::BelowMinimum { .. }),
            "{:?}: {}",
            c.part,
            c.evidence()
        );
        assert_eq!(c.verdict(), Verdict::Fail);
        assert!(
            c.evidence().contains("below the required minimum"),
            "{}",
            c.evidence()
        );
        assert!(f.floquet.rate_per_second < 0.01);
    }
}

#[test]
fn paper_sample_time_bound_is_the_dwell() {
    // Every reference radius up to h = τ = 0.1 is far below 1 − δ ≈ 0.994.
    let (d, net) = design_and_network(PAPER);
    let b = network_sample_time_bound(&d, &net, &NetworkOptions::for_design(&d), 1.0, 50)
        .expect("eigenvalues converge");
    let best = b.largest.expect("h = τ passes");
    assert!((best.sample_time - 0.1).abs() < 1e-15);
    assert_eq!(b.limited_by, SampleTimeLimit::Cap);
    assert!((best.observer.0.upper - 0.7192).abs() < 1e-3);
}

#[test]
fn with_a_longer_dwell_the_observer_limits_the_sample_time() {
    // Paper schedule with τ = 0.5 s: the observer's step is not contractive for every h
    // (its own coupling is exact but the neighbours' messages are held), the estimator's
    // is (non-negative entries, unit row sums). The scan h = τ/q finds the first
    // passing q; whichever part fails at τ/(q−1) must include the observer and not the
    // estimator.
    let (d, net) = design_and_network(PAPER);
    let Network::Switching { subgraphs, .. } = net else {
        unreachable!("the paper network switches")
    };
    let net = Network::Switching {
        subgraphs,
        dwell: 0.5,
    };
    let b = network_sample_time_bound(&d, &net, &NetworkOptions::for_design(&d), 1.0, 100)
        .expect("eigenvalues converge");
    let best = b.largest.expect("a small enough h passes");
    let q = (0.5 / best.sample_time).round();
    assert!(
        q > 1.0 && (0.5 / best.sample_time - q).abs() < 1e-9,
        "{}",
        best.sample_time
    );
    assert_eq!(b.limited_by, SampleTimeLimit::Parts(vec![Part::Observer]));
    let next = b.next_larger.expect("the failing larger h");
    assert!((next.sample_time - 0.5 / (q - 1.0)).abs() < 1e-12);
    assert!(next.observer.0.upper > 1.0 - Margin::new(0.01, 3.0).delta);
    assert!(next.estimator.0.upper < 1.0);
}

#[test]
fn a_static_network_has_one_step_per_period() {
    // The paper's union as a static graph: Φ_h is the single step matrix, period h; its
    // radius equals that of the brute-force step (8 states: eigenvalue rounding ≈ 1e-15,
    // 1e-12 allows for the non-normal step).
    let (d, net) = design_and_network(PAPER);
    let stat = Network::Static(net.union());
    for h in [0.001, 0.05] {
        for part in [Part::Observer, Part::Estimator] {
            let f = discrete(&d, &stat, part, h);
            assert_eq!(f.steps_per_dwell, 1);
            assert!((f.floquet.period - h).abs() < 1e-18);
            let mut s = brute_step(&d, &net.union(), part, h);
            if part == Part::Estimator {
                let n = s.nrows();
                s = Mat::from_fn(n, n, |i, j| s[(i, j)] - 1.0 / n as f64);
            }
            let want = coreg_design::linalg::spectral_radius(s.as_ref()).expect("eigenvalues");
            assert!(
                (f.floquet.spectral_radius - want).abs() < 1e-12,
                "{part:?} h = {h}"
            );
            assert!(f.floquet.spectral_radius < 1.0);
        }
    }
}

/// A graph on `agents` agents with unit-weight directed edges `from → to`.
fn graph(agents: usize, edges: &[(usize, usize)]) -> Graph {
    Graph {
        agents,
        edges: edges
            .iter()
            .map(|&(from, to)| Edge {
                from,
                to,
                weight: 1.0,
            })
            .collect(),
    }
}

#[test]
fn reachability_follows_the_edge_direction() {
    // Each expected set is read off the drawing: an agent is reachable iff a directed
    // path 0 → … → i exists.
    // (a) 0 → 1, 0 → 2, 1 — 2, 3 — 4: agents 3 and 4 both have incoming edges (from each
    // other), but no path from the leader enters {3, 4}.
    let a = graph(4, &[(0, 1), (0, 2), (1, 2), (2, 1), (3, 4), (4, 3)]);
    assert_eq!(unreachable_from_leader(&a), vec![3, 4]);
    assert_eq!(agent_components(&a), vec![vec![1, 2], vec![3, 4]]);
    assert_eq!(components_text(&agent_components(&a)), "{1, 2} {3, 4}");
    // (b) a reversed leader edge 1 → 0 (the scenario reader refuses it, see
    // `certify::tests::a_reversed_leader_edge_is_refused_by_the_reader`), plus 0 → 2:
    // agent 1 talks to the leader but hears no one, agent 2 hears the leader.
    assert_eq!(
        unreachable_from_leader(&graph(2, &[(1, 0), (0, 2)])),
        vec![1]
    );
    // The reversed edge alone reaches nobody.
    assert_eq!(unreachable_from_leader(&graph(2, &[(1, 0)])), vec![1, 2]);
    // (c) the directed chain 0 → 1 → 2 → 3 → 4: only agent 1 hears the leader, yet every
    // agent is reachable (through 1, 2, 3 in turn) — and not along the reversed chain.
    assert!(unreachable_from_leader(&graph(4, &[(0, 1), (1, 2), (2, 3), (3, 4)])).is_empty());
    assert_eq!(
        unreachable_from_leader(&graph(4, &[(0, 1), (2, 1), (3, 2), (4, 3)])),
        vec![2, 3, 4]
    );
    // (d) 0 → 1, 4 → 3, 3 → 2: agent 2's only incoming edge comes from 3, whose only
    // incoming edge comes from 4, which hears no one: 2, 3, 4 unreachable.
    let d = graph(4, &[(0, 1), (4, 3), (3, 2)]);
    assert_eq!(unreachable_from_leader(&d), vec![2, 3, 4]);
    assert_eq!(components_text(&agent_components(&d)), "{1} {2, 3, 4}");
    // No edges: nobody is reachable; no agents: nothing to report.
    assert_eq!(unreachable_from_leader(&graph(3, &[])), vec![1, 2, 3]);
    assert!(unreachable_from_leader(&graph(0, &[])).is_empty());
}

/// Union 0 → 1, 0 → 2, 1 — 2, 3 — 4 (case (a) of
/// [`reachability_follows_the_edge_direction`]) as a scenario.
fn agents_3_4_cut_off() -> String {
    paper_with_subgraphs(&[
        "edges = [{ from = 0, to = 1 }]",
        "edges = [{ between = [1, 2] }]",
        "edges = [{ from = 0, to = 2 }]",
        "edges = [{ between = [3, 4] }]",
    ])
}

#[test]
fn assumption_2_needs_undirected_links_and_a_connected_union() {
    // Paper: every agent link two-way, union 1 — 2 — 3 — 4 — 1 connected.
    let (d, net) = design_and_network(PAPER);
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    assert!(r.directed_links.is_empty() && r.agent_components.len() == 1);
    assert!(r.assumption_2());
    assert!(r.assumption_1());
    assert_eq!(r.agent_components_text(), "{1, 2, 3, 4}");
    // A directed link 3 → 4 (subgraph 4, index 3) in a union that stays connected
    // (1 — 2 — 3 → 4 — 1): only the direction condition fails.
    let (d, net) = design_and_network(&PAPER.replace(
        "edges = [{ between = [3, 4] }]",
        "edges = [{ from = 3, to = 4 }]",
    ));
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    assert_eq!(
        r.directed_links,
        vec![DirectedLink {
            subgraph: 3,
            from: 3,
            to: 4
        }]
    );
    assert_eq!(r.agent_components.len(), 1);
    assert!(!r.assumption_2());
    // Every link two-way but the union split into {1, 2} and {3, 4}: only the
    // connectivity condition fails.
    let (d, net) = design_and_network(&agents_3_4_cut_off());
    let r = certify_network(&d, &net).expect("eigenvalues converge");
    assert!(r.directed_links.is_empty());
    assert_eq!(r.agent_components, vec![vec![1, 2], vec![3, 4]]);
    assert_eq!(r.agent_components_text(), "{1, 2} {3, 4}");
    assert!(!r.assumption_2());
    assert_eq!(r.unreachable_agents, vec![3, 4]);
    assert!(!r.assumption_1());
}

/// `Floquet::converges` is `ρ < 1`, strictly: a radius of exactly 1 (an isolated agent's
/// mode, see `an_agent_that_never_hears_anyone_fails_assumption_1`) does not contract.
#[test]
fn a_monodromy_converges_only_below_radius_one() {
    let at = |rho: f64| Floquet {
        spectral_radius: rho,
        period: 0.6,
        rate_per_second: -rho.ln() / 0.6,
        radius: RadiusFigure {
            upper: rho,
            lower: rho,
            method: RadiusMethod::ExactDense,
            allowance: 0.0,
        },
    };
    assert!(at(0.72).converges());
    assert!(at(1.0 - f64::EPSILON).converges());
    assert!(!at(1.0).converges());
    assert!(!at(1.3).converges());
    // The paper's continuous observer monodromy (ρ ≈ 0.72) contracts.
    let (d, net) = design_and_network(PAPER);
    assert!(certify_network(&d, &net)
        .expect("eigenvalues")
        .observer
        .converges());
}

/// The defaults are the documented ones (`NetworkOptions::at_sample_time`'s contract),
/// and the parts are named as the deployment summary names them.
#[test]
fn the_defaults_and_names_are_the_documented_ones() {
    let o = NetworkOptions::at_sample_time(0.002);
    assert_eq!(o.sample_time, 0.002);
    assert_eq!(o.min_rate, 0.01);
    assert_eq!(o.commensurate_tolerance, 1e-9);
    assert_eq!(o.exact_max_states, 400);
    assert_eq!(o.max_nonzeros, 1_500_000);
    assert_eq!(o.max_work, 50_000_000);
    assert_eq!(o.max_power, 1_048_576, "p ≤ 2^20");
    let (d, _) = design_and_network(PAPER);
    assert_eq!(
        NetworkOptions::for_design(&d),
        NetworkOptions::at_sample_time(0.001)
    );
    assert_eq!(Part::Observer.as_str(), "observer");
    assert_eq!(Part::Estimator.as_str(), "estimator");
}

/// A sample time of 0 (or NaN, or negative) is refused as such, not reported as a dwell
/// that is no whole number of samples; a dwell of exactly 100 samples counts 100.
#[test]
fn samples_per_dwell_refuse_a_zero_sample_time_by_name() {
    for h in [0.0, -1e-3, f64::NAN] {
        assert!(
            matches!(
                steps_per_dwell(0.1, h, 1e-9),
                Err(DiscreteOutcome::InvalidSampleTime { .. })
            ),
            "h = {h}"
        );
    }
    assert!(matches!(steps_per_dwell(0.1, 0.001, 1e-9), Ok(100)));
    assert!(matches!(
        steps_per_dwell(0.1, 0.003, 1e-9),
        Err(DiscreteOutcome::NotCommensurate { .. })
    ));
}

#[test]
fn commensurability_is_judged_relative_to_the_sample_count() {
    // The tolerance is on |τ/h − q| relative to τ/h: at q = 100 and tolerance 1e-9 a
    // ratio off by 5e-8 (5e-10 relative) is whole, one off by 2e-7 (2e-9) is not.
    assert!(matches!(
        steps_per_dwell(0.1, 0.1 / (100.0 + 5e-8), 1e-9),
        Ok(100)
    ));
    assert!(matches!(
        steps_per_dwell(0.1, 0.1 / (100.0 + 2e-7), 1e-9),
        Err(DiscreteOutcome::NotCommensurate { .. })
    ));
    // More samples per dwell than a usize counts are refused, not saturated: 2^52 is
    // counted exactly, 2^64 (one more than usize::MAX on a 64-bit target) is not.
    let two = |e: i32| 2f64.powi(e);
    assert!(matches!(steps_per_dwell(1.0, two(-52), 1e-9), Ok(q) if q == 1usize << 52));
    if usize::BITS == 64 {
        assert!(matches!(
            steps_per_dwell(1.0, two(-64), 1e-9),
            Err(DiscreteOutcome::NotCommensurate { .. })
        ));
    }
}

#[test]
fn a_static_network_refuses_an_invalid_sample_time_by_name() {
    let (d, net) = design_and_network(PAPER);
    let union = Network::Static(net.union());
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        for part in [Part::Observer, Part::Estimator] {
            let opts = NetworkOptions::at_sample_time(h);
            let outcome = discrete_floquet(&d, &union, part, &opts).expect("no eigenvalues");
            assert!(
                matches!(outcome, DiscreteOutcome::InvalidSampleTime { sample_time } if sample_time.to_bits() == h.to_bits()),
                "h = {h} {part:?}: {outcome:?}"
            );
        }
    }
    // A valid one gives the one-step monodromy.
    let opts = NetworkOptions::at_sample_time(0.01);
    assert!(matches!(
        discrete_floquet(&d, &union, Part::Observer, &opts).expect("no eigenvalues"),
        DiscreteOutcome::Monodromy(_)
    ));
}

#[test]
fn a_failure_is_refuted_only_when_the_radius_is_proved_above_the_limit() {
    // The paper's observer at 1 ms, with r_min chosen so that the admissible radius
    // e^{−r_min T} falls just below, just above, or between the radius's bounds.
    let (d, net) = design_and_network(PAPER);
    let base = NetworkOptions::at_sample_time(0.001);
    let radius_of = |opts: &NetworkOptions| {
        let c = certify_part(&d, &net, Part::Observer, opts).expect("no eigenvalue failure");
        let f = c.discrete.floquet().expect("a monodromy").floquet.clone();
        (f.radius, f.period)
    };
    let rate_for = |limit: f64, period: f64| -limit.ln() / period;
    let outcome = |opts: NetworkOptions| {
        certify_part(&d, &net, Part::Observer, &opts)
            .expect("no eigenvalue failure")
            .outcome
    };
    // Exact radius ρ (lower = upper): a limit below ρ is a proved failure, above it a pass.
    let (exact, period) = radius_of(&base);
    assert_eq!(exact.lower, exact.upper);
    let rho = exact.upper;
    let at = |limit: f64, opts: NetworkOptions| NetworkOptions {
        min_rate: rate_for(limit, period),
        ..opts
    };
    assert_eq!(
        outcome(at(rho * (1.0 - 1e-6), base)),
        PartOutcome::BelowMinimum { refuted: true }
    );
    assert_eq!(outcome(at(rho * (1.0 + 1e-6), base)), PartOutcome::Met);
    // The sparse bounds (no dense eigenvalues): lower < ρ < upper; a limit between the
    // lower bound and the upper one fails without proof, one below the lower bound is
    // refuted.
    let sparse = NetworkOptions {
        exact_max_states: 0,
        ..base
    };
    let (bounds, _) = radius_of(&sparse);
    assert!(
        bounds.lower < rho && rho < bounds.upper,
        "{bounds:?} vs ρ {rho}"
    );
    assert_eq!(
        outcome(at(0.5 * (bounds.lower + bounds.upper), sparse)),
        PartOutcome::BelowMinimum { refuted: false }
    );
    assert_eq!(
        outcome(at(bounds.lower * (1.0 - 1e-6), sparse)),
        PartOutcome::BelowMinimum { refuted: true }
    );
}

#[test]
fn a_cap_below_the_dwell_skips_the_larger_divisions_uncounted() {
    // Paper network (dwell 0.1 s), cap 30 ms: 0.1, 0.05 and 0.1/3 exceed it and are not
    // evaluated; 25 ms (q = 4) is the first candidate, and it passes (on this network
    // both parts pass up to the dwell itself, `paper_sample_time_bound_is_the_dwell`), so
    // it is the bound, limited by the cap, after one candidate.
    let (d, net) = design_and_network(PAPER);
    let opts = NetworkOptions::at_sample_time(0.001);
    let b = network_sample_time_bound(&d, &net, &opts, 0.03, 10).expect("no eigenvalues");
    assert_eq!(b.cap, 0.03);
    assert_eq!(
        b.largest.as_ref().map(|c| c.sample_time),
        Some(0.025),
        "{b:?}"
    );
    assert_eq!(b.limited_by, SampleTimeLimit::Cap);
    assert_eq!(b.next_larger, None);
    assert_eq!(b.candidates_checked, 1);
}

#[test]
fn the_ring_network_is_the_documented_schedule() {
    // n = 5: the leader reaches agent 1 in the first subgraph; the ring links i — i+1
    // go to subgraph (i − 1) mod 3 and the closing link 5 — 1 to the second; every
    // link both ways, weight 1, dwell as given.
    let Network::Switching { subgraphs, dwell } = ring_network(5, 0.25) else {
        panic!("a switching network");
    };
    assert_eq!(dwell, 0.25);
    let pairs = |g: &Graph| {
        assert_eq!(g.agents, 5);
        assert!(g.edges.iter().all(|e| e.weight == 1.0));
        let mut p: Vec<(usize, usize)> = g.edges.iter().map(|e| (e.from, e.to)).collect();
        p.sort_unstable();
        p
    };
    let both = |links: &[(usize, usize)]| {
        let mut p: Vec<(usize, usize)> =
            links.iter().flat_map(|&(a, b)| [(a, b), (b, a)]).collect();
        p.sort_unstable();
        p
    };
    let mut first = both(&[(1, 2), (4, 5)]);
    first.insert(0, (0, 1));
    assert_eq!(subgraphs.len(), 3);
    assert_eq!(pairs(&subgraphs[0]), first);
    assert_eq!(pairs(&subgraphs[1]), both(&[(2, 3), (5, 1)]));
    assert_eq!(pairs(&subgraphs[2]), both(&[(3, 4)]));
}

#[test]
fn self_loops_edges_into_the_leader_and_unknown_agents_are_not_links() {
    // A graph built by hand (not through a validated scenario) may hold edges the
    // scenario refuses; the transition ignores them, as the Laplacian ignores
    // self-loops, instead of indexing out of range: every part and law gives exactly
    // the transition of the graph without them.
    let (d, _) = design_and_network(PAPER);
    let clean = graph(4, &[(0, 1), (1, 2), (2, 1), (3, 4)]);
    let mut dirty = clean.clone();
    dirty
        .edges
        .extend(graph(4, &[(2, 2), (3, 0), (1, 5), (6, 1), (0, 0)]).edges);
    for part in [Part::Observer, Part::Estimator] {
        for law in [
            Law::Continuous { duration: 0.1 },
            Law::Discrete { h: 0.01, steps: 10 },
        ] {
            assert_eq!(
                dwell_transition(&d, &dirty, part, law),
                dwell_transition(&d, &clean, part, law),
                "{part:?} {law:?}"
            );
        }
    }
}
