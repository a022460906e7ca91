//! Tests of the placement module. Every check is an identity recomputed independently
//! (eigenvalues of the closed loop recomputed from `A + B K`), never a printed value.

use faer::{Mat, MatRef};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::*;
use crate::linalg::{eigenvalues, kron, sort_complex, Complex};

fn c(re: f64, im: f64) -> Complex {
    Complex::new(re, im)
}

/// The per-axis block `A_axis`, `B_axis` of docs/model.md §M6.
fn axis_plant(g: (f64, f64, f64), m: usize) -> (Mat<f64>, Mat<f64>) {
    let k = m + 3;
    let mut a = Mat::<f64>::zeros(k, k);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = g.0;
    a[(1, 1)] = g.1;
    a[(2 + m, 0)] = 1.0; // z' gets e_{m+1} p
    for j in 0..m {
        a[(2 + j, 3 + j)] = 1.0; // ξ: ones on the superdiagonal
    }
    let mut b = Mat::<f64>::zeros(k, 1);
    b[(1, 0)] = g.2;
    (a, b)
}

/// The full augmented plant `Ā = [[A, 0], [𝒢₂ C, 𝒢₁]]`, `B̄ = [0; γ₃ I; 0]`, built from
/// its definition with Kronecker products (independently of `axis_plant`).
fn augmented_plant(g: (f64, f64, f64), n: usize, m: usize) -> (Mat<f64>, Mat<f64>) {
    let q = m + 1;
    let big = 2 * n + n * q;
    let eye = Mat::<f64>::identity(n, n);
    let xi = Mat::from_fn(q, q, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let e_last = Mat::from_fn(q, 1, |i, _| if i == m { 1.0 } else { 0.0 });
    let g1 = kron(eye.as_ref(), xi.as_ref());
    let g2 = kron(eye.as_ref(), e_last.as_ref());
    let mut a = Mat::<f64>::zeros(big, big);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        a[(n + i, i)] = g.0;
        a[(n + i, n + i)] = g.1;
    }
    // 𝒢₂ C: C = [I_n, 0] picks p.
    for r in 0..n * q {
        for cidx in 0..n {
            a[(2 * n + r, cidx)] = g2[(r, cidx)];
        }
        for cc in 0..n * q {
            a[(2 * n + r, 2 * n + cc)] = g1[(r, cc)];
        }
    }
    let mut b = Mat::<f64>::zeros(big, n);
    for i in 0..n {
        b[(n + i, i)] = g.2;
    }
    (a, b)
}

/// Max relative error between requested and the eigenvalues of `A + B K`, recomputed
/// here. Matching: both lists sorted, then each requested pole (in order) takes the
/// nearest unmatched achieved pole.
fn placement_error(a: MatRef<f64>, b: MatRef<f64>, k: MatRef<f64>, req: &[Complex]) -> f64 {
    let cl = a.to_owned() + b * k;
    let ach = eigenvalues(cl.as_ref()).expect("eigenvalues");
    let mut req = req.to_vec();
    sort_complex(&mut req);
    assert_eq!(ach.len(), req.len());
    let mut used = vec![false; ach.len()];
    let mut worst: f64 = 0.0;
    for r in &req {
        let (j, d) = ach
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, z)| (j, (z - r).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .expect("unmatched pole");
        used[j] = true;
        worst = worst.max(d / r.norm().max(1e-300));
    }
    worst
}

fn paper_poles() -> Vec<Complex> {
    (0..12).map(|i| c(-5.0 - 0.5 * i as f64, 0.0)).collect()
}

#[test]
fn paper_plant_knv() {
    let (a, b) = augmented_plant((5.0, -10.0, 8.0), 3, 1);
    assert_eq!((a.nrows(), b.ncols()), (12, 3));
    let poles = paper_poles();
    let pl = place(a.as_ref(), b.as_ref(), &poles).expect("place");
    assert_eq!((pl.gain.nrows(), pl.gain.ncols()), (3, 12));
    let err = placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles);
    assert!(err < 1e-9, "relative error {err}");
    assert!(pl.max_relative_pole_error < 1e-9);
    assert!(pl.eigenvector_condition.is_finite() && pl.eigenvector_condition >= 1.0);
    assert!(pl.iterations >= 1);
}

#[test]
fn paper_plant_per_axis() {
    let (n, m) = (3, 1);
    let g = (5.0, -10.0, 8.0);
    let (aa, ba) = axis_plant(g, m);
    let poles = paper_poles();
    let pa = place_per_axis(aa.as_ref(), ba.as_ref(), n, &poles).expect("per axis");
    let k = assemble_block_gain(n, m, &pa.axis_gains).expect("assemble");
    let (a, b) = augmented_plant(g, n, m);
    assert_eq!((k.nrows(), k.ncols()), (3, 12));
    let err = placement_error(a.as_ref(), b.as_ref(), k.as_ref(), &poles);
    assert!(err < 1e-9, "relative error {err}");
    assert!(pa.max_relative_pole_error < 1e-9);
    // the documented dealing rule: sorted, round-robin
    assert_eq!(
        pa.axis_poles[0],
        vec![c(-10.5, 0.), c(-9., 0.), c(-7.5, 0.), c(-6., 0.)]
    );
    assert!(pa.eigenvector_condition.is_some());
}

/// Random conjugation-closed stable pole set of size `total` with at least `min_real`
/// real poles, distinct poles separated by at least `sep`; each distinct pole (or pair)
/// is repeated up to `max_mult` times.
fn random_poles(
    rng: &mut StdRng,
    total: usize,
    min_real: usize,
    max_mult: usize,
    sep: f64,
) -> Vec<Complex> {
    let mut out: Vec<Complex> = Vec::with_capacity(total);
    let mut distinct: Vec<Complex> = Vec::new();
    let far = |z: Complex, d: &[Complex]| {
        d.iter()
            .all(|w| (z - w).norm() >= sep && (z - w.conj()).norm() >= sep)
    };
    let mut reals = 0;
    let mut guard = 0;
    while out.len() < total {
        guard += 1;
        assert!(guard < 100_000, "pole generator stuck");
        let left = total - out.len();
        let need_real = min_real.saturating_sub(reals);
        let pair = left >= 2 + need_real && rng.random_bool(0.5);
        let mult = rng.random_range(1..=max_mult);
        let z = if pair {
            c(rng.random_range(-3.0..-0.3), rng.random_range(0.2..2.5))
        } else {
            c(rng.random_range(-3.0..-0.3), 0.0)
        };
        if !far(z, &distinct) {
            continue;
        }
        distinct.push(z);
        for _ in 0..mult {
            let size = if pair { 2 } else { 1 };
            if out.len() + size > total || (pair && total - out.len() - size < need_real) {
                break;
            }
            out.push(z);
            if pair {
                out.push(z.conj());
            } else {
                reals += 1;
            }
        }
    }
    out
}

fn random_gamma(rng: &mut StdRng) -> (f64, f64, f64) {
    let mut g = || {
        let v: f64 = rng.random_range(0.5..5.0);
        if rng.random_bool(0.5) {
            v
        } else {
            -v
        }
    };
    (g(), g(), g())
}

/// Tolerance on the relative pole error: 1e-9 up to 12 states, 1e-7 beyond.
///
/// Why 1e-7 for the large systems: a backward-stable placement perturbs the closed-loop
/// data by `‖E‖ ≈ ε (‖A‖ + ‖B‖ ‖K‖)`, and each pole then moves by up to about
/// `κ(X) ‖E‖` (Bauer–Fike). The large augmented plants are long integrator chains (up to
/// 9 states per input) whose closed-loop eigenvector matrices have κ between 1e5 and
/// 1e8 whatever the method, so errors of 1e-9 to 1e-8 are the honest floor there (the
/// worst seen over these seeds is 8e-9). 1e-7 leaves a safety factor of about ten.
fn tolerance(states: usize) -> f64 {
    if states <= 12 {
        1e-9
    } else {
        1e-7
    }
}

#[test]
fn random_augmented_plants_both_strategies() {
    let mut rng = StdRng::seed_from_u64(0x5eed_0001);
    for trial in 0..40 {
        let n = rng.random_range(1..=6usize);
        let m = rng.random_range(0..=6usize);
        let k = m + 3;
        let total = n * k;
        let g = random_gamma(&mut rng);
        let (a, b) = augmented_plant(g, n, m);
        let tol = tolerance(total);
        let min_real = if k % 2 == 1 { n } else { 0 };

        // KNV: real poles, pairs, and repeats up to rank B̄ = n.
        let poles = random_poles(&mut rng, total, 0, n, 0.1);
        let pl = place(a.as_ref(), b.as_ref(), &poles)
            .unwrap_or_else(|e| panic!("trial {trial}: knv failed: {e}"));
        let err = placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles);
        assert!(
            err <= tol,
            "trial {trial} (n={n}, m={m}) knv: err {err:e} > tol {tol:e}"
        );
        assert!(pl.max_relative_pole_error <= tol);

        // Per axis: distinct poles (a repeated pole within one axis is defective).
        let poles = random_poles(&mut rng, total, min_real, 1, 0.1);
        let (aa, ba) = axis_plant(g, m);
        let pa = place_per_axis(aa.as_ref(), ba.as_ref(), n, &poles)
            .unwrap_or_else(|e| panic!("trial {trial}: per-axis failed: {e}"));
        let kf = assemble_block_gain(n, m, &pa.axis_gains).expect("assemble");
        let err = placement_error(a.as_ref(), b.as_ref(), kf.as_ref(), &poles);
        assert!(pa.eigenvector_condition.is_some(), "distinct poles");
        assert!(
            err <= tol,
            "trial {trial} (n={n}, m={m}) per-axis: err {err:e} > tol {tol:e}"
        );
        assert!(pa.max_relative_pole_error <= tol);
        assert_eq!(pa.achieved_poles.len(), total);
    }
}

#[test]
fn random_general_pairs_knv() {
    let mut rng = StdRng::seed_from_u64(0x5eed_0002);
    let mut done = 0;
    while done < 40 {
        let n = rng.random_range(2..=20usize);
        let m = rng.random_range(1..=5usize.min(n));
        // Keep the instance well posed: with few inputs and many states the closed-loop
        // eigenvectors are intrinsically ill conditioned (κ ~ 1e12 for n = 16, m = 1),
        // whatever the method.
        if n > 6 * m {
            continue;
        }
        done += 1;
        let s = 1.7 / (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0) * s);
        let b = Mat::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
        let poles = random_poles(&mut rng, n, 0, m, 0.1);
        let pl =
            place(a.as_ref(), b.as_ref(), &poles).unwrap_or_else(|e| panic!("n={n} m={m}: {e}"));
        assert_eq!((pl.gain.nrows(), pl.gain.ncols()), (m, n));
        let tol = tolerance(n);
        let err = placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles);
        assert!(err <= tol, "n={n} m={m}: err {err:e} > tol {tol:e}");
        assert!(pl.max_relative_pole_error <= tol);
        let mut sorted = pl.achieved_poles.clone();
        sort_complex(&mut sorted);
        assert_eq!(sorted, pl.achieved_poles);
    }
}

#[test]
fn square_b_gives_orthonormal_eigenvectors() {
    // rank B = n: every eigenvector is free, and KNV finds a unitary X.
    let mut rng = StdRng::seed_from_u64(3);
    let n = 6;
    let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let b = Mat::from_fn(n, n, |i, j| if i == j { 2.0 } else { 0.1 * (i + j) as f64 });
    let poles = vec![
        c(-1., 0.),
        c(-1., 0.),
        c(-2., 1.),
        c(-2., -1.),
        c(-2., 1.),
        c(-2., -1.),
    ];
    let pl = place(a.as_ref(), b.as_ref(), &poles).unwrap();
    assert!(
        (pl.eigenvector_condition - 1.0).abs() < 1e-10,
        "{}",
        pl.eigenvector_condition
    );
    assert!(placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles) < 1e-12);
}

#[test]
fn rank_one_b_uses_single_input_path() {
    let mut rng = StdRng::seed_from_u64(4);
    let n = 5;
    let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let col: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let b = Mat::from_fn(n, 2, |i, j| col[i] * (j as f64 + 1.0)); // rank 1
    let poles = vec![
        c(-1., 0.),
        c(-1.5, 0.5),
        c(-1.5, -0.5),
        c(-2., 0.),
        c(-3., 0.),
    ];
    let pl = place(a.as_ref(), b.as_ref(), &poles).unwrap();
    assert_eq!(pl.iterations, 0);
    // B K = b (K₁ + 2 K₂) must be the unique single-input gain
    let bs = Mat::from_fn(n, 1, |i, _| col[i]);
    let single = place_single_input(a.as_ref(), bs.as_ref(), &poles).unwrap();
    for j in 0..n {
        let comb = pl.gain[(0, j)] + 2.0 * pl.gain[(1, j)];
        assert!((comb - single.gain[(0, j)]).abs() <= 1e-12 * single.gain.norm_l2());
    }
    // κ ≈ 1.7e5 here, hence the tolerance (see `tolerance`)
    assert!(placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles) < 1e-7);
    let bad = vec![c(-1., 0.), c(-1., 0.), c(-2., 0.), c(-3., 0.), c(-4., 0.)];
    assert_eq!(
        place(a.as_ref(), b.as_ref(), &bad),
        Err(PlaceError::MultiplicityExceedsRank {
            pole: c(-1., 0.),
            multiplicity: 2,
            rank: 1
        })
    );
}

