//! Tests of the CARE and Lyapunov solvers. They check identities (residuals, symmetry,
//! closed-loop stability, closed-form solutions), never printed values.

use super::*;
use crate::linalg::spectral_abscissa;
use crate::rng::SplitMix64;
use faer::linalg::solvers::Solve;

const EPS: f64 = f64::EPSILON;

/// Random test matrices from the workspace's seeded stream.
trait RandomMatrices {
    /// A `rows × cols` matrix of standard normal entries.
    fn matrix(&mut self, rows: usize, cols: usize) -> Mat<f64>;
    /// A random symmetric positive definite `M Mᵀ + 0.1 I`.
    fn spd(&mut self, n: usize) -> Mat<f64>;
}

impl RandomMatrices for SplitMix64 {
    fn matrix(&mut self, rows: usize, cols: usize) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| self.normal())
    }
    fn spd(&mut self, n: usize) -> Mat<f64> {
        let m = self.matrix(n, n);
        &m * m.transpose() + Mat::<f64>::identity(n, n) * 0.1
    }
}

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows.first().map_or(0, |r| r.len()), |i, j| {
        rows[i][j]
    })
}

fn diag(d: &[f64]) -> Mat<f64> {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

fn scalar(v: f64) -> Mat<f64> {
    mat(&[&[v]])
}

fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

fn rel_err(x: &Mat<f64>, exact: &Mat<f64>) -> f64 {
    (x - exact).norm_l2() / exact.norm_l2()
}

/// Solves and checks every contract of a [`CareSolution`]; returns it.
fn solve_checked(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
    residual_bound: f64,
) -> CareSolution {
    let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
        .unwrap_or_else(|e| panic!("solve_care failed: {e}"));
    let n = a.nrows();
    let x = &sol.x;
    assert_eq!((x.nrows(), x.ncols()), (n, n));
    assert!(
        (0..n).all(|i| (0..n).all(|j| x[(i, j)] == x[(j, i)])),
        "X not symmetric"
    );
    assert!(
        sol.relative_residual <= residual_bound,
        "relative residual {:e} > {residual_bound:e}",
        sol.relative_residual
    );
    // The reported residual against one computed here from its definition, with
    // G = B R⁻¹ Bᵀ formed by an LU solve (not the solver's Cholesky/W route). The
    // reported one is O(nε) with O(nε) rounding; the one here carries the LU solve's
    // error, ≤ cond(R)·nε relative in G, hence in XGX, whose size the denominator
    // includes. So they agree to a few cond(R)·nε in absolute terms (the measure is in
    // [0, 1]); cond(R) is bounded by the Frobenius product ‖R‖‖R⁻¹‖. Forming the
    // products in floating point costs a further nε·(‖X‖²‖G‖ + 2‖A‖‖X‖ + ‖Q‖), which
    // exceeds the terms themselves when X is large where G is small.
    let r_inv = r
        .partial_piv_lu()
        .solve(Mat::<f64>::identity(r.nrows(), r.nrows()));
    let cond_r = (r.norm_l2() * r_inv.norm_l2()).max(1.0);
    let g = b * &r_inv * b.transpose();
    let xgx = x * &g * x;
    let residual = a.transpose() * x + x * a - &xgx + q;
    let scale = (a.transpose() * x).norm_l2() + (x * a).norm_l2() + xgx.norm_l2() + q.norm_l2();
    let independent = if scale > 0.0 {
        residual.norm_l2() / scale
    } else {
        0.0
    };
    let rounding =
        x.norm_l2().powi(2) * g.norm_l2() + 2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2();
    let agreement =
        20.0 * (n + 1) as f64 * EPS * cond_r * (rounding / scale.max(f64::MIN_POSITIVE)).max(1.0);
    assert!(
        (independent - sol.relative_residual).abs() <= agreement,
        "reported residual {:e}, recomputed {independent:e}",
        sol.relative_residual
    );
    let recomputed =
        care_relative_residual(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), x.as_ref())
            .expect("valid data");
    assert_eq!(recomputed, sol.relative_residual);
    // Closed loop A − BK Hurwitz, independently of the reported eigenvalues.
    let closed_loop = a - b * &sol.gain;
    assert!(spectral_abscissa(closed_loop.as_ref()).expect("eigenvalues") < 0.0);
    assert_eq!(sol.closed_loop_eigenvalues.len(), n);
    assert!(sol.closed_loop_eigenvalues.iter().all(|z| z.re < 0.0));
    // K = R⁻¹BᵀX  ⇔  R K = BᵀX.
    let gain_defect = (r * &sol.gain - b.transpose() * x).norm_l2();
    let gain_scale = r.norm_l2() * sol.gain.norm_l2() + b.norm_l2() * x.norm_l2();
    assert!(gain_defect <= 100.0 * (n + 1) as f64 * EPS * gain_scale.max(f64::MIN_POSITIVE));
    sol
}

/// `X ⪰ 0` up to roundoff (for `Q ⪰ 0`).
fn assert_psd(x: &Mat<f64>, strict: bool) {
    let ev = x
        .self_adjoint_eigenvalues(Side::Lower)
        .expect("symmetric eigenvalues");
    let floor = 100.0 * x.nrows() as f64 * EPS * x.norm_l2();
    for &v in &ev {
        if strict {
            assert!(v > floor, "eigenvalue {v:e} of X not positive");
        } else {
            assert!(v >= -floor, "eigenvalue {v:e} of X negative");
        }
    }
}

// ---------------------------------------------------------------- random systems

/// A random system `(A, B)` that is stabilizable *with a margin*: `A = A₀ + B F₀` with
/// `A₀` Hurwitz (spectral abscissa −0.2) and `F₀` random, so the gain `K = F₀` gives
/// `A − BK = A₀` and bounds the optimal `X`. (Plain random `A, B` with one input and
/// many unstable modes are numerically unstabilizable already at n ≈ 15, `‖X‖ ≈ 10⁹`
/// or more: ill-conditioned problems, not tests of the 1e-12 residual.)
fn random_stabilizable(rng: &mut SplitMix64, n: usize, m: usize) -> (Mat<f64>, Mat<f64>) {
    let m0 = rng.matrix(n, n) * (1.0 / (n as f64).sqrt());
    let a0 = &m0 - eye(n) * (spectral_abscissa(m0.as_ref()).unwrap() + 0.2);
    let b = rng.matrix(n, m);
    let f0 = rng.matrix(m, n) * (2.0 / (n as f64).sqrt());
    (&a0 + &b * &f0, b)
}

#[test]
fn random_stabilizable_systems_sizes_1_to_40() {
    let mut rng = SplitMix64(0x00C0_FFEE);
    let mut unstable_cases = 0;
    for n in 1..=40_usize {
        let mut input_counts = vec![1, 2, n.div_ceil(2), n];
        input_counts.dedup();
        for &m in &input_counts {
            let (a, b) = random_stabilizable(&mut rng, n, m);
            if spectral_abscissa(a.as_ref()).unwrap() > 0.0 {
                unstable_cases += 1;
            }
            let p = 1 + (n + m) % n.max(1);
            let c = rng.matrix(p, n);
            let q = c.transpose() * &c;
            let r = rng.spd(m);
            let sol = solve_checked(&a, &b, &q, &r, 1e-12);
            assert_psd(&sol.x, false);
            // Identity: X solves the closed-loop Lyapunov equation
            // (A − GX)ᵀX + X(A − GX) + Q + XGX = 0.
            let kx = sol.gain.transpose() * &r * &sol.gain; // = XGX
            let closed_loop = &a - &b * &sol.gain;
            let x_lyap = solve_lyapunov(closed_loop.as_ref(), (&q + &kx).as_ref()).unwrap();
            assert!(rel_err(&x_lyap, &sol.x) <= 1e-8, "n = {n}, m = {m}");
        }
    }
    // The family really exercises stabilization, not just stable plants.
    assert!(
        unstable_cases >= 100,
        "only {unstable_cases} open-loop unstable cases"
    );
}

#[test]
fn random_systems_with_indefinite_q_and_unstable_a() {
    let mut rng = SplitMix64(42);
    for n in [3, 8, 15] {
        let a = rng.matrix(n, n) + eye(n) * 2.0; // mostly unstable
        let b = rng.matrix(n, 2);
        let s = rng.matrix(n, n);
        let q = (&s + s.transpose()) * 0.05 + eye(n); // symmetric, small indefinite part
        let r = rng.spd(2);
        solve_checked(&a, &b, &q, &r, 1e-12);
    }
}

// ---------------------------------------------------------------- the paper's CARE

