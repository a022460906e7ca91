//! Unit tests of the sampled-data LMI's pieces as linear algebra, on seeded random data
//! of two states (cones of size 6): the pair (L0, Lh) against the module docs' formulas
//! built with nalgebra, the Clarabel encoding's cone residuals `b − Ax` against them, the
//! map back from balanced coordinates, and the independent check's margins and verdict.
//! Tolerances: every figure is a sum of at most a few dozen products of entries below
//! 4 in magnitude, so 1e-12 covers its rounding (≈ 30 ε · 16 · 10 = 1e-12 at worst).

use super::*;
use crate::lmi::tests::{svec, to_nalgebra};
use nalgebra::DMatrix;

const S: usize = 2;

fn random(rng: &mut coreg_design::rng::SplitMix64, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| 2.0 * rng.uniform() - 1.0)
}

/// `R + Rᵀ + shift·I`, symmetric.
fn random_symmetric_of(rng: &mut coreg_design::rng::SplitMix64, s: usize, shift: f64) -> Mat<f64> {
    let r = random(rng, s, s);
    Mat::from_fn(s, s, |i, j| {
        r[(i, j)] + r[(j, i)] + if i == j { shift } else { 0.0 }
    })
}

fn random_variables(seed: u64) -> SampledVariables {
    random_variables_of(seed, S)
}

fn random_variables_of(seed: u64, s: usize) -> SampledVariables {
    let mut rng = coreg_design::rng::SplitMix64::new(seed);
    SampledVariables {
        p: random_symmetric_of(&mut rng, s, 3.0),
        u: random_symmetric_of(&mut rng, s, 2.5),
        y: random_symmetric_of(&mut rng, s, 0.5),
        n: random(&mut rng, 2 * s, s),
    }
}

fn random_loops(seed: u64, count: usize) -> Vec<(Mat<f64>, Mat<f64>)> {
    random_loops_of(seed, count, S)
}

fn random_loops_of(seed: u64, count: usize, s: usize) -> Vec<(Mat<f64>, Mat<f64>)> {
    let mut rng = coreg_design::rng::SplitMix64::new(seed);
    (0..count)
        .map(|_| (random(&mut rng, s, s), random(&mut rng, s, s)))
        .collect()
}

fn he(x: &DMatrix<f64>) -> DMatrix<f64> {
    x + x.transpose()
}

/// L0 and Lh from the module docs, with nalgebra: `J1 = [I 0]`, `E = [I −I]`,
/// `A_ν = [F + αI, θH]`, `Ω0 = He(J1ᵀPA_ν) + He(NE) − EᵀYE`,
/// `L0 = [[Ω0 + h He(EᵀYA_ν), √h A_νᵀU], [√h UA_ν, −U]]`, `Lh = [[Ω0, √h N], [√h Nᵀ, −U]]`.
fn documented_pair(
    f: &Mat<f64>,
    hm: &Mat<f64>,
    alpha: f64,
    theta: f64,
    v: &SampledVariables,
    h: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let s = f.nrows();
    let eye = DMatrix::<f64>::identity(s, s);
    let mut j1 = DMatrix::<f64>::zeros(s, 2 * s);
    j1.view_mut((0, 0), (s, s)).copy_from(&eye);
    let mut e = j1.clone();
    e.view_mut((0, s), (s, s)).copy_from(&(-&eye));
    let mut a_nu = DMatrix::<f64>::zeros(s, 2 * s);
    a_nu.view_mut((0, 0), (s, s))
        .copy_from(&(to_nalgebra(f) + &eye * alpha));
    a_nu.view_mut((0, s), (s, s))
        .copy_from(&(to_nalgebra(hm) * theta));
    let (p, u, y, n) = (
        to_nalgebra(&v.p),
        to_nalgebra(&v.u),
        to_nalgebra(&v.y),
        to_nalgebra(&v.n),
    );
    let omega0 = he(&(j1.transpose() * &p * &a_nu)) + he(&(&n * &e)) - e.transpose() * &y * &e;
    let rh = h.sqrt();
    let mut l0 = DMatrix::<f64>::zeros(3 * s, 3 * s);
    l0.view_mut((0, 0), (2 * s, 2 * s))
        .copy_from(&(&omega0 + he(&(e.transpose() * &y * &a_nu)) * h));
    l0.view_mut((0, 2 * s), (2 * s, s))
        .copy_from(&(a_nu.transpose() * &u * rh));
    l0.view_mut((2 * s, 0), (s, 2 * s))
        .copy_from(&(&u * &a_nu * rh));
    l0.view_mut((2 * s, 2 * s), (s, s)).copy_from(&(-&u));
    let mut lh = DMatrix::<f64>::zeros(3 * s, 3 * s);
    lh.view_mut((0, 0), (2 * s, 2 * s)).copy_from(&omega0);
    lh.view_mut((0, 2 * s), (2 * s, s)).copy_from(&(&n * rh));
    lh.view_mut((2 * s, 0), (s, 2 * s))
        .copy_from(&(n.transpose() * rh));
    lh.view_mut((2 * s, 2 * s), (s, s)).copy_from(&(-&u));
    (l0, lh)
}