/// `p(F) = Π (F − λ_j I)` in real arithmetic (pairs as `F² − 2 Re λ F + |λ|² I`).
fn char_poly_at(f: MatRef<f64>, poles: &[Complex]) -> Mat<f64> {
    let n = f.nrows();
    let eye = Mat::<f64>::identity(n, n);
    let mut acc = eye.clone();
    for p in poles {
        if p.im == 0.0 {
            acc = &acc * (f.to_owned() - &eye * p.re);
        } else if p.im > 0.0 {
            let q = f * f - f * (2.0 * p.re) + &eye * p.norm_sqr();
            acc = &acc * q;
        }
    }
    acc
}

#[test]
fn single_input_repeated_and_complex_poles() {
    // A repeated pole makes the single-input closed loop defective, so its computed
    // eigenvalues scatter like ε^{1/k}; the exact identity to check is Cayley–Hamilton:
    // F = A + bK is non-derogatory, so p(F) = 0 iff det(sI − F) = p(s).
    let mut rng = StdRng::seed_from_u64(5);
    let n = 6;
    let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let b = Mat::from_fn(n, 1, |_, _| rng.random_range(-1.0..1.0));
    let poles = vec![
        c(-1., 0.),
        c(-1., 0.),
        c(-1., 0.),
        c(-2., 1.),
        c(-2., -1.),
        c(-0.5, 0.),
    ];
    let pl = place_single_input(a.as_ref(), b.as_ref(), &poles).unwrap();
    assert!(pl.eigenvector_condition.is_infinite());
    let f = a.to_owned() + &b * &pl.gain;
    let p = char_poly_at(f.as_ref(), &poles);
    let scale = (f.norm_l2() + 3.0).powi(n as i32);
    assert!(p.norm_l2() / scale < 1e-13, "{}", p.norm_l2() / scale);
    // the triple pole is within the ε^{1/3} scatter
    assert!(pl.max_relative_pole_error < 1e-4);

    // distinct poles: direct eigenvalue check
    let poles = vec![
        c(-1., 0.),
        c(-1.2, 0.),
        c(-1.4, 0.),
        c(-2., 1.),
        c(-2., -1.),
        c(-0.5, 0.),
    ];
    let pl = place_single_input(a.as_ref(), b.as_ref(), &poles).unwrap();
    assert!(placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &poles) < 1e-9);
    assert!(pl.eigenvector_condition.is_finite());
}

#[test]
fn per_axis_repeated_pole_in_one_axis() {
    // one axis of order 4 receiving a 4-fold pole: non-derogatory, condition None
    let (aa, ba) = axis_plant((5.0, -10.0, 8.0), 1);
    let poles = vec![c(-3., 0.); 4];
    let pa = place_per_axis(aa.as_ref(), ba.as_ref(), 1, &poles).unwrap();
    assert_eq!(pa.eigenvector_condition, None);
    let f = aa.to_owned() + &ba * &pa.axis_gains[0];
    let p = char_poly_at(f.as_ref(), &poles);
    assert!(p.norm_l2() / (f.norm_l2() + 3.0).powi(4) < 1e-13);
}

#[test]
fn axis_permutation_block_diagonalises_the_augmented_plant() {
    for (n, m) in [(1, 0), (3, 1), (2, 4), (4, 2)] {
        let g = (1.5, -2.0, 3.0);
        let (a, b) = augmented_plant(g, n, m);
        let (aa, ba) = axis_plant(g, m);
        let k = m + 3;
        let perm = axis_permutation(n, m);
        let mut seen = perm.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..n * k).collect::<Vec<_>>());
        for i in 0..n * k {
            for j in 0..n * k {
                let want = if i / k == j / k {
                    aa[(i % k, j % k)]
                } else {
                    0.0
                };
                assert_eq!(a[(perm[i], perm[j])], want);
            }
            for ax in 0..n {
                let want = if i / k == ax { ba[(i % k, 0)] } else { 0.0 };
                assert_eq!(b[(perm[i], ax)], want);
            }
        }
        // assemble_block_gain puts axis a's gain on row a at its own indices
        let gains: Vec<Mat<f64>> = (0..n)
            .map(|ax| Mat::from_fn(1, k, |_, i| (ax * 100 + i) as f64 + 1.0))
            .collect();
        let full = assemble_block_gain(n, m, &gains).unwrap();
        for ax in 0..n {
            for i in 0..k {
                assert_eq!(full[(ax, perm[ax * k + i])], gains[ax][(0, i)]);
            }
            let nonzero = (0..n * k).filter(|&j| full[(ax, j)] != 0.0).count();
            assert_eq!(nonzero, k);
        }
    }
}

#[test]
fn split_rule_is_valid_and_separates_repeats() {
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..200 {
        let n_axes = rng.random_range(1..=6usize);
        let k = rng.random_range(1..=9usize);
        let min_real = if k % 2 == 1 { n_axes } else { 0 };
        let poles = random_poles(&mut rng, n_axes * k, min_real, 3, 0.05);
        let items = poles::classify(&poles).unwrap();
        let groups = poles::split_axes(&items, n_axes, k).unwrap();
        let mut all: Vec<Complex> = Vec::new();
        for g in &groups {
            let e = poles::expand(g);
            assert_eq!(e.len(), k);
            assert!(poles::classify(&e).is_ok());
            all.extend(e);
        }
        let mut want = poles.clone();
        sort_complex(&mut want);
        sort_complex(&mut all);
        assert_eq!(all, want);
    }
    // equal real poles go to different axes
    let poles: Vec<Complex> = [-1., -1., -1., -2., -2., -2.]
        .iter()
        .map(|&x| c(x, 0.))
        .collect();
    let groups = poles::split_axes(&poles::classify(&poles).unwrap(), 3, 2).unwrap();
    for g in groups {
        assert_eq!(
            g,
            vec![poles::PoleItem::Real(-2.), poles::PoleItem::Real(-1.)]
        );
    }
}