/// The dual (control) form of the observer Riccati equation (10): `A = ξᵀ`, `B = πᵀ`,
/// `Q = I`, `R = 1`, with ξ the `(m+1)×(m+1)` upper shift and `π = e₁ᵀ`.
fn observer_care(m: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let k = m + 1;
    let xi = Mat::from_fn(k, k, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let pi_t = Mat::from_fn(k, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    (xi.transpose().to_owned(), pi_t, eye(k), eye(1))
}

#[test]
fn paper_observer_riccati_m1_closed_form() {
    let (a, b, q, r) = observer_care(1);
    let sol = solve_checked(&a, &b, &q, &r, 1e-12);
    let s3 = 3f64.sqrt();
    let chi = mat(&[&[s3, 1.0], &[1.0, s3]]);
    assert!((&sol.x - &chi).norm_max() <= 1e-12, "χ = {:?}", sol.x);
    // χ also satisfies the filter form (10): χξᵀ + ξχ − χπᵀπχ + I = 0.
    let xi = a.transpose().to_owned();
    let pi = b.transpose().to_owned();
    let res =
        &sol.x * xi.transpose() + &xi * &sol.x - &sol.x * pi.transpose() * &pi * &sol.x + eye(2);
    assert!(res.norm_max() <= 1e-13);
}

#[test]
fn paper_observer_riccati_m0_to_8() {
    for m in 0..=8 {
        let (a, b, q, r) = observer_care(m);
        let sol = solve_checked(&a, &b, &q, &r, 1e-12);
        assert_psd(&sol.x, true);
    }
    // m = 0: ξ = 0, so −χ² + 1 = 0 and χ = 1.
    let (a, b, q, r) = observer_care(0);
    let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    assert!((sol.x[(0, 0)] - 1.0).abs() <= 1e-15);
}

// ---------------------------------------------------------------- CAREX
//
// Data from J. Abels & P. Benner, "CAREX — a collection of benchmark examples for
// continuous-time algebraic Riccati equations (version 2.0)", SLICOT Working Note 1999-14,
// as generated by SLICOT routine BB01AD (example numbers are CAREX's), cross-checked
// with the CAREX data encoded in scipy's `scipy/linalg/tests/test_solvers.py`
// (`TestSolveContinuousAre`, which uses the 1995 numbering #1–#20 of the same examples).

#[test]
fn carex_1_1_laub_ex1() {
    // Laub 1979, Ex. 1: closed form X = [2 1; 1 2].
    let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
    let b = mat(&[&[0.0], &[1.0]]);
    let sol = solve_checked(&a, &b, &diag(&[1.0, 2.0]), &scalar(1.0), 1e-14);
    assert!(rel_err(&sol.x, &mat(&[&[2.0, 1.0], &[1.0, 2.0]])) <= 1e-14);
}

#[test]
fn carex_1_2_uncontrollable_unobservable_mode() {
    // Laub 1979, Ex. 2: the mode −1/2 is uncontrollable and unobservable;
    // X = (1 + √2) [9 6; 6 4].
    let a = mat(&[&[4.0, 3.0], &[-4.5, -3.5]]);
    let b = mat(&[&[1.0], &[-1.0]]);
    let q = mat(&[&[9.0, 6.0], &[6.0, 4.0]]);
    let sol = solve_checked(&a, &b, &q, &scalar(1.0), 1e-14);
    let exact = &q * (1.0 + 2f64.sqrt());
    assert!(rel_err(&sol.x, &exact) <= 1e-13);
}

#[test]
fn carex_1_3_to_1_5_residual_only() {
    // 1.3: Beale/Shafai 1989, L-1011 aircraft (n = 4, m = 2).
    let a = mat(&[
        &[0.0, 1.0, 0.0, 0.0],
        &[0.0, -1.89, 0.39, -5.53],
        &[0.0, -0.034, -2.98, 2.43],
        &[0.034, -0.0011, -0.99, -0.21],
    ]);
    let b = mat(&[&[0.0, 0.0], &[0.36, -1.6], &[-0.95, -0.032], &[0.03, 0.0]]);
    let q = mat(&[
        &[2.313, 2.727, 0.688, 0.023],
        &[2.727, 4.271, 1.148, 0.323],
        &[0.688, 1.148, 0.313, 0.102],
        &[0.023, 0.323, 0.102, 0.083],
    ]);
    solve_checked(&a, &b, &q, &eye(2), 1e-13);

    // 1.4: Bhattacharyya et al. 1983, binary distillation column (n = 8, m = 2).
    let a = mat(&[
        &[-0.991, 0.529, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        &[0.522, -1.051, 0.596, 0.0, 0.0, 0.0, 0.0, 0.0],
        &[0.0, 0.522, -1.118, 0.596, 0.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.522, -1.548, 0.718, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 0.922, -1.64, 0.799, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.922, -1.721, 0.901, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.922, -1.823, 1.021],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.922, -1.943],
    ]);
    let b_t = [
        [3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
        [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96],
    ];
    let b = Mat::from_fn(8, 2, |i, j| 0.001 * b_t[j][i]);
    let q = mat(&[
        &[1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.1],
        &[0.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        &[0.5, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.5, 0.0, 0.0, 0.1, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0],
        &[0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1],
    ]);
    solve_checked(&a, &b, &q, &eye(2), 1e-13);

    // 1.5: Patnaik et al. 1980, tubular ammonia reactor (n = 9, m = 3).
    let a = mat(&[
        &[-4.019, 5.120, 0.0, 0.0, -2.082, 0.0, 0.0, 0.0, 0.870],
        &[-0.346, 0.986, 0.0, 0.0, -2.340, 0.0, 0.0, 0.0, 0.970],
        &[-7.909, 15.407, -4.069, 0.0, -6.450, 0.0, 0.0, 0.0, 2.680],
        &[
            -21.816, 35.606, -0.339, -3.870, -17.800, 0.0, 0.0, 0.0, 7.390,
        ],
        &[
            -60.196, 98.188, -7.907, 0.340, -53.008, 0.0, 0.0, 0.0, 20.400,
        ],
        &[0.0, 0.0, 0.0, 0.0, 94.000, -147.200, 0.0, 53.200, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 94.000, -147.200, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, 12.800, 0.0, -31.600, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 12.800, 0.0, 0.0, 18.800, -31.600],
    ]);
    let b = mat(&[
        &[0.010, -0.011, -0.151],
        &[0.003, -0.021, 0.0],
        &[0.009, -0.059, 0.0],
        &[0.024, -0.162, 0.0],
        &[0.068, -0.445, 0.0],
        &[0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0],
    ]);
    solve_checked(&a, &b, &eye(9), &eye(3), 1e-13);
}

#[test]
fn carex_2_1_nearly_unstabilizable() {
    // Arnold/Laub 1984, Ex. 1: (A, B) unstabilizable as ε → 0. Closed form with
    // s = √(1 + ε²): X = [(1+s)/ε², 1/(2+s); 1/(2+s), (1 − ε²/(2+s)²)/4].
    // ‖X‖ ≈ 2/ε² and the relative condition number grows like 1/ε².
    for eps in [1.0, 1e-1, 1e-2, 1e-3, 1e-4] {
        let a = diag(&[1.0, -2.0]);
        let b = mat(&[&[eps], &[0.0]]);
        let q = mat(&[&[1.0, 1.0], &[1.0, 1.0]]);
        let sol = solve_checked(&a, &b, &q, &scalar(1.0), 1e-13);
        let s = (1.0 + eps * eps).sqrt();
        let off = 1.0 / (2.0 + s);
        let exact = mat(&[
            &[(1.0 + s) / (eps * eps), off],
            &[off, (1.0 - eps * eps * off * off) / 4.0],
        ]);
        assert!(
            rel_err(&sol.x, &exact) <= 100.0 * EPS / (eps * eps),
            "ε = {eps}"
        );
    }
}

#[test]
fn carex_2_2_nearly_singular_r() {
    // Arnold/Laub 1984, Ex. 3: R = [1+ε 1; 1 1] singular as ε → 0 (default ε = 1e-8).
    for eps in [1e-2, 1e-4, 1e-6, 1e-8] {
        let a = diag(&[-0.1, -0.02]);
        let b = mat(&[&[0.1, 0.0], &[0.001, 0.01]]);
        let r = mat(&[&[1.0 + eps, 1.0], &[1.0, 1.0]]);
        let q = mat(&[&[100.0, 1000.0], &[1000.0, 10000.0]]);
        // κ(R) ≈ 4/ε: the attainable residual grows like ε_mach·√κ(R) (≈ 2e-13 at the
        // default ε = 1e-8), since G = BR⁻¹Bᵀ is formed from a nearly singular R.
        solve_checked(&a, &b, &q, &r, 1e-12);
    }
}

#[test]
fn carex_2_3_ill_conditioned_for_large_eps() {
    // Kenney/Laub/Wette 1989, Ex. 2: X = [s/ε 1; 1 s], s = √(1 + 2ε) (default ε = 1e6).
    for eps in [1.0, 1e2, 1e4, 1e6] {
        let a = mat(&[&[0.0, eps], &[0.0, 0.0]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let sol = solve_checked(&a, &b, &eye(2), &scalar(1.0), 1e-13);
        let s = (1.0 + 2.0 * eps).sqrt();
        let exact = mat(&[&[s / eps, 1.0], &[1.0, s]]);
        assert!(
            rel_err(&sol.x, &exact) <= 100.0 * EPS * eps.max(1.0),
            "ε = {eps}"
        );
    }
}

#[test]
fn carex_2_4_ill_conditioned_hamiltonian() {
    // Bai/Qian 1994: ill-conditioned Hamiltonian as ε → 0 (default ε = 1e-7); closed form
    // x₁ = (2(1+ε) + √2(√((1+ε)² + 1) + ε))/2, x₂ = x₁/(x₁ − (1+ε)), X = [x₁ x₂; x₂ x₁].
    for eps in [1e-1, 1e-3, 1e-5, 1e-7] {
        let d1 = 1.0 + eps;
        let a = mat(&[&[d1, 1.0], &[1.0, d1]]);
        let sol = solve_checked(&a, &eye(2), &(eye(2) * (eps * eps)), &eye(2), 1e-13);
        let x1 = (2.0 * d1 + 2f64.sqrt() * ((d1 * d1 + 1.0).sqrt() + eps)) / 2.0;
        let x2 = x1 / (x1 - d1);
        let exact = mat(&[&[x1, x2], &[x2, x1]]);
        // The condition number of this CARE grows like 1/ε.
        assert!(rel_err(&sol.x, &exact) <= 100.0 * EPS / eps, "ε = {eps}");
    }
}

/// CAREX 2.5 (Laub 1992, H∞-type): Hamiltonian eigenvalues ±ε ± i, indefinite Q,
/// X = [2 1; 1 1] for every ε, closed loop −ε ± i.
fn carex_2_5(eps: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = mat(&[&[3.0 - eps, 1.0], &[4.0, 2.0 - eps]]);
    let b = mat(&[&[1.0], &[1.0]]);
    let q = mat(&[
        &[4.0 * eps - 11.0, 2.0 * eps - 5.0],
        &[2.0 * eps - 5.0, 2.0 * eps - 2.0],
    ]);
    (a, b, q, scalar(1.0))
}

#[test]
fn carex_2_5_eigenvalues_near_imaginary_axis() {
    let exact = mat(&[&[2.0, 1.0], &[1.0, 1.0]]);
    for eps in [1.0, 1e-2, 1e-4, 1e-6] {
        let (a, b, q, r) = carex_2_5(eps);
        let sol = solve_checked(&a, &b, &q, &r, 1e-13);
        // The closed-loop eigenvalues −ε ± i are within ε of the axis: the conditioning
        // of X degrades like 1/ε.
        assert!(rel_err(&sol.x, &exact) <= 100.0 * EPS / eps, "ε = {eps}");
        for z in &sol.closed_loop_eigenvalues {
            assert!((z.re + eps).abs() <= 100.0 * EPS / eps, "ε = {eps}: {z:?}");
            assert!(
                (z.im.abs() - 1.0).abs() <= 100.0 * EPS / eps,
                "ε = {eps}: {z:?}"
            );
        }
    }
    // ε = 0 (the collection's default): eigenvalues ±i on the axis, no stabilizing
    // solution (X = [2 1; 1 1] only gives a marginally stable closed loop).
    // (A, B) is controllable and Q indefinite: the mode at ω = 1 is neither
    // uncontrollable nor unobservable, the coupling puts H's eigenvalues ±i on the axis.
    let (a, b, q, r) = carex_2_5(0.0);
    let err = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap_err();
    assert!(
        matches!(
            err,
            CareError::HamiltonianEigenvaluesOnImaginaryAxis {
                cause: AxisModeCause::Coupled,
                frequency,
                ..
            } if (frequency - 1.0).abs() <= 1e-7
        ),
        "{err}"
    );
}

#[test]
fn carex_2_6_badly_scaled() {
    // Petkov et al. 1987: increasingly badly scaled as ε → ∞ (default 1e6). With the
    // orthogonal V = I − (2/3)𝟙𝟙ᵀ: A = ε V diag(1,2,3) V, B = I, R = ε I,
    // Q = V diag(1/ε, 1, ε) V, X = V diag(ε² + √(ε⁴+1), 2ε² + √(4ε⁴+ε), 3ε² + ε√(9ε²+1)) V.
    for eps in [1.0, 1e1, 1e2, 1e3] {
        let v = Mat::from_fn(3, 3, |i, j| f64::from(u8::from(i == j)) - 2.0 / 3.0);
        let a = &v * diag(&[eps, 2.0 * eps, 3.0 * eps]) * &v;
        let q = &v * diag(&[1.0 / eps, 1.0, eps]) * &v;
        let q = (&q + q.transpose()) * 0.5;
        let e2 = eps * eps;
        let x_diag = [
            e2 + (e2 * e2 + 1.0).sqrt(),
            2.0 * e2 + (4.0 * e2 * e2 + eps).sqrt(),
            3.0 * e2 + eps * (9.0 * e2 + 1.0).sqrt(),
        ];
        let exact = &v * diag(&x_diag) * &v;
        let sol = solve_checked(&a, &eye(3), &q, &(eye(3) * eps), 1e-13);
        assert!(rel_err(&sol.x, &exact) <= 1e3 * EPS * eps, "ε = {eps}");
    }
}

#[test]
fn carex_2_7_and_2_8_residual_only() {
    // 2.7: Chow/Kokotovic 1976, magnetic tape drive, stiff as ε → 0 (default 1e-6).
    for eps in [1e-2, 1e-4, 1e-6] {
        let a = mat(&[
            &[0.0, 0.4, 0.0, 0.0],
            &[0.0, 0.0, 0.345, 0.0],
            &[0.0, -0.524 / eps, -0.465 / eps, 0.262 / eps],
            &[0.0, 0.0, 0.0, -1.0 / eps],
        ]);
        let b = mat(&[&[0.0], &[0.0], &[0.0], &[1.0 / eps]]);
        solve_checked(&a, &b, &diag(&[1.0, 0.0, 1.0, 0.0]), &scalar(1.0), 1e-13);
    }
    // 2.8: Arnold/Laub 1984, Ex. 2: poor separation of the closed-loop spectrum as
    // ε → 0 (default 1e-6). Two closed-loop eigenvalues are −ε²/2 ± i(1 − ε²/2 + …):
    // at the default ε = 1e-6 they are within 5e-13 of the axis, 350 times the rounding
    // level ε‖H‖_F = 1.4e-15 of this well-conditioned (κ(λ) ≈ 1) eigenvalue, so the
    // solution exists and is computed; at ε = 1e-7 they are at 5e-15, below the test's
    // 2n·ε‖H‖_F·κ = 1.1e-14: within roundoff of the axis, refused.
    let carex_2_8 = |eps: f64| {
        let a = mat(&[
            &[-eps, 1.0, 0.0, 0.0],
            &[-1.0, -eps, 0.0, 0.0],
            &[0.0, 0.0, eps, 1.0],
            &[0.0, 0.0, -1.0, eps],
        ]);
        (
            a,
            Mat::from_fn(4, 1, |_, _| 1.0),
            Mat::from_fn(4, 4, |_, _| 1.0),
            scalar(1.0),
        )
    };
    for eps in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let (a, b, q, r) = carex_2_8(eps);
        let sol = solve_checked(&a, &b, &q, &r, 1e-13);
        let slowest = sol
            .closed_loop_eigenvalues
            .iter()
            .map(|z| z.re)
            .fold(f64::MIN, f64::max);
        assert!(
            (slowest + eps * eps / 2.0).abs() <= 0.01 * eps * eps,
            "ε = {eps}: {slowest:e}"
        );
    }
    let (a, b, q, r) = carex_2_8(1e-7);
    let err = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap_err();
    let CareError::HamiltonianEigenvaluesOnImaginaryAxis {
        min_abs_real_part,
        tolerance,
        frequency,
        cause,
    } = err
    else {
        panic!("{err}");
    };
    // Q = 𝟙𝟙ᵀ ⪰ 0: a mode within roundoff of the axis is nearly uncontrollable or nearly
    // unobservable (A's two oscillators, −ε ± i and ε ± i, share one input and one
    // weighted output), never coupled.
    assert_ne!(cause, AxisModeCause::Coupled);
    // The critical eigenvalue is the closed-loop pair −ε²/2 ± i (to rounding), compared
    // with 2n·ε‖H‖_F·κ, κ ≈ 1 (‖H‖_F = √40).
    assert!((frequency - 1.0).abs() <= 1e-6, "{frequency}");
    assert!(min_abs_real_part <= 1e-14, "{min_abs_real_part:e}");
    let rounding = 8.0 * EPS * 40f64.sqrt();
    assert!(
        tolerance >= rounding && tolerance <= 1.1 * rounding,
        "{tolerance:e} vs {rounding:e}"
    );
}

#[test]
fn carex_3_1_string_of_vehicles() {
    // Laub 1979, Ex. 4: l = 20 vehicles, n = 2l − 1 = 39, m = l, Q = 10 CᵀC.
    let l = 20;
    let n = 2 * l - 1;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, l);
    let mut c = Mat::<f64>::zeros(l - 1, n);
    for i in 0..n {
        if i % 2 == 0 {
            a[(i, i)] = -1.0;
            b[(i, i / 2)] = 1.0;
        } else {
            a[(i, i - 1)] = 1.0;
            a[(i, i + 1)] = -1.0;
            c[(i / 2, i)] = 1.0;
        }
    }
    let q = c.transpose() * &c * 10.0;
    solve_checked(&a, &b, &q, &eye(l), 1e-13);
}

#[test]
fn carex_3_2_circulant() {
    // Laub 1979, Ex. 5: A circulant tridiag(1, −2, 1) of order 64, B = R = Q = I.
    // Diagonalized by the Fourier basis: X is circulant with first column
    // x_j = (1/n) Σ_k d_k cos(2πkj/n), d_k = λ_k + √(λ_k² + 1), λ_k = −2 + 2cos(2πk/n).
    let n = 64;
    let a = Mat::from_fn(n, n, |i, j| {
        if i == j {
            -2.0
        } else if (i + 1) % n == j || (j + 1) % n == i {
            1.0
        } else {
            0.0
        }
    });
    let theta = std::f64::consts::TAU / n as f64;
    let d: Vec<f64> = (0..n)
        .map(|k| {
            let lambda = -2.0 + 2.0 * (theta * k as f64).cos();
            lambda + (lambda * lambda + 1.0).sqrt()
        })
        .collect();
    let first: Vec<f64> = (0..n)
        .map(|j| {
            (0..n)
                .map(|k| d[k] * (theta * (k * j) as f64).cos())
                .sum::<f64>()
                / n as f64
        })
        .collect();
    let exact = Mat::from_fn(n, n, |i, j| first[(i + n - j) % n]);
    let sol = solve_checked(&a, &eye(n), &eye(n), &eye(n), 1e-13);
    assert!(rel_err(&sol.x, &exact) <= 1e3 * EPS * n as f64);
}

#[test]
fn carex_4_1_ill_conditioned_chain() {
    // Laub 1979, Ex. 6: A = upper shift of order n, B = e_n, Q = q e₁e₁ᵀ, R = r;
    // the known entry is X(1,n) = X(n,1) = √(q r). The solution norm grows
    // combinatorially with n (n = 21 is the default).
    for (n, q0, r0) in [
        (5, 1.0, 1.0),
        (10, 1.0, 1.0),
        (21, 1.0, 1.0),
        (8, 4.0, 0.25),
        (8, 2.0, 8.0),
    ] {
        let a = Mat::from_fn(n, n, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
        let b = Mat::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
        let q = Mat::from_fn(n, n, |i, j| if i == 0 && j == 0 { q0 } else { 0.0 });
        let sol = solve_checked(&a, &b, &q, &scalar(r0), 1e-12);
        let expected = (q0 * r0).sqrt();
        let tol = 1e3 * EPS * sol.x.norm_l2();
        assert!((sol.x[(0, n - 1)] - expected).abs() <= tol, "n = {n}");
    }
}

#[test]
fn carex_4_2_heat_equation() {
    // Rosen/Wang 1992: LQ control of 1-D heat flow, Galerkin finite elements of order
    // n = 100, α = 0.01, β = γ = 1, actuator/sensor supports [0.2, 0.3].
    let n = 100;
    let (alpha, beta, gamma) = (0.01, 1.0, 1.0);
    let (b_int, c_int) = ((0.2, 0.3), (0.2, 0.3));
    let h = (n + 1) as f64;
    let tridiag = |d: f64, o: f64| {
        Mat::from_fn(n, n, |i, j| {
            if i == j {
                d
            } else if i.abs_diff(j) == 1 {
                o
            } else {
                0.0
            }
        })
    };
    let gram = tridiag(4.0 / (6.0 * h), 1.0 / (6.0 * h));
    let stiffness = tridiag(-2.0 * alpha * h, alpha * h);
    let lu = gram.partial_piv_lu();
    let a = lu.solve(&stiffness);
    // ∫ of the i-th hat function over [lo, hi] (1-based i, as in BB01AD).
    let hat_integral = |i: usize, (lo, hi): (f64, f64)| {
        let i = i as f64;
        let x1 = ((i - 1.0) / h).max(lo);
        let x2 = ((i + 1.0) / h).min(hi);
        if x1 >= x2 {
            return 0.0;
        }
        let mut v = x2 - x1;
        let t = x2.min(i / h);
        if x1 < t {
            v += h * (t * t - x1 * x1) / 2.0 + i * (x1 - t);
        }
        let t = x1.max(i / h);
        if t < x2 {
            v -= h * (x2 * x2 - t * t) / 2.0 + i * (t - x2);
        }
        v
    };
    let b_raw = Mat::from_fn(n, 1, |i, _| beta * hat_integral(i + 1, b_int));
    let c = Mat::from_fn(1, n, |_, j| gamma * hat_integral(j + 1, c_int));
    let b = lu.solve(&b_raw);
    let q = c.transpose() * &c;
    solve_checked(&a, &b, &q, &scalar(1.0), 1e-13);
}

#[test]
fn carex_4_3_coupled_springs() {
    // Hench et al. 1995: l = 30 masses, n = 2l = 60, m = 2, μ = 4, δ = 4, κ = 1, Q = I.
    let l = 30;
    let n = 2 * l;
    let (mu, delta, kappa) = (4.0, 4.0, 1.0);
    let mut a = Mat::<f64>::zeros(n, n);
    for i in 0..l {
        a[(i, l + i)] = 1.0;
        a[(l + i, l + i)] = -delta / mu;
        let self_coupling = if i == 0 || i == l - 1 { 1.0 } else { 2.0 };
        a[(l + i, i)] = -kappa / mu * self_coupling;
        if i > 0 {
            a[(l + i, i - 1)] = kappa / mu;
        }
        if i + 1 < l {
            a[(l + i, i + 1)] = kappa / mu;
        }
    }
    let mut b = Mat::<f64>::zeros(n, 2);
    b[(l, 0)] = 1.0 / mu;
    b[(n - 1, 1)] = -1.0 / mu;
    solve_checked(&a, &b, &eye(n), &eye(2), 1e-13);
}

/// CAREX 4.4 (n = 421, m = 211, R = I) from `testdata/carex_4_4.txt` (see its header).
fn carex_4_4() -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let text = include_str!("testdata/carex_4_4.txt");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut read = |name: &str| -> Mat<f64> {
        let header: Vec<&str> = lines.next().expect("header").split(' ').collect();
        assert_eq!(header[0], name);
        let [rows, cols, nonzeros] = [1, 2, 3].map(|k| header[k].parse::<usize>().expect("size"));
        let mut m = Mat::zeros(rows, cols);
        for _ in 0..nonzeros {
            let entry: Vec<&str> = lines.next().expect("entry").split(' ').collect();
            let (i, j) = (entry[0].parse::<usize>(), entry[1].parse::<usize>());
            m[(i.expect("row"), j.expect("col"))] = entry[2].parse::<f64>().expect("value");
        }
        m
    };
    let (a, b, q) = (read("A"), read("B"), read("Q"));
    let m = b.ncols();
    (a, b, q, eye(m))
}

#[test]
fn carex_4_4_badly_scaled_states_are_balanced_before_the_axis_test() {
    // ‖A‖_F = 6.1e11 with entries from 1e-6 to 1e12: unbalanced, ‖Ĥ‖_F = 8.6e11 makes
    // the coarse bound 100·2n·ε‖Ĥ‖_F = 16 against a true gap min|Re λ| = 0.016. After
    // balancing ‖H̃‖_F ≈ 2.5e6 (the units of the states, not the problem, made the
    // norm), and the problem solves to a backward error at the level of a few n·ε.
    let (a, b, q, r) = carex_4_4();
    assert_eq!((a.nrows(), b.ncols()), (421, 211));
    let sol = solve_checked(&a, &b, &q, &r, 1e-12);
    let (lo, hi) = sol
        .state_scaling
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
    assert!(hi / lo >= 2f64.powi(16), "balancing range {lo:e}..{hi:e}");
    assert_psd(&sol.x, false);
}

// ---------------------------------------------------------------- edge cases

#[test]
fn empty_state_space() {
    let sol = solve_care(
        Mat::<f64>::zeros(0, 0).as_ref(),
        Mat::<f64>::zeros(0, 2).as_ref(),
        Mat::<f64>::zeros(0, 0).as_ref(),
        eye(2).as_ref(),
    )
    .unwrap();
    assert_eq!((sol.x.nrows(), sol.x.ncols()), (0, 0));
    assert_eq!((sol.gain.nrows(), sol.gain.ncols()), (2, 0));
    assert!(sol.closed_loop_eigenvalues.is_empty());
    assert_eq!(sol.relative_residual, 0.0);
    // R is still validated when n = 0.
    let err = solve_care(
        Mat::<f64>::zeros(0, 0).as_ref(),
        Mat::<f64>::zeros(0, 1).as_ref(),
        Mat::<f64>::zeros(0, 0).as_ref(),
        scalar(-1.0).as_ref(),
    )
    .unwrap_err();
    assert_eq!(err, CareError::RNotPositiveDefinite);
}

#[test]
fn no_inputs_reduces_to_lyapunov() {
    let mut rng = SplitMix64(5);
    let n = 6;
    let m0 = rng.matrix(n, n);
    let shift = spectral_abscissa(m0.as_ref()).unwrap() + 1.0;
    let a = &m0 - eye(n) * shift; // Hurwitz
    let c = rng.matrix(2, n);
    let q = c.transpose() * &c;
    let b = Mat::<f64>::zeros(n, 0);
    let r = Mat::<f64>::zeros(0, 0);
    let sol = solve_checked(&a, &b, &q, &r, 1e-13);
    let x_lyap = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
    assert!(rel_err(&sol.x, &x_lyap) <= 1e-10);
    // Unstable A without inputs: not stabilizable.
    let err = solve_care(
        (&a + eye(n) * (2.0 * shift)).as_ref(),
        b.as_ref(),
        q.as_ref(),
        r.as_ref(),
    );
    assert!(
        matches!(err, Err(CareError::NotStabilizable { .. })),
        "{err:?}"
    );
}

#[test]
fn stable_a_with_zero_q_gives_zero_solution() {
    let a = mat(&[&[-1.0, 2.0], &[0.0, -3.0]]);
    let b = mat(&[&[1.0], &[1.0]]);
    let sol = solve_checked(&a, &b, &Mat::zeros(2, 2), &scalar(1.0), 1e-14);
    assert!(sol.x.norm_max() <= 1e-14);
}

// ---------------------------------------------------------------- no stabilizing solution

#[test]
fn uncontrollable_unstable_mode_is_not_stabilizable() {
    let a = diag(&[1.0, -1.0]);
    let b = mat(&[&[0.0], &[1.0]]);
    let err = solve_care(
        a.as_ref(),
        b.as_ref(),
        eye(2).as_ref(),
        scalar(1.0).as_ref(),
    );
    assert!(
        matches!(err, Err(CareError::NotStabilizable { .. })),
        "{err:?}"
    );
    // Larger: a random controllable part plus an uncontrollable unstable block.
    let mut rng = SplitMix64(11);
    let n = 7;
    let mut a = rng.matrix(n, n);
    for j in 0..n - 2 {
        a[(n - 2, j)] = 0.0;
        a[(n - 1, j)] = 0.0;
    }
    a[(n - 2, n - 2)] = 0.5;
    a[(n - 2, n - 1)] = 1.0;
    a[(n - 1, n - 2)] = -1.0;
    a[(n - 1, n - 1)] = 0.5; // eigenvalues 0.5 ± i, unreachable
    let mut b = rng.matrix(n, 2);
    for j in 0..2 {
        b[(n - 2, j)] = 0.0;
        b[(n - 1, j)] = 0.0;
    }
    let err = solve_care(a.as_ref(), b.as_ref(), eye(n).as_ref(), eye(2).as_ref());
    assert!(
        matches!(err, Err(CareError::NotStabilizable { .. })),
        "{err:?}"
    );
}

#[test]
fn imaginary_axis_modes_have_no_stabilizing_solution() {
    use AxisModeCause::{Uncontrollable, UncontrollableAndUnobservable, Unobservable};
    let axis = |a: &Mat<f64>,
                b: &Mat<f64>,
                q: &Mat<f64>,
                r: &Mat<f64>,
                (omega, expected): (f64, AxisModeCause)| {
        let err = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap_err();
        let CareError::HamiltonianEigenvaluesOnImaginaryAxis {
            frequency, cause, ..
        } = err
        else {
            panic!("{err}");
        };
        // A defective pair is split by up to √ε in the frequency as well.
        assert!((frequency - omega).abs() <= 1e-7, "{frequency} vs {omega}");
        assert_eq!(cause, expected, "{err}");
        assert!(err.to_string().contains(&cause.to_string()), "{err}");
    };
    let oscillator = mat(&[&[0.0, 1.0], &[-1.0, 0.0]]);
    // Unobservable imaginary-axis modes (Q = 0): oscillator, and an integrator.
    axis(
        &oscillator,
        &eye(2),
        &Mat::zeros(2, 2),
        &eye(2),
        (1.0, Unobservable),
    );
    axis(
        &mat(&[&[0.0, 2.0], &[-0.5, 0.0]]),
        &mat(&[&[1.0], &[0.0]]),
        &Mat::zeros(2, 2),
        &scalar(1.0),
        (1.0, Unobservable),
    );
    axis(
        &scalar(0.0),
        &scalar(1.0),
        &scalar(0.0),
        &scalar(1.0),
        (0.0, Unobservable),
    );
    // Unobservable through C: mode ±2i of a 4×4 system, Q = CᵀC with C blind to it.
    let a = mat(&[
        &[-1.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 2.0, 0.0],
        &[0.0, -2.0, 0.0, 0.0],
        &[1.0, 0.0, 0.0, -3.0],
    ]);
    let c = mat(&[&[1.0, 0.0, 0.0, 1.0]]);
    let b = Mat::from_fn(4, 1, |_, _| 1.0);
    axis(
        &a,
        &b,
        &(c.transpose() * &c),
        &scalar(1.0),
        (2.0, Unobservable),
    );
    // Uncontrollable imaginary-axis modes (defective Hamiltonian eigenvalues).
    axis(
        &oscillator,
        &Mat::zeros(2, 1),
        &eye(2),
        &scalar(1.0),
        (1.0, Uncontrollable),
    );
    axis(
        &scalar(0.0),
        &scalar(0.0),
        &scalar(1.0),
        &scalar(1.0),
        (0.0, Uncontrollable),
    );
    // Both: an integrator neither driven nor weighted.
    axis(
        &scalar(0.0),
        &scalar(0.0),
        &scalar(0.0),
        &scalar(1.0),
        (0.0, UncontrollableAndUnobservable),
    );
    let a = mat(&[
        &[0.0, 1.0, 0.0, 0.0],
        &[-1.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, -1.0, 1.0],
        &[0.0, 0.0, 0.0, -2.0],
    ]);
    axis(
        &a,
        &mat(&[&[0.0], &[0.0], &[1.0], &[1.0]]),
        &eye(4),
        &scalar(1.0),
        (1.0, Uncontrollable),
    );
    // Uncontrollable but observable through a rank-one Q, at n = 3 and n = 4: the
    // oscillator's eigenvector (1, i, 0, …)/√2 is seen by Q = e₁e₁ᵀ, so [A − iI; Q] has
    // full column rank. (Its real embedding is 4n × 2n: any truncation to fewer rows
    // would have a null vector here, Q x = 0 leaving n − 1 directions for the one row
    // kept of the lower block, and name the mode unobservable too.)
    let e1 = |n: usize| Mat::from_fn(n, n, |i, j| if i == 0 && j == 0 { 1.0 } else { 0.0 });
    axis(
        &mat(&[&[0.0, 1.0, 0.0], &[-1.0, 0.0, 0.0], &[0.0, 0.0, -1.0]]),
        &mat(&[&[0.0], &[0.0], &[1.0]]),
        &e1(3),
        &scalar(1.0),
        (1.0, Uncontrollable),
    );
    axis(
        &a,
        &mat(&[&[0.0], &[0.0], &[1.0], &[1.0]]),
        &e1(4),
        &scalar(1.0),
        (1.0, Uncontrollable),
    );
}

#[test]
fn a_mode_near_the_axis_is_named_by_the_nearer_relative_rank_deficiency() {
    // Neither PBH test is deficient at √ε, Q ⪰ 0: the cause is the test with the smaller
    // singular value relative to its scale. A = diag(ωJ, −1, −1) with ω = 100, J the unit
    // rotation, has the mode iω with right and left eigenvector v = (1, i, 0, 0)/√2 and
    // its other singular values of A − iωI at 2ω and |−1 − iω|, far above the data below;
    // so to relative O(10⁻⁸):
    //   σ_min[A − iωI, W] = |vᴴ W| = w/√2  for W = (w, 0, 1, 1)ᵀ,
    //   σ_min[A − iωI; Q] = ‖Q v‖ = q      for Q = diag(q, q, 1000, d), |d| ≪ q,
    // with the scales ‖A‖_F + ω + ‖W‖_F = √(2ω² + 2) + ω + √(2 + w²) ≈ 242.84 and
    // ‖A‖_F + ω + ‖Q‖_F ≈ 1241.43, whose ratio is 0.1956. The mode is named uncontrollable
    // when (w/√2)/q is below that ratio: 0.1 and 0.5 fall on either side by a factor 2
    // (a scale ‖A‖_F − ω would put the ratio at 0.041, ‖A‖_F · ω at 0.934).
    // d = −2·10⁻¹¹ is zero to rounding (the floor −100 n ε ‖Q‖_F ≈ −8.9·10⁻¹¹; a floor
    // 16 times smaller would not admit it), so Q counts as semidefinite; d = −10⁻⁶ does
    // not, and with indefinite Q and neither test deficient the cause is the coupling.
    let omega = 100.0;
    let a = mat(&[
        &[0.0, omega, 0.0, 0.0],
        &[-omega, 0.0, 0.0, 0.0],
        &[0.0, 0.0, -1.0, 0.0],
        &[0.0, 0.0, 0.0, -1.0],
    ]);
    let q_small = 1e-3;
    let cause = |ratio: f64, d: f64| {
        let q = diag(&[q_small, q_small, 1000.0, d]);
        let w_small = ratio * q_small * 2f64.sqrt();
        let w = mat(&[&[w_small], &[0.0], &[1.0], &[1.0]]);
        // Both relative margins ≥ 4·10⁻⁷, over 10 times the √ε ≈ 1.5·10⁻⁸ of a deficiency.
        let scale = (2.0 * omega * omega + 2.0_f64).sqrt() + omega;
        assert!(w_small / 2f64.sqrt() / (scale + 2.0 + w_small) > 10.0 * f64::EPSILON.sqrt());
        assert!(q_small / (scale + 1000.0) > 10.0 * f64::EPSILON.sqrt());
        axis::axis_mode_cause(a.as_ref(), w.as_ref(), q.as_ref(), omega)
    };
    let floor = -100.0 * 4.0 * f64::EPSILON * diag(&[q_small, q_small, 1000.0, -2e-11]).norm_l2();
    assert!(-2e-11 > floor && -2e-11 < floor / 16.0, "{floor:e}");
    assert_eq!(cause(0.1, -2e-11), AxisModeCause::Uncontrollable);
    assert_eq!(cause(0.5, -2e-11), AxisModeCause::Unobservable);
    assert_eq!(cause(0.1, -1e-6), AxisModeCause::Coupled);
    assert_eq!(cause(0.5, -1e-6), AxisModeCause::Coupled);
}

// ---------------------------------------------------------------- invalid input

#[test]
fn invalid_shapes_are_reported() {
    let a = eye(3);
    let b = Mat::<f64>::zeros(3, 2);
    let q = eye(3);
    let r = eye(2);
    let shape_err = |a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>| -> &'static str {
        match solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()) {
            Err(CareError::Argument(ArgumentError::DimensionMismatch { which, .. })) => which,
            other => panic!("expected DimensionMismatch, got {other:?}"),
        }
    };
    assert_eq!(shape_err(&Mat::zeros(3, 2), &b, &q, &r), "A");
    assert_eq!(shape_err(&a, &Mat::zeros(2, 2), &q, &r), "B");
    assert_eq!(shape_err(&a, &b, &eye(2), &r), "Q");
    assert_eq!(shape_err(&a, &b, &Mat::zeros(3, 2), &r), "Q");
    assert_eq!(shape_err(&a, &b, &q, &eye(3)), "R");
    let err = care_relative_residual(
        a.as_ref(),
        b.as_ref(),
        q.as_ref(),
        r.as_ref(),
        eye(2).as_ref(),
    );
    assert!(matches!(
        err,
        Err(CareError::Argument(ArgumentError::DimensionMismatch {
            which: "X",
            ..
        }))
    ));
}

#[test]
fn non_finite_input_is_reported() {
    let base = [eye(2), mat(&[&[0.0], &[1.0]]), eye(2), scalar(1.0)];
    for (k, name) in ["A", "B", "Q", "R"].into_iter().enumerate() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = base.clone();
            m[k][(0, 0)] = bad;
            let err = solve_care(m[0].as_ref(), m[1].as_ref(), m[2].as_ref(), m[3].as_ref());
            assert_eq!(
                err.unwrap_err(),
                CareError::Argument(ArgumentError::NonFinite { which: name })
            );
        }
    }
    let x = mat(&[&[f64::NAN, 0.0], &[0.0, 1.0]]);
    let err = care_relative_residual(
        base[0].as_ref(),
        base[1].as_ref(),
        base[2].as_ref(),
        base[3].as_ref(),
        x.as_ref(),
    );
    assert_eq!(
        err.unwrap_err(),
        CareError::Argument(ArgumentError::NonFinite { which: "X" })
    );
}