fn assert_close(got: &DMatrix<f64>, want: &DMatrix<f64>, what: &str) {
    assert_eq!(got.shape(), want.shape(), "{what}");
    let err = (got - want).abs().max();
    assert!(err <= 1e-12, "{what}: error {err}\n{got}\n{want}");
}

/// The cones the independent check and the encoding impose: every loop, θ ∈ {1, e^{αh}}
/// (θ = 1 alone at α = 0), τ ∈ {0, h}; at s = 1, 2 and 3 (s = 2 alone would not tell
/// `2s` from `s + 2`).
#[test]
fn the_lmi_pair_is_the_documented_pair_at_every_theta() {
    assert_eq!(thetas(0.0, 0.3), vec![1.0]);
    assert_eq!(thetas(0.7, 0.3), vec![1.0, (0.7_f64 * 0.3).exp()]);
    for s in 1..=3 {
        let v = random_variables_of(11, s);
        for (f, hm) in &random_loops_of(12, 2, s) {
            for (alpha, h) in [(0.0, 0.3), (0.7, 0.3), (1.9, 0.05)] {
                for theta in thetas(alpha, h) {
                    let (l0, lh) = lmi_pair(&a_nu(f, hm, alpha, theta), &v, h);
                    let (w0, wh) = documented_pair(f, hm, alpha, theta, &v, h);
                    assert_close(&to_nalgebra(&l0), &w0, "L0");
                    assert_close(&to_nalgebra(&lh), &wh, "Lh");
                }
            }
        }
    }
}

/// A packed point of the problem: P, U, Y upper triangles column by column, N
/// column-major.
fn pack(v: &SampledVariables) -> Vec<f64> {
    let s = v.p.nrows();
    let mut x = Vec::new();
    for m in [&v.p, &v.u, &v.y] {
        for j in 0..s {
            for i in 0..=j {
                x.push(m[(i, j)]);
            }
        }
    }
    for j in 0..s {
        for i in 0..2 * s {
            x.push(v.n[(i, j)]);
        }
    }
    x
}

/// The Clarabel encoding as linear algebra: at a random point x (two loops, α > 0, so 8
/// cones; s = 2 and 3), `b − Ax` is `svec(P − I)`, then `svec(Y − εI)`, then
/// `svec(−L_c − εI)` for every cone in the order (loop, θ, τ = 0 then h), with L_c the
/// documented pair; the objective is trace P; `unpack` inverts the packing and refuses a
/// wrong length.
#[test]
fn the_clarabel_encoding_is_the_sampled_lmi() {
    let (h, alpha, eps) = (0.2, 0.9, 1e-3);
    for s in [2, 3] {
        let v = random_variables_of(21, s);
        let loops = random_loops_of(22, 2, s);
        let problem = sampled_problem(&loops, h, alpha, eps).expect("loops given");
        assert_eq!(problem.states, s);
        let x = pack(&v);
        let (ds, dq) = (s * (s + 1) / 2, 3 * s * (3 * s + 1) / 2);
        assert_eq!(x.len(), 3 * ds + 2 * s * s);
        let a = &problem.a;
        assert_eq!((a.m, a.n), (2 * ds + 8 * dq, x.len()));
        let mut residual = problem.b.clone();
        for (col, xc) in x.iter().enumerate() {
            for idx in a.colptr[col]..a.colptr[col + 1] {
                residual[a.rowval[idx]] -= a.nzval[idx] * xc;
            }
        }
        let eye = |k: usize| DMatrix::<f64>::identity(k, k);
        let mut want = svec(&(to_nalgebra(&v.p) - eye(s)));
        want.extend(svec(&(to_nalgebra(&v.y) - eye(s) * eps)));
        for (f, hm) in &loops {
            for theta in thetas(alpha, h) {
                let (l0, lh) = documented_pair(f, hm, alpha, theta, &v, h);
                for l in [l0, lh] {
                    want.extend(svec(&(-l - eye(3 * s) * eps)));
                }
            }
        }
        assert_eq!(residual.len(), want.len());
        for (r, (got, w)) in residual.iter().zip(&want).enumerate() {
            assert!(
                (got - w).abs() <= 1e-12,
                "s = {s}, row {r}: {got} against {w}"
            );
        }
        let trace: f64 = (0..s).map(|i| v.p[(i, i)]).sum();
        let objective: f64 = problem.cost.iter().zip(&x).map(|(c, x)| c * x).sum();
        assert!((objective - trace).abs() <= 1e-12);
        let mut cones = vec![SupportedConeT::<f64>::PSDTriangleConeT(s); 2];
        cones.extend(std::iter::repeat_n(
            SupportedConeT::PSDTriangleConeT(3 * s),
            8,
        ));
        assert_eq!(format!("{:?}", problem.cones), format!("{cones:?}"));
        assert_eq!(unpack(s, &x), Some(v));
        assert_eq!(unpack(s, &x[1..]), None);
        // At α = 0 there is one θ: 2 cones per loop.
        let problem = sampled_problem(&loops, h, 0.0, eps).expect("loops given");
        assert_eq!(problem.cones.len(), 2 + 4);
    }
    assert!(sampled_problem(&[], h, alpha, eps).is_none());
    assert_eq!(
        solve_balanced(&[], h, alpha, eps, 10),
        (SdpStatus::InvalidData, None)
    );
}

