//! End-to-end: Clarabel's SDP solver (DefaultSolver + PSDTriangleConeT)
//! running on this crate's BLAS/LAPACK symbols, on problems whose answers
//! are known.
//!
//! Clarabel uses dense BLAS/LAPACK for every PSD cone (gemm/syrk/syr2k) and
//! for Cholesky / eigenvalues / SVD of cones of side ≥ 4 (sides 1–3 have
//! hand-written kernels), so most problems here use cones of side ≥ 4.
//!
//! Clarabel is used through the re-export `coreg_lapack::clarabel`, the
//! pattern dependent crates should follow (it also guarantees the symbols
//! are linked).
#![allow(non_snake_case)]

use coreg_lapack::clarabel::algebra::*;
use coreg_lapack::clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    PSDTriangleConeT, PowerConeT, SolverStatus, SupportedConeT, ZeroConeT,
};
use coreg_lapack::psd::{smat, svec, svec_index, svec_len};
use faer::{Mat, MatRef, Side};

/// `(P, q, A, b, cones)` of a Clarabel problem.
type Problem = (
    CscMatrix<f64>,
    Vec<f64>,
    CscMatrix<f64>,
    Vec<f64>,
    Vec<SupportedConeT<f64>>,
);

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(std::env::var("SDP_VERBOSE").is_ok())
        .build()
        .unwrap()
}