#[test]
fn asymmetric_weights_and_indefinite_r_are_rejected() {
    let a = eye(2);
    let b = eye(2);
    let run =
        |q: &Mat<f64>, r: &Mat<f64>| solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
    let q_bad = mat(&[&[1.0, 0.1], &[0.0, 1.0]]);
    assert!(matches!(
        run(&q_bad, &eye(2)),
        Err(CareError::NotSymmetric { which: "Q", .. })
    ));
    let r_bad = mat(&[&[1.0, 0.0], &[1e-6, 1.0]]);
    assert!(matches!(
        run(&eye(2), &r_bad),
        Err(CareError::NotSymmetric { which: "R", .. })
    ));
    for r in [
        mat(&[&[1.0, 2.0], &[2.0, 1.0]]),
        Mat::zeros(2, 2),
        eye(2) * -1.0,
    ] {
        assert_eq!(
            run(&eye(2), &r).unwrap_err(),
            CareError::RNotPositiveDefinite
        );
    }
    // Asymmetry at roundoff level is accepted (and removed).
    // With A = B = Q = R = I the stabilizing solution is X = (1 + √2) I; an asymmetry
    // of 1e-17 perturbs X by O(1e-17), far below 1e-14.
    let mut q = eye(2);
    q[(0, 1)] = 1e-17;
    let sol = run(&q, &eye(2)).expect("roundoff-level asymmetry is accepted");
    let exact = eye(2) * (1.0 + 2f64.sqrt());
    assert!(rel_err(&sol.x, &exact) <= 1e-14, "X = {:?}", sol.x);
    assert_eq!(sol.x[(0, 1)], sol.x[(1, 0)], "X not exactly symmetric");
}

