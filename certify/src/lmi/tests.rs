//! Unit tests of the common-Lyapunov LMI on cases whose answers are known in closed
//! form: the shear pair of Shorten & Narendra (a CQLF exists iff a < 2, and `P = I`
//! proves the largest rate, `α* = 1 − a/2`), diagonal and rotated fixed matrices for the
//! rate and scale a given P proves, and the balancing's congruence identities. Every
//! certificate is re-checked with nalgebra's symmetric eigensolver (independent of the
//! faer one the code uses). Tolerances: the closed-form figures are computed from 2 × 2
//! eigenproblems, exact to a few ulps (1e-12); Clarabel's P is accurate to its default
//! tolerance 1e-8, so figures read from a Clarabel P are compared to 1e-6.

use super::*;
use crate::barrier::tests::shear_pair;
use nalgebra::DMatrix;

pub(crate) fn to_nalgebra(m: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

/// `R(θ) diag(d) R(θ)ᵀ` for a 2 × 2 rotation.
fn rotated_diag(d: [f64; 2], theta: f64) -> Mat<f64> {
    let (s, c) = theta.sin_cos();
    let r = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) | (1, 1) => c,
        (0, 1) => -s,
        _ => s,
    });
    &r * diag(&d) * r.transpose()
}

fn max_symmetric_eigenvalue(m: &DMatrix<f64>) -> f64 {
    let s = (m + m.transpose()) * 0.5;
    s.symmetric_eigenvalues().max()
}

/// What `Certified` promises, re-checked with nalgebra: `P ≻ 0` and `M_vᵀP + PM_v ≺ 0`,
/// and the reported figures are P's.
fn assert_certificate(vertices: &[Mat<f64>], c: &LyapunovCertificate) {
    let p = to_nalgebra(&c.p);
    let min_p = ((&p + p.transpose()) * 0.5).symmetric_eigenvalues().min();
    assert!(min_p > 0.0, "λ_min(P) = {min_p}");
    assert!((min_p - c.min_eig_p).abs() <= 1e-9 * min_p.abs().max(1.0));
    let mut worst = f64::NEG_INFINITY;
    for m in vertices {
        let m = to_nalgebra(m);
        worst = worst.max(max_symmetric_eigenvalue(&(m.transpose() * &p + &p * m)));
    }
    assert!(worst < 0.0, "max λ_max(MᵀP + PM) = {worst}");
    assert!((worst - c.max_vertex_eig).abs() <= 1e-9 * worst.abs().max(1.0));
    assert!(c.decay_rate > 0.0);
}

fn clarabel_only() -> SolverOptions {
    SolverOptions {
        lmi_backend: LmiBackend::ClarabelOnly,
        trace: None,
    }
}

/// Both back ends, on the shear pair: certified below a = 2 (and, at a = 1.5, below
/// α* = 0.25), refused above, and a refusal of the full solve is always Clarabel's. The
/// rates asked of Clarabel are positive: at α = 0 its minimum-trace P lies on the LMI's
/// boundary (`λ_max(MᵀP + PM) ≈ +2·10⁻⁹` at a = 1.8), which the strict check rightly
/// refuses (`CheckFailed`); a positive α leaves a margin 2αP far above its tolerance.
#[test]
fn both_backends_follow_the_shorten_narendra_condition() {
    for solver in [SolverOptions::default(), clarabel_only()] {
        for (a, alpha) in [(1.8, 0.01), (1.5, 0.01), (1.5, 0.2), (0.0, 0.9)] {
            let m = shear_pair(a);
            match common_lyapunov_with(&m, alpha, None, &solver).expect("eigenvalues") {
                LmiOutcome::Certified(c) => {
                    assert_certificate(&m, &c);
                    // Clarabel's P may sit on the boundary of the rate-α LMI, to its
                    // tolerance; the barrier's is strictly inside.
                    assert!(c.decay_rate >= alpha - 1e-6, "a = {a}, α = {alpha}");
                    assert!(c.decay_rate <= 1.0 - a / 2.0 + 1e-9, "a = {a}: α_P ≤ α*");
                    let expected = if solver.lmi_backend == LmiBackend::ClarabelOnly {
                        SdpStatus::Solved
                    } else {
                        SdpStatus::BarrierFeasible
                    };
                    assert_eq!(c.solver_status, expected);
                }
                other => panic!("a = {a}, α = {alpha}: {other:?}"),
            }
        }
        for (a, alpha) in [(2.2, 0.0), (3.0, 0.0), (1.5, 0.3)] {
            match common_lyapunov_with(&shear_pair(a), alpha, None, &solver).expect("eigenvalues") {
                LmiOutcome::Infeasible { status } => assert!(
                    matches!(
                        status,
                        SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible
                    ),
                    "a = {a}, α = {alpha}: {status:?}"
                ),
                other => panic!("a = {a}, α = {alpha}: {other:?}"),
            }
        }
    }
}