#[test]
fn conjugates_matched_within_tolerance() {
    let a = Mat::from_fn(2, 2, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let poles = vec![c(-1., 2.), c(-(1.0 + 1e-15), -2.)];
    let pl = place_single_input(a.as_ref(), b.as_ref(), &poles).unwrap();
    // double integrator: K = [−|λ|², 2 Re λ] exactly
    assert!((pl.gain[(0, 0)] + 5.0).abs() < 1e-13 && (pl.gain[(0, 1)] + 2.0).abs() < 1e-13);
    let bad = vec![c(-1., 2.), c(-1.001, -2.)];
    assert!(matches!(
        place_single_input(a.as_ref(), b.as_ref(), &bad),
        Err(PlaceError::NotConjugateClosed { .. })
    ));
}

#[test]
fn options_and_empty_system() {
    let (a, b) = augmented_plant((5.0, -10.0, 8.0), 3, 1);
    let o = PlaceOptions {
        max_iterations: 0,
        tolerance: 1e-6,
    };
    let pl = place_with(a.as_ref(), b.as_ref(), &paper_poles(), &o).unwrap();
    assert_eq!(pl.iterations, 0);
    assert!(placement_error(a.as_ref(), b.as_ref(), pl.gain.as_ref(), &paper_poles()) < 1e-8);
    let e = Mat::<f64>::zeros(0, 0);
    let b0 = Mat::<f64>::zeros(0, 2);
    let pl = place(e.as_ref(), b0.as_ref(), &[]).unwrap();
    assert_eq!((pl.gain.nrows(), pl.gain.ncols()), (2, 0));
}

#[test]
fn error_uncontrollable() {
    // multi-input: the last state is decoupled from both inputs
    let mut a = Mat::<f64>::zeros(5, 5);
    for i in 0..4 {
        a[(i, (i + 1) % 4)] = 1.0;
        a[(i, i)] = -0.5;
    }
    a[(4, 4)] = 3.0;
    let b = Mat::from_fn(
        5,
        2,
        |i, j| if i < 4 { (i + 2 * j) as f64 - 1.5 } else { 0.0 },
    );
    let poles: Vec<Complex> = (1..=5).map(|i| c(-(i as f64), 0.)).collect();
    match place(a.as_ref(), b.as_ref(), &poles) {
        Err(PlaceError::Uncontrollable {
            controllable_dim,
            state_dim,
            modes,
        }) => {
            assert_eq!((controllable_dim, state_dim), (4, 5));
            assert_eq!(modes.len(), 1);
            assert!((modes[0] - c(3., 0.)).norm() < 1e-12);
        }
        other => panic!("expected Uncontrollable, got {other:?}"),
    }
    // single input: diag(1, 2, 3) with b = (1, 1, 0): mode 3 uncontrollable
    let a = Mat::from_fn(3, 3, |i, j| if i == j { (i + 1) as f64 } else { 0.0 });
    let b = Mat::from_fn(3, 1, |i, _| if i < 2 { 1.0 } else { 0.0 });
    let p = [c(-1., 0.), c(-2., 0.), c(-3., 0.)];
    for res in [
        place(a.as_ref(), b.as_ref(), &p),
        place_single_input(a.as_ref(), b.as_ref(), &p),
    ] {
        match res {
            Err(e @ PlaceError::Uncontrollable { .. }) => {
                let PlaceError::Uncontrollable {
                    controllable_dim,
                    ref modes,
                    ..
                } = e
                else {
                    unreachable!()
                };
                assert_eq!(controllable_dim, 2);
                assert!((modes[0] - c(3., 0.)).norm() < 1e-12);
                assert!(e.to_string().contains("uncontrollable modes [3]"), "{e}");
            }
            other => panic!("expected Uncontrollable, got {other:?}"),
        }
    }
    // per-axis with γ3 = 0
    let (aa, ba) = axis_plant((5.0, -10.0, 0.0), 1);
    assert_eq!(
        place_per_axis(aa.as_ref(), ba.as_ref(), 1, &paper_poles()[..4]),
        Err(PlaceError::ZeroInputRank)
    );
    let (aa, _) = axis_plant((5.0, -10.0, 8.0), 1);
    let bz = Mat::from_fn(4, 1, |i, _| if i == 2 { 1.0 } else { 0.0 });
    assert!(matches!(
        place_per_axis(aa.as_ref(), bz.as_ref(), 1, &paper_poles()[..4]),
        Err(PlaceError::Uncontrollable { .. })
    ));
}

#[test]
fn error_multiplicity_exceeds_rank() {
    let (a, b) = augmented_plant((5.0, -10.0, 8.0), 2, 0); // 6 states, rank B = 2
    let poles = vec![
        c(-1., 0.),
        c(-1., 0.),
        c(-1., 0.),
        c(-2., 0.),
        c(-3., 1.),
        c(-3., -1.),
    ];
    let e = place(a.as_ref(), b.as_ref(), &poles).unwrap_err();
    assert_eq!(
        e,
        PlaceError::MultiplicityExceedsRank {
            pole: c(-1., 0.),
            multiplicity: 3,
            rank: 2
        }
    );
    let msg = e.to_string();
    assert!(
        msg.contains("-1") && msg.contains('3') && msg.contains('2'),
        "{msg}"
    );
    // a pair repeated three times
    let poles = vec![
        c(-3., 1.),
        c(-3., -1.),
        c(-3., 1.),
        c(-3., -1.),
        c(-3., 1.),
        c(-3., -1.),
    ];
    assert_eq!(
        place(a.as_ref(), b.as_ref(), &poles),
        Err(PlaceError::MultiplicityExceedsRank {
            pole: c(-3., 1.),
            multiplicity: 3,
            rank: 2
        })
    );
}

#[test]
fn error_bad_poles_and_data() {
    let (a, b) = augmented_plant((5.0, -10.0, 8.0), 1, 0); // 3 states
    let good = [c(-1., 0.), c(-2., 0.), c(-3., 0.)];
    // unpaired complex pole
    let e = place(
        a.as_ref(),
        b.as_ref(),
        &[c(-1., 1.), c(-2., 0.), c(-3., 0.)],
    )
    .unwrap_err();
    assert_eq!(e, PlaceError::NotConjugateClosed { pole: c(-1., 1.) });
    assert!(e.to_string().contains("-1+1i"));
    // wrong count
    assert_eq!(
        place(a.as_ref(), b.as_ref(), &good[..2]),
        Err(PlaceError::WrongPoleCount {
            expected: 3,
            got: 2
        })
    );
    // NaN / inf
    let mut an = a.clone();
    an[(0, 0)] = f64::NAN;
    assert_eq!(
        place(an.as_ref(), b.as_ref(), &good),
        Err(PlaceError::NonFinite { what: "A" })
    );
    assert_eq!(
        place_single_input(an.as_ref(), b.as_ref(), &good),
        Err(PlaceError::NonFinite { what: "A" })
    );
    let mut bn = b.clone();
    bn[(1, 0)] = f64::INFINITY;
    assert_eq!(
        place(a.as_ref(), bn.as_ref(), &good),
        Err(PlaceError::NonFinite { what: "B" })
    );
    let nanp = [c(-1., 0.), c(f64::NAN, 0.), c(-3., 0.)];
    assert_eq!(
        place(a.as_ref(), b.as_ref(), &nanp),
        Err(PlaceError::NonFinite { what: "poles" })
    );
    // zero B
    let bz = Mat::<f64>::zeros(3, 2);
    assert_eq!(
        place(a.as_ref(), bz.as_ref(), &good),
        Err(PlaceError::ZeroInputRank)
    );
    let b0 = Mat::<f64>::zeros(3, 0);
    assert_eq!(
        place(a.as_ref(), b0.as_ref(), &good),
        Err(PlaceError::ZeroInputRank)
    );
    // dimension mismatches
    let rect = Mat::<f64>::zeros(3, 2);
    assert!(matches!(
        place(rect.as_ref(), b.as_ref(), &good),
        Err(PlaceError::DimensionMismatch { .. })
    ));
    let b4 = Mat::<f64>::zeros(4, 1);
    assert!(matches!(
        place(a.as_ref(), b4.as_ref(), &good),
        Err(PlaceError::DimensionMismatch { .. })
    ));
    let b2 = Mat::<f64>::zeros(3, 2);
    assert!(matches!(
        place_single_input(a.as_ref(), b2.as_ref(), &good),
        Err(PlaceError::DimensionMismatch { .. })
    ));
    let (aa, ba) = axis_plant((5.0, -10.0, 8.0), 0); // k = 3
    assert!(matches!(
        place_per_axis(aa.as_ref(), ba.as_ref(), 0, &[]),
        Err(PlaceError::DimensionMismatch { .. })
    ));
    assert_eq!(
        place_per_axis(aa.as_ref(), ba.as_ref(), 2, &good),
        Err(PlaceError::WrongPoleCount {
            expected: 6,
            got: 3
        })
    );
    assert!(matches!(
        assemble_block_gain(2, 0, &[Mat::zeros(1, 3)]),
        Err(PlaceError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        assemble_block_gain(1, 0, &[Mat::zeros(1, 4)]),
        Err(PlaceError::DimensionMismatch { .. })
    ));
}

#[test]
fn error_cannot_split() {
    // order-3 axes need a real pole each; three pairs for two axes have none
    let (aa, ba) = axis_plant((5.0, -10.0, 8.0), 0);
    let poles = vec![
        c(-1., 1.),
        c(-1., -1.),
        c(-2., 1.),
        c(-2., -1.),
        c(-3., 1.),
        c(-3., -1.),
    ];
    let e = place_per_axis(aa.as_ref(), ba.as_ref(), 2, &poles).unwrap_err();
    assert!(matches!(e, PlaceError::CannotSplit { .. }));
    assert!(e.to_string().contains("odd order 3"), "{e}");
}

#[test]
fn fuzz_never_panics() {
    // arbitrary (often degenerate) inputs: every call returns, Ok or Err
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..1000 {
        let n = rng.random_range(0..=6usize);
        let m = rng.random_range(0..=3usize);
        let pick = |rng: &mut StdRng| match rng.random_range(0..9) {
            0 => 0.0,
            1 => 1.0,
            2 => -1.0,
            3 => 1e-300,
            4 => 1e150,
            5 => -1e300,
            6 => 1e300,
            _ => rng.random_range(-2.0..2.0),
        };
        let a = Mat::from_fn(n, n, |_, _| pick(&mut rng));
        let b = Mat::from_fn(n, m, |_, _| pick(&mut rng));
        let np = if rng.random_bool(0.9) {
            n
        } else {
            rng.random_range(0..=7)
        };
        let poles: Vec<Complex> = (0..np)
            .map(|_| match rng.random_range(0..10) {
                0 => c(-1.0, 1.0),
                1 => c(-1.0, -1.0),
                _ => c(pick(&mut rng), 0.0),
            })
            .collect();
        let _ = place(a.as_ref(), b.as_ref(), &poles);
        if m == 1 {
            let _ = place_single_input(a.as_ref(), b.as_ref(), &poles);
        }
        if n > 0 && m == 1 {
            let _ = place_per_axis(a.as_ref(), b.as_ref(), 1, &poles);
        }
    }
}

#[test]
fn perturbed_gain_reports_the_independently_known_pole_error() {
    // A strictly upper-triangular A (seeded entries), B = I and K = diag(λ) + δ e₂ e₂ᵀ:
    // A + B K is upper triangular with diagonal λ_i + δ [i = 2], so its eigenvalues are
    // exactly that diagonal (the Schur iteration leaves a triangular matrix as it is), and
    // the only misplaced pole is λ₂ = −3, moved to −3 + δ: relative error δ / 3 exactly
    // up to the rounding of −3 + δ (≤ ε·3/δ relative, 1e-13 for δ = 3e-3). The greedy
    // matching pairs −3 with −2.997 (its nearest achieved pole, distance 3e-3 < 1).
    let mut rng = StdRng::seed_from_u64(90_001);
    let n = 4;
    let a = Mat::from_fn(n, n, |i, j| {
        if j > i {
            rng.random_range(-1.0..1.0)
        } else {
            0.0
        }
    });
    let b = Mat::<f64>::identity(n, n);
    let lambda = [-1.0, -2.0, -3.0, -4.0];
    let delta = 3e-3;
    let k = Mat::from_fn(n, n, |i, j| {
        if i != j {
            0.0
        } else if i == 2 {
            lambda[i] + delta
        } else {
            lambda[i]
        }
    });
    let requested: Vec<Complex> = lambda.iter().map(|&x| c(x, 0.0)).collect();
    let items = poles::classify(&requested).unwrap();
    let pl = finish(a.as_ref(), b.as_ref(), k.clone(), &items, 1.0, 0).unwrap();
    let want = delta / 3.0;
    assert!(
        (pl.max_relative_pole_error - want).abs() <= 1e-10 * want,
        "{} vs {want}",
        pl.max_relative_pole_error
    );
    let w = worst_pole_match(&requested, &pl.achieved_poles).unwrap();
    assert_eq!(w.requested, c(-3.0, 0.0));
    assert!((w.achieved - c(-3.0 + delta, 0.0)).norm() <= 1e-14);
    // The unperturbed gain places every pole exactly.
    let exact = Mat::from_fn(n, n, |i, j| if i == j { lambda[i] } else { 0.0 });
    let pl = finish(a.as_ref(), b.as_ref(), exact, &items, 1.0, 0).unwrap();
    assert!(pl.max_relative_pole_error <= 4.0 * f64::EPSILON);
}

/// `split_axes` with a total that is not `n_axes · k` (an inconsistent call: more real
/// poles than the axes hold, fewer poles, or an overflowing product) is a typed error.
#[test]
fn real_poles_that_do_not_fit_the_axes_are_refused() {
    let reals = poles::classify(&[c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0)]).unwrap();
    for (n_axes, k, total) in [(1, 1, 3), (1, 4, 3), (2, 1, 3), (usize::MAX, 2, 3)] {
        match poles::split_axes(&reals, n_axes, k) {
            Err(PlaceError::CannotSplit { reason }) => assert_eq!(
                reason,
                format!("{total} poles cannot fill {n_axes} axes of order {k}")
            ),
            other => panic!("{other:?}"),
        }
    }
    // A pair counts twice: −1 ± i and −2 fill one axis of order 3 exactly.
    let mixed = poles::classify(&[c(-1.0, 1.0), c(-1.0, -1.0), c(-2.0, 0.0)]).unwrap();
    assert_eq!(poles::split_axes(&mixed, 1, 3).unwrap()[0].len(), 2);
    assert!(matches!(
        poles::split_axes(&mixed, 1, 2),
        Err(PlaceError::CannotSplit { .. })
    ));
}

/// The real poles are shared out `k mod 2` per axis and then two at a time from the
/// first axis: 7 reals and 1 pair over 3 axes of order 3 give the axes 3, 3, 1 reals
/// (the pair goes to the third); 8 reals over 2 axes of order 4 give 4 each.
#[test]
fn real_poles_are_shared_two_at_a_time_from_the_first_axis() {
    let mut poles: Vec<Complex> = (1..=7).map(|i| c(-f64::from(i), 0.0)).collect();
    poles.extend([c(-1.0, 2.0), c(-1.0, -2.0)]);
    let groups = poles::split_axes(&poles::classify(&poles).unwrap(), 3, 3).unwrap();
    let reals: Vec<usize> = groups
        .iter()
        .map(|g| {
            g.iter()
                .filter(|i| matches!(i, poles::PoleItem::Real(_)))
                .count()
        })
        .collect();
    assert_eq!(reals, vec![3, 3, 1]);
    let even: Vec<Complex> = (1..=8).map(|i| c(-f64::from(i), 0.0)).collect();
    let groups = poles::split_axes(&poles::classify(&even).unwrap(), 2, 4).unwrap();
    assert!(groups.iter().all(|g| g.len() == 4));
}

/// The matching's two tie rules, on exact binary numbers: a requested pole takes the
/// *first* of two equally near achieved poles, and the worst match is the *first* of two
/// equal relative errors (requested poles in (real, imaginary) order).
#[test]
fn pole_matching_breaks_ties_toward_the_first() {
    // −2 is 0.5 from both −2.5 and −1.5. Taking −2.5 leaves −1.5 to −1.5 (error 0): the
    // worst is 0.5/2 = 0.25. Taking −1.5 would leave −2.5 to −1.5: 1/1.5 ≈ 0.67.
    let req = [c(-2.0, 0.0), c(-1.5, 0.0)];
    let ach = [c(-2.5, 0.0), c(-1.5, 0.0)];
    assert_eq!(poles::max_relative_error(&req, &ach), 0.25);
    let w = worst_pole_match(&req, &ach).unwrap();
    assert_eq!((w.requested, w.achieved), (c(-2.0, 0.0), c(-2.5, 0.0)));
    // −2 → −2.5 and −1 → −1.25 both miss by 25 %: the first requested pole is reported.
    let w = worst_pole_match(
        &[c(-1.0, 0.0), c(-2.0, 0.0)],
        &[c(-1.25, 0.0), c(-2.5, 0.0)],
    )
    .unwrap();
    assert_eq!(w.relative_error, 0.25);
    assert_eq!((w.requested, w.achieved), (c(-2.0, 0.0), c(-2.5, 0.0)));
}

#[test]
fn relative_error_of_a_requested_pole_at_zero_uses_the_largest_requested_modulus() {
    // λ = 0 has no modulus of its own: its error is measured against max |λ| = 2.
    let req = [c(0.0, 0.0), c(-2.0, 0.0)];
    let ach = [c(0.1, 0.0), c(-2.0, 0.0)];
    assert_eq!(poles::max_relative_error(&req, &ach), 0.1 / 2.0);
    let w = worst_pole_match(&req, &ach).unwrap();
    assert_eq!((w.requested, w.achieved), (c(0.0, 0.0), c(0.1, 0.0)));
    // Every requested pole at zero: the denominator is 1.
    let zeros = [c(0.0, 0.0), c(0.0, 0.0)];
    assert_eq!(
        poles::max_relative_error(&zeros, &[c(0.25, 0.0), c(-0.125, 0.0)]),
        0.25
    );
    // Lengths differ: inf; empty lists: 0 (no pole missed).
    assert_eq!(poles::max_relative_error(&req, &ach[..1]), f64::INFINITY);
    assert!(worst_pole_match(&req, &ach[..1]).is_none());
    assert_eq!(poles::max_relative_error(&[], &[]), 0.0);
    // A NaN achieved pole counts as an infinite error.
    assert_eq!(
        poles::max_relative_error(&req, &[c(f64::NAN, 0.0), c(-2.0, 0.0)]),
        f64::INFINITY
    );
}

#[test]
fn conjugate_tolerance_is_relative_to_the_pole_modulus() {
    // p = −1 + 2i, |p| = √5 ≈ 2.236: a partner −1 − (2 + δ)i is accepted iff
    // δ ≤ 1e-12 · |partner| ≈ 2.236e-12. δ = 2e-12 passes only because the tolerance is
    // relative (an absolute 1e-12 would refuse it); δ = 3e-12 is refused.
    let p = c(-1.0, 2.0);
    let ok = poles::classify(&[p, c(-1.0, -(2.0 + 2e-12))]).unwrap();
    assert_eq!(ok, vec![poles::PoleItem::Pair { re: -1.0, im: 2.0 }]);
    assert!(matches!(
        poles::classify(&[p, c(-1.0, -(2.0 + 3e-12))]),
        Err(PlaceError::NotConjugateClosed { .. })
    ));
    // Same test on the real part.
    assert!(poles::classify(&[p, c(-1.0 - 2e-12, -2.0)]).is_ok());
    assert!(poles::classify(&[p, c(-1.0 - 3e-12, -2.0)]).is_err());
}

/// Each upper pole takes its *nearest* unused lower partner, the first one on a tie, so a
/// set that is conjugate-closed within the tolerance is accepted whatever order its
/// near-conjugates sort in. All numbers are exact binary fractions (δ = 2⁻⁴⁰ ≈ 9.1e-13,
/// tolerance 1e-12·|p| ≈ 1.4e-12), so the distances compared are exact.
#[test]
fn conjugates_are_paired_nearest_first() {
    let delta = 2f64.powi(-40);
    // Sorted by real part the lower poles come in the other order than their partners:
    // the first unused one is not the nearest.
    let set = [
        c(-1.0, 1.0),
        c(-1.0, 2.0),
        c(-1.0, -2.0),
        c(-1.0 + delta, -1.0),
    ];
    assert_eq!(
        poles::classify(&set).unwrap(),
        vec![
            poles::PoleItem::Pair { re: -1.0, im: 1.0 },
            poles::PoleItem::Pair { re: -1.0, im: 2.0 }
        ]
    );
    // p1 is δ from both lower poles; p2 is δ from the second and 3δ (outside the
    // tolerance) from the first. Only "first on a tie" leaves p2 its partner.
    let p1 = c(-1.0, 1.0);
    let p2 = c(-1.0 + 2.0 * delta, 1.0);
    let (q1, q2) = (c(-1.0 - delta, -1.0), c(-1.0 + delta, -1.0));
    assert_eq!(poles::classify(&[p1, p2, q1, q2]).unwrap().len(), 2);
    assert!(
        3.0 * delta > 1e-12 * q1.norm(),
        "3δ is outside the tolerance"
    );
}

/// The accuracy sweep of the notes (h9-place): n = 3, the paper's nominal agent
/// (γ = (5, −10, 8)), path order m, the n(m+3) distinct poles −5, −5.5, −6, …. Prints,
/// for each method, the relative pole error of the single-pass design measured as
/// before this change (unbalanced eigensolver), the same gain measured after balancing,
/// and the shipped design (balanced re-design), with cond(X) and the spectral abscissa.
#[test]
#[ignore = "prints the accuracy sweep table of the notes; run with --ignored --nocapture"]
fn accuracy_sweep_print() {
    use super::kernels::{eigenvalues_balanced, eigenvalues_fast};
    let g = (5.0, -10.0, 8.0);
    let n = 3;
    let fmt = |r: &Result<(f64, f64), PlaceError>| match r {
        Ok((e, a)) => format!("{e:.1e} ({a:+.2})"),
        Err(_) => "breakdown".to_string(),
    };
    let measure = |a: &Mat<f64>, b: &Mat<f64>, k: &Mat<f64>, poles: &[Complex], balanced: bool| {
        let cl = a + b * k;
        let ach = if balanced {
            eigenvalues_balanced(cl.as_ref())
        } else {
            eigenvalues_fast(cl.as_ref())
        }
        .map_err(PlaceError::from)?;
        let abs = ach.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        Ok((poles::max_relative_error(poles, &ach), abs))
    };
    println!("| m | poles | robust, old | robust, old gain balanced-measured | robust, new | cond(X) | per-axis, old | per-axis, new | cond(X) axis |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for m in 1..=12 {
        let count = n * (m + 3);
        let poles: Vec<Complex> = (0..count).map(|i| c(-5.0 - 0.5 * i as f64, 0.0)).collect();
        let items = poles::classify(&poles).unwrap();
        let (a, b) = augmented_plant(g, n, m);
        let old = robust_gain(a.as_ref(), b.as_ref(), &items, &PlaceOptions::default());
        let old_u = old
            .as_ref()
            .map_err(|e| e.clone())
            .and_then(|(k, _, _)| measure(&a, &b, k, &poles, false));
        let old_b = old
            .as_ref()
            .map_err(|e| e.clone())
            .and_then(|(k, _, _)| measure(&a, &b, k, &poles, true));
        let new = place(a.as_ref(), b.as_ref(), &poles);
        let new_m = new
            .as_ref()
            .map_err(|e| e.clone())
            .and_then(|p| measure(&a, &b, &p.gain, &poles, true));
        let new_c = new.as_ref().map_or(f64::NAN, |p| p.eigenvector_condition);
        // per-axis, old: single pass per axis, assembled, measured unbalanced
        let (aa, ba) = axis_plant(g, m);
        let groups = poles::split_axes(&items, n, m + 3).unwrap();
        let old_pa: Result<Vec<Mat<f64>>, PlaceError> = groups
            .iter()
            .map(|grp| single_input_solve(aa.as_ref(), ba.as_ref(), grp).map(|r| r.0))
            .collect();
        let old_pa_m = old_pa.and_then(|gs| {
            let k = assemble_block_gain(n, m, &gs)?;
            measure(&a, &b, &k, &poles, false)
        });
        let pa = place_per_axis(aa.as_ref(), ba.as_ref(), n, &poles);
        let pa_m = pa.as_ref().map_err(|e| e.clone()).and_then(|p| {
            let k = assemble_block_gain(n, m, &p.axis_gains)?;
            measure(&a, &b, &k, &poles, true)
        });
        let pa_c = pa
            .as_ref()
            .ok()
            .and_then(|p| p.eigenvector_condition)
            .unwrap_or(f64::INFINITY);
        println!(
            "| {m} | {count} | {} | {} | {} | {new_c:.1e} | {} | {} | {pa_c:.1e} |",
            fmt(&old_u),
            fmt(&old_b),
            fmt(&new_m),
            fmt(&old_pa_m),
            fmt(&pa_m)
        );
    }
}

#[test]
fn companion_plant_with_a_perturbed_gain_misses_by_the_closed_form_error() {
    // Single-input companion plant ẋ = A x + B u with characteristic polynomial
    // s² + a1 s + a0 (a0 = −3, a1 = 1: unstable), B = e₂. For K = [k0, k1] the loop
    // A + B K is again companion with polynomial s² + (a1 − k1) s + (a0 − k0), so
    // K = [a0 − 2, a1 − 3] = [−5, −2] places s² + 3s + 2 = (s + 1)(s + 2). Perturbing k0
    // by δ gives s² + 3s + (2 − δ), with roots (−3 ± √(1 + 4δ))/2: −1 moves by
    // (√(1 + 4δ) − 1)/2 (relative error the same, |λ| = 1) and −2 by half as much
    // relative to |λ| = 2, so the worst relative error is
    //   e(δ) = (√(1 + 4δ) − 1)/2 = 2δ/(√(1 + 4δ) + 1)   (the second form has no cancellation),
    // at the requested pole −1, achieved (−3 + √(1 + 4δ))/2 = −1 + e(δ).
    let (a0, a1) = (-3.0, 1.0);
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-a0, -a1]][i][j]);
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let requested = [c(-1.0, 0.0), c(-2.0, 0.0)];
    let items = poles::classify(&requested).unwrap();
    let exact_error = |delta: f64| 2.0 * delta / ((1.0 + 4.0 * delta).sqrt() + 1.0);
    // Rounding: the computed poles are the exact eigenvalues of A + BK + E with
    // ‖E‖₂ ≤ c·n·u·‖A + BK‖_F (backward-stable Schur iteration, c = 10 for n = 2) plus
    // the rounding of the entries −a0 + (k0 + δ) (≤ 2u·‖A + BK‖_F), each moved by at most
    // κ(λ)‖E‖. The eigenvectors of the companion matrix are x = (1, λ) and the left ones
    // y = (λ + 3, 1), so κ(−1) = ‖(1, −1)‖‖(2, 1)‖/|yᵀx| = √10 and κ(−2) = √10 too. The
    // relative error figure divides by |λ| ≥ 1, and the closed form itself carries a few
    // u relative (≪ the above for δ ≤ 0.1).
    let u = f64::EPSILON / 2.0;
    let kappa = 10f64.sqrt();
    let tolerance_for = |k: &Mat<f64>| {
        let cl = &a + &b * k;
        kappa * (10.0 * 2.0 * u + 2.0 * u) * cl.norm_l2() + 8.0 * u
    };
    let pole_tolerance = crate::scenario::ControlSpec::DEFAULT_POLE_TOLERANCE;
    // δ = 5e-7 → e ≈ 5e-7 (below the default pole_tolerance 1e-6); δ = 2e-6 → e ≈ 2e-6
    // (above it); δ = 0.1 → e = (√1.4 − 1)/2 ≈ 0.0916 (far from linear in δ).
    for (delta, missed) in [(5e-7, false), (2e-6, true), (0.1, true)] {
        let k = Mat::from_fn(1, 2, |_, j| [a0 - 2.0 + delta, a1 - 3.0][j]);
        let want = exact_error(delta);
        let tolerance = tolerance_for(&k);
        assert!(
            (want - pole_tolerance).abs() > tolerance,
            "δ = {delta}: the case must lie clearly on one side of pole_tolerance"
        );
        let achieved = closed_loop_poles(a.as_ref(), b.as_ref(), k.as_ref()).unwrap();
        let got = poles::max_relative_error(&requested, &achieved);
        assert!(
            (got - want).abs() <= tolerance,
            "δ = {delta}: max_relative_error {got} vs closed form {want} (± {tolerance:.1e})"
        );
        assert_eq!(got > pole_tolerance, missed, "δ = {delta}: {got}");
        let worst = worst_pole_match(&requested, &achieved).unwrap();
        assert_eq!(worst.requested, c(-1.0, 0.0));
        assert!((worst.achieved - c(-1.0 + want, 0.0)).norm() <= tolerance);
        assert_eq!(worst.relative_error, got);
        // The placement bookkeeping reports the same figure for this gain.
        let pl = finish(a.as_ref(), b.as_ref(), k.clone(), &items, 1.0, 0).unwrap();
        assert!(
            (pl.max_relative_pole_error - want).abs() <= tolerance,
            "δ = {delta}: placement reports {} vs {want}",
            pl.max_relative_pole_error
        );
    }
    // The unperturbed gain is what placement computes for this plant (a single-input gain
    // is unique), and it places both poles to rounding.
    let placed = place(a.as_ref(), b.as_ref(), &requested).unwrap();
    let exact = Mat::from_fn(1, 2, |_, j| [a0 - 2.0, a1 - 3.0][j]);
    let tolerance = tolerance_for(&exact);
    assert!(
        placed.max_relative_pole_error <= tolerance,
        "{}",
        placed.max_relative_pole_error
    );
    // K = [a0 − λ1λ2, a1 + λ1 + λ2]: poles off by Δλ (|Δλ_i| ≤ |λ_i|·tolerance ≤
    // 2·tolerance, doubled for the measurement's own error) move K by
    // |Δk0| ≤ (|λ1| + |λ2|)·max|Δλ| = 3·max|Δλ| and |Δk1| ≤ 2·max|Δλ|, so
    // ‖ΔK‖₂ ≤ √13 · 4 · tolerance < 15 · tolerance.
    assert!(
        (&placed.gain - &exact).norm_l2() <= 15.0 * tolerance,
        "{:?}",
        placed.gain
    );
}

