//! Unit tests of the sampled-data barrier method: its pieces against the matrix-product
//! LMI, its layout against the encoding's, its Newton system against finite differences
//! of the barrier function, and its three outcomes on loops whose answer is known
//! (a loop that is not Schur, or whose shifted rate is unstable, has no certificate, so
//! "feasible" there would be a false certificate).

use super::*;
use crate::sampled::sdp::verify_variables;
use crate::sampled::tests::first_order_loop;

/// The rank-2 pieces reproduce the matrix-product LMI exactly (linear map check on
/// a seeded random x: both are linear in x, so one generic point suffices up to
/// rounding, ~1e-12 relative).
#[test]
fn pieces_match_matrix_products() {
    let s = 4;
    let mut rng = coreg_design::rng::SplitMix64(7);
    let mut r = || rng.uniform() - 0.5;
    let f = Mat::from_fn(s, s, |_, _| r());
    let hm = Mat::from_fn(s, s, |_, _| r());
    let prob = Problem::new(&[(f, hm)], 0.03, 0.7);
    let x: Vec<f64> = (0..prob.lay.nvars()).map(|_| r()).collect();
    let v = prob.lay.unpack(&x);
    for (spec, (an, tau0)) in prob.specs.iter().zip(&prob.data) {
        let (l0, lh) = lmi_pair(an, &v, prob.h);
        let want = if *tau0 { l0 } else { lh };
        let got = pieces_matrix(spec, &x);
        let err = (&got - &want).norm_l2();
        assert!(err < 1e-12 * want.norm_l2().max(1.0), "{err}");
    }
    // The five box cones: P − I, cI − P, cI − U, Y, cI − Y, as D_x G = sign · Σ x_i A_i.
    let q = 3 * s;
    assert_eq!(prob.specs.len(), 2 * 2 + 5);
    let eye = Mat::<f64>::identity(s, s);
    let boxes = [
        (1.0, &v.p),
        (-1.0, &v.p),
        (-1.0, &v.u),
        (1.0, &v.y),
        (-1.0, &v.y),
    ];
    for (spec, (sign, z)) in prob.specs[4..].iter().zip(boxes) {
        assert_eq!(spec.sign, sign);
        assert!(!spec.has_t);
        let got = pieces_matrix(spec, &x);
        assert!((&got - z).norm_l2() <= 1e-15 * z.norm_l2(), "box cone");
        assert_eq!(spec.gens, eye);
    }
    for spec in &prob.specs[..4] {
        assert_eq!((spec.sign, spec.has_t, spec.gens.nrows()), (-1.0, true, q));
    }
    // The cone matrices: −He(L)/2 − tI, then the boxes with their constants.
    let t = 0.375;
    let cones = prob.cones(&x, t);
    for (g, (an, tau0)) in cones.iter().zip(&prob.data) {
        let (l0, lh) = lmi_pair(an, &v, prob.h);
        let l = if *tau0 { l0 } else { lh };
        let want = Mat::from_fn(q, q, |i, j| {
            -0.5 * (l[(i, j)] + l[(j, i)]) - if i == j { t } else { 0.0 }
        });
        assert!((g - &want).norm_l2() <= 1e-15 * want.norm_l2());
    }
    let c = &eye * UPPER;
    let want = [&v.p - &eye, &c - &v.p, &c - &v.u, v.y.clone(), &c - &v.y];
    for (g, w) in cones[4..].iter().zip(&want) {
        assert_eq!(g, w);
    }
}

/// A strictly feasible point of a two-state problem away from the solver's start
/// (N ≠ 0), with t one unit below the smallest LMI eigenvalue.
fn interior_point(prob: &Problem) -> (Vec<f64>, f64) {
    let lay = &prob.lay;
    let mut rng = coreg_design::rng::SplitMix64::new(91);
    let mut x: Vec<f64> = (0..lay.nvars())
        .map(|_| 0.05 * (rng.uniform() - 0.5))
        .collect();
    for i in 0..lay.s {
        x[lay.p(i, i)] = 2.0;
        x[lay.u(i, i)] = 0.5;
        x[lay.y(i, i)] = 0.1;
    }
    let lo = prob
        .cones(&x, 0.0)
        .iter()
        .zip(&prob.specs)
        .filter(|(_, spec)| spec.has_t)
        .flat_map(|(g, _)| g.self_adjoint_eigenvalues(Side::Lower).unwrap())
        .fold(f64::INFINITY, f64::min);
    (x, lo - 1.0)
}