/// The SDP is posed in the balanced coordinates of the vertex mean's Lyapunov matrix
/// `P_ref` (`M̄ᵀP_ref + P_refM̄ = −I`), where Clarabel minimises trace P̃ subject to
/// `P̃ ⪰ I`: where `P̃ = I` is feasible it is the optimum, so the certificate is `P_ref`
/// itself, normalised to `λ_min = 1`. For the shear pair at a = 0.5, `P_ref ∝ [1 ¼; ¼ 1]`
/// and `A₁ᵀP_ref + P_refA₁ ∝ diag(−2, −1.75)`, so `P̃ = I` is feasible at α = 0.1 (at
/// a = 1.5 it is not: `P_ref` certifies neither vertex). `P_ref` is recomputed here from
/// the Kronecker form of the Lyapunov equation with nalgebra.
#[test]
fn clarabel_returns_the_minimum_trace_certificate_of_the_balanced_problem() {
    let m = shear_pair(0.5);
    let LmiOutcome::Certified(c) = common_lyapunov_with(&m, 0.1, None, &clarabel_only()).unwrap()
    else {
        panic!("the shear pair at a = 0.5 is certified at α = 0.1");
    };
    let mean = (to_nalgebra(&m[0]) + to_nalgebra(&m[1])) * 0.5;
    let eye = DMatrix::<f64>::identity(2, 2);
    let kron = eye.kronecker(&mean.transpose()) + mean.transpose().kronecker(&eye);
    let rhs = DMatrix::from_column_slice(4, 1, &[-1.0, 0.0, 0.0, -1.0]);
    let vec_p = kron.lu().solve(&rhs).expect("M̄ Hurwitz");
    let p_ref = DMatrix::from_column_slice(2, 2, vec_p.as_slice());
    let p_ref = &p_ref / p_ref.symmetric_eigenvalues().min();
    assert!(
        (to_nalgebra(&c.p) - &p_ref).amax() <= 1e-6,
        "P = {:?}, P_ref = {p_ref}",
        c.p
    );
    assert!(
        (c.min_eig_p - 1.0).abs() <= 1e-12,
        "P is normalised to λ_min = 1"
    );
    assert_certificate(&m, &c);
}

/// The quick variant steers bisections: the barrier's duality bound answers a refusal,
/// Clarabel never runs (the trace has no Clarabel line); with Clarabel alone it decides.
#[test]
fn the_quick_variant_accepts_the_barriers_refusal() {
    let (trace, lines) = crate::sdp::tests::collecting_trace();
    let traced = SolverOptions {
        lmi_backend: LmiBackend::BarrierThenClarabel,
        trace: Some(trace),
    };
    let m = shear_pair(1.5);
    assert_eq!(
        common_lyapunov_quick(&m, 0.3, None, &traced).unwrap(),
        LmiOutcome::Infeasible {
            status: SdpStatus::BarrierInfeasible
        }
    );
    assert!(lines
        .lock()
        .unwrap()
        .iter()
        .all(|l| !l.starts_with("clarabel")));
    let outcome = common_lyapunov_with(&m, 0.3, None, &traced).unwrap();
    assert!(
        matches!(outcome, LmiOutcome::Infeasible { .. }),
        "{outcome:?}"
    );
    assert!(lines
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.starts_with("clarabel")));
    match common_lyapunov_quick(&m, 0.3, None, &clarabel_only()).unwrap() {
        LmiOutcome::Infeasible { status } => assert!(matches!(
            status,
            SdpStatus::PrimalInfeasible | SdpStatus::AlmostPrimalInfeasible
        )),
        other => panic!("{other:?}"),
    }
    let LmiOutcome::Certified(c) = common_lyapunov_quick(&m, 0.2, None, &traced).unwrap() else {
        panic!("certified at α = 0.2");
    };
    assert_certificate(&m, &c);
}