/// Dense row-major rows → CSC.
fn csc(rows: &[Vec<f64>], ncols: usize) -> CscMatrix<f64> {
    let m = rows.len();
    let mut colptr = vec![0usize];
    let mut rowval = vec![];
    let mut nzval = vec![];
    for j in 0..ncols {
        for (i, row) in rows.iter().enumerate() {
            if row[j] != 0.0 {
                rowval.push(i);
                nzval.push(row[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, ncols, colptr, rowval, nzval)
}

fn identity_rows(n: usize, scale: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| (0..n).map(|j| if i == j { scale } else { 0.0 }).collect())
        .collect()
}

fn solve(
    P: &CscMatrix<f64>,
    q: &[f64],
    A: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> DefaultSolver<f64> {
    let mut solver = DefaultSolver::new(P, q, A, b, cones, settings()).unwrap();
    solver.solve();
    solver
}

fn eigvals(x: MatRef<'_, f64>) -> Vec<f64> {
    x.self_adjoint_eigenvalues(Side::Lower).unwrap()
}

fn l2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn svec_is_clarabels_scaled_upper_triangle() {
    // Clarabel's example_sdp: rows of A for svec(X) of a 3×3 X are
    // [X00, √2 X01, X11, √2 X02, √2 X12, X22]
    let x = Mat::from_fn(3, 3, |i, j| (10 * i.min(j) + i.max(j)) as f64 + 1.0);
    let r2 = std::f64::consts::SQRT_2;
    let v = svec(x.as_ref());
    assert_eq!(v.len(), svec_len(3));
    let expect = [1.0, r2 * 2.0, 12.0, r2 * 3.0, r2 * 13.0, 23.0];
    assert!(l2(&v, &expect) < 1e-14);
    assert_eq!(svec_index(2, 1), 4);
    assert_eq!(svec_index(1, 2), 4);
    let back = smat(&v);
    assert!((&back - &x).norm_max() < 1e-14);
    // isometry: <svec X, svec Y> = trace(X Y)
    let y = Mat::from_fn(3, 3, |i, j| ((i + j) % 3) as f64 - 1.0);
    let ip: f64 = svec(x.as_ref())
        .iter()
        .zip(svec(y.as_ref()))
        .map(|(a, b)| a * b)
        .sum();
    let tr = (&x * &y).diagonal().column_vector().sum();
    assert!((ip - tr).abs() < 1e-12);
}

// ---------------------------------------------------------------------
// (a) feasible SDPs with known optimum
// ---------------------------------------------------------------------

/// Clarabel.rs tests/basic_sdp.rs, verbatim data and reference solution:
/// min ½‖x‖² s.t. svec⁻¹(b − x) ⪰ 0 (3×3 cone).
fn basic_sdp_data() -> Problem {
    let P = CscMatrix::identity(6);
    let A = CscMatrix::identity(6);
    let c = vec![0.0; 6];
    let b = vec![-3., 1., 4., 1., 2., 5.];
    (P, c, A, b, vec![PSDTriangleConeT(3)])
}

#[test]
fn basic_sdp_feasible_matches_clarabel_reference() {
    let (P, c, A, b, cones) = basic_sdp_data();
    let refsol = [
        -3.0729833267361095,
        0.3696004167288786,
        -0.022226685581313674,
        0.31441213129613066,
        -0.026739700851545107,
        -0.016084530571308823,
    ];
    let refobj = 4.840076866013861;
    let s = solve(&P, &c, &A, &b, &cones);
    assert_eq!(s.solution.status, SolverStatus::Solved);
    assert!(l2(&s.solution.x, &refsol) <= 1e-6);
    assert!((s.info.cost_primal - refobj).abs() <= 1e-6);
}

/// Euclidean projection onto the PSD cone: min ½‖X − M‖²_F s.t. X ⪰ 0,
/// i.e. P = I, q = −svec(M), s = x ∈ PSD. The answer is M with its negative
/// eigenvalues clipped to zero, and the optimal value −½‖M₊‖²_F.
#[test]
fn psd_projection_matches_clipped_eigendecomposition() {
    for (n, seed) in [(4usize, 1u64), (6, 2), (9, 3)] {
        // deterministic symmetric M with mixed-sign spectrum
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let b = Mat::from_fn(n, n, |_, _| next());
        let M = Mat::from_fn(n, n, |i, j| b[(i, j)] + b[(j, i)]);
        let evd = M.self_adjoint_eigen(Side::Lower).unwrap();
        let (U, S) = (evd.U(), evd.S().column_vector());
        let clipped = Mat::from_fn(n, n, |i, j| if i == j { S[i].max(0.0) } else { 0.0 });
        let Xstar = U * &clipped * U.transpose();
        assert!(S[0] < -0.1 && S[n - 1] > 0.1, "want a mixed spectrum");

        let nv = svec_len(n);
        let P = CscMatrix::identity(nv);
        let q: Vec<f64> = svec(M.as_ref()).iter().map(|x| -x).collect();
        let A = csc(&identity_rows(nv, -1.0), nv);
        let bvec = vec![0.0; nv];
        let s = solve(&P, &q, &A, &bvec, &[PSDTriangleConeT(n)]);
        assert_eq!(s.solution.status, SolverStatus::Solved, "n={n}");
        let x = smat(&s.solution.x);
        assert!(
            (&x - &Xstar).norm_l2() <= 1e-6,
            "n={n}: ‖X − X*‖ = {:e}",
            (&x - &Xstar).norm_l2()
        );
        let refobj = -0.5 * Xstar.norm_l2().powi(2);
        assert!((s.info.cost_primal - refobj).abs() <= 1e-6, "n={n}");
    }
}

/// min trace(C X) s.t. trace(X) = 1, X ⪰ 0 has optimum λ_min(C), attained at
/// X = v vᵀ for the unit eigenvector v. With C = tridiag(−1, 2, −1) (n × n)
/// λ_min = 2 − 2 cos(π / (n + 1)) and v_k ∝ sin(k π / (n + 1)).
#[test]
fn min_eigenvalue_sdp_of_second_difference_matrix() {
    for n in [4usize, 6, 10] {
        let C = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 2.0,
            1 => -1.0,
            _ => 0.0,
        });
        let pi = std::f64::consts::PI;
        let lmin = 2.0 - 2.0 * (pi / (n as f64 + 1.0)).cos();
        let v: Vec<f64> = (1..=n)
            .map(|k| (k as f64 * pi / (n as f64 + 1.0)).sin())
            .collect();
        let nv_norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let Xstar = Mat::from_fn(n, n, |i, j| v[i] * v[j] / (nv_norm * nv_norm));

        let nv = svec_len(n);
        let P = CscMatrix::zeros((nv, nv));
        let c = svec(C.as_ref());
        // row 0: trace(X) = 1 (zero cone); rows 1..: s = x ∈ PSD
        let mut rows = vec![svec(Mat::<f64>::identity(n, n).as_ref())];
        rows.extend(identity_rows(nv, -1.0));
        let A = csc(&rows, nv);
        let mut b = vec![1.0];
        b.extend(vec![0.0; nv]);
        let s = solve(&P, &c, &A, &b, &[ZeroConeT(1), PSDTriangleConeT(n)]);
        assert_eq!(s.solution.status, SolverStatus::Solved, "n={n}");
        assert!(
            (s.info.cost_primal - lmin).abs() <= 1e-6,
            "n={n}: {} vs {lmin}",
            s.info.cost_primal
        );
        let x = smat(&s.solution.x);
        assert!(
            (&x - &Xstar).norm_l2() <= 1e-4,
            "n={n}: ‖X − X*‖ = {:e}",
            (&x - &Xstar).norm_l2()
        );
    }
}

/// Clarabel.rs tests/sdp_chordal.rs: a sparse 6×6 PSD cone mixed with
/// power cones, solved with chordal decomposition (every merge strategy,
/// compact or not, with and without dual completion). All variants must be
/// Solved and agree on the optimal value.
#[test]
fn chordal_decomposition_sdp_all_variants_agree() {
    let r2 = std::f64::consts::SQRT_2;
    let P = CscMatrix::new(8, 8, vec![0; 9], vec![], vec![]);
    let q = vec![-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let A = CscMatrix::new(
        28,
        8,
        vec![0, 1, 4, 5, 8, 9, 10, 13, 16],
        vec![24, 7, 10, 22, 8, 12, 15, 25, 9, 13, 18, 21, 26, 0, 23, 27],
        vec![
            -1.0, -r2, -1.0, -1.0, -r2, -r2, -1.0, -1.0, -r2, -r2, -r2, -1.0, -1.0, -1.0, -1.0,
            -1.0,
        ],
    );
    let mut b = vec![0.0; 28];
    b[1..7].copy_from_slice(&[3.0, 2. * r2, 2.0, r2, r2, 3.0]);
    let cones = vec![
        NonnegativeConeT(1),
        PSDTriangleConeT(6),
        PowerConeT(1.0 / 3.0),
        PowerConeT(0.5),
    ];
    let mut objs = vec![];
    for compact in [false, true] {
        for complete_dual in [false, true] {
            for merge in ["clique_graph", "parent_child", "none"] {
                let settings = DefaultSettingsBuilder::default()
                    .verbose(false)
                    .chordal_decomposition_enable(true)
                    .chordal_decomposition_compact(compact)
                    .chordal_decomposition_complete_dual(complete_dual)
                    .chordal_decomposition_merge_method(merge.to_string())
                    .max_iter(50)
                    .build()
                    .unwrap();
                let mut s = DefaultSolver::new(&P, &q, &A, &b, &cones, settings).unwrap();
                s.solve();
                assert_eq!(
                    s.solution.status,
                    SolverStatus::Solved,
                    "{merge} compact={compact} dual={complete_dual}"
                );
                // the completed slack of the 6×6 cone is PSD
                let slack = smat(&s.solution.s[1..22]);
                assert!(eigvals(slack.as_ref())[0] >= -1e-7);
                objs.push(s.info.cost_primal);
            }
        }
    }
    assert!(objs.iter().all(|o| (o - objs[0]).abs() <= 1e-6), "{objs:?}");
}

// ---------------------------------------------------------------------
// (b) primal infeasible SDPs
// ---------------------------------------------------------------------

#[test]
fn basic_sdp_primal_infeasible() {
    // Clarabel.rs tests/basic_sdp.rs: also require −x ⪰ 0
    let (P, c, A, mut b, mut cones) = basic_sdp_data();
    let mut A2 = A.clone();
    A2.negate();
    let A = CscMatrix::vcat(&A, &A2).unwrap();
    b.extend(vec![0.0; b.len()]);
    cones.push(cones[0].clone());
    let s = solve(&P, &c, &A, &b, &cones);
    assert_eq!(s.solution.status, SolverStatus::PrimalInfeasible);
}

/// 0 ⪯ X ⪯ B is infeasible when B has a negative eigenvalue (n = 5).
#[test]
fn sandwich_sdp_primal_infeasible() {
    let n = 5;
    let nv = svec_len(n);
    let B = Mat::from_fn(n, n, |i, j| match (i, j) {
        (0, 0) => -0.5,
        _ if i == j => 2.0,
        _ => 0.1,
    });
    assert!(eigvals(B.as_ref())[0] < 0.0);
    // s1 = svec(B) − x ⪰ 0 (A = I), s2 = x ⪰ 0 (A = −I)
    let mut rows = identity_rows(nv, 1.0);
    rows.extend(identity_rows(nv, -1.0));
    let A = csc(&rows, nv);
    let mut b = svec(B.as_ref());
    b.extend(vec![0.0; nv]);
    let c = vec![1.0; nv];
    let s = solve(
        &CscMatrix::zeros((nv, nv)),
        &c,
        &A,
        &b,
        &[PSDTriangleConeT(n), PSDTriangleConeT(n)],
    );
    assert_eq!(s.solution.status, SolverStatus::PrimalInfeasible);

    // sanity: with B ⪰ 0 the same problem is feasible, optimum X = 0... for
    // c = svec(I) it is min trace(X) = 0
    let Bpd = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.1 });
    let mut b = svec(Bpd.as_ref());
    b.extend(vec![0.0; nv]);
    let c = svec(Mat::<f64>::identity(n, n).as_ref());
    let s = solve(
        &CscMatrix::zeros((nv, nv)),
        &c,
        &A,
        &b,
        &[PSDTriangleConeT(n), PSDTriangleConeT(n)],
    );
    assert_eq!(s.solution.status, SolverStatus::Solved);
    assert!(s.info.cost_primal.abs() <= 1e-6);
}

// ---------------------------------------------------------------------
// (c) Lyapunov LMI: find P ⪰ I with AᵀP + PA ⪯ 0
// ---------------------------------------------------------------------

/// Builds and solves  min trace(P)  s.t.  P − I ⪰ 0,  −(AᵀP + PA) ⪰ 0
/// over symmetric P (variables x = svec(P)). Returns the solver.
///
/// Cone rows (Clarabel form s = b − A x):
/// * s₁ = svec(P − I) = −svec(I) + x       → A₁ = −I,  b₁ = −svec(I)
/// * s₂ = −svec(AᵀP + PA) = −L x            → A₂ = L,   b₂ = 0
///
/// where column k of L is svec(AᵀE_k + E_kA) for the basis matrix
/// E_k = smat(e_k) (the svec isometry makes this exact).
fn lyapunov_lmi(a: &Mat<f64>) -> DefaultSolver<f64> {
    let n = a.nrows();
    let nv = svec_len(n);
    let lcols: Vec<Vec<f64>> = (0..nv)
        .map(|k| {
            let mut e = vec![0.0; nv];
            e[k] = 1.0;
            let ek = smat(&e);
            svec((a.transpose() * &ek + &ek * a).as_ref())
        })
        .collect();
    let mut rows = identity_rows(nv, -1.0);
    rows.extend((0..nv).map(|i| (0..nv).map(|k| lcols[k][i]).collect::<Vec<f64>>()));
    let A = csc(&rows, nv);
    let eye = svec(Mat::<f64>::identity(n, n).as_ref());
    let mut b: Vec<f64> = eye.iter().map(|x| -x).collect();
    b.extend(vec![0.0; nv]);
    let c = eye; // trace(P) = svec(I)·svec(P)
    solve(
        &CscMatrix::zeros((nv, nv)),
        &c,
        &A,
        &b,
        &[PSDTriangleConeT(n), PSDTriangleConeT(n)],
    )
}

fn check_lyapunov_certificate(a: &Mat<f64>, s: &DefaultSolver<f64>) {
    let n = a.nrows();
    let p = smat(&s.solution.x);
    let lam_p = eigvals((&p - Mat::<f64>::identity(n, n)).as_ref());
    assert!(lam_p[0] >= -1e-7, "P − I not PSD: {lam_p:?}");
    let lyap = a.transpose() * &p + &p * a;
    let lam_l = eigvals(lyap.as_ref());
    assert!(lam_l[n - 1] <= 1e-7, "AᵀP + PA not NSD: {lam_l:?}");
    assert!(s.info.cost_primal >= n as f64 - 1e-7); // trace(P) ≥ trace(I)
}

#[test]
fn lyapunov_lmi_2x2_stable_is_feasible() {
    // eigenvalues −1, −2
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-2.0, -3.0]][i][j]);
    let s = lyapunov_lmi(&a);
    assert_eq!(s.solution.status, SolverStatus::Solved);
    check_lyapunov_certificate(&a, &s);
}