/// `deal`'s rule by hand: capacities (1, 0, 2) take items 1, 2, 3 as group 0, (1 is
/// empty), 2, then 2 again (group 0 is full), and a fourth item finds every group full.
#[test]
fn dealing_skips_full_groups_in_turn_and_refuses_an_overflow() {
    use poles::PoleItem::Real;
    let items = [Real(-1.0), Real(-2.0), Real(-3.0)];
    let mut groups = vec![Vec::new(); 3];
    poles::deal(&items, &[1, 0, 2], &mut groups).unwrap();
    assert_eq!(
        groups,
        vec![vec![Real(-1.0)], vec![], vec![Real(-2.0), Real(-3.0)]]
    );
    // Round-robin from the group after the last one used: (2, 2) deals 1, 2, 1, 2.
    let items = [Real(-1.0), Real(-2.0), Real(-3.0), Real(-4.0)];
    let mut groups = vec![Vec::new(); 2];
    poles::deal(&items, &[2, 2], &mut groups).unwrap();
    assert_eq!(
        groups,
        vec![vec![Real(-1.0), Real(-3.0)], vec![Real(-2.0), Real(-4.0)]]
    );
    let mut groups = vec![Vec::new(); 3];
    match poles::deal(&items, &[1, 0, 2], &mut groups) {
        Err(PlaceError::CannotSplit { reason }) => assert!(reason.contains("more poles")),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// `common_axis_gain` inverts `assemble_block_gain` for equal axis gains, and refuses a
/// gain that differs between axes or couples them, or has the wrong size.
#[test]
fn a_common_axis_gain_is_recovered_exactly_and_only_from_block_gains() {
    let (n, m) = (3, 1);
    let axis = Mat::from_fn(1, 4, |_, j| -1.0 - j as f64);
    let full = assemble_block_gain(n, m, &vec![axis.clone(); n]).unwrap();
    assert_eq!(common_axis_gain(n, m, &full), Some(axis.clone()));
    let mut other = vec![axis.clone(); n];
    other[2][(0, 1)] = 0.5;
    let differing = assemble_block_gain(n, m, &other).unwrap();
    assert_eq!(common_axis_gain(n, m, &differing), None);
    let mut coupled = full.clone();
    coupled[(0, 1)] = 1e-9;
    assert_eq!(common_axis_gain(n, m, &coupled), None);
    assert_eq!(common_axis_gain(2, m, &full), None);
    // Each wrong size alone: no axes, rows, columns.
    assert_eq!(common_axis_gain(0, m, &Mat::zeros(0, 0)), None);
    assert_eq!(common_axis_gain(n, m, &full.subrows(0, 2).to_owned()), None);
    assert_eq!(
        common_axis_gain(n, m, &full.subcols(0, 11).to_owned()),
        None
    );
    // The tolerance is 10⁻¹² of the largest entry over the whole gain: at n = 3, m = 0
    // the largest (the z entries, 1000) sit only in the last three columns, and an
    // off-block entry of 5·10⁻¹⁰ (half the tolerance) is rounding, one of 2·10⁻⁹ is not.
    let axis = Mat::from_fn(1, 3, |_, j| [1.0, 2.0, 1000.0][j]);
    let full = assemble_block_gain(3, 0, &vec![axis.clone(); 3]).unwrap();
    for (off, accepted) in [(5e-10, true), (2e-9, false)] {
        // Off the block, in the second and in the last column.
        for col in [1, 8] {
            let mut g = full.clone();
            g[(0, col)] = off;
            assert_eq!(
                common_axis_gain(3, 0, &g).is_some(),
                accepted,
                "{off} at column {col}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// KNV method 0 against a brute-force optimum. With m = 2 the admissible eigenvectors of
// a pole λ are the unit x with U₁ᵀ(A − λI)x = 0 ((A − λI)x must lie in range B), a plane
// (`admissible_planes`). Method 0 maximises |det X| over unit columns one column (or
// conjugate pair) at a time; on the n = 3 cases that is the global maximum, found here by
// a grid over the columns' angles and a coordinate-wise golden-section refinement, with
// nalgebra only.
// ---------------------------------------------------------------------------------------

type NaC = nalgebra::Complex<f64>;

/// The largest value of `f` over `[0, π)^k`: the best of a grid of `g^k` points, then
/// coordinate-wise golden-section sweeps within a grid step of it.
fn brute_max(k: usize, g: usize, f: &dyn Fn(&[f64]) -> f64) -> f64 {
    let h = std::f64::consts::PI / g as f64;
    let (mut v, mut t) = (f64::NEG_INFINITY, vec![0.0; k]);
    for flat in 0..g.pow(k as u32) {
        let point: Vec<f64> = (0..k)
            .map(|d| ((flat / g.pow(d as u32)) % g) as f64 * h)
            .collect();
        let value = f(&point);
        if value > v {
            (v, t) = (value, point);
        }
    }
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..20 {
        for d in 0..k {
            let mut trial = t.clone();
            let (mut lo, mut hi) = (t[d] - h, t[d] + h);
            for _ in 0..60 {
                let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
                trial[d] = x1;
                let f1 = f(&trial);
                trial[d] = x2;
                if f1 >= f(&trial) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            trial[d] = 0.5 * (lo + hi);
            let value = f(&trial);
            if value > v {
                (v, t) = (value, trial);
            }
        }
    }
    v
}

#[test]
fn knv_maximises_the_eigenvector_determinant_over_the_admissible_directions() {
    let mut rng = StdRng::seed_from_u64(41);
    for case in 0..4 {
        let a = nalgebra::DMatrix::<f64>::from_fn(3, 3, |_, _| rng.random_range(-1.0..1.0));
        let b = nalgebra::DMatrix::<f64>::from_fn(3, 2, |_, _| rng.random_range(-1.0..1.0));
        // Three real poles, and one real pole with a conjugate pair; every column's (or
        // pair's) angles at once.
        let pair = [c(-1.0, 0.0), c(-2.0, 1.5), c(-2.0, -1.5)];
        let real = [c(-1.0, 0.0), c(-2.0, 0.0), c(-3.5, 0.0)];
        for (poles, grid) in [(&real, 90), (&pair, 60)] {
            let uppers: Vec<Complex> = poles.iter().copied().filter(|z| z.im >= 0.0).collect();
            // Fixed-size copies of the planes: the grid evaluates |det X| at 10⁵–10⁶
            // points, where dynamic nalgebra arithmetic (compiled at the test profile's
            // opt-level) would cost seconds.
            let planes: Vec<[nalgebra::Vector3<NaC>; 2]> = admissible_planes(&a, &b, &uppers)
                .iter()
                .map(|p| [0, 1].map(|k| nalgebra::Vector3::from_fn(|i, _| p[k][i])))
                .collect();
            let best = brute_max(3, grid, &|t| {
                let mut columns = Vec::with_capacity(3);
                let mut k = 0;
                for (z, [p0, p1]) in uppers.iter().zip(&planes) {
                    // the parametrisation of `group_columns`, at a fixed size
                    if z.im == 0.0 {
                        columns
                            .push(p0 * NaC::new(t[k].cos(), 0.0) + p1 * NaC::new(t[k].sin(), 0.0));
                        k += 1;
                    } else {
                        let x = p0 * NaC::new(t[k].cos(), 0.0)
                            + p1 * NaC::from_polar(t[k].sin(), 2.0 * t[k + 1]);
                        columns.push(x);
                        columns.push(x.map(|z| z.conj()));
                        k += 2;
                    }
                }
                nalgebra::Matrix3::from_columns(&columns)
                    .determinant()
                    .norm()
            });
            let pl = place_nalgebra(&a, &b, poles, &PlaceOptions::default());
            let closed = &a + &b * nalgebra::DMatrix::from_fn(2, 3, |i, j| pl.gain[(i, j)]);
            let cols: Vec<_> = poles
                .iter()
                .map(|z| unit_eigenvector_of(&closed, NaC::new(z.re, z.im)))
                .collect();
            let got = nalgebra::DMatrix::from_columns(&cols).determinant().norm();
            assert!(
                got >= best * (1.0 - 1e-6) && got <= best * (1.0 + 1e-9),
                "case {case} {poles:?}: |det X| = {got}, the optimum {best}"
            );
        }
    }
}

#[test]
fn the_controllability_threshold_is_ten_n_eps_times_the_data_scale() {
    // (A, e₁) with A upper Hessenberg is already in controller-Hessenberg form up to the
    // signs the reflections flip (exactly), so the subdiagonal entries are tested as
    // given: negligible iff |h_{i+1,i}| ≤ 10·n·ε·max(‖A‖_F, ‖b‖). A large entry 2²⁰
    // above the diagonal makes the scale ‖A‖_F, not 1; the subdiagonal h₂₁ = δ at half
    // and at twice that threshold is refused (the trailing block's modes 3 and 5 named)
    // and accepted.
    let n = 4;
    let build = |delta: f64| {
        let mut a = Mat::<f64>::zeros(n, n);
        a[(0, 3)] = 1048576.0;
        a[(1, 0)] = 1.0;
        a[(2, 1)] = delta;
        a[(3, 2)] = 1.0;
        a[(2, 2)] = 3.0;
        a[(3, 3)] = 5.0;
        a
    };
    let b = Mat::from_fn(n, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let poles = [c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0), c(-4.0, 0.0)];
    let frobenius = |a: &Mat<f64>| {
        let mut s = 0.0;
        for j in 0..n {
            for i in 0..n {
                s += a[(i, j)] * a[(i, j)];
            }
        }
        s.sqrt()
    };
    let threshold = 10.0 * n as f64 * f64::EPSILON * frobenius(&build(0.0)).max(1.0);
    let a = build(0.5 * threshold);
    match place_single_input(a.as_ref(), b.as_ref(), &poles) {
        Err(PlaceError::Uncontrollable {
            controllable_dim,
            state_dim,
            mut modes,
        }) => {
            assert_eq!((controllable_dim, state_dim), (2, 4));
            sort_complex(&mut modes);
            assert_eq!(modes.len(), 2);
            assert!((modes[0] - c(3.0, 0.0)).norm() < 1e-12, "{modes:?}");
            assert!((modes[1] - c(5.0, 0.0)).norm() < 1e-12, "{modes:?}");
        }
        other => panic!("δ = threshold/2 must be refused: {other:?}"),
    }
    let a = build(2.0 * threshold);
    let pl = place_single_input(a.as_ref(), b.as_ref(), &poles)
        .expect("δ = 2·threshold is controllable");
    assert!(pl.gain.ncols() == n && pl.gain.nrows() == 1);
}

// ---------------------------------------------------------------------------------------
// Kernels: pivoting, and the diagonal balancing behind the achieved-pole measurement.
// ---------------------------------------------------------------------------------------

#[test]
fn lu_pivots_on_the_largest_entry_of_the_column() {
    // [[ε, 1], [1, 1]] with ε = 2⁻⁶⁰: without row exchanges the elimination forms
    // 1 − 1/ε, which loses the 1, and the computed inverse is wrong in its first column;
    // with partial pivoting it is exact to rounding: A⁻¹ = [[−1, 1], [1, −ε]]/(1 − ε).
    use super::kernels::{invert, Dense};
    let eps = 2f64.powi(-60);
    let mut a = Dense::<f64>::zeros(2, 2);
    *a.at_mut(0, 0) = eps;
    *a.at_mut(0, 1) = 1.0;
    *a.at_mut(1, 0) = 1.0;
    *a.at_mut(1, 1) = 1.0;
    let (mut lu, mut piv, mut inv) = (Dense::zeros(0, 0), Vec::new(), Dense::zeros(0, 0));
    assert!(invert(&a, &mut lu, &mut piv, &mut inv));
    let det = 1.0 - eps;
    let want = [[-1.0 / det, 1.0 / det], [1.0 / det, -eps / det]];
    for (i, row) in want.iter().enumerate() {
        for (j, w) in row.iter().enumerate() {
            assert!(
                (inv.at(i, j) - w).abs() <= 4.0 * f64::EPSILON,
                "({i}, {j}): {} against {w}",
                inv.at(i, j)
            );
        }
    }
    assert_eq!(piv, vec![1, 1]);
}

/// `lu_factor` reports an exactly zero or non-finite pivot as `false`, wherever it
/// occurs: in the first column, or only in the last after elimination (rank one:
/// [[1, 2], [2, 4]] leaves 0 in the (2, 2) position), or as NaN; and of equal
/// candidates it takes the first row, as LAPACK's `idamax` does.
#[test]
fn lu_refuses_zero_and_non_finite_pivots_and_takes_the_first_of_equal_candidates() {
    use super::kernels::{lu_factor, Dense};
    let dense = |rows: &[[f64; 2]; 2]| {
        let mut a = Dense::<f64>::zeros(2, 2);
        for (i, row) in rows.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                *a.at_mut(i, j) = v;
            }
        }
        a
    };
    let mut piv = Vec::new();
    for rows in [
        [[0.0, 1.0], [0.0, 1.0]],
        [[1.0, 2.0], [2.0, 4.0]],
        [[1.0, 2.0], [f64::NAN, 4.0]],
        [[1.0, f64::INFINITY], [2.0, 4.0]],
    ] {
        assert!(!lu_factor(&mut dense(&rows), &mut piv), "{rows:?}");
    }
    // |−3| = |3|: the first row is the pivot, so no exchange.
    let mut a = dense(&[[-3.0, 1.0], [3.0, 2.0]]);
    assert!(lu_factor(&mut a, &mut piv));
    assert_eq!(piv, vec![0, 1]);
    assert_eq!((a.at(0, 0), a.at(1, 0), a.at(1, 1)), (-3.0, -1.0, 3.0));
}

/// An index whose off-diagonal column or row is zero keeps its factor 1 (module docs of
/// `balance`): for [[1, 5], [0, 2]] index 0 has column sum 0 and index 1 row sum 0, and
/// scaling either would only push a factor to the limit 2^±500 (the row sum of the one,
/// the column sum of the other, can never be matched).
#[test]
fn balancing_leaves_an_index_with_a_zero_row_or_column_unscaled() {
    use super::kernels::balance;
    for rows in [[[1.0, 5.0], [0.0, 2.0]], [[1.0, 0.0], [5.0, 2.0]]] {
        let a = Mat::from_fn(2, 2, |i, j| rows[i][j]);
        let (m, d) = balance(a.as_ref());
        assert_eq!(d, vec![1.0, 1.0], "{rows:?}");
        assert_eq!(m, a);
    }
}

/// The factors stop at the limits 2^±500 exactly. [[0, 2⁶⁰⁰], [2⁻⁶⁰⁰, 0]] asks index 0
/// for 2⁶⁰⁰; it gets 2⁵⁰⁰ (m₀₁ = 2¹⁰⁰, m₁₀ = 2⁻¹⁰⁰), and index 1 then balances the rest
/// with 2⁻¹⁰⁰, so `d = (2⁵⁰⁰, 2⁻¹⁰⁰)` and the result is [[0, 1], [1, 0]]; the transpose
/// mirrors it at the lower limit. (The three-index case was found by a search over
/// power-of-two patterns with a model of the sweep.)
#[test]
fn balancing_factors_stop_at_their_limits() {
    use super::kernels::balance;
    let p = |e: i32| 2f64.powi(e);
    for (rows, want) in [
        ([[0.0, p(600)], [p(-600), 0.0]], vec![p(500), p(-100)]),
        ([[0.0, p(-600)], [p(600), 0.0]], vec![p(-500), p(100)]),
    ] {
        let a = Mat::from_fn(2, 2, |i, j| rows[i][j]);
        let (m, d) = balance(a.as_ref());
        assert_eq!(d, want, "{rows:?}");
        assert_eq!(
            (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]),
            (0.0, 1.0, 1.0, 0.0)
        );
    }
    // The limit binds on the product d·f, not on the step alone: here index 0 is first
    // scaled by 2²⁵⁰ and later asks for 2³⁰⁰ more, of which it gets 2²⁵⁰ (d₀ = 2⁵⁰⁰).
    let e = [
        [None, Some(250), Some(-100)],
        [Some(-550), None, Some(350)],
        [None, Some(50), None],
    ];
    let a = Mat::from_fn(3, 3, |i, j| e[i][j].map_or(0.0, p));
    let (_, d) = balance(a.as_ref());
    assert_eq!(d, vec![p(500), p(150), 1.0]);
}

#[test]
fn balancing_is_an_exact_power_of_two_similarity_at_its_fixed_point() {
    use super::kernels::balance;
    // The worked case: [[0, 2²⁰], [1, 0]] balances to [[0, 2¹⁰], [2¹⁰, 0]] with d = (2¹⁰, 1)
    // (index 0: column norm 1, row norm 2²⁰; ten doublings bring c·f² to 2²⁰ ≥ r/2).
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1048576.0], [1.0, 0.0]][i][j]);
    let (m, d) = balance(a.as_ref());
    assert_eq!(d, vec![1024.0, 1.0]);
    assert_eq!(
        (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]),
        (0.0, 1024.0, 1024.0, 0.0)
    );
    // [[0, 2.2], [1, 0]]: the best step at either index (f = 2 at index 0) lowers its
    // c + r from 3.2 to 3.1, by less than the 5 % a step must gain, so nothing changes.
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 2.2], [1.0, 0.0]][i][j]);
    let (m, d) = balance(a.as_ref());
    assert_eq!(d, vec![1.0, 1.0]);
    assert_eq!(m, a);
    // Random badly scaled matrices D₀ B D₀⁻¹: the output is exactly D⁻¹ A D with d powers
    // of two, and no index admits a balancing step that lowers its row + column norm
    // by the 5 % the sweep requires (the documented stopping rule).
    let mut rng = StdRng::seed_from_u64(17);
    for case in 0..20 {
        let n = 2 + case % 7;
        let d0: Vec<f64> = (0..n)
            .map(|_| 2f64.powi(rng.random_range(-30..30)))
            .collect();
        let a = Mat::from_fn(n, n, |i, j| {
            let b = if rng.random_range(0.0..1.0) < 0.2 {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            };
            b * d0[i] / d0[j]
        });
        let (m, d) = balance(a.as_ref());
        for (i, di) in d.iter().enumerate() {
            let (mantissa, _) = frexp(*di);
            assert_eq!(
                mantissa, 0.5,
                "case {case}: d[{i}] = {di} is not a power of two"
            );
            for j in 0..n {
                assert_eq!(m[(i, j)], a[(i, j)] * d[j] / d[i], "case {case}");
            }
        }
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| m[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| m[(i, j)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            // The best power-of-two step f: c·f and r/f within a factor 2 of each other.
            let f = 2f64.powi(((r / c).log2() / 2.0).round() as i32);
            assert!(
                c * f + r / f >= 0.95 * (c + r) * (1.0 - 1e-12),
                "case {case}, index {i}: c = {c}, r = {r}, a step of {f} still lowers c + r"
            );
        }
    }
}