/// Inconsistent input is `InvalidData`, whichever way it is inconsistent.
#[test]
fn inconsistent_vertices_are_invalid_data() {
    let invalid = LmiOutcome::SolverFailed {
        status: SdpStatus::InvalidData,
    };
    let good = shear_pair(1.0);
    let cases: Vec<(Vec<Mat<f64>>, f64)> = vec![
        (vec![], 0.0),
        (vec![Mat::zeros(0, 0)], 0.0),
        (vec![Mat::zeros(2, 3)], 0.0),
        (vec![good[0].clone(), diag(&[-1.0, -1.0, -1.0])], 0.0),
        (vec![good[0].clone(), diag(&[-1.0, f64::INFINITY])], 0.0),
        (vec![good[0].clone(), diag(&[-1.0, f64::NAN])], 0.0),
        (good.clone(), f64::INFINITY),
        (good.clone(), f64::NAN),
    ];
    for (vertices, alpha) in cases {
        for quick in [false, true] {
            let outcome = solve_lmi(&vertices, alpha, None, quick, &SolverOptions::default());
            assert_eq!(outcome.unwrap(), invalid, "{vertices:?} at α = {alpha}");
        }
    }
}

/// A hint of the wrong size, or not positive definite, falls back to the vertex-mean
/// balancing: the answer is the same as without a hint.
#[test]
fn an_unusable_hint_falls_back_to_the_default_balancing() {
    let m = shear_pair(1.5);
    let solver = clarabel_only();
    let plain = common_lyapunov_with(&m, 0.2, None, &solver).unwrap();
    for hint in [
        diag(&[1.0, 1.0, 1.0]),
        diag(&[1.0, -1.0]),
        Mat::zeros(2, 3),
        Mat::zeros(3, 2),
    ] {
        assert_eq!(
            common_lyapunov_with(&m, 0.2, Some(&hint), &solver).unwrap(),
            plain
        );
    }
}

/// A usable hint is the balancing: at a = 0.5 the identity certifies the shear pair at
/// α = 0.1 (`A₁ᵀ + A₁ + 0.2I` has eigenvalues −1.3 and −2.3), so with the hint 5I the
/// balanced optimum is `P̃ = I` and Clarabel's certificate is the identity, where without
/// a hint it is the vertex mean's `P_ref ∝ [4 1; 1 4]`.
#[test]
fn a_usable_hint_is_the_balancing() {
    let m = shear_pair(0.5);
    let solver = clarabel_only();
    let hint = diag(&[5.0, 5.0]);
    let LmiOutcome::Certified(c) = common_lyapunov_with(&m, 0.1, Some(&hint), &solver).unwrap()
    else {
        panic!("certified with the hint");
    };
    assert!(
        (to_nalgebra(&c.p) - DMatrix::identity(2, 2)).amax() <= 1e-6,
        "{:?}",
        c.p
    );
    let LmiOutcome::Certified(plain) = common_lyapunov_with(&m, 0.1, None, &solver).unwrap() else {
        panic!("certified without the hint");
    };
    assert!((plain.p[(0, 1)] - 1.0 / 3.0).abs() <= 1e-6, "{:?}", plain.p);
}

/// `verified` maps the balanced P̃ back, normalises it to `λ_min = 1` only when it is
/// positive definite, and reports a failed check with the figures of P as mapped back:
/// `diag(2, −1)` keeps its λ_min = −1 (normalising would report −2), `diag(1, 0)` its 0
/// (normalising would divide by zero).
#[test]
fn a_p_that_is_not_positive_definite_fails_the_check_as_it_is() {
    let m = shear_pair(0.5);
    let identity = Balancing::identity(2);
    for (p_tilde, min) in [(diag(&[2.0, -1.0]), -1.0), (diag(&[1.0, 0.0]), 0.0)] {
        match verified(&m, &identity, &p_tilde, SdpStatus::Solved).unwrap() {
            LmiOutcome::CheckFailed {
                status, min_eig_p, ..
            } => {
                assert_eq!(status, SdpStatus::Solved);
                assert_eq!(min_eig_p, min, "{p_tilde:?}");
            }
            other => panic!("{other:?}"),
        }
    }
    // A positive definite P̃ that certifies is normalised: 4I → I.
    let LmiOutcome::Certified(c) = verified(
        &m,
        &identity,
        &diag(&[4.0, 4.0]),
        SdpStatus::BarrierFeasible,
    )
    .unwrap() else {
        panic!("4I certifies the shear pair at a = 0.5");
    };
    assert_eq!(c.min_eig_p, 1.0);
    assert_eq!(c.solver_status, SdpStatus::BarrierFeasible);
}