#[test]
fn time_scaling_invariance_over_extreme_magnitudes() {
    // (A, B, Q, R) → (sA, √s B, sQ, R) multiplies the CARE by s: X is unchanged.
    let mut rng = SplitMix64(77);
    let (a, b) = random_stabilizable(&mut rng, 6, 2);
    let c = rng.matrix(2, 6);
    let q = c.transpose() * &c;
    let r = rng.spd(2);
    let reference = solve_checked(&a, &b, &q, &r, 1e-12);
    for s in [1e-300, 1e-150, 1e-20, 1e20, 1e150, 1e300] {
        let sol = solve_checked(&(&a * s), &(&b * s.sqrt()), &(&q * s), &r, 1e-12);
        assert!(rel_err(&sol.x, &reference.x) <= 1e-12, "s = {s:e}");
    }
}

#[test]
fn extreme_magnitudes_never_panic() {
    // Every outcome is a value or a typed error; solutions that are returned honour
    // their contract.
    let mut rng = SplitMix64(99);
    let scales = [
        0.0,
        1e-300,
        1e-150,
        1e-20,
        1.0,
        1e20,
        1e150,
        1e300,
        f64::MAX,
    ];
    for (k, &sa) in scales.iter().enumerate() {
        for &sq in &scales {
            let sr = scales[(k * 7 + 3) % scales.len()];
            let a = rng.matrix(3, 3) * sa;
            let b = rng.matrix(3, 2) * sa.sqrt();
            let q = rng.spd(3) * sq;
            let r = rng.spd(2) * sr;
            if let Ok(sol) = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()) {
                assert!(sol.x.is_all_finite() && sol.relative_residual <= 1e-10);
                assert!(sol.closed_loop_eigenvalues.iter().all(|z| z.re < 0.0));
            }
            if let Ok(x) = solve_lyapunov(a.as_ref(), q.as_ref()) {
                // A returned solution honours its contract: finite, and a residual
                // AᵀX + XA + Q at roundoff level relative to the terms (Bartels–Stewart
                // is backward stable with respect to the Schur reduction).
                assert!(x.is_all_finite(), "non-finite Lyapunov solution");
                // Below ~1e-150 the Schur iteration's products of entries underflow
                // past f64::MIN_POSITIVE and relative accuracy is lost by design of
                // the format: only finiteness is a contract there.
                // Likewise when the solution's own size ‖Q‖/‖A‖ underflows (X rounds
                // to 0, the nearest representable matrix).
                if sa.min(sq) < 1e-150 || sq / sa < 1e-280 {
                    continue;
                }
                let residual = (a.transpose() * &x + &x * &a + &q).norm_l2();
                let terms = 2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2();
                assert!(
                    residual <= 1e-10 * terms || !terms.is_finite(),
                    "Lyapunov residual {residual:e} vs terms {terms:e} (sa = {sa:e}, sq = {sq:e})"
                );
            }
        }
    }
    let huge_b = mat(&[&[1e300], &[1e300]]);
    let err = solve_care(
        eye(2).as_ref(),
        huge_b.as_ref(),
        eye(2).as_ref(),
        scalar(1e-300).as_ref(),
    );
    assert!(matches!(err, Err(CareError::Overflow { .. })), "{err:?}");
}

