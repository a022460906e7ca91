//! LAPACK routines (`dpotrf_`, `dpotrs_`, `dgesv_`, `dsyevr_`, `dgesdd_`,
//! `dgesvd_`): residual / reconstruction / orthogonality checks on seeded
//! random inputs, option variants, workspace queries and argument errors.

mod common;

use common::*;
use coreg_lapack::{dgesdd_, dgesv_, dgesvd_, dpotrf_, dpotrs_, dsyevr_};
use faer::{Mat, Side};

const SIZES: [usize; 7] = [1, 2, 3, 4, 7, 16, 33];

/// Stores the `uplo` triangle of `a` in a buffer with leading dimension
/// `ld`; the other triangle and the padding hold `pad`.
fn tri_buf(a: &Mat<f64>, ld: usize, upper: bool, pad: f64) -> Vec<f64> {
    let n = a.nrows();
    let mut v = vec![pad; ld * n.max(1)];
    for j in 0..n {
        for i in 0..n {
            if if upper { i <= j } else { i >= j } {
                v[i + j * ld] = a[(i, j)];
            }
        }
    }
    v
}

fn potrf(uplo: u8, n: usize, a: &mut [f64], lda: usize) -> i32 {
    let (ni, ldai, mut info) = (n as i32, lda as i32, 99);
    unsafe { dpotrf_(&ch(uplo), &ni, a.as_mut_ptr(), &ldai, &mut info) };
    info
}