/// `verify_certificate` in closed form: for `M = −diag(1, 3)` and `P = diag(1, 2)`,
/// `MᵀP + PM = diag(−2, −12)` and `P^{-1/2}(MᵀP + PM)P^{-1/2} = diag(−2, −6)`; for
/// `M = −I` and any `P ≻ 0` the scaled matrix is `−2I` (rate 1), which checks `P^{-1/2}`
/// on a rotated P; a P with a negative eigenvalue proves no rate.
#[test]
fn the_certificate_check_has_its_closed_form_figures() {
    let (min_p, top, rate) =
        verify_certificate(&[diag(&[-1.0, -3.0])], &diag(&[1.0, 2.0])).unwrap();
    assert!((min_p - 1.0).abs() <= 1e-12);
    assert!((top - -2.0).abs() <= 1e-12);
    assert!((rate - 1.0).abs() <= 1e-12);
    let p = rotated_diag([1.0, 9.0], 0.4);
    let (min_p, top, rate) = verify_certificate(&[diag(&[-1.0, -1.0])], &p).unwrap();
    assert!((min_p - 1.0).abs() <= 1e-12, "{min_p}");
    assert!((top - -2.0).abs() <= 1e-12, "λ_max(−2P) = −2 λ_min(P)");
    assert!((rate - 1.0).abs() <= 1e-12, "{rate}");
    // Two vertices: the figures are the worst of the two.
    let (_, top, rate) = verify_certificate(
        &[diag(&[-1.0, -3.0]), diag(&[-0.5, -4.0])],
        &diag(&[1.0, 2.0]),
    )
    .unwrap();
    assert!((top - -1.0).abs() <= 1e-12 && (rate - 0.5).abs() <= 1e-12);
    let (min_p, _, rate) = verify_certificate(&[diag(&[-1.0, -1.0])], &diag(&[1.0, -1.0])).unwrap();
    assert_eq!((min_p, rate), (-1.0, f64::NEG_INFINITY));
    let (min_p, _, rate) = verify_certificate(&[diag(&[-1.0, -1.0])], &diag(&[1.0, 0.0])).unwrap();
    assert_eq!((min_p, rate), (0.0, f64::NEG_INFINITY));
}

/// `fixed_p_rate` is the smallest eigenvalue of the pencil `(−(MᵀP + PM), 2P)`,
/// recomputed here with nalgebra through the Cholesky factor of P, for a non-normal M
/// and a rotated P.
#[test]
fn the_fixed_p_rate_is_the_pencils_smallest_eigenvalue() {
    let m = Mat::from_fn(2, 2, |i, j| [[-1.0, 0.7], [-0.2, -2.5]][i][j]);
    let p = rotated_diag([1.5, 4.0], 0.3);
    let (pn, mn) = (to_nalgebra(&p), to_nalgebra(&m));
    let l = pn.clone().cholesky().expect("P ≻ 0").l();
    let l_inv = l.try_inverse().expect("invertible");
    let lyap = mn.transpose() * &pn + &pn * &mn;
    let pencil = &l_inv * (-lyap) * l_inv.transpose() * 0.5;
    let expected = ((&pencil + pencil.transpose()) * 0.5)
        .symmetric_eigenvalues()
        .min();
    let rate = fixed_p_rate(&[m], &p).unwrap();
    assert!((rate - expected).abs() <= 1e-12, "{rate} vs {expected}");
}