// ---------------------------------------------------------------- Lyapunov

fn lyapunov_relative_residual(a: &Mat<f64>, q: &Mat<f64>, x: &Mat<f64>) -> f64 {
    let res = a.transpose() * x + x * a + q;
    res.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2())
}

#[test]
fn lyapunov_random_stable_systems() {
    let mut rng = SplitMix64(2024);
    for n in 1..=40 {
        let m0 = rng.matrix(n, n);
        let shift = spectral_abscissa(m0.as_ref()).unwrap() + 0.1 + rng.uniform();
        let a = &m0 - eye(n) * shift;
        // Symmetric positive definite Q: X symmetric positive definite.
        let q = rng.spd(n);
        let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
        assert!((0..n).all(|i| (0..n).all(|j| x[(i, j)] == x[(j, i)])));
        assert!(
            lyapunov_relative_residual(&a, &q, &x) <= 10.0 * n as f64 * EPS,
            "n = {n}"
        );
        assert_psd(&x, true);
        // General (nonsymmetric) Q.
        let q = rng.matrix(n, n);
        let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
        assert!(
            lyapunov_relative_residual(&a, &q, &x) <= 10.0 * n as f64 * EPS,
            "n = {n}"
        );
    }
}

#[test]
fn lyapunov_closed_forms_and_unstable_nonsingular_a() {
    // A = −I: 2X = Q.
    let q = mat(&[&[2.0, 1.0], &[1.0, 4.0]]);
    let x = solve_lyapunov((eye(2) * -1.0).as_ref(), q.as_ref()).unwrap();
    assert!(rel_err(&x, &(&q * 0.5)) <= 4.0 * EPS);
    // Unstable but nonsingular operator (λᵢ + λⱼ ≠ 0): still uniquely solvable.
    let a = mat(&[&[1.0, 3.0], &[0.0, 2.0]]);
    let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
    assert!(lyapunov_relative_residual(&a, &q, &x) <= 10.0 * EPS);
    // Rotation-dominated A (complex eigenvalues, 2×2 Schur blocks in a 6×6).
    let mut rng = SplitMix64(3);
    let s = rng.matrix(6, 6);
    let a = (&s - s.transpose()) * 3.0 - eye(6) * 0.01;
    let q = rng.spd(6);
    let x = solve_lyapunov(a.as_ref(), q.as_ref()).unwrap();
    assert!(lyapunov_relative_residual(&a, &q, &x) <= 1e3 * EPS);
}