#[test]
fn lyapunov_lmi_2x2_symmetric_stable_has_optimum_identity() {
    // For a symmetric stable A, P = I is feasible (2A ⪯ 0) and optimal:
    // trace(P) ≥ trace(I) = 2.
    let a = Mat::from_fn(2, 2, |i, j| [[-2.0, 0.5], [0.5, -1.0]][i][j]);
    let s = lyapunov_lmi(&a);
    assert_eq!(s.solution.status, SolverStatus::Solved);
    assert!((s.info.cost_primal - 2.0).abs() <= 1e-6);
    let p = smat(&s.solution.x);
    assert!((&p - Mat::<f64>::identity(2, 2)).norm_l2() <= 1e-5);
}

#[test]
fn lyapunov_lmi_2x2_unstable_is_infeasible() {
    // eigenvalues 1, −2
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [2.0, -1.0]][i][j]);
    let s = lyapunov_lmi(&a);
    assert_eq!(s.solution.status, SolverStatus::PrimalInfeasible);
}

/// 4×4 versions: cones of side 4 go through dpotrf/dsyevr/dgesdd.
fn companion(coeffs: [f64; 4]) -> Mat<f64> {
    // x'''' + c3 x''' + c2 x'' + c1 x' + c0 x
    Mat::from_fn(4, 4, |i, j| {
        if i < 3 {
            if j == i + 1 {
                1.0
            } else {
                0.0
            }
        } else {
            -coeffs[j]
        }
    })
}

#[test]
fn lyapunov_lmi_4x4_stable_feasible_unstable_infeasible() {
    // (s+1)(s+2)(s+3)(s+4) = s⁴ + 10s³ + 35s² + 50s + 24
    let stable = companion([24.0, 50.0, 35.0, 10.0]);
    let s = lyapunov_lmi(&stable);
    assert_eq!(s.solution.status, SolverStatus::Solved);
    check_lyapunov_certificate(&stable, &s);

    // (s−0.5)(s+2)(s+3)(s+4) = s⁴ + 8.5s³ + 21.5s² + 11s − 12
    let unstable = companion([-12.0, 11.0, 21.5, 8.5]);
    let s = lyapunov_lmi(&unstable);
    assert_eq!(s.solution.status, SolverStatus::PrimalInfeasible);
}