/// `fixed_p_scale` in closed form. With `M₀ = −I`, `P = diag(1, 4)`, α = 0.5:
/// `N = −(M₀ᵀP + PM₀ + 2αP) = P`. The vertex `Δ = E₁₂` gives `G = [0 1; 1 0]` and
/// `N^{-1/2}GN^{-1/2} = [0 ½; ½ 0]`, so s ≤ 2 (it would be 1 with `P = I`); the vertex
/// `Δ = diag(0.25, −1)` gives `diag(0.5, −2)` scaled to `diag(0.5, −0.5)`, s ≤ 2; a vertex
/// with `G ⪯ 0` limits nothing; N not positive definite gives 0.
#[test]
fn the_fixed_p_scale_has_its_closed_form_limits() {
    let nominal = diag(&[-1.0, -1.0]);
    let off = &nominal + Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
    let p = diag(&[1.0, 4.0]);
    let s = fixed_p_scale(&nominal, std::slice::from_ref(&off), &p, 0.5).unwrap();
    assert!((s - 2.0).abs() <= 1e-12, "{s}");
    let s = fixed_p_scale(
        &nominal,
        std::slice::from_ref(&off),
        &diag(&[1.0, 1.0]),
        0.5,
    )
    .unwrap();
    assert!((s - 1.0).abs() <= 1e-12, "{s}");
    let stretch = &nominal + diag(&[0.25, -1.0]);
    let s = fixed_p_scale(&nominal, std::slice::from_ref(&stretch), &p, 0.5).unwrap();
    assert!((s - 2.0).abs() <= 1e-12, "{s}");
    // α = 0.75 halves N, so the off-diagonal vertex's limit halves to 1; the vertex
    // `Δ = diag(1, 0)` (G = diag(2, 0), scaled diag(4, 0)) allows 1/4 and decides.
    let tight = &nominal + diag(&[1.0, 0.0]);
    let s = fixed_p_scale(&nominal, &[off.clone(), tight], &p, 0.75).unwrap();
    assert!((s - 0.25).abs() <= 1e-12, "min(1, 1/4): {s}");
    let shrink = &nominal + diag(&[-1.0, -1.0]);
    assert_eq!(
        fixed_p_scale(&nominal, &[shrink], &p, 0.5).unwrap(),
        f64::INFINITY
    );
    assert_eq!(
        fixed_p_scale(&nominal, std::slice::from_ref(&off), &p, 1.0).unwrap(),
        0.0
    );
    assert_eq!(fixed_p_scale(&nominal, &[off], &p, 2.0).unwrap(), 0.0);
}

/// The balancing's identities: `TᵀP_refT = I`, `T T⁻¹ = I`, `to_original(I) = P_ref`; from
/// the vertex mean, `M̃ᵀ + M̃ = −TᵀT` (the Lyapunov equation in the new coordinates);
/// the refusals of `from_reference` at the relative floor 10³ε.
#[test]
fn the_balancing_is_the_documented_congruence() {
    let p_ref = rotated_diag([0.5, 8.0], 0.7);
    let b = Balancing::from_reference(&p_ref).expect("positive definite");
    let (t, t_inv) = (to_nalgebra(&b.t), to_nalgebra(&b.t_inv));
    let tol = 1e-12 * 8.0;
    assert!((t.transpose() * to_nalgebra(&p_ref) * &t - DMatrix::identity(2, 2)).amax() <= tol);
    assert!((&t * &t_inv - DMatrix::identity(2, 2)).amax() <= tol);
    let back = b.to_original(&Mat::identity(2, 2));
    assert!((to_nalgebra(&back) - to_nalgebra(&p_ref)).amax() <= tol);
    let m = Mat::from_fn(2, 2, |i, j| [[-1.0, 2.0], [-0.5, -3.0]][i][j]);
    let balanced = to_nalgebra(&b.to_balanced(&m));
    assert!((&balanced - &t_inv * to_nalgebra(&m) * &t).amax() <= tol);

    let vertices = [m.clone(), &m * 2.0];
    let mean = to_nalgebra(&(&m * 1.5));
    let bm = Balancing::from_vertex_mean(&vertices);
    let (t, t_inv) = (to_nalgebra(&bm.t), to_nalgebra(&bm.t_inv));
    let mt = &t_inv * mean * &t;
    let residual = &mt + mt.transpose() + t.transpose() * &t;
    assert!(residual.amax() <= 1e-10, "{residual}");
    // Not Hurwitz on average, or no vertex at all: the identity.
    assert_eq!(
        Balancing::from_vertex_mean(&[diag(&[1.0, -1.0])]),
        Balancing::identity(2)
    );
    assert_eq!(Balancing::from_vertex_mean(&[]), Balancing::identity(0));
    for other in [
        diag(&[-1.0, -1.0, -1.0]),
        Mat::zeros(2, 3),
        Mat::zeros(3, 2),
    ] {
        assert_eq!(
            Balancing::from_vertex_mean(&[m.clone(), other]),
            Balancing::identity(2)
        );
    }
    assert!(Balancing::from_reference(&Mat::zeros(0, 0)).is_none());
    assert!(Balancing::from_reference(&Mat::zeros(2, 3)).is_none());

    let floor = 1e3 * f64::EPSILON;
    assert!(Balancing::from_reference(&diag(&[1.0, 2.0 * floor])).is_some());
    assert!(Balancing::from_reference(&diag(&[1.0, 0.5 * floor])).is_none());
    assert!(Balancing::from_reference(&diag(&[4.0, 3.0 * floor])).is_none());
    assert!(Balancing::from_reference(&diag(&[1.0, f64::INFINITY])).is_none());
    assert!(Balancing::from_reference(&diag(&[1.0, f64::NAN])).is_none());
}