#[test]
fn lyapunov_singular_and_invalid_input() {
    let q = eye(2);
    for a in [
        diag(&[1.0, -1.0]),
        mat(&[&[0.0, 1.0], &[-1.0, 0.0]]),
        Mat::zeros(2, 2),
    ] {
        assert_eq!(
            solve_lyapunov(a.as_ref(), q.as_ref()).unwrap_err(),
            LyapunovError::Singular
        );
    }
    assert!(matches!(
        solve_lyapunov(Mat::<f64>::zeros(2, 3).as_ref(), q.as_ref()),
        Err(LyapunovError::Argument(ArgumentError::DimensionMismatch {
            which: "A",
            ..
        }))
    ));
    assert!(matches!(
        solve_lyapunov(eye(3).as_ref(), q.as_ref()),
        Err(LyapunovError::Argument(ArgumentError::DimensionMismatch {
            which: "Q",
            ..
        }))
    ));
    let mut bad = eye(2);
    bad[(1, 0)] = f64::NAN;
    assert_eq!(
        solve_lyapunov(bad.as_ref(), q.as_ref()).unwrap_err(),
        LyapunovError::Argument(ArgumentError::NonFinite { which: "A" })
    );
    assert_eq!(
        solve_lyapunov((eye(2) * -1.0).as_ref(), bad.as_ref()).unwrap_err(),
        LyapunovError::Argument(ArgumentError::NonFinite { which: "Q" })
    );
    let empty = solve_lyapunov(
        Mat::<f64>::zeros(0, 0).as_ref(),
        Mat::<f64>::zeros(0, 0).as_ref(),
    );
    assert_eq!(empty.unwrap().nrows(), 0);
}