/// The Newton system is the gradient and Hessian of `f(x, t) = −τt − Σ log det G`:
/// against central differences of the barrier (gradient) and of the gradient
/// (Hessian), step δ = 1e-5. Their error is O(δ²·f‴) ≈ 1e-10 relative plus rounding
/// ε·|f|/δ ≈ 1e-10, so 1e-6 relative to the largest entry is a loose, derived bound.
#[test]
fn the_newton_system_is_the_barriers_gradient_and_hessian() {
    let mut rng = coreg_design::rng::SplitMix64::new(92);
    let mut r = || rng.uniform() - 0.5;
    let s = 2;
    let loops: Vec<_> = (0..2)
        .map(|_| {
            (
                Mat::from_fn(s, s, |_, _| r()),
                Mat::from_fn(s, s, |_, _| r()),
            )
        })
        .collect();
    let prob = Problem::new(&loops, 0.1, 0.5);
    let (x, t) = interior_point(&prob);
    let m = prob.lay.nvars();
    let tau = 3.0;
    let value = |z: &[f64]| -> f64 {
        let (phi, _) = prob.barrier(&z[..m], z[m]).expect("inside the domain");
        -tau * z[m] + phi
    };
    let gradient = |z: &[f64]| -> Vec<f64> {
        let (_, fs) = prob.barrier(&z[..m], z[m]).expect("inside the domain");
        prob.newton_system(&fs, tau).0
    };
    let mut z = x.clone();
    z.push(t);
    let (_, fs) = prob.barrier(&x, t).unwrap();
    let (g, hess) = prob.newton_system(&fs, tau);
    assert_eq!((g.len(), hess.nrows(), hess.ncols()), (m + 1, m + 1, m + 1));
    let delta = 1e-5;
    let shifted = |i: usize, d: f64| {
        let mut w = z.clone();
        w[i] += d;
        w
    };
    let gmax = g.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let hmax = (0..=m)
        .flat_map(|i| (0..=m).map(move |j| (i, j)))
        .fold(0.0_f64, |a, (i, j)| a.max(hess[(i, j)].abs()));
    for i in 0..=m {
        let fd = (value(&shifted(i, delta)) - value(&shifted(i, -delta))) / (2.0 * delta);
        assert!(
            (g[i] - fd).abs() <= 1e-6 * gmax,
            "gradient {i}: {} vs {fd}",
            g[i]
        );
        let (gp, gm) = (gradient(&shifted(i, delta)), gradient(&shifted(i, -delta)));
        for j in 0..=m {
            let fd = (gp[j] - gm[j]) / (2.0 * delta);
            assert!(
                (hess[(j, i)] - fd).abs() <= 1e-6 * hmax,
                "Hessian ({j}, {i}): {} vs {fd}",
                hess[(j, i)]
            );
        }
    }
    // Outside the domain (t above every LMI eigenvalue) there is no barrier value, nor
    // where a cone is not finite (t = −∞ puts +∞ on the LMI cones' diagonals).
    assert!(prob.barrier(&x, t + 1e6).is_none());
    assert!(prob.barrier(&x, f64::NEG_INFINITY).is_none());
}

/// Whether balanced variables clear every cone by `margin`: each LMI below −margin and
/// inside the box `I ⪯ P ⪯ cI`, `U ⪯ cI`, `0 ⪯ Y ⪯ cI`.
fn clears_by(
    loops: &[(Mat<f64>, Mat<f64>)],
    h: f64,
    alpha: f64,
    margin: f64,
    v: &SampledVariables,
) -> bool {
    let eigs = |m: &Mat<f64>| m.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let lmi_ok = lmi_margin(loops, h, alpha, v) > margin;
    let lo = |m: &Mat<f64>| eigs(m).into_iter().fold(f64::INFINITY, f64::min);
    let hi = |m: &Mat<f64>| eigs(m).into_iter().fold(f64::NEG_INFINITY, f64::max);
    lmi_ok
        && lo(&v.p) >= 1.0
        && hi(&v.p) <= UPPER
        && hi(&v.u) <= UPPER
        && lo(&v.y) >= 0.0
        && hi(&v.y) <= UPPER
}