/// The rate search on the shear pair at a = 1.5: the vertices' bound is 1 (both have
/// the double eigenvalue −1), the largest common rate α* = 0.25. Each back end ends
/// within the tolerance 10⁻³ below α* with a checked certificate, in at most 12 solves:
/// one just below the bound, one at the floor, and a bisection whose bracket
/// [α_P(floor), 0.999] at least halves each step (a certified step raises `lo` to at
/// least its midpoint) until below 10⁻³ — at most ⌈log₂(999)⌉ = 10 steps.
///
/// The pair scaled by c has bound c and α* = c/4, and the tolerance is relative to the
/// bound: at c = 1/4 the search must end within 2.5·10⁻⁴ of α*.
#[test]
fn the_rate_search_finds_the_largest_common_rate() {
    for scale in [1.0, 0.25, 4.0] {
        let m: Vec<Mat<f64>> = shear_pair(1.5).iter().map(|v| v * scale).collect();
        let exact = 0.25 * scale;
        for solver in [clarabel_only(), SolverOptions::default()] {
            let search = max_decay_rate(&m, 1e-4 * scale, 1e-3, &solver).unwrap();
            assert!((search.upper_bound - scale).abs() <= 1e-12 * scale);
            assert!(
                (3..=12).contains(&search.solves),
                "{} solves",
                search.solves
            );
            assert!(search.failure.is_none());
            let best = search.best.expect("certified");
            assert_certificate(&m, &best);
            let rate = best.decay_rate;
            assert!(
                rate <= exact * (1.0 + 1e-9),
                "α_P ≤ α*: {rate} at scale {scale}"
            );
            assert!(
                rate >= exact - 1e-3 * scale,
                "within the tolerance: {rate} at {scale}"
            );
        }
    }
}

/// The search's other ends: a single vertex is certified just below its bound in one
/// solve; a floor at or above the bound solves nothing; a floor that fails is the
/// failure reported.
#[test]
fn the_rate_search_stops_at_the_bound_or_the_floor() {
    let one = [diag(&[-1.0, -2.0])];
    let search = max_decay_rate(&one, 1e-4, 1e-3, &SolverOptions::default()).unwrap();
    assert_eq!(search.solves, 1);
    let best = search.best.expect("certified");
    assert!(best.decay_rate >= 0.999 * (1.0 - 1e-9) && best.decay_rate <= 1.0 + 1e-12);

    let search = max_decay_rate(&one, 1.0, 1e-3, &SolverOptions::default()).unwrap();
    assert_eq!(search.solves, 0);
    assert_eq!(
        search.failure,
        Some(LmiOutcome::VertexBound { abscissa: -1.0 })
    );
    assert!(search.best.is_none());

    let search = max_decay_rate(&shear_pair(3.0), 1e-4, 1e-3, &clarabel_only()).unwrap();
    assert_eq!(search.solves, 2);
    assert!(search.best.is_none());
    assert!(matches!(
        search.failure,
        Some(LmiOutcome::Infeasible { .. })
    ));
}

/// `svec` in Clarabel's convention: the upper triangle column by column, off-diagonal
/// entries × √2.
pub(crate) fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let k = m.nrows();
    let mut out = Vec::new();
    for j in 0..k {
        for i in 0..=j {
            let scale = if i == j {
                1.0
            } else {
                std::f64::consts::SQRT_2
            };
            out.push(m[(i, j)] * scale);
        }
    }
    out
}