// ------------------------------------------------ generalized CARE (S, E)

/// The scalar case by hand: a = 1, b = 1, e = 2, q = 1, r = 1, s = 1/2 gives
/// 4x − (2x + 1/2)² + 1 = 0, i.e. 4x² − 2x − 3/4 = 0, x ∈ {3/4, −1/4}; the stabilizing
/// root is 3/4 (K = 2x + 1/2 = 2, pencil eigenvalue (1 − 2)/2 = −1/2).
#[test]
fn generalized_scalar_case_has_the_closed_form_root() {
    let sol = solve_generalized_care(
        scalar(1.0).as_ref(),
        scalar(1.0).as_ref(),
        scalar(1.0).as_ref(),
        scalar(1.0).as_ref(),
        Some(scalar(0.5).as_ref()),
        Some(scalar(2.0).as_ref()),
    )
    .unwrap();
    assert!((sol.x[(0, 0)] - 0.75).abs() < 1e-14, "{:?}", sol.x);
    assert!((sol.gain[(0, 0)] - 2.0).abs() < 1e-14);
    assert!((sol.closed_loop_eigenvalues[0].re + 0.5).abs() < 1e-14);
    assert!(sol.relative_residual < 1e-15);
}

/// With E = I and S = 0 it is the standard CARE: the same X as `solve_care`.
#[test]
fn generalized_with_identity_e_and_no_cross_term_is_the_standard_care() {
    let mut rng = SplitMix64(7);
    let n = 5;
    let a = Mat::from_fn(n, n, |_, _| rng.normal());
    let b = Mat::from_fn(n, 2, |_, _| rng.normal());
    let q = Mat::<f64>::identity(n, n);
    let r = Mat::<f64>::identity(2, 2);
    let standard = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    let general =
        solve_generalized_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, None).unwrap();
    let diff = (&general.x - &standard.x).norm_l2() / standard.x.norm_l2();
    assert!(diff < 1e-13, "{diff}");
}