/// The smallest margin by which the LMI cones of `v` clear zero: the largest t with every
/// `L_c(v) ⪯ −tI` (the barrier's objective at `v`).
fn lmi_margin(loops: &[(Mat<f64>, Mat<f64>)], h: f64, alpha: f64, v: &SampledVariables) -> f64 {
    let mut worst = f64::INFINITY;
    for (f, hm) in loops {
        for theta in thetas(alpha, h) {
            let (l0, lh) = lmi_pair(&a_nu(f, hm, alpha, theta), v, h);
            for l in [l0, lh] {
                let sym = coreg_design::linalg::symmetric_part(l.as_ref());
                for e in sym.self_adjoint_eigenvalues(Side::Lower).unwrap() {
                    worst = worst.min(-e);
                }
            }
        }
    }
    worst
}

/// Loops the LMI certifies with room to spare — `x' = −x − 0.5x_k` (Γ(0.2) = 0.728)
/// at α = 0 and 0.3, and two such loops with different gains as the vertices of one
/// problem — end `Feasible` with variables that clear every cone by the margin,
/// checked again here by eigenvalues and by the module's f64 check.
#[test]
fn a_feasible_answer_clears_every_cone_by_its_margin() {
    let one = [first_order_loop(1.0, 0.5)];
    let two = [first_order_loop(1.0, 0.5), first_order_loop(0.5, 1.0)];
    for (loops, alpha) in [(&one[..], 0.0), (&one[..], 0.3), (&two[..], 0.2)] {
        for margin in [1e-6, 1e-2] {
            let BarrierOutcome::Feasible(v) = solve(loops, 0.2, alpha, margin) else {
                panic!("feasible at α = {alpha}, margin {margin}");
            };
            assert!(clears_by(loops, 0.2, alpha, margin, &v), "α = {alpha}");
            assert!(verify_variables(loops, 0.2, alpha, &v).unwrap().certifies());
        }
    }
}

/// Loops with no certificate end `Infeasible` (the duality bound): `x' = +0.5x`
/// (unstable at any h), `x' = −x_k` at h = 2.5 (Γ = 1 − h = −1.5, not Schur), and
/// `x' = −x` at α = 1.5 (the shifted loop grows). Without loops nothing is decided.
#[test]
fn loops_without_a_certificate_are_infeasible() {
    for (loop_, h, alpha) in [
        (first_order_loop(-0.5, 0.0), 0.1, 0.0),
        (first_order_loop(0.0, 1.0), 2.5, 0.0),
        (first_order_loop(1.0, 0.0), 0.1, 1.5),
    ] {
        assert!(
            matches!(solve(&[loop_], h, alpha, 1e-6), BarrierOutcome::Infeasible),
            "h = {h}, α = {alpha}"
        );
    }
    assert!(matches!(
        solve(&[], 0.2, 0.0, 1e-6),
        BarrierOutcome::Undecided
    ));
}

/// Near its optimum the barrier needs more than one centring, and the duality bound
/// must not refuse a margin the problem reaches. On `x' = −x_k` at h = 1.9 (Γ = −0.9,
/// Schur; the exact limit is h = 2) the first centring ends at t ≈ 3012 with the bound
/// t + 2θ/τ ≈ 3113, the second at t ≈ 3032 with ≈ 3045, so the largest margin t* lies in
/// between. The witness below (the barrier's answer at margin 3030, stored to 10 digits)
/// clears every cone by more than 3033 — checked here by eigenvalues, independently of
/// the solver — so t* > 3033 and the barrier must answer `Feasible` at 3020 and 3030
/// (beyond the first centring). Above its own bound it must refuse: at 3050 and 3100 it
/// answers `Infeasible`, within its Newton cap.
#[test]
fn near_the_optimum_margin_the_barrier_centres_again_before_refusing() {
    let edge = [first_order_loop(0.0, 1.0)];
    let (h, alpha) = (1.9, 0.0);
    let scalar = |v: f64| Mat::from_fn(1, 1, |_, _| v);
    let witness = SampledVariables {
        p: scalar(99992.26363),
        u: scalar(98926.81336),
        y: scalar(1044.146747),
        n: Mat::from_fn(2, 1, |i, _| [-1009.181958, 99934.65445][i]),
    };
    let reached = lmi_margin(&edge, h, alpha, &witness);
    assert!(reached > 3033.0, "the witness clears by {reached}");
    assert!(clears_by(&edge, h, alpha, 3033.0, &witness));
    for margin in [3020.0, 3030.0] {
        let BarrierOutcome::Feasible(v) = solve(&edge, h, alpha, margin) else {
            panic!("margin {margin} is reached by the witness ({reached})");
        };
        assert!(clears_by(&edge, h, alpha, margin, &v), "margin {margin}");
    }
    for margin in [3050.0, 3100.0] {
        assert!(
            matches!(solve(&edge, h, alpha, margin), BarrierOutcome::Infeasible),
            "margin {margin}"
        );
    }
}