/// The Clarabel encoding as linear algebra: for a random symmetric P (k = 3, two
/// non-symmetric vertices, α = 0.3) and the slacks `s_v = −svec(T_v(P))`, the cone
/// residual `b − Ax` is `svec(P − I)` on the first PSD cone, 0 on the zero cone, and
/// `−svec(T_v(P))` on each vertex's PSD cone, with `T_v(P) = M_vᵀP + PM_v + 2αP`
/// recomputed with nalgebra; the objective is trace P and there is no quadratic term.
/// `unpack` inverts the packing of P.
#[test]
fn the_clarabel_encoding_is_the_lifted_lmi() {
    let k = 3;
    let mut rng = coreg_design::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut next = || rng.uniform() - 0.5;
    let vertices: Vec<Mat<f64>> = (0..2).map(|_| Mat::from_fn(k, k, |_, _| next())).collect();
    let alpha = 0.3;
    let p_full = {
        let r = DMatrix::from_fn(k, k, |_, _| next());
        &r + r.transpose() + DMatrix::identity(k, k) * 3.0
    };
    let problem = lmi_problem(&vertices, alpha);
    let d = k * (k + 1) / 2;
    assert_eq!(problem.entries, d);
    let mut x = vec![0.0; d];
    for j in 0..k {
        for i in 0..=j {
            x[tri_index(i, j)] = p_full[(i, j)];
        }
    }
    assert_eq!(to_nalgebra(&unpack(k, &x)), p_full);
    let lyap: Vec<DMatrix<f64>> = vertices
        .iter()
        .map(|m| {
            let m = to_nalgebra(m);
            m.transpose() * &p_full + &p_full * m + &p_full * (2.0 * alpha)
        })
        .collect();
    for t in &lyap {
        x.extend(svec(t).iter().map(|v| -v));
    }
    let a = &problem.a;
    assert_eq!((a.m, a.n), (d + 2 * 2 * d, d * 3));
    let mut residual = problem.b.clone();
    for (col, xc) in x.iter().enumerate() {
        for idx in a.colptr[col]..a.colptr[col + 1] {
            residual[a.rowval[idx]] -= a.nzval[idx] * xc;
        }
    }
    let mut want = svec(&(&p_full - DMatrix::identity(k, k)));
    want.extend(std::iter::repeat_n(0.0, 2 * d));
    for t in &lyap {
        want.extend(svec(t).iter().map(|v| -v));
    }
    assert_eq!(residual.len(), want.len());
    for (r, (got, w)) in residual.iter().zip(&want).enumerate() {
        assert!(
            (got - w).abs() <= 1e-12 * 10.0,
            "row {r}: {got} against {w}"
        );
    }
    let trace: f64 = (0..k).map(|i| p_full[(i, i)]).sum();
    let objective: f64 = problem.q.iter().zip(&x).map(|(q, x)| q * x).sum();
    assert!((objective - trace).abs() <= 1e-12 * trace.abs());
    assert_eq!(problem.p.nnz(), 0);
    assert_eq!((problem.p.m, problem.p.n), (3 * d, 3 * d));
    assert_eq!(
        format!("{:?}", problem.cones),
        format!(
            "{:?}",
            [
                SupportedConeT::<f64>::PSDTriangleConeT(k),
                SupportedConeT::ZeroConeT(2 * d),
                SupportedConeT::PSDTriangleConeT(k),
                SupportedConeT::PSDTriangleConeT(k),
            ]
        )
    );
}

/// Where the barrier decides nothing — `M = −1` at α = 1 balanced by the hint 1, so
/// `N = M + α = 0` exactly and the maximal margin is 0 — the quick variant reports
/// `BarrierUndecided` without calling Clarabel, and the full solve asks Clarabel, whose
/// `P = 1` (the LMI `0 ⪯ 0` holds) proves the rate 1.
#[test]
fn an_undecided_barrier_is_reported_by_the_quick_variant_and_decided_by_clarabel() {
    let m = [diag(&[-1.0])];
    let hint = diag(&[1.0]);
    let solver = SolverOptions::default();
    assert_eq!(
        common_lyapunov_quick(&m, 1.0, Some(&hint), &solver).unwrap(),
        LmiOutcome::SolverFailed {
            status: SdpStatus::BarrierUndecided
        }
    );
    let LmiOutcome::Certified(c) = common_lyapunov_with(&m, 1.0, Some(&hint), &solver).unwrap()
    else {
        panic!("Clarabel certifies the rate 1");
    };
    assert_eq!(c.solver_status, SdpStatus::Solved);
    assert!((c.decay_rate - 1.0).abs() <= 1e-12);
}