/// `(mantissa, exponent)` with `x = mantissa · 2^exponent`, mantissa in [0.5, 1).
fn frexp(x: f64) -> (f64, i32) {
    let e = x.abs().log2().floor() as i32 + 1;
    (x / 2f64.powi(e), e)
}

#[test]
fn the_input_rank_and_the_staircase_use_their_documented_thresholds() {
    // Rank of B: singular values above max(n, m)·ε·σ_max count. B = 2²⁰·[e₁, δ e₂]
    // (n = 3, m = 2) has σ = 2²⁰·(1, δ): with δ at 0.9 times that relative threshold the
    // rank is 1 and a double pole is refused as exceeding it; at 1.1 times it the rank is
    // 2 and the pole is placed. (The margins tell n + m = 5 from n·m = 6 below.)
    let (n, m) = (3, 2);
    let a = Mat::from_fn(n, n, |i, j| {
        [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 2.0, 3.0]][i][j]
    });
    let double = [c(-1.0, 0.0), c(-1.0, 0.0), c(-2.0, 0.0)];
    let rank_threshold = n.max(m) as f64 * f64::EPSILON;
    let b_with = |delta: f64| {
        Mat::from_fn(n, m, |i, j| match (i, j) {
            (0, 0) => 1048576.0,
            (1, 1) => 1048576.0 * delta,
            _ => 0.0,
        })
    };
    match place(a.as_ref(), b_with(0.9 * rank_threshold).as_ref(), &double) {
        Err(PlaceError::MultiplicityExceedsRank {
            multiplicity, rank, ..
        }) => assert_eq!((multiplicity, rank), (2, 1)),
        other => panic!("δ = 0.9·threshold: rank 1 expected, got {other:?}"),
    }
    if let Err(e @ PlaceError::MultiplicityExceedsRank { .. }) =
        place(a.as_ref(), b_with(1.1 * rank_threshold).as_ref(), &double)
    {
        panic!("δ = 1.1·threshold: rank 2 expected: {e}")
    }
    // Staircase: with B = [e₁, e₂] the third state is reached only through A₃₁ = δ; it is
    // negligible iff |δ| ≤ (n + m)·ε·max(‖A‖_F, ‖B‖₂). An entry 2²⁰ in the controllable
    // block makes that scale ‖A‖_F. At 0.9 times the threshold: uncontrollable, the mode
    // 5 named; at 1.1 times it: controllable.
    let b = Mat::from_fn(n, m, |i, j| if i == j { 1.0 } else { 0.0 });
    let a_with = |delta: f64| {
        Mat::from_fn(n, n, |i, j| match (i, j) {
            (0, 1) => 1048576.0,
            (2, 0) => delta,
            (2, 2) => 5.0,
            _ => 0.0,
        })
    };
    let scale = (1048576.0f64.powi(2) + 25.0).sqrt();
    let threshold = (n + m) as f64 * f64::EPSILON * scale;
    let poles = [c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0)];
    match place(a_with(0.9 * threshold).as_ref(), b.as_ref(), &poles) {
        Err(PlaceError::Uncontrollable {
            controllable_dim,
            state_dim,
            modes,
        }) => {
            assert_eq!((controllable_dim, state_dim), (2, 3));
            assert_eq!(modes.len(), 1);
            assert!((modes[0] - c(5.0, 0.0)).norm() < 1e-9, "{modes:?}");
        }
        other => panic!("δ = 0.9·threshold must be refused: {other:?}"),
    }
    if let Err(e @ PlaceError::Uncontrollable { .. }) =
        place(a_with(1.1 * threshold).as_ref(), b.as_ref(), &poles)
    {
        panic!("δ = 1.1·threshold: {e}")
    }
}