/// A nonsymmetric E and a cross term: X against a reference computed independently
/// (numpy: Â = E⁻¹A, B̂ = E⁻¹B, A_s = Â − B̂R⁻¹Sᵀ, Q_s = Q − SR⁻¹Sᵀ, scipy 1.17's
/// `solve_continuous_are(A_s, B̂, Q_s, R)`, X = E⁻ᵀX̃E⁻¹; its residual on the original
/// equation 2.4e-14). scipy's own `e=` path returns a residual of 0.30 on this E, so it
/// is not the reference.
#[test]
fn generalized_nonsymmetric_e_with_a_cross_term_matches_the_reference() {
    let a = mat(&[&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[-1.0, -2.0, 0.5]]);
    let b = mat(&[&[0.0], &[0.0], &[1.0]]);
    let e = mat(&[&[1.0, 0.2, 0.0], &[0.0, 1.5, 0.0], &[0.1, 0.0, 1.0]]);
    let q = diag(&[2.0, 1.0, 0.5]);
    let r = scalar(0.7);
    let s = mat(&[&[0.1], &[0.0], &[0.2]]);
    let sol = solve_generalized_care(
        a.as_ref(),
        b.as_ref(),
        q.as_ref(),
        r.as_ref(),
        Some(s.as_ref()),
        Some(e.as_ref()),
    )
    .unwrap();
    let want = mat(&[
        &[4.817852829319091, 2.8951739947131405, 0.471856884327143],
        &[2.89517399471314, 3.671662568729345, 1.1212839113039321],
        &[0.471856884327143, 1.1212839113039321, 1.5292380055035848],
    ]);
    let diff = (&sol.x - &want).norm_l2() / want.norm_l2();
    assert!(diff < 1e-12, "{diff}: {:?}", sol.x);
    let k = [1.0354009783964306, 2.5375674911733244, 2.470340007862264];
    for (j, kj) in k.iter().enumerate() {
        assert!((sol.gain[(0, j)] - kj).abs() < 1e-11 * kj.abs().max(1.0));
    }
    assert!(sol.relative_residual < 1e-14, "{}", sol.relative_residual);
    // The pencil's eigenvalues (numpy): −0.69912, −0.62894 ± 1.24312i.
    assert!((sol.closed_loop_eigenvalues[0].re - -0.699122706087766).abs() < 1e-10);
}

/// Seeded random well-conditioned problems: residual ≤ 1e-12 and a stable pencil.
#[test]
fn generalized_random_well_conditioned_cases_solve_to_a_small_residual() {
    let mut rng = SplitMix64(1477);
    for (n, m) in [(3, 1), (6, 2), (10, 3), (15, 4)] {
        let a = Mat::from_fn(n, n, |_, _| rng.normal());
        let b = Mat::from_fn(n, m, |_, _| rng.normal());
        let c = Mat::from_fn(n, n, |_, _| rng.normal());
        let q = c.transpose() * &c + Mat::<f64>::identity(n, n);
        let rr = Mat::from_fn(m, m, |_, _| rng.normal());
        let r = rr.transpose() * &rr + Mat::<f64>::identity(m, m);
        let s = Mat::from_fn(n, m, |_, _| 0.1 * rng.normal());
        let e = Mat::from_fn(
            n,
            n,
            |i, j| if i == j { 1.0 } else { 0.0 } + 0.1 * rng.normal(),
        );
        let sol = solve_generalized_care(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
            Some(s.as_ref()),
            Some(e.as_ref()),
        )
        .unwrap();
        assert!(
            sol.relative_residual <= 1e-12,
            "n = {n}: {}",
            sol.relative_residual
        );
        assert!(
            sol.closed_loop_eigenvalues.iter().all(|z| z.re < 0.0),
            "n = {n}"
        );
        assert_eq!(sol.x, sol.x.transpose().to_owned());
    }
}

#[test]
fn generalized_refuses_a_singular_e_and_wrong_shapes() {
    let a = diag(&[-1.0, -2.0]);
    let b = mat(&[&[1.0], &[1.0]]);
    let q = diag(&[1.0, 1.0]);
    let r = scalar(1.0);
    let singular = mat(&[&[1.0, 2.0], &[2.0, 4.0]]);
    assert!(matches!(
        solve_generalized_care(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
            None,
            Some(singular.as_ref())
        ),
        Err(CareError::SingularE { .. })
    ));
    let s = mat(&[&[1.0, 0.0]]);
    assert!(matches!(
        solve_generalized_care(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
            Some(s.as_ref()),
            None
        ),
        Err(CareError::GeneralShape {
            which: "S",
            expected: (2, 1),
            found: (1, 2)
        })
    ));
    let e = mat(&[&[1.0, f64::NAN], &[0.0, 1.0]]);
    assert!(matches!(
        solve_generalized_care(
            a.as_ref(),
            b.as_ref(),
            q.as_ref(),
            r.as_ref(),
            None,
            Some(e.as_ref())
        ),
        Err(CareError::GeneralNotFinite { which: "E" })
    ));
}

#[test]
fn axis_mode_causes_are_named_in_the_refusal() {
    // The cause is what a user reads in the refusal: each names its mode.
    for (cause, words) in [
        (
            AxisModeCause::Uncontrollable,
            &["uncontrollable", "(A, B)"][..],
        ),
        (AxisModeCause::Unobservable, &["unobservable", "(Q, A)"][..]),
        (
            AxisModeCause::UncontrollableAndUnobservable,
            &["uncontrollable by B", "unobservable by Q"][..],
        ),
        (
            AxisModeCause::Coupled,
            &["controllable and observable", "indefinite Q"][..],
        ),
    ] {
        let text = cause.to_string();
        for w in words {
            assert!(text.contains(w), "{cause:?}: {text:?} lacks {w:?}");
        }
    }
}

#[test]
fn the_gap_of_a_real_hamiltonian_spectrum_is_its_nearest_real_eigenvalue() {
    // n = 1: H = [a −g; −q −a] has the real eigenvalues ±√(a² + g q); with a = 1,
    // g = 1, q = 3 they are ±2, both on the real axis (Im = 0), far from the imaginary
    // axis: the gap is 2, the critical eigenvalue +2, and the test finds it off the axis.
    let m = |x: f64| Mat::from_fn(1, 1, |_, _| x);
    let gap = axis::hamiltonian_gap(m(1.0).as_ref(), m(1.0).as_ref(), m(3.0).as_ref())
        .expect("a finite Hamiltonian");
    assert!(
        (gap.min_abs_real_part - 2.0).abs() <= 4.0 * f64::EPSILON,
        "{}",
        gap.min_abs_real_part
    );
    assert!((gap.critical.re.abs() - 2.0).abs() <= 4.0 * f64::EPSILON && gap.critical.im == 0.0);
    assert!(gap.on_axis.is_none());
    // ‖H‖_F = √(1 + 1 + 9 + 1) = √12.
    assert!((gap.ambiguous_below - f64::EPSILON.sqrt() * 12f64.sqrt()).abs() <= 1e-20);
}

#[test]
fn a_real_eigenvalue_within_roundoff_of_the_axis_is_judged_with_its_condition() {
    // n = 1, a = δ, g = 1, q = 0: H = [δ −1; 0 −δ] is triangular with eigenvalues ±δ.
    // For λ = δ the right eigenvector is (1, 0) and the left one (1, −1/(2δ)), so
    // κ(δ) = √(1 + 1/(4δ²)) — and with δ = 10⁻¹⁴ the bound 2n ε ‖H‖_F κ ≈ 0.02 is far
    // above δ: on the axis to working precision (the mode is unobservable: q = 0), the
    // critical eigenvalue real (ω = 0).
    // The data are also scaled by σ = 10⁸ (H → σH: κ unchanged, ‖H‖ and the shift
    // ε‖H‖ scaled with λ), where a shift that did not grow with ‖H‖ would vanish in
    // λ's rounding and leave H − λI exactly singular.
    let delta: f64 = 1e-14;
    let m = |x: f64| Mat::from_fn(1, 1, |_, _| x);
    let kappa = (1.0 + 1.0 / (4.0 * delta * delta)).sqrt();
    for sigma in [1.0, 1e8] {
        let gap = axis::hamiltonian_gap(
            m(sigma * delta).as_ref(),
            m(sigma).as_ref(),
            m(0.0).as_ref(),
        )
        .expect("a finite Hamiltonian");
        let h_norm = sigma * (2.0 * delta * delta + 1.0_f64).sqrt();
        let want = 2.0 * f64::EPSILON * h_norm * kappa;
        let bound = gap.on_axis.expect("on the axis to working precision");
        // Three steps of inverse iteration from a shift ε‖H‖ away, with the other
        // eigenvalue 2σδ away: each step gains a factor ε‖H‖/(2σδ) ≈ 0.01, so κ to ≈ 1e-6.
        assert!(
            (bound / want - 1.0).abs() <= 1e-4,
            "σ = {sigma}: {bound:e} vs {want:e}"
        );
        assert_eq!(gap.critical.im, 0.0);
        let lambda = sigma * delta;
        assert!(
            (gap.critical.re.abs() - lambda).abs() <= 1e-3 * lambda,
            "{:?}",
            gap.critical
        );
    }
}