#[test]
fn dpotrf_dpotrs_factor_and_solve() {
    let mut r = rng(10);
    for &n in &SIZES {
        for uplo in [b'L', b'U', b'l', b'u'] {
            let upper = uplo == b'U' || uplo == b'u';
            let a0 = rand_spd(&mut r, n);
            let lda = n + 3;
            let mut a = tri_buf(&a0, lda, upper, SENT);
            assert_eq!(potrf(uplo, n, &mut a, lda), 0);
            // the other strict triangle and the padding are not referenced
            for j in 0..n {
                for i in 0..lda {
                    let inside = i < n && if upper { i <= j } else { i >= j };
                    if !inside {
                        assert!(is_sent(a[i + j * lda]), "dpotrf touched ({i},{j})");
                    }
                }
            }
            // reconstruct: L L^T (lower) or U^T U (upper)
            let f = Mat::from_fn(n, n, |i, j| {
                let inside = if upper { i <= j } else { i >= j };
                if inside {
                    a[i + j * lda]
                } else {
                    0.0
                }
            });
            let rec = if upper {
                f.transpose() * &f
            } else {
                &f * f.transpose()
            };
            assert_small(
                dist(rec.as_ref(), a0.as_ref()),
                (n as f64) * fro(a0.as_ref()),
                4.0,
                "dpotrf reconstruction",
            );
            // diagonal of the factor is positive (LAPACK convention)
            assert!((0..n).all(|i| f[(i, i)] > 0.0));

            for nrhs in [1usize, 3] {
                let ldb = n + 2;
                let xs = Mat::from_fn(n, nrhs, |i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
                let rhs = &a0 * &xs;
                let mut b = buf_from(rhs.as_ref(), ldb, SENT);
                let (ni, nri, ldai, ldbi, mut info) =
                    (n as i32, nrhs as i32, lda as i32, ldb as i32, 99);
                unsafe {
                    dpotrs_(
                        &ch(uplo),
                        &ni,
                        &nri,
                        a.as_ptr(),
                        &ldai,
                        b.as_mut_ptr(),
                        &ldbi,
                        &mut info,
                    )
                };
                assert_eq!(info, 0);
                let x = mat(&b, n, nrhs, ldb);
                let res = &a0 * &x - &rhs;
                // backward-error style residual
                assert_small(
                    fro(res.as_ref()),
                    (n as f64) * fro(a0.as_ref()) * fro(x.as_ref()),
                    8.0,
                    "dpotrs residual",
                );
                for j in 0..nrhs {
                    for i in n..ldb {
                        assert!(is_sent(b[i + j * ldb]), "dpotrs wrote padding");
                    }
                }
            }
        }
    }
}

#[test]
fn dpotrf_reports_first_non_pd_minor() {
    // [[1, 2], [2, 1]]: leading minor of order 2 is -3
    let mut a = [1.0, 2.0, 2.0, 1.0];
    assert_eq!(potrf(b'L', 2, &mut a, 2), 2);
    let mut a = [1.0, 2.0, 2.0, 1.0];
    assert_eq!(potrf(b'U', 2, &mut a, 2), 2);
    // zero / negative first pivot
    let mut a = [0.0];
    assert_eq!(potrf(b'L', 1, &mut a, 1), 1);
    let mut a = [-1.0, 0.0, 0.0, 1.0];
    assert_eq!(potrf(b'U', 2, &mut a, 2), 1);
    // random SPD with the k-th pivot destroyed: minors < k stay PD
    let mut r = rng(11);
    for &n in &[4usize, 9, 20] {
        for k in [0, n / 2, n - 1] {
            for uplo in [b'L', b'U'] {
                let mut a0 = rand_spd(&mut r, n);
                a0[(k, k)] -= 1e3 * (n as f64) * (n as f64);
                let mut a = tri_buf(&a0, n, uplo == b'U', 0.0);
                assert_eq!(potrf(uplo, n, &mut a, n), k as i32 + 1, "n={n} k={k}");
            }
        }
    }
    // NaN pivot
    let mut a = [4.0, 1.0, 1.0, f64::NAN];
    assert_eq!(potrf(b'L', 2, &mut a, 2), 2);
}

#[test]
fn dpotrf_dpotrs_argument_errors() {
    let mut a = [1.0; 9];
    let (mut info, n2, n3) = (0, 2, 3);
    unsafe {
        dpotrf_(&ch(b'X'), &n2, a.as_mut_ptr(), &n2, &mut info);
        assert_eq!(info, -1);
        dpotrf_(&ch(b'L'), &-1, a.as_mut_ptr(), &n2, &mut info);
        assert_eq!(info, -2);
        dpotrf_(&ch(b'L'), &n3, a.as_mut_ptr(), &n2, &mut info);
        assert_eq!(info, -4);
        dpotrf_(&ch(b'L'), &0, a.as_mut_ptr(), &1, &mut info);
        assert_eq!(info, 0);
        let mut b = [1.0; 9];
        dpotrs_(
            &ch(b'Z'),
            &n2,
            &1,
            a.as_ptr(),
            &n2,
            b.as_mut_ptr(),
            &n2,
            &mut info,
        );
        assert_eq!(info, -1);
        dpotrs_(
            &ch(b'L'),
            &-2,
            &1,
            a.as_ptr(),
            &n2,
            b.as_mut_ptr(),
            &n2,
            &mut info,
        );
        assert_eq!(info, -2);
        dpotrs_(
            &ch(b'L'),
            &n2,
            &-1,
            a.as_ptr(),
            &n2,
            b.as_mut_ptr(),
            &n2,
            &mut info,
        );
        assert_eq!(info, -3);
        dpotrs_(
            &ch(b'L'),
            &n3,
            &1,
            a.as_ptr(),
            &n2,
            b.as_mut_ptr(),
            &n3,
            &mut info,
        );
        assert_eq!(info, -5);
        dpotrs_(
            &ch(b'L'),
            &n3,
            &1,
            a.as_ptr(),
            &n3,
            b.as_mut_ptr(),
            &n2,
            &mut info,
        );
        assert_eq!(info, -7);
    }
    assert!(a.iter().all(|&x| x == 1.0));
}

#[test]
fn dgesv_solves_and_pivots() {
    let mut r = rng(12);
    for &n in &SIZES {
        let lda = n + 1;
        let a0 = mat(&rand_buf(&mut r, n, n, n, 0.0), n, n, n);
        let mut a = buf_from(a0.as_ref(), lda, SENT);
        let nrhs = 2;
        let rhs = mat(&rand_buf(&mut r, n, nrhs, n, 0.0), n, nrhs, n);
        let ldb = n + 2;
        let mut b = buf_from(rhs.as_ref(), ldb, SENT);
        let mut ipiv = vec![0i32; n];
        let (ni, nri, ldai, ldbi, mut info) = (n as i32, nrhs as i32, lda as i32, ldb as i32, 99);
        unsafe {
            dgesv_(
                &ni,
                &nri,
                a.as_mut_ptr(),
                &ldai,
                ipiv.as_mut_ptr(),
                b.as_mut_ptr(),
                &ldbi,
                &mut info,
            )
        };
        assert_eq!(info, 0);
        let x = mat(&b, n, nrhs, ldb);
        let res = &a0 * &x - &rhs;
        assert_small(
            fro(res.as_ref()),
            (n as f64) * fro(a0.as_ref()) * fro(x.as_ref()),
            16.0,
            "dgesv residual",
        );
        // P A = L U with LAPACK-style interchanges
        let lu = mat(&a, n, n, lda);
        let l = Mat::from_fn(n, n, |i, j| {
            if i == j {
                1.0
            } else if i > j {
                lu[(i, j)]
            } else {
                0.0
            }
        });
        let u = Mat::from_fn(n, n, |i, j| if i <= j { lu[(i, j)] } else { 0.0 });
        let mut pa = a0.clone();
        for (i, &p) in ipiv.iter().enumerate() {
            let p = p as usize - 1;
            assert!(p >= i && p < n, "ipiv out of range");
            for c in 0..n {
                let t = pa[(i, c)];
                pa[(i, c)] = pa[(p, c)];
                pa[(p, c)] = t;
            }
        }
        assert_small(
            dist((&l * &u).as_ref(), pa.as_ref()),
            (n as f64) * fro(a0.as_ref()),
            16.0,
            "dgesv P A = L U",
        );
        // partial pivoting: |L| <= 1
        assert!((0..n).all(|i| (0..i).all(|j| l[(i, j)].abs() <= 1.0)));
    }
    // exactly singular
    let mut a = [1.0, 2.0, 2.0, 4.0];
    let mut b = [1.0, 1.0];
    let mut ipiv = [0i32; 2];
    let mut info = 0;
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &2,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    assert_eq!(info, 2);
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &1,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    assert_eq!(info, -4);
}

/// Calls `dsyevr_` with LAPACK's two-pass workspace protocol, like
/// Clarabel. Returns `(info, m, w, z)`.
#[allow(clippy::too_many_arguments)]
fn syevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut [f64],
    n: usize,
    lda: usize,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
    ldz: usize,
) -> (i32, usize, Vec<f64>, Vec<f64>) {
    let (ni, ldai, ldzi) = (n as i32, lda as i32, ldz as i32);
    let mut m = -7;
    let mut w = vec![f64::NAN; n.max(1)];
    let mut z = vec![SENT; ldz * n.max(1)];
    let mut isuppz = vec![0i32; 2 * n.max(1)];
    let mut work = vec![0.0; 1];
    let mut iwork = vec![0i32; 1];
    let mut info = 99;
    unsafe {
        dsyevr_(
            &ch(jobz),
            &ch(range),
            &ch(uplo),
            &ni,
            a.as_mut_ptr(),
            &ldai,
            &vl,
            &vu,
            &il,
            &iu,
            &-1.0,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &ldzi,
            isuppz.as_mut_ptr(),
            work.as_mut_ptr(),
            &-1,
            iwork.as_mut_ptr(),
            &-1,
            &mut info,
        );
    }
    if info != 0 {
        return (info, 0, w, z);
    }
    assert_eq!(m, -7, "query must not compute");
    assert!(w.iter().all(|x| x.is_nan()), "query must not compute");
    let lwork = work[0] as i32;
    let liwork = iwork[0];
    assert!(lwork >= (26 * n as i32).max(1) && liwork >= (10 * n as i32).max(1));
    work.resize(lwork as usize, 0.0);
    iwork.resize(liwork as usize, 0);
    unsafe {
        dsyevr_(
            &ch(jobz),
            &ch(range),
            &ch(uplo),
            &ni,
            a.as_mut_ptr(),
            &ldai,
            &vl,
            &vu,
            &il,
            &iu,
            &-1.0,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &ldzi,
            isuppz.as_mut_ptr(),
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &liwork,
            &mut info,
        );
    }
    if jobz == b'V' && info == 0 {
        for c in 0..m as usize {
            let (lo, hi) = (isuppz[2 * c], isuppz[2 * c + 1]);
            assert!(1 <= lo && lo <= hi && hi as usize <= n, "isuppz");
        }
    }
    (info, m as usize, w, z)
}