/// The Newton steps of each solve, measured when this test was written and pinned: the
/// path-following's start, centring stop, line search and τ growth decide how many steps
/// a solve takes but not its answer (a feasible answer is verified, the others are refusals), so only
/// its cost shows a change to them. A deliberate change to the path-following changes
/// these figures: re-measure them and say why in the commit. Infeasible problems need
/// three centrings here (30 steps), the near-optimum margins of
/// [`near_the_optimum_margin_the_barrier_centres_again_before_refusing`] two.
#[test]
fn the_newton_steps_of_each_solve_are_pinned() {
    let one = [first_order_loop(1.0, 0.5)];
    let two = [first_order_loop(1.0, 0.5), first_order_loop(0.5, 1.0)];
    let edge = [first_order_loop(0.0, 1.0)];
    let unstable = [first_order_loop(-0.5, 0.0)];
    let slow = [first_order_loop(1.0, 0.0)];
    // Gains above 1, so that ‖A_ν‖ > 1 sets the start's U (u₀ = 1/(h‖A_ν‖²) < 1).
    let stiff = [first_order_loop(0.0, 3.0)];
    let fast = [first_order_loop(1.0, 4.0)];
    type Case<'a> = (
        &'a [(Mat<f64>, Mat<f64>)],
        f64,
        f64,
        f64,
        &'static str,
        usize,
    );
    let cases: [Case; 14] = [
        (&one, 0.2, 0.0, 1e-6, "feasible", 1),
        (&one, 0.2, 0.3, 1e-6, "feasible", 2),
        (&two, 0.2, 0.2, 1e-6, "feasible", 4),
        (&one, 0.2, 0.0, 1e-2, "feasible", 1),
        (&edge, 1.9, 0.0, 1e-6, "feasible", 9),
        (&stiff, 0.5, 0.0, 1e-6, "feasible", 7),
        (&fast, 0.3, 0.0, 1e-6, "feasible", 6),
        (&edge, 1.9, 0.0, 3020.0, "feasible", 23),
        (&edge, 1.9, 0.0, 3030.0, "feasible", 23),
        (&edge, 1.9, 0.0, 3050.0, "infeasible", 27),
        (&edge, 1.9, 0.0, 3100.0, "infeasible", 27),
        (&unstable, 0.1, 0.0, 1e-6, "infeasible", 30),
        (&edge, 2.5, 0.0, 1e-6, "infeasible", 30),
        (&slow, 0.1, 1.5, 1e-6, "infeasible", 30),
    ];
    for (loops, h, alpha, margin, outcome, steps) in cases {
        let mut taken = 0;
        let end = follow_central_path(loops, h, alpha, margin, MAX_NEWTON, &mut taken);
        let ended = match end {
            BarrierOutcome::Feasible(_) => "feasible",
            BarrierOutcome::Infeasible => "infeasible",
            BarrierOutcome::Undecided => "undecided",
        };
        assert_eq!(
            (ended, taken),
            (outcome, steps),
            "h = {h}, α = {alpha}, margin {margin}"
        );
    }
}

/// The Newton cap ends a solve after exactly that many steps, undecided: the margin 3030
/// of the near-optimum test is reached at the 23rd step, so a cap of 23 still reaches it
/// and a cap of 22 (or 0) does not.
#[test]
fn the_newton_cap_ends_a_solve_after_exactly_its_steps() {
    let edge = [first_order_loop(0.0, 1.0)];
    for (cap, feasible) in [(23, true), (22, false), (0, false)] {
        let mut steps = 0;
        let outcome = follow_central_path(&edge, 1.9, 0.0, 3030.0, cap, &mut steps);
        assert_eq!(steps, cap, "cap {cap}");
        assert_eq!(
            matches!(outcome, BarrierOutcome::Feasible(_)),
            feasible,
            "cap {cap}"
        );
        assert!(
            feasible || matches!(outcome, BarrierOutcome::Undecided),
            "cap {cap}"
        );
    }
    let mut steps = 0;
    follow_central_path(&[], 0.2, 0.0, 1e-6, MAX_NEWTON, &mut steps);
    assert_eq!(steps, 0);
}