/// Clarabel on one scalar loop `x' = −x − 0.5 x_k` at h = 0.2, α = 0 (Schur with a wide
/// margin: Γ = 1.5e^{−0.2} − 0.5 = 0.728): a point that the independent check accepts.
#[test]
fn clarabel_solves_a_scalar_loop_that_the_check_accepts() {
    let loops = [(
        Mat::from_fn(1, 1, |_, _| -1.0),
        Mat::from_fn(1, 1, |_, _| -0.5),
    )];
    let (status, vars) = solve_balanced(&loops, 0.2, 0.0, CLARABEL_MARGIN, 200);
    assert_eq!(status, SdpStatus::Solved);
    let vars = vars.expect("a point");
    assert!(verify_variables(&loops, 0.2, 0.0, &vars)
        .unwrap()
        .certifies());
}

/// The map back is the documented congruence: `T̃ᵀ P T = P̃` for P, U, Y and
/// `diag(T, T)ᵀ N T = Ñ`, checked with nalgebra from a balancing of a random reference;
/// the margin scale is `λ_min(TᵀT)`; at s = 2 and 3.
#[test]
fn balanced_variables_map_back_by_congruence() {
    for s in [2, 3] {
        let mut rng = coreg_design::rng::SplitMix64::new(31);
        let reference = random_symmetric_of(&mut rng, s, 4.0);
        let bal = Balancing::from_reference(&reference).expect("positive definite");
        let balanced = random_variables_of(32, s);
        let back = to_original(&bal, &balanced);
        let t = to_nalgebra(&bal.t);
        let congruence = |m: &Mat<f64>| t.transpose() * to_nalgebra(m) * &t;
        assert_close(&congruence(&back.p), &to_nalgebra(&balanced.p), "P");
        assert_close(&congruence(&back.u), &to_nalgebra(&balanced.u), "U");
        assert_close(&congruence(&back.y), &to_nalgebra(&balanced.y), "Y");
        let mut tt = DMatrix::<f64>::zeros(2 * s, 2 * s);
        tt.view_mut((0, 0), (s, s)).copy_from(&t);
        tt.view_mut((s, s), (s, s)).copy_from(&t);
        assert_close(
            &(tt.transpose() * to_nalgebra(&back.n) * &t),
            &to_nalgebra(&balanced.n),
            "N",
        );
        let gram = t.transpose() * &t;
        let want = gram.symmetric_eigenvalues().min();
        let got = margin_scale(&bal).unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
    }
}

fn lambda_max(m: &DMatrix<f64>) -> f64 {
    m.symmetric_eigenvalues().max()
}

fn lambda_min(m: &Mat<f64>) -> f64 {
    to_nalgebra(m).symmetric_eigenvalues().min()
}