fn check_eigenpairs(a0: &Mat<f64>, w: &[f64], z: &Mat<f64>, what: &str) {
    let n = a0.nrows();
    let k = w.len();
    assert!(w.windows(2).all(|p| p[0] <= p[1]), "{what}: not ascending");
    let lam = Mat::from_fn(k, k, |i, j| if i == j { w[i] } else { 0.0 });
    let res = a0 * z - z * &lam;
    assert_small(
        fro(res.as_ref()),
        (n as f64) * fro(a0.as_ref()),
        8.0,
        &format!("{what}: A Z - Z Λ"),
    );
    assert_small(
        orth_err(z.as_ref()),
        n as f64,
        8.0,
        &format!("{what}: Z^T Z - I"),
    );
}

#[test]
fn dsyevr_all_eigenpairs() {
    let mut r = rng(13);
    for &n in &SIZES {
        let mut mats = vec![rand_sym(&mut r, n), Mat::<f64>::identity(n, n)];
        if n >= 4 {
            // repeated eigenvalues: Clarabel's own test matrix ⊕ 2·I
            let mut c = Mat::<f64>::identity(n, n) * 2.0;
            let t = [
                [3., 2., 4., 0.],
                [2., 0., 2., 0.],
                [4., 2., 3., 0.],
                [0., 0., 0., 9.],
            ];
            for i in 0..4 {
                for j in 0..4 {
                    c[(i, j)] = t[i][j];
                }
            }
            mats.push(c);
        }
        for a0 in &mats {
            let reference = a0.self_adjoint_eigenvalues(Side::Lower).unwrap();
            for uplo in [b'U', b'L'] {
                for jobz in [b'V', b'N'] {
                    let lda = n + 2;
                    let mut a = tri_buf(a0, lda, uplo == b'U', SENT);
                    let ldz = if jobz == b'V' { n + 1 } else { 1 };
                    let (info, m, w, z) =
                        syevr(jobz, b'A', uplo, &mut a, n, lda, 0.0, 0.0, 0, 0, ldz);
                    assert_eq!(info, 0);
                    assert_eq!(m, n);
                    let w = &w[..m];
                    for (x, y) in w.iter().zip(&reference) {
                        assert_small(
                            (x - y).abs(),
                            (n as f64) * fro(a0.as_ref()),
                            8.0,
                            "dsyevr eigenvalues vs faer",
                        );
                    }
                    if jobz == b'V' {
                        let zm = mat(&z, n, m, ldz);
                        check_eigenpairs(a0, w, &zm, "dsyevr A");
                        // padding rows of Z untouched
                        assert!((0..m).all(|c| (n..ldz).all(|i| is_sent(z[i + c * ldz]))));
                    } else {
                        assert!(z.iter().all(|&x| is_sent(x)), "jobz=N must not touch Z");
                    }
                }
            }
        }
    }
    // Clarabel's unit test: eigenvalues of its 4×4 example
    let t = [
        3., 2., 4., 0., 2., 0., 2., 0., 4., 2., 3., 0., 0., 0., 0., 9.,
    ];
    let mut a = t.to_vec();
    let (info, m, w, _) = syevr(b'N', b'A', b'U', &mut a, 4, 4, 0.0, 0.0, 0, 0, 4);
    assert_eq!((info, m), (0, 4));
    for (x, y) in w.iter().zip([-1.0, -1.0, 8.0, 9.0]) {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn dsyevr_value_and_index_ranges() {
    let mut r = rng(14);
    for &n in &[3usize, 8, 21] {
        let a0 = rand_sym(&mut r, n);
        let ev = a0.self_adjoint_eigenvalues(Side::Lower).unwrap();
        for uplo in [b'U', b'L'] {
            // index range il..iu (1-based)
            for (il, iu) in [(1, n), (2, n - 1), (n, n), (1, 1)] {
                let mut a = tri_buf(&a0, n, uplo == b'U', SENT);
                let (info, m, w, z) = syevr(
                    b'V', b'I', uplo, &mut a, n, n, 0.0, 0.0, il as i32, iu as i32, n,
                );
                assert_eq!(info, 0);
                assert_eq!(m, iu - il + 1);
                for (x, y) in w[..m].iter().zip(&ev[il - 1..iu]) {
                    assert_small(
                        (x - y).abs(),
                        (n as f64) * fro(a0.as_ref()),
                        8.0,
                        "dsyevr range I",
                    );
                }
                check_eigenpairs(&a0, &w[..m], &mat(&z, n, m, n), "dsyevr range I");
            }
            // value range (vl, vu] between eigenvalues
            let mid = |i: usize| 0.5 * (ev[i] + ev[i + 1]);
            for (vl, vu, expect) in [
                (ev[0] - 1.0, ev[n - 1] + 1.0, n),
                (mid(0), mid(n - 2), n - 2),
                (mid(1), 0.5 * (mid(1) + ev[2]), 0),
            ] {
                let mut a = tri_buf(&a0, n, uplo == b'U', SENT);
                let (info, m, w, z) = syevr(b'V', b'V', uplo, &mut a, n, n, vl, vu, 0, 0, n);
                assert_eq!(info, 0);
                assert_eq!(m, expect);
                assert!(w[..m].iter().all(|&x| x > vl && x <= vu));
                if m > 0 {
                    check_eigenpairs(&a0, &w[..m], &mat(&z, n, m, n), "dsyevr range V");
                }
                let mut a = tri_buf(&a0, n, uplo == b'U', SENT);
                let (info, m2, _, _) = syevr(b'N', b'V', uplo, &mut a, n, n, vl, vu, 0, 0, 1);
                assert_eq!((info, m2), (0, m));
            }
        }
    }
}

#[test]
fn dsyevr_argument_errors_and_queries() {
    let n = 3;
    let mut a = vec![1.0; 9];
    let call = |jobz: u8,
                range: u8,
                uplo: u8,
                n: i32,
                lda: i32,
                vl: f64,
                vu: f64,
                il: i32,
                iu: i32,
                ldz: i32,
                lwork: i32,
                liwork: i32| {
        let mut a = vec![1.0; 16];
        let (mut m, mut info) = (0, 99);
        let mut w = [0.0; 4];
        let mut z = [0.0; 16];
        let mut isuppz = [0; 8];
        let mut work = vec![0.0; 200];
        let mut iwork = vec![0; 200];
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &ch(uplo),
                &n,
                a.as_mut_ptr(),
                &lda,
                &vl,
                &vu,
                &il,
                &iu,
                &0.0,
                &mut m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            );
        }
        (info, work[0], iwork[0])
    };
    let ok = (b'V', b'A', b'U', 3, 3, 0.0, 1.0, 1, 3, 3, 78, 30);
    macro_rules! with {
        ($($f:tt = $v:expr),*) => {{ #[allow(unused_mut)] let mut c = ok; $(c.$f = $v;)* call(c.0, c.1, c.2, c.3, c.4, c.5, c.6, c.7, c.8, c.9, c.10, c.11).0 }};
    }
    assert_eq!(with!(), 0);
    assert_eq!(with!(0 = b'Q'), -1);
    assert_eq!(with!(1 = b'Q'), -2);
    assert_eq!(with!(2 = b'Q'), -3);
    assert_eq!(with!(3 = -1), -4);
    assert_eq!(with!(4 = 2), -6);
    assert_eq!(with!(1 = b'V', 5 = 1.0, 6 = 1.0), -8);
    assert_eq!(with!(1 = b'I', 7 = 0), -9);
    assert_eq!(with!(1 = b'I', 7 = 2, 8 = 1), -10);
    assert_eq!(with!(1 = b'I', 8 = 4), -10);
    assert_eq!(with!(9 = 2), -15);
    assert_eq!(with!(0 = b'N', 9 = 1), 0); // ldz >= 1 suffices without vectors
    assert_eq!(with!(10 = 77), -18);
    assert_eq!(with!(11 = 29), -20);
    // workspace queries: either -1 is a query, sizes are LAPACK's minimums
    let (info, lw, liw) = call(b'V', b'A', b'U', 3, 3, 0.0, 0.0, 0, 0, 3, -1, 30);
    assert_eq!((info, lw, liw), (0, 78.0, 30));
    let (info, lw, liw) = call(b'N', b'A', b'L', 5, 5, 0.0, 0.0, 0, 0, 1, 1, -1);
    assert_eq!((info, lw, liw), (0, 130.0, 50));
    let (info, lw, liw) = call(b'N', b'A', b'L', 0, 1, 0.0, 0.0, 0, 0, 1, -1, -1);
    assert_eq!((info, lw, liw), (0, 1.0, 1));
    // n = 0 is a quick return
    let (info, _, _) = call(b'V', b'A', b'U', 0, 1, 0.0, 0.0, 0, 0, 1, 1, 1);
    assert_eq!(info, 0);
    // non-finite input reports failure instead of garbage
    a[4] = f64::NAN;
    let (info, _, _, _) = syevr(b'N', b'A', b'U', &mut a, n, n, 0.0, 0.0, 0, 0, 1);
    assert!(info > 0);
}

/// Checks an SVD: `A = U Σ V^T`, orthonormal factors, descending
/// nonnegative `σ` matching faer's singular values.
fn check_svd(a0: &Mat<f64>, s: &[f64], u: Option<&Mat<f64>>, vt: Option<&Mat<f64>>, what: &str) {
    let (m, n) = a0.shape();
    let mn = m.min(n);
    assert_eq!(s.len(), mn);
    assert!(s.iter().all(|&x| x >= 0.0), "{what}: negative σ");
    assert!(
        s.windows(2).all(|p| p[0] >= p[1]),
        "{what}: σ not descending"
    );
    let reference = a0.singular_values().unwrap();
    let scale = (m.max(n) as f64) * fro(a0.as_ref());
    for (x, y) in s.iter().zip(&reference) {
        assert_small((x - y).abs(), scale, 8.0, &format!("{what}: σ vs faer"));
    }
    if let Some(u) = u {
        assert_small(
            orth_err(u.as_ref()),
            m as f64,
            8.0,
            &format!("{what}: U^T U - I"),
        );
    }
    if let Some(vt) = vt {
        assert_small(
            orth_err(vt.transpose()),
            n as f64,
            8.0,
            &format!("{what}: V^T V - I"),
        );
    }
    if let (Some(u), Some(vt)) = (u, vt) {
        let sig = Mat::from_fn(mn, mn, |i, j| if i == j { s[i] } else { 0.0 });
        let rec = u.get(.., ..mn) * &sig * vt.get(..mn, ..);
        assert_small(
            dist(rec.as_ref(), a0.as_ref()),
            scale,
            8.0,
            &format!("{what}: U Σ V^T - A"),
        );
    }
}

const SVD_SHAPES: [(usize, usize); 9] = [
    (1, 1),
    (4, 4),
    (5, 3),
    (3, 5),
    (9, 9),
    (17, 6),
    (6, 17),
    (1, 7),
    (40, 40),
];

#[test]
fn dgesdd_all_jobz() {
    let mut r = rng(15);
    for &(m, n) in &SVD_SHAPES {
        let mn = m.min(n);
        let a0 = mat(&rand_buf(&mut r, m, n, m, 0.0), m, n, m);
        for jobz in [b'S', b'A', b'O', b'N', b's'] {
            let lda = m + 2;
            let mut a = buf_from(a0.as_ref(), lda, SENT);
            let up = jobz.to_ascii_uppercase();
            let (ucols, vtrows) = match up {
                b'A' => (m, n),
                b'S' => (mn, mn),
                b'O' if m >= n => (0, n),
                b'O' => (m, 0),
                _ => (0, 0),
            };
            let ldu = m + 1;
            let ldvt = vtrows.max(1) + 1;
            let mut s = vec![f64::NAN; mn];
            let mut u = vec![SENT; ldu * ucols.max(1)];
            let mut vt = vec![SENT; ldvt * n];
            let mut iwork = vec![0i32; 8 * mn];
            let mut work = vec![0.0; 1];
            let (mi, ni, ldai, ldui, ldvti) =
                (m as i32, n as i32, lda as i32, ldu as i32, ldvt as i32);
            let mut info = 99;
            // pass 1: workspace query (Clarabel's protocol)
            unsafe {
                dgesdd_(
                    &ch(jobz),
                    &mi,
                    &ni,
                    a.as_mut_ptr(),
                    &ldai,
                    s.as_mut_ptr(),
                    u.as_mut_ptr(),
                    &ldui,
                    vt.as_mut_ptr(),
                    &ldvti,
                    work.as_mut_ptr(),
                    &-1,
                    iwork.as_mut_ptr(),
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            assert!(s.iter().all(|x| x.is_nan()));
            let lwork = work[0] as i32;
            assert!(lwork >= 1);
            work.resize(lwork as usize, 0.0);
            unsafe {
                dgesdd_(
                    &ch(jobz),
                    &mi,
                    &ni,
                    a.as_mut_ptr(),
                    &ldai,
                    s.as_mut_ptr(),
                    u.as_mut_ptr(),
                    &ldui,
                    vt.as_mut_ptr(),
                    &ldvti,
                    work.as_mut_ptr(),
                    &lwork,
                    iwork.as_mut_ptr(),
                    &mut info,
                );
            }
            assert_eq!(info, 0);
            let what = format!("dgesdd {} {m}×{n}", jobz as char);
            let (um, vtm) = match up {
                b'A' | b'S' => (
                    Some(mat(&u, m, ucols, ldu)),
                    Some(mat(&vt, vtrows, n, ldvt)),
                ),
                b'O' if m >= n => (Some(mat(&a, m, n, lda)), Some(mat(&vt, n, n, ldvt))),
                b'O' => (Some(mat(&u, m, m, ldu)), Some(mat(&a, m, n, lda))),
                _ => (None, None),
            };
            if up != b'O' {
                assert!(
                    dist(mat(&a, m, n, lda).as_ref(), a0.as_ref()) == 0.0,
                    "{what}: A modified"
                );
            }
            check_svd(&a0, &s, um.as_ref(), vtm.as_ref(), &what);
            // padding of A stays untouched
            assert!((0..n).all(|j| (m..lda).all(|i| is_sent(a[i + j * lda]))));
        }
    }
}

#[test]
fn dgesvd_all_job_combinations() {
    let mut r = rng(16);
    let jobs = [b'A', b'S', b'O', b'N'];
    for &(m, n) in &SVD_SHAPES {
        let mn = m.min(n);
        let a0 = mat(&rand_buf(&mut r, m, n, m, 0.0), m, n, m);
        for &ju in &jobs {
            for &jv in &jobs {
                if ju == b'O' && jv == b'O' {
                    continue;
                }
                let lda = m + 1;
                let mut a = buf_from(a0.as_ref(), lda, SENT);
                let ucols = if ju == b'A' { m } else { mn };
                let vtrows = if jv == b'A' { n } else { mn };
                let (ldu, ldvt) = (m + 2, vtrows + 3);
                let mut s = vec![f64::NAN; mn];
                let mut u = vec![f64::NAN; ldu * ucols];
                let mut vt = vec![f64::NAN; ldvt * n];
                let mut work = vec![0.0; 1];
                let (mi, ni, ldai, ldui, ldvti) =
                    (m as i32, n as i32, lda as i32, ldu as i32, ldvt as i32);
                let mut info = 99;
                unsafe {
                    dgesvd_(
                        &ch(ju),
                        &ch(jv),
                        &mi,
                        &ni,
                        a.as_mut_ptr(),
                        &ldai,
                        s.as_mut_ptr(),
                        u.as_mut_ptr(),
                        &ldui,
                        vt.as_mut_ptr(),
                        &ldvti,
                        work.as_mut_ptr(),
                        &-1,
                        &mut info,
                    );
                }
                assert_eq!(info, 0);
                let lwork = work[0] as i32;
                assert!(lwork >= (3 * mn + m.max(n)).max(5 * mn) as i32);
                work.resize(lwork as usize, 0.0);
                unsafe {
                    dgesvd_(
                        &ch(ju),
                        &ch(jv),
                        &mi,
                        &ni,
                        a.as_mut_ptr(),
                        &ldai,
                        s.as_mut_ptr(),
                        u.as_mut_ptr(),
                        &ldui,
                        vt.as_mut_ptr(),
                        &ldvti,
                        work.as_mut_ptr(),
                        &lwork,
                        &mut info,
                    );
                }
                assert_eq!(info, 0);
                let um = match ju {
                    b'A' | b'S' => Some(mat(&u, m, ucols, ldu)),
                    b'O' => Some(mat(&a, m, mn, lda)),
                    _ => None,
                };
                let vtm = match jv {
                    b'A' | b'S' => Some(mat(&vt, vtrows, n, ldvt)),
                    b'O' => Some(mat(&a, mn, n, lda)),
                    _ => None,
                };
                if ju != b'O' && jv != b'O' {
                    assert!(
                        dist(mat(&a, m, n, lda).as_ref(), a0.as_ref()) == 0.0,
                        "A modified"
                    );
                }
                check_svd(
                    &a0,
                    &s,
                    um.as_ref(),
                    vtm.as_ref(),
                    &format!("dgesvd {} {} {m}×{n}", ju as char, jv as char),
                );
            }
        }
    }
}

#[test]
fn svd_rank_deficient_and_clarabel_pinv_solve() {
    // Clarabel's PSD completion uses the SVD as a pseudo-inverse for rank
    // deficient symmetric blocks: check σ of a rank-2 4×4 matrix.
    let mut r = rng(17);
    let b = mat(&rand_buf(&mut r, 4, 2, 4, 0.0), 4, 2, 4);
    let a0 = &b * b.transpose();
    let mut a = buf_from(a0.as_ref(), 4, 0.0);
    let (mut s, mut u, mut vt) = (vec![0.0; 4], vec![0.0; 16], vec![0.0; 16]);
    let mut work = vec![0.0; 200];
    let mut iwork = vec![0; 32];
    let mut info = 0;
    unsafe {
        dgesdd_(
            &ch(b'S'),
            &4,
            &4,
            a.as_mut_ptr(),
            &4,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &4,
            vt.as_mut_ptr(),
            &4,
            work.as_mut_ptr(),
            &200,
            iwork.as_mut_ptr(),
            &mut info,
        );
    }
    assert_eq!(info, 0);
    assert!(s[2].abs() < 1e-14 * s[0] && s[3].abs() < 1e-14 * s[0]);
    check_svd(
        &a0,
        &s,
        Some(&mat(&u, 4, 4, 4)),
        Some(&mat(&vt, 4, 4, 4)),
        "rank-2 dgesdd",
    );
}

#[test]
fn svd_argument_errors() {
    let call_dd = |jobz: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32| {
        let mut a = vec![1.0; 64];
        let (mut s, mut u, mut vt) = (vec![0.0; 8], vec![0.0; 64], vec![0.0; 64]);
        let mut work = vec![0.0; 400];
        let mut iwork = vec![0; 64];
        let mut info = 99;
        unsafe {
            dgesdd_(
                &ch(jobz),
                &m,
                &n,
                a.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldu,
                vt.as_mut_ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &mut info,
            );
        }
        (info, work[0])
    };
    assert_eq!(call_dd(b'S', 4, 3, 4, 4, 3, 100).0, 0);
    assert_eq!(call_dd(b'X', 4, 3, 4, 4, 3, 100).0, -1);
    assert_eq!(call_dd(b'S', -1, 3, 4, 4, 3, 100).0, -2);
    assert_eq!(call_dd(b'S', 4, -1, 4, 4, 3, 100).0, -3);
    assert_eq!(call_dd(b'S', 4, 3, 3, 4, 3, 100).0, -5);
    assert_eq!(call_dd(b'S', 4, 3, 4, 3, 3, 100).0, -8);
    assert_eq!(call_dd(b'O', 3, 4, 3, 2, 3, 100).0, -8);
    assert_eq!(call_dd(b'O', 4, 3, 4, 1, 3, 100).0, 0); // U not referenced
    assert_eq!(call_dd(b'A', 4, 3, 4, 4, 2, 100).0, -10);
    assert_eq!(call_dd(b'S', 3, 4, 3, 3, 2, 100).0, -10);
    assert_eq!(call_dd(b'N', 4, 3, 4, 1, 1, 100).0, 0);
    assert_eq!(call_dd(b'S', 4, 3, 4, 4, 3, 0).0, -12);
    // queries (LAPACK's documented sizes)
    let (mn, mx) = (3.0, 4.0);
    assert_eq!(
        call_dd(b'S', 4, 3, 4, 4, 3, -1),
        (0, 4.0 * mn * mn + 7.0 * mn)
    );
    assert_eq!(
        call_dd(b'A', 3, 4, 3, 3, 4, -1),
        (0, 4.0 * mn * mn + 6.0 * mn + mx)
    );
    assert_eq!(
        call_dd(b'N', 4, 3, 4, 1, 1, -1),
        (0, 3.0 * mn + f64::max(mx, 7.0 * mn))
    );
    assert_eq!(call_dd(b'S', 0, 3, 1, 1, 1, -1), (0, 1.0));
    assert_eq!(call_dd(b'S', 0, 3, 1, 1, 1, 1).0, 0); // quick return

    let call_vd = |ju: u8, jv: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32| {
        let mut a = vec![1.0; 64];
        let (mut s, mut u, mut vt) = (vec![0.0; 8], vec![0.0; 64], vec![0.0; 64]);
        let mut work = vec![0.0; 400];
        let mut info = 99;
        unsafe {
            dgesvd_(
                &ch(ju),
                &ch(jv),
                &m,
                &n,
                a.as_mut_ptr(),
                &lda,
                s.as_mut_ptr(),
                u.as_mut_ptr(),
                &ldu,
                vt.as_mut_ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                &mut info,
            );
        }
        (info, work[0])
    };
    assert_eq!(call_vd(b'S', b'S', 4, 3, 4, 4, 3, 100).0, 0);
    assert_eq!(call_vd(b'X', b'S', 4, 3, 4, 4, 3, 100).0, -1);
    assert_eq!(call_vd(b'S', b'X', 4, 3, 4, 4, 3, 100).0, -2);
    assert_eq!(call_vd(b'O', b'O', 4, 3, 4, 4, 3, 100).0, -2);
    assert_eq!(call_vd(b'S', b'S', -1, 3, 4, 4, 3, 100).0, -3);
    assert_eq!(call_vd(b'S', b'S', 4, -1, 4, 4, 3, 100).0, -4);
    assert_eq!(call_vd(b'S', b'S', 4, 3, 3, 4, 3, 100).0, -6);
    assert_eq!(call_vd(b'A', b'S', 4, 3, 4, 3, 3, 100).0, -9);
    assert_eq!(call_vd(b'S', b'A', 3, 4, 3, 3, 3, 100).0, -11);
    assert_eq!(call_vd(b'S', b'S', 3, 4, 3, 3, 2, 100).0, -11);
    assert_eq!(call_vd(b'S', b'S', 4, 3, 4, 4, 3, 0).0, -13);
    assert_eq!(call_vd(b'S', b'S', 4, 3, 4, 4, 3, -1), (0, 15.0)); // max(3·3 + 4, 5·3)
    assert_eq!(call_vd(b'N', b'N', 9, 2, 9, 1, 1, -1), (0, 15.0)); // max(3·2 + 9, 5·2)
}