/// Unit eigenvector of `m` for its simple eigenvalue `lam` (right singular vector of
/// `m − λI` for its smallest singular value), with nalgebra.
fn unit_eigenvector_of(m: &nalgebra::DMatrix<f64>, lam: NaC) -> nalgebra::DVector<NaC> {
    let n = m.nrows();
    let shifted = m.map(|x| NaC::new(x, 0.0)) - nalgebra::DMatrix::<NaC>::identity(n, n) * lam;
    let svd = shifted.svd(false, true);
    let vt = svd.v_t.expect("right singular vectors");
    let (j, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("singular values");
    vt.row(j).transpose().map(|z| z.conj())
}

#[test]
fn the_single_input_condition_is_that_of_the_unit_eigenvector_matrix() {
    // cond₂ of [x₁ … x_n] (unit eigenvectors of A + b k, a pair as x and x̄), recomputed
    // with nalgebra's complex SVD from the closed loop the gain gives.
    let mut rng = StdRng::seed_from_u64(29);
    let cases: [&[Complex]; 3] = [
        &[
            c(-1.0, 0.0),
            c(-2.0, 0.0),
            c(-3.0, 0.0),
            c(-4.0, 0.0),
            c(-5.5, 0.0),
        ],
        &[
            c(-1.0, 0.0),
            c(-1.5, 2.0),
            c(-1.5, -2.0),
            c(-3.0, 0.0),
            c(-0.5, 0.0),
        ],
        &[
            c(-1.0, 1.0),
            c(-1.0, -1.0),
            c(-2.0, 3.0),
            c(-2.0, -3.0),
            c(-4.0, 0.0),
            c(-6.0, 0.0),
        ],
    ];
    for poles in cases {
        let n = poles.len();
        for _ in 0..3 {
            let a = Mat::from_fn(n, n, |_, _| rng.random_range(-2.0..2.0));
            let b = Mat::from_fn(n, 1, |_, _| rng.random_range(-1.0..1.0));
            let pl = place_single_input(a.as_ref(), b.as_ref(), poles).expect("place");
            let m =
                nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)] + b[(i, 0)] * pl.gain[(0, j)]);
            let mut x = nalgebra::DMatrix::<NaC>::zeros(n, n);
            for (j, z) in poles.iter().enumerate() {
                x.set_column(j, &unit_eigenvector_of(&m, NaC::new(z.re, z.im)));
            }
            let sv = x.svd(false, false).singular_values;
            let want = sv.max() / sv.min();
            assert!(
                (pl.eigenvector_condition - want).abs() <= 1e-8 * want,
                "{poles:?}: reported {} against {want}",
                pl.eigenvector_condition
            );
        }
    }
}

#[test]
fn kernel_figures_at_their_edges() {
    use super::kernels::{condition_number, eigenvalues_balanced, eigenvalues_fast, Dense};
    use faer::c64;
    // cond₂: 1 for an empty matrix, σ_max/σ_min otherwise, ∞ when singular or not finite.
    assert_eq!(condition_number(&Dense::<f64>::zeros(0, 0)), 1.0);
    assert_eq!(condition_number(&Dense::<f64>::zeros(0, 3)), 1.0);
    let mut d = Dense::<f64>::zeros(2, 2);
    *d.at_mut(0, 0) = 1.0;
    *d.at_mut(1, 1) = -4.0;
    assert!((condition_number(&d) - 4.0).abs() <= 4.0 * f64::EPSILON * 4.0);
    *d.at_mut(1, 1) = 0.0;
    assert_eq!(condition_number(&d), f64::INFINITY);
    // All singular values 0 (σ_max/σ_min would be 0/0): singular, ∞, not NaN.
    assert_eq!(condition_number(&Dense::<f64>::zeros(2, 3)), f64::INFINITY);
    *d.at_mut(1, 1) = f64::NAN;
    assert_eq!(condition_number(&d), f64::INFINITY);
    // Finiteness of complex buffers looks at both parts.
    let mut z = Dense::<c64>::zeros(1, 2);
    assert!(z.is_finite());
    *z.at_mut(0, 1) = c64::new(0.0, f64::INFINITY);
    assert!(!z.is_finite());
    *z.at_mut(0, 1) = c64::new(f64::NAN, 0.0);
    assert!(!z.is_finite());
    // Eigenvalues, sorted by real part: the companion matrix of (s + 1)(s + 2); none of
    // an empty matrix; a non-finite entry is an error for both entry points.
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-2.0, -3.0]][i][j]);
    for ev in [
        eigenvalues_fast(a.as_ref()).expect("eigenvalues"),
        eigenvalues_balanced(a.as_ref()).expect("eigenvalues"),
    ] {
        assert_eq!(ev.len(), 2);
        assert!((ev[0] - c(-2.0, 0.0)).norm() < 1e-14 && (ev[1] - c(-1.0, 0.0)).norm() < 1e-14);
    }
    assert!(eigenvalues_fast(Mat::<f64>::zeros(0, 0).as_ref())
        .expect("empty")
        .is_empty());
    let bad = Mat::from_fn(2, 2, |i, j| if (i, j) == (1, 0) { f64::NAN } else { 1.0 });
    assert!(eigenvalues_fast(bad.as_ref()).is_err());
    assert!(eigenvalues_balanced(bad.as_ref()).is_err());
}