/// The independent check's margins recomputed with nalgebra: the variables normalised to
/// `λ_min(P) = 1`, the smallest eigenvalues of P, U, Y, the largest eigenvalue over
/// every cone, and the allowance `64 ε max(‖P‖_F, ‖U‖_F, max_c ‖L_c‖_F)`; a P that is
/// not positive definite is used as given.
#[test]
fn the_check_reports_the_documented_margins() {
    let loops = random_loops(41, 2);
    let (h, alpha) = (0.15, 0.4);
    let raw = random_variables(42);
    for scale in [1.0, 1.0e3, -1.0] {
        let given = raw.scaled(scale);
        let m = verify_variables(&loops, h, alpha, &given).unwrap();
        let mp = lambda_min(&given.p);
        let v = if mp > 0.0 {
            given.scaled(1.0 / mp)
        } else {
            given.clone()
        };
        let mut top = f64::NEG_INFINITY;
        let mut norm = to_nalgebra(&v.p).norm().max(to_nalgebra(&v.u).norm());
        for (f, hm) in &loops {
            for theta in thetas(alpha, h) {
                let (l0, lh) = documented_pair(f, hm, alpha, theta, &v, h);
                for l in [l0, lh] {
                    top = top.max(lambda_max(&l));
                    norm = norm.max(l.norm());
                }
            }
        }
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "scale {scale}, {what}: {got} vs {want}"
            );
        };
        close(m.min_eig_p, lambda_min(&v.p), "P");
        close(m.min_eig_u, lambda_min(&v.u), "U");
        close(m.min_eig_y, lambda_min(&v.y), "Y");
        close(m.max_lmi_eig, top, "L");
        let rounding = 64.0 * f64::EPSILON * norm;
        assert!(
            (m.rounding - rounding).abs() <= 1e-12 * rounding,
            "scale {scale}: rounding {} vs {rounding}",
            m.rounding
        );
        if scale > 0.0 {
            close(m.min_eig_p, 1.0, "normalised P");
        }
    }
    // Without loops there is no cone: the largest cone eigenvalue is −∞, no certificate.
    let m = verify_variables(&[], h, alpha, &raw).unwrap();
    assert_eq!(m.max_lmi_eig, f64::NEG_INFINITY);
    assert!(!m.certifies());
}

/// The verdict needs P ≻ 0 and U ≻ 0 beyond the allowance, Y ⪰ 0, and every cone below
/// minus the allowance, finite: each condition at its exact edge.
#[test]
fn the_verdict_needs_every_margin_beyond_the_allowance() {
    let good = SampledMargins {
        min_eig_p: 1.0,
        min_eig_u: 0.5,
        min_eig_y: 0.0,
        max_lmi_eig: -0.25,
        rounding: 0.125,
    };
    assert!(good.certifies());
    let fails = [
        SampledMargins {
            min_eig_p: 0.125,
            ..good
        },
        SampledMargins {
            min_eig_u: 0.125,
            ..good
        },
        SampledMargins {
            min_eig_y: -1e-300,
            ..good
        },
        SampledMargins {
            max_lmi_eig: -0.125,
            ..good
        },
        SampledMargins {
            max_lmi_eig: f64::NEG_INFINITY,
            ..good
        },
        SampledMargins {
            max_lmi_eig: f64::NAN,
            ..good
        },
    ];
    for m in fails {
        assert!(!m.certifies(), "{m:?}");
    }
    let edges = [
        SampledMargins {
            min_eig_p: 0.125_f64.next_up(),
            ..good
        },
        SampledMargins {
            min_eig_u: 0.125_f64.next_up(),
            ..good
        },
        SampledMargins {
            max_lmi_eig: (-0.125_f64).next_down(),
            ..good
        },
    ];
    for m in edges {
        assert!(m.certifies(), "{m:?}");
    }
}

/// Every variable is scaled (the LMIs are homogeneous).
#[test]
fn scaling_multiplies_every_variable() {
    let v = random_variables(51);
    let w = v.scaled(-2.5);
    for (a, b) in [(&v.p, &w.p), (&v.u, &w.u), (&v.y, &w.y), (&v.n, &w.n)] {
        assert_eq!(a.nrows(), b.nrows());
        for i in 0..a.nrows() {
            for j in 0..a.ncols() {
                assert_eq!(b[(i, j)], -2.5 * a[(i, j)]);
            }
        }
    }
}

/// The normalisation to `λ_min(P) = 1` applies only to a positive definite P: a P with
/// λ_min = 0.5 is doubled, one with λ_min exactly 0 or negative is returned as it is.
#[test]
fn only_a_positive_definite_p_is_normalised() {
    let diag = |d: [f64; 2]| Mat::from_fn(2, 2, |i, j| if i == j { d[i] } else { 0.0 });
    let with_p = |p: Mat<f64>| SampledVariables {
        p,
        ..random_variables(61)
    };
    let v = with_p(diag([0.5, 3.0]));
    assert_eq!(v.normalised().unwrap(), v.scaled(2.0));
    for d in [[0.0, 3.0], [-0.5, 3.0]] {
        let v = with_p(diag(d));
        assert_eq!(v.normalised().unwrap(), v, "{d:?}");
        assert_eq!(
            verify_variables(&random_loops(62, 1), 0.1, 0.0, &v)
                .unwrap()
                .min_eig_p,
            d[0]
        );
    }
}