/// An orthonormal basis (Hermitian product) of the vectors of Cⁿ orthogonal to every
/// vector of `against`: Gram–Schmidt of the unit vectors against them, keeping the
/// `n − against.len()` largest residuals.
fn complement(n: usize, against: &[nalgebra::DVector<NaC>]) -> Vec<nalgebra::DVector<NaC>> {
    let mut basis: Vec<nalgebra::DVector<NaC>> = Vec::new();
    for v in against {
        let mut r = v.clone();
        for q in &basis {
            r -= q * q.dotc(&r);
        }
        basis.push(r.normalize());
    }
    let mut out = Vec::new();
    for _ in 0..n - against.len() {
        let best = (0..n)
            .map(|i| {
                let mut r = nalgebra::DVector::<NaC>::zeros(n);
                r[i] = NaC::new(1.0, 0.0);
                for q in basis.iter().chain(&out) {
                    r -= q * q.dotc(&r);
                }
                r
            })
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .expect("n > 0");
        out.push(best.normalize());
    }
    out
}

/// The admissible eigenvector planes of `(a, b)` for the upper members `uppers` (real
/// poles and one member of each pair): S(λ) = {x : U₁ᵀ(A − λI)x = 0}, U₁ an orthonormal
/// basis of range(B)^⊥, as an orthonormal pair of vectors — real ones for a real pole.
fn admissible_planes(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    uppers: &[Complex],
) -> Vec<Vec<nalgebra::DVector<NaC>>> {
    let n = a.nrows();
    let ac = a.map(|x| NaC::new(x, 0.0));
    let cols: Vec<_> = (0..b.ncols())
        .map(|j| b.column(j).map(|x| NaC::new(x, 0.0)))
        .collect();
    let u1 = complement(n, &cols);
    uppers
        .iter()
        .map(|z| {
            let shifted = &ac - nalgebra::DMatrix::<NaC>::identity(n, n) * NaC::new(z.re, z.im);
            let normals: Vec<_> = u1
                .iter()
                .map(|u| (shifted.transpose() * u).map(|z| z.conj()))
                .collect();
            let p = complement(n, &normals);
            if z.im != 0.0 {
                return p;
            }
            // a real plane: a real basis from the real and imaginary parts
            let mut cand: Vec<_> = p
                .iter()
                .flat_map(|v| {
                    [
                        v.map(|z| NaC::new(z.re, 0.0)),
                        v.map(|z| NaC::new(z.im, 0.0)),
                    ]
                })
                .filter(|v| v.norm() > 1e-8)
                .collect();
            cand.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
            let e1 = cand[0].normalize();
            let e2 = cand
                .iter()
                .map(|v| v - &e1 * e1.dotc(v))
                .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                .expect("two candidates")
                .normalize();
            vec![e1, e2]
        })
        .collect()
}

/// The columns of one group at the angles `t` in its plane `p = (p₀, p₁)`: a real pole's
/// x = p₀ cos θ + p₁ sin θ; a pair's x = p₀ cos θ + p₁ e^{iφ} sin θ and x̄ (φ = 2·t₁, so
/// `[0, π)` covers every phase; a common phase does not change |det X|).
fn group_columns(
    p: &[nalgebra::DVector<NaC>],
    real: bool,
    t: &[f64],
) -> Vec<nalgebra::DVector<NaC>> {
    if real {
        vec![&p[0] * NaC::new(t[0].cos(), 0.0) + &p[1] * NaC::new(t[0].sin(), 0.0)]
    } else {
        let x = &p[0] * NaC::new(t[0].cos(), 0.0) + &p[1] * NaC::from_polar(t[0].sin(), 2.0 * t[1]);
        vec![x.clone(), x.map(|z| z.conj())]
    }
}

/// The unit eigenvectors of `A + B K` for `poles` and, for each group (a real pole's
/// column, or a pair's two columns, in the placement's order: sorted by real part), the
/// largest |det X| that changing only that group within its plane reaches.
fn eigenvectors_and_group_optima(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    gain: &Mat<f64>,
    poles: &[Complex],
) -> (f64, Vec<(Complex, f64)>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut uppers: Vec<Complex> = poles.iter().copied().filter(|z| z.im >= 0.0).collect();
    uppers.sort_by(|x, y| x.re.total_cmp(&y.re));
    let planes = admissible_planes(a, b, &uppers);
    let closed = a + b * nalgebra::DMatrix::from_fn(m, n, |i, j| gain[(i, j)]);
    let mut eig = Vec::new();
    for z in &uppers {
        eig.push(unit_eigenvector_of(&closed, NaC::new(z.re, z.im)));
        if z.im != 0.0 {
            eig.push(unit_eigenvector_of(&closed, NaC::new(z.re, -z.im)));
        }
    }
    let got = nalgebra::DMatrix::from_columns(&eig).determinant().norm();
    let mut first = 0;
    let mut optima = Vec::new();
    for (z, p) in uppers.iter().zip(&planes) {
        let real = z.im == 0.0;
        let best = brute_max(
            if real { 1 } else { 2 },
            if real { 400 } else { 60 },
            &|t| {
                let mut columns = eig.clone();
                for (k, x) in group_columns(p, real, t).into_iter().enumerate() {
                    columns[first + k] = x;
                }
                nalgebra::DMatrix::from_columns(&columns)
                    .determinant()
                    .norm()
            },
        );
        optima.push((*z, best));
        first += if real { 1 } else { 2 };
    }
    (got, optima)
}

/// Two random 4 × 4 plants with 2 inputs per pole set, seeded.
fn knv_plants(seed: u64) -> Vec<(nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>)> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..2)
        .map(|_| {
            (
                nalgebra::DMatrix::<f64>::from_fn(4, 4, |_, _| rng.random_range(-1.0..1.0)),
                nalgebra::DMatrix::<f64>::from_fn(4, 2, |_, _| rng.random_range(-1.0..1.0)),
            )
        })
        .collect()
}

fn place_nalgebra(
    a: &nalgebra::DMatrix<f64>,
    b: &nalgebra::DMatrix<f64>,
    poles: &[Complex],
    opts: &PlaceOptions,
) -> Placement {
    let fa = Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]);
    let fb = Mat::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)]);
    place_with(fa.as_ref(), fb.as_ref(), poles, opts).expect("place")
}

#[test]
fn knv_leaves_no_column_or_pair_that_could_raise_the_determinant() {
    // n = 4, m = 2: a real pole's column is x = e₁ cos θ + e₂ sin θ in its real plane; a
    // pair's columns are x = c₁ cos θ + c₂ e^{iφ} sin θ and x̄. Method 0 is a coordinate
    // ascent, so its result need not be the global maximum (with two pairs it is not, by
    // 1 %), but at its stop no column or pair alone can raise |det X| (brute force over
    // the group's own angles).
    let cases: [&[Complex]; 2] = [
        &[c(-1.0, 0.0), c(-2.5, 0.0), c(-1.5, 2.0), c(-1.5, -2.0)],
        &[c(-1.0, 1.0), c(-1.0, -1.0), c(-2.0, 3.0), c(-2.0, -3.0)],
    ];
    for (case, poles) in cases.iter().enumerate() {
        for (a, b) in knv_plants(43 + case as u64) {
            let opts = PlaceOptions::default();
            let pl = place_nalgebra(&a, &b, poles, &opts);
            // It stops by its tolerance (a sweep gaining less than 10⁻⁶ of log |det X|),
            // not by the sweep cap.
            assert!(
                pl.iterations >= 1 && pl.iterations < opts.max_iterations,
                "case {case}: {} sweeps",
                pl.iterations
            );
            let (got, optima) = eigenvectors_and_group_optima(&a, &b, &pl.gain, poles);
            for (z, best) in optima {
                assert!(
                    got >= best * (1.0 - 1e-5) && got <= best * (1.0 + 1e-9),
                    "case {case}, pole {z:?}: |det X| = {got}, the best of its plane {best}"
                );
            }
        }
    }
}

#[test]
fn one_sweep_leaves_its_last_group_exactly_optimal() {
    // Each step of a sweep maximises |det X| over its own column (or pair) exactly, so
    // after one sweep the group updated last (the largest real part) is the best of its
    // plane given the others, far from the fixed point: the pair's rank-two step
    // (the extreme eigenvector of its 2 × 2 Hermitian form) is checked where its
    // coupling term does not vanish.
    let one = PlaceOptions {
        max_iterations: 1,
        ..PlaceOptions::default()
    };
    let cases: [&[Complex]; 2] = [
        &[c(-3.0, 0.0), c(-2.5, 0.0), c(-1.0, 2.0), c(-1.0, -2.0)],
        &[c(-2.0, 1.0), c(-2.0, -1.0), c(-1.0, 3.0), c(-1.0, -3.0)],
    ];
    for (case, poles) in cases.iter().enumerate() {
        for (a, b) in knv_plants(53 + case as u64) {
            let pl = place_nalgebra(&a, &b, poles, &one);
            assert_eq!(pl.iterations, 1);
            let (got, optima) = eigenvectors_and_group_optima(&a, &b, &pl.gain, poles);
            let (z, best) = optima.last().copied().expect("groups");
            assert!(
                got >= best * (1.0 - 1e-9) && got <= best * (1.0 + 1e-9),
                "case {case}, pole {z:?}: |det X| = {got}, the best of its plane {best}"
            );
        }
    }
}

/// The 4 × 4 companion-like pair of the scale tests, its poles, and a second input.
fn scale_case() -> (Mat<f64>, Mat<f64>, Mat<f64>, Vec<Complex>) {
    let rows = [
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-2.0, 1.0, -3.0, 0.5],
    ];
    let a = Mat::from_fn(4, 4, |i, j| rows[i][j]);
    let b = Mat::from_fn(4, 1, |i, _| if i == 3 { 1.0 } else { 0.0 });
    let b2 = Mat::from_fn(4, 2, |i, j| match (i, j) {
        (3, 0) | (2, 1) => 1.0,
        _ => 0.0,
    });
    let poles = vec![c(-1.0, 0.0), c(-2.0, 0.0), c(-1.0, 1.0), c(-1.0, -1.0)];
    (a, b, b2, poles)
}

/// Placement is equivariant under scaling: `A + B K` has the poles λ iff
/// `sA + tB (sK/t)` has `sλ`. Every method, at scales of A (and the poles) and of B from
/// 10⁻¹⁵⁵ to 10¹⁵⁵ and at s = t = 10^±300, returns a gain within rounding of `(s/t) K`
/// and places the poles to the same relative accuracy — or, where `(s/t) K` is beyond
/// f64 (|log₁₀ s/t| = 310 here), says so as a breakdown. Before the power-of-two
/// prescaling of `scale.rs`, entries of 10¹⁵⁵ were reported uncontrollable, and so was
/// a B 10⁴⁵ times larger than A. With s = t a power of two inside the range placed
/// unscaled (2^±150) the gain is exactly K: scaling every datum by the same power of two
/// commutes with rounding.
#[test]
fn placement_is_equivariant_under_extreme_scales() {
    let (a, b, b2, poles) = scale_case();
    let single = place_single_input(a.as_ref(), b.as_ref(), &poles).unwrap();
    let multi = place(a.as_ref(), b2.as_ref(), &poles).unwrap();
    let axis_poles = [poles.clone(), poles.clone()].concat();
    let axes = place_per_axis(a.as_ref(), b.as_ref(), 2, &axis_poles).unwrap();
    let scales = [1e-155, 2f64.powi(-150), 1.0, 2f64.powi(150), 1e155];
    let mut cases: Vec<(f64, f64)> = scales
        .iter()
        .flat_map(|&s| scales.iter().map(move |&t| (s, t)))
        .collect();
    cases.extend([(1e300, 1e300), (1e-300, 1e-300)]);
    for (s, t) in cases {
        let (sa, sb, sb2) = (&a * s, &b * t, &b2 * t);
        let sp: Vec<Complex> = poles.iter().map(|z| c(z.re * s, z.im * s)).collect();
        let sap: Vec<Complex> = axis_poles.iter().map(|z| c(z.re * s, z.im * s)).collect();
        let what = format!("A × {s:e}, B × {t:e}");
        let ratio = s.log10() - t.log10();
        if ratio.abs() > 300.0 {
            let refusals = [
                place_single_input(sa.as_ref(), sb.as_ref(), &sp).map(|_| ()),
                place(sa.as_ref(), sb2.as_ref(), &sp).map(|_| ()),
                place_per_axis(sa.as_ref(), sb.as_ref(), 2, &sap).map(|_| ()),
            ];
            let flow = if ratio > 0.0 {
                "overflows"
            } else {
                "underflows"
            };
            for r in refusals {
                assert!(
                    matches!(&r, Err(PlaceError::Breakdown { what }) if what.contains(flow)),
                    "{what}: {r:?}"
                );
            }
            continue;
        }
        let exact = s == t && s.log2().fract() == 0.0 && s.log2().abs() <= 150.0;
        let check = |got: &Mat<f64>, want: &Mat<f64>, name: &str| {
            // (s/t)·w without forming s/t, which may not be representable.
            let scaled = |w: f64| w * s / t;
            let tol = 1e-12 * scaled(want.norm_max()).abs();
            for i in 0..want.nrows() {
                for j in 0..want.ncols() {
                    let w = scaled(want[(i, j)]);
                    if exact {
                        assert_eq!(got[(i, j)], w, "{name}, {what}");
                    } else {
                        assert!(
                            (got[(i, j)] - w).abs() <= tol,
                            "{name}, {what}: {} against {w}",
                            got[(i, j)]
                        );
                    }
                }
            }
        };
        let p = place_single_input(sa.as_ref(), sb.as_ref(), &sp)
            .unwrap_or_else(|e| panic!("single input, {what}: {e}"));
        check(&p.gain, &single.gain, "single input");
        assert!(p.max_relative_pole_error <= 1e-12, "{what}: {p:?}");
        for (z, w) in p.achieved_poles.iter().zip(&single.achieved_poles) {
            assert!(
                (z - w * s).norm() <= 1e-12 * 3.0 * s,
                "{what}: {z} vs {w} × {s:e}"
            );
        }
        let p =
            place(sa.as_ref(), sb2.as_ref(), &sp).unwrap_or_else(|e| panic!("robust, {what}: {e}"));
        // The robust gain is not unique (m = 2): KNV's greedy start breaks near-ties by
        // rounding, so a problem scaled by a factor that is not a power of two may end
        // at another valid gain (at A, B × 10³⁰⁰: condition 13.97 against 11.21). Only
        // the exactly scaled cases must return the same gain.
        if exact {
            check(&p.gain, &multi.gain, "robust");
            assert_eq!(p.eigenvector_condition, multi.eigenvector_condition);
        }
        assert!(p.max_relative_pole_error <= 1e-12, "{what}: {p:?}");
        let p = place_per_axis(sa.as_ref(), sb.as_ref(), 2, &sap)
            .unwrap_or_else(|e| panic!("per axis, {what}: {e}"));
        for (g, w) in p.axis_gains.iter().zip(&axes.axis_gains) {
            check(g, w, "per axis");
        }
        assert!(p.max_relative_pole_error <= 1e-12, "{what}: {p:?}");
        for (q, w) in p
            .axis_poles
            .iter()
            .flatten()
            .zip(axes.axis_poles.iter().flatten())
        {
            assert_eq!(*q, w * s, "per axis, {what}");
        }
        for (z, w) in p.achieved_poles.iter().zip(&axes.achieved_poles) {
            assert!(
                (z - w * s).norm() <= 1e-12 * 3.0 * s,
                "per axis, {what}: {z} vs {w}"
            );
        }
    }
}

/// When prescaling happens, at the edges of its rule (`scale.rs`): the exponent of A's
/// (and the poles') magnitude beyond ±200, B's beyond ±200, or the two more than 20
/// apart. Exponents are those of the nearest power of two, so 2^200 is inside and 2^201
/// outside.
#[test]
fn prescaling_starts_exactly_beyond_its_limits() {
    use super::scale::Prescale;
    let p = |e: i32| 2f64.powi(e);
    let needed = |ea: i32, eb: i32, pole: f64| {
        let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { p(ea) } else { 0.0 });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { p(eb) } else { 0.0 });
        Prescale::needed(a.as_ref(), b.as_ref(), &[c(pole, 0.0), c(-pole, 0.0)]).is_some()
    };
    for (ea, eb, want) in [
        (0, 0, false),
        (200, 190, false),
        (201, 190, true),
        (-200, -190, false),
        (-201, -190, true),
        (190, 200, false),
        (190, 201, true),
        (-190, -200, false),
        (-190, -201, true),
        (0, 20, false),
        (0, 21, true),
        (0, -20, false),
        (0, -21, true),
        (150, 130, false),
        (150, 129, true),
    ] {
        assert_eq!(needed(ea, eb, 0.0), want, "A 2^{ea}, B 2^{eb}");
    }
    // The poles count with A: A = 1 with poles of 2²⁰¹ is prescaled, as is B = 2²¹ against
    // A = 1, but not against poles of 2¹.
    assert!(needed(0, 0, p(201)));
    assert!(!needed(0, 21, p(1)));
    // The imaginary part counts too.
    let a = Mat::<f64>::zeros(2, 2);
    let b = Mat::from_fn(2, 1, |i, _| f64::from(i == 1));
    assert!(Prescale::needed(a.as_ref(), b.as_ref(), &[c(0.0, p(201)), c(0.0, -p(201))]).is_some());
    // Zero data have no magnitude to correct.
    let zero_b = Mat::<f64>::zeros(2, 1);
    assert!(Prescale::needed(a.as_ref(), zero_b.as_ref(), &[c(0.0, 0.0); 2]).is_none());
}

/// The errors of a prescaled problem name the modes in the units of the input: an
/// uncontrollable pair at 10²⁰⁰ reports its uncontrollable mode × 10²⁰⁰; a gain beyond
/// f64 is a breakdown, not an infinite gain.
#[test]
fn prescaled_errors_are_in_the_units_of_the_input() {
    let s = 1e200;
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => -s,
        (1, 1) => -3.0 * s,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let poles = [c(-2.0 * s, 0.0), c(-4.0 * s, 0.0)];
    for err in [
        place_single_input(a.as_ref(), b.as_ref(), &poles).unwrap_err(),
        place(a.as_ref(), b.as_ref(), &poles).unwrap_err(),
    ] {
        let PlaceError::Uncontrollable { modes, .. } = err else {
            panic!("{err:?}");
        };
        assert_eq!(modes.len(), 1);
        assert!(
            (modes[0] - c(-3.0 * s, 0.0)).norm() <= 1e-12 * 3.0 * s,
            "{modes:?}"
        );
    }
    // A gain beyond f64: (s/t) K with s/t = 10⁴⁰⁰.
    let (a, b, _, poles) = scale_case();
    let big: Vec<Complex> = poles
        .iter()
        .map(|z| c(z.re * 1e200, z.im * 1e200))
        .collect();
    let err = place_single_input((&a * 1e200).as_ref(), (&b * 1e-200).as_ref(), &big);
    assert!(
        matches!(&err, Err(PlaceError::Breakdown { what }) if what == "the gain overflows f64"),
        "{err:?}"
    );
}

/// The public pre-check of a pole set (used by scenario validation) applies the
/// placement's own rule: conjugate pairs within a relative 1e-12 and real poles pass;
/// an unmatched pole or a non-finite one is named.
#[test]
fn conjugate_pairs_checks_the_placements_rule() {
    assert_eq!(
        conjugate_pairs(&[c(-1., 2.), c(-3., 0.), c(-1., -2. * (1.0 + 1e-13))]),
        Ok(())
    );
    assert_eq!(conjugate_pairs(&[]), Ok(()));
    assert_eq!(
        conjugate_pairs(&[c(-1., 2.), c(-1., -2.5)]),
        Err(PlaceError::NotConjugateClosed { pole: c(-1., 2.) })
    );
    assert_eq!(
        conjugate_pairs(&[c(-1., 0.), c(f64::NAN, 0.)]),
        Err(PlaceError::NonFinite { what: "poles" })
    );
}

/// The loop's eigenvalues for any gain: those of `A + BK` in closed form
/// (`[[0, 1], [−2, −3]]`, eigenvalues −1 and −2), each inconsistent shape named, and a
/// loop that overflows refused.
#[test]
fn closed_loop_poles_checks_every_shape_and_finiteness() {
    let a = Mat::from_fn(2, 2, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let k = Mat::from_fn(1, 2, |_, j| [-2.0, -3.0][j]);
    let poles = closed_loop_poles(a.as_ref(), b.as_ref(), k.as_ref()).unwrap();
    assert_eq!(poles.len(), 2);
    for (p, want) in poles.iter().zip([c(-2., 0.), c(-1., 0.)]) {
        assert!((p - want).norm() <= 1e-14, "{poles:?}");
    }
    let wide = Mat::<f64>::zeros(2, 3);
    let tall = Mat::<f64>::zeros(3, 1);
    let k2 = Mat::<f64>::zeros(2, 2);
    let k3 = Mat::<f64>::zeros(1, 3);
    for (a, b, k) in [
        (wide.as_ref(), b.as_ref(), k.as_ref()),
        (a.as_ref(), tall.as_ref(), k.as_ref()),
        (a.as_ref(), b.as_ref(), k2.as_ref()),
        (a.as_ref(), b.as_ref(), k3.as_ref()),
    ] {
        assert!(
            matches!(
                closed_loop_poles(a, b, k),
                Err(PlaceError::DimensionMismatch { .. })
            ),
            "A {}×{}, B {}×{}, K {}×{}",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            k.nrows(),
            k.ncols()
        );
    }
    let huge = Mat::from_fn(1, 2, |_, _| f64::MAX);
    let big_b = Mat::from_fn(2, 1, |_, _| 4.0);
    assert!(matches!(
        closed_loop_poles(a.as_ref(), big_b.as_ref(), huge.as_ref()),
        Err(PlaceError::Breakdown { .. })
    ));
}

/// Single-input placement with a repeated pole makes the closed loop defective: its
/// eigenvector condition is ∞ as documented (not the condition of a nearly singular
/// eigenvector matrix), finite for distinct poles. (`place` refuses a multiplicity
/// above rank B, so only the single-input entry point meets this.)
#[test]
fn a_repeated_single_input_pole_reports_an_infinite_condition() {
    let (a, b) = augmented_plant((5.0, -10.0, 8.0), 1, 0); // 3 states, one input
    for poles in [
        [c(-1., 0.), c(-1., 0.), c(-2., 0.)],
        [c(-1., 1.), c(-1., -1.), c(-1., 0.)],
        [c(-2., 0.), c(-2., 0.), c(-2., 0.)],
    ] {
        let pl = place_single_input(a.as_ref(), b.as_ref(), &poles).expect("placed");
        let repeated = poles.iter().filter(|z| **z == poles[0]).count() > 1;
        assert_eq!(
            pl.eigenvector_condition.is_infinite(),
            repeated,
            "{poles:?}: {}",
            pl.eigenvector_condition
        );
    }
}

/// Per-axis placement names each inconsistent shape: a non-square or empty axis A, an
/// axis b with the wrong rows or more than one column, no axes.
#[test]
fn per_axis_placement_refuses_each_inconsistent_shape() {
    let a = Mat::from_fn(2, 2, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let poles = [c(-1., 0.), c(-2., 0.)];
    assert!(place_per_axis(a.as_ref(), b.as_ref(), 1, &poles).is_ok());
    let wide = Mat::<f64>::zeros(2, 3);
    let empty = Mat::<f64>::zeros(0, 0);
    let tall = Mat::<f64>::zeros(3, 1);
    let two = Mat::<f64>::zeros(2, 2);
    let empty_b = Mat::<f64>::zeros(0, 1);
    for (a, b, axes) in [
        (wide.as_ref(), b.as_ref(), 1),
        (empty.as_ref(), empty_b.as_ref(), 1),
        (a.as_ref(), tall.as_ref(), 1),
        (a.as_ref(), two.as_ref(), 1),
        (a.as_ref(), b.as_ref(), 0),
    ] {
        assert!(
            matches!(
                place_per_axis(a, b, axes, &poles),
                Err(PlaceError::DimensionMismatch { .. })
            ),
            "A {}×{}, b {}×{}, {axes} axes",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols()
        );
    }
}

/// KNV's sweeps and the eigenvector condition it ends at, on seeded random multi-input
/// problems (n = 6–12, 2–4 inputs, 2–6 conjugate pairs), measured when this test was
/// written and pinned. The greedy start, the growth bookkeeping and the spared steps
/// decide which of many valid eigenvector bases the sweeps end at and how fast, not
/// whether the poles are placed (every other placement test checks that), so only the
/// path shows a change to them — and the path is what ships: the gain it ends at is
/// rendered into the generated controllers. A deliberate change to KNV changes these
/// figures: re-measure them and say why in the commit.
#[test]
fn knv_sweeps_and_conditions_are_pinned() {
    let pinned: [(usize, usize, usize, f64); 8] = [
        (12, 3, 8, 4.315611294028e3),
        (12, 4, 38, 7.873140941382e2),
        (8, 2, 13, 8.294049667540e3),
        (12, 2, 2, 1.076981664595e6),
        (11, 4, 79, 5.587604176302e1),
        (9, 3, 30, 9.133787115351e2),
        (8, 3, 2, 2.468675116013e1),
        (6, 2, 2, 1.981917488348e3),
    ];
    let mut rng = StdRng::seed_from_u64(0x5eed_0077);
    for (case, &(n_pinned, m_pinned, sweeps, condition)) in pinned.iter().enumerate() {
        let n = rng.random_range(5..=12usize);
        let m = rng.random_range(2..=4usize);
        assert_eq!(
            (n, m),
            (n_pinned, m_pinned),
            "case {case}: the generator changed"
        );
        let s = 1.7 / (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0) * s);
        let b = Mat::from_fn(n, m, |_, _| rng.random_range(-1.0..1.0));
        let poles = random_poles(&mut rng, n, 0, m, 0.1);
        let pl = place(a.as_ref(), b.as_ref(), &poles).unwrap();
        assert_eq!(pl.iterations, sweeps, "case {case} (n = {n}, m = {m})");
        assert!(
            (pl.eigenvector_condition / condition - 1.0).abs() < 1e-9,
            "case {case}: condition {:e} against {condition:e}",
            pl.eigenvector_condition
        );
    }
}
