//! BLAS routines (`dgemm_`, `dsyrk_`, `dsyr2k_`, `dgemv_`, `dsymv_`)
//! against direct faer computations on seeded random data.

mod common;

use common::*;
use coreg_lapack::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_};
use faer::Mat;

/// `(m, n, k)` shapes, including degenerate ones.
const SHAPES: [(usize, usize, usize); 9] = [
    (1, 1, 1),
    (3, 4, 5),
    (7, 2, 9),
    (5, 5, 1),
    (16, 16, 16),
    (33, 17, 8),
    (4, 6, 0),
    (0, 3, 2),
    (3, 0, 2),
];
const ALPHAS: [f64; 3] = [1.0, -0.7, 0.0];
const BETAS: [f64; 4] = [0.0, 1.0, 0.5, -2.0];

fn op(a: &Mat<f64>, t: bool) -> Mat<f64> {
    if t {
        a.transpose().to_owned()
    } else {
        a.clone()
    }
}

#[test]
fn dgemm_matches_faer() {
    let mut r = rng(1);
    for &(m, n, k) in &SHAPES {
        for (ta, tb) in [
            (b'N', b'N'),
            (b'N', b'T'),
            (b'T', b'N'),
            (b'T', b'T'),
            (b'c', b'n'),
        ] {
            let (tra, trb) = (ta != b'N' && ta != b'n', tb != b'N' && tb != b'n');
            for &alpha in &ALPHAS {
                for &beta in &BETAS {
                    for pad in [0usize, 3] {
                        let (ar, ac) = if tra { (k, m) } else { (m, k) };
                        let (br, bc) = if trb { (n, k) } else { (k, n) };
                        let (lda, ldb, ldc) = (ar.max(1) + pad, br.max(1) + pad, m.max(1) + pad);
                        let mut a = rand_buf(&mut r, ar, ac, lda, f64::NAN);
                        let mut b = rand_buf(&mut r, br, bc, ldb, f64::NAN);
                        if alpha == 0.0 {
                            // A and B must not be referenced at all
                            a.iter_mut().for_each(|x| *x = f64::NAN);
                            b.iter_mut().for_each(|x| *x = f64::NAN);
                        }
                        let mut c = rand_buf(&mut r, m, n, ldc, SENT);
                        if beta == 0.0 {
                            // C is output only: garbage must be ignored
                            for j in 0..n {
                                for i in 0..m {
                                    c[i + j * ldc] = if (i + j) % 2 == 0 {
                                        f64::NAN
                                    } else {
                                        f64::INFINITY
                                    };
                                }
                            }
                        }
                        let am = op(&mat(&a, ar, ac, lda), tra);
                        let bm = op(&mat(&b, br, bc, ldb), trb);
                        let c0 = mat(&c, m, n, ldc);
                        let expect = if beta == 0.0 {
                            if alpha == 0.0 || k == 0 {
                                Mat::zeros(m, n)
                            } else {
                                alpha * (&am * &bm)
                            }
                        } else if alpha == 0.0 || k == 0 {
                            beta * &c0
                        } else {
                            alpha * (&am * &bm) + beta * &c0
                        };
                        let (mi, ni, ki) = (m as i32, n as i32, k as i32);
                        let (ldai, ldbi, ldci) = (lda as i32, ldb as i32, ldc as i32);
                        unsafe {
                            dgemm_(
                                &ch(ta),
                                &ch(tb),
                                &mi,
                                &ni,
                                &ki,
                                &alpha,
                                a.as_ptr(),
                                &ldai,
                                b.as_ptr(),
                                &ldbi,
                                &beta,
                                c.as_mut_ptr(),
                                &ldci,
                            );
                        }
                        let got = mat(&c, m, n, ldc);
                        let scale = (k as f64)
                            * (fro(am.as_ref()) * fro(bm.as_ref()) + fro(expect.as_ref()));
                        assert!(
                            got.norm_max().is_finite() || m * n == 0,
                            "non-finite output"
                        );
                        assert_small(
                            dist(got.as_ref(), expect.as_ref()),
                            scale,
                            8.0,
                            &format!(
                                "dgemm {} {} m={m} n={n} k={k} a={alpha} b={beta}",
                                ta as char, tb as char
                            ),
                        );
                        // padding rows of C untouched
                        for j in 0..n {
                            for i in m..ldc {
                                assert!(is_sent(c[i + j * ldc]), "dgemm wrote padding");
                            }
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn dgemm_clarabel_example() {
    // Clarabel's own gemm unit test (src/algebra/dense/blas/gemm.rs)
    let a = [1.0, 4.0, 2.0, 5.0, 3.0, 6.0]; // 2 × 3
    let b = [
        1.0, 5.0, 9.0, 2.0, 6.0, 10.0, 3.0, 7.0, 11.0, 4.0, 8.0, 12.0,
    ]; // 3 × 4
    let mut c = [2.0, 7.0, 6.0, 2.0, 0.0, 7.0, 4.0, 2.0];
    let (m, n, k) = (2, 4, 3);
    unsafe {
        dgemm_(
            &ch(b'N'),
            &ch(b'N'),
            &m,
            &n,
            &k,
            &1.0,
            a.as_ptr(),
            &m,
            b.as_ptr(),
            &k,
            &1.0,
            c.as_mut_ptr(),
            &m,
        );
    }
    assert_eq!(c, [40.0, 90.0, 50.0, 100.0, 50.0, 120.0, 60.0, 130.0]);
    // C (4 × 2) = B^T A^T
    let mut c = [f64::NAN; 8];
    unsafe {
        dgemm_(
            &ch(b'T'),
            &ch(b'T'),
            &n,
            &m,
            &k,
            &1.0,
            b.as_ptr(),
            &k,
            a.as_ptr(),
            &m,
            &0.0,
            c.as_mut_ptr(),
            &n,
        );
    }
    assert_eq!(c, [38.0, 44.0, 50.0, 56.0, 83.0, 98.0, 113.0, 128.0]);
}

#[test]
fn dgemm_illegal_arguments_leave_c_untouched() {
    let a = [1.0; 16];
    let b = [1.0; 16];
    // (transa, transb, m, n, k, lda, ldb, ldc)
    type Case = (u8, u8, i32, i32, i32, i32, i32, i32);
    let cases: [(Case, i32); 8] = [
        ((b'X', b'N', 2, 2, 2, 2, 2, 2), 1),
        ((b'N', b'Q', 2, 2, 2, 2, 2, 2), 2),
        ((b'N', b'N', -1, 2, 2, 2, 2, 2), 3),
        ((b'N', b'N', 2, -1, 2, 2, 2, 2), 4),
        ((b'N', b'N', 2, 2, -1, 2, 2, 2), 5),
        ((b'N', b'N', 3, 2, 2, 2, 3, 3), 8),  // lda < m
        ((b'T', b'T', 2, 3, 2, 2, 2, 2), 10), // ldb < n
        ((b'N', b'N', 3, 2, 2, 3, 2, 2), 13), // ldc < m
    ];
    for ((ta, tb, m, n, k, lda, ldb, ldc), illegal) in cases {
        let mut c = [7.0; 16];
        unsafe {
            dgemm_(
                &ch(ta),
                &ch(tb),
                &m,
                &n,
                &k,
                &1.0,
                a.as_ptr(),
                &lda,
                b.as_ptr(),
                &ldb,
                &0.0,
                c.as_mut_ptr(),
                &ldc,
            );
        }
        assert!(c.iter().all(|&x| x == 7.0));
        // Reported (not printed), naming the first illegal argument.
        assert_eq!(
            coreg_lapack::last_illegal_argument(),
            Some(("DGEMM ", illegal))
        );
    }
}

/// Reference for `dsyrk_`/`dsyr2k_`: the full symmetric result.
fn check_triangle(
    c: &[f64],
    n: usize,
    ldc: usize,
    upper: bool,
    expect: &Mat<f64>,
    scale: f64,
    what: &str,
) {
    let mut err: f64 = 0.0;
    for j in 0..n {
        for i in 0..ldc {
            let inside = i < n && if upper { i <= j } else { i >= j };
            let x = c[i + j * ldc];
            if inside {
                err = err.max((x - expect[(i, j)]).abs());
            } else {
                assert!(
                    is_sent(x),
                    "{what}: wrote outside the {} triangle at ({i},{j})",
                    if upper { "upper" } else { "lower" }
                );
            }
        }
    }
    assert_small(err, scale, 8.0, what);
}

#[test]
fn dsyrk_matches_faer_on_one_triangle() {
    let mut r = rng(2);
    for &(n, k, _) in &SHAPES {
        for uplo in [b'U', b'L', b'u', b'l'] {
            for trans in [b'N', b'T', b'C'] {
                for &alpha in &ALPHAS {
                    for &beta in &BETAS {
                        for pad in [0usize, 2] {
                            let upper = uplo == b'U' || uplo == b'u';
                            let tr = trans != b'N';
                            let (ar, ac) = if tr { (k, n) } else { (n, k) };
                            let (lda, ldc) = (ar.max(1) + pad, n.max(1) + pad);
                            let mut a = rand_buf(&mut r, ar, ac, lda, f64::NAN);
                            if alpha == 0.0 {
                                a.iter_mut().for_each(|x| *x = f64::NAN);
                            }
                            // C: other triangle and padding NaN (must stay NaN)
                            let c0 = rand_sym(&mut r, n);
                            let mut c = vec![SENT; ldc * n.max(1)];
                            for j in 0..n {
                                for i in 0..n {
                                    if if upper { i <= j } else { i >= j } {
                                        c[i + j * ldc] =
                                            if beta == 0.0 { f64::NAN } else { c0[(i, j)] };
                                    }
                                }
                            }
                            let opa = op(&mat(&a, ar, ac, lda), tr);
                            let mut expect = if beta == 0.0 {
                                Mat::zeros(n, n)
                            } else {
                                beta * &c0
                            };
                            if alpha != 0.0 && k != 0 {
                                expect += alpha * (&opa * opa.transpose());
                            }
                            let (ni, ki, ldai, ldci) = (n as i32, k as i32, lda as i32, ldc as i32);
                            unsafe {
                                dsyrk_(
                                    &ch(uplo),
                                    &ch(trans),
                                    &ni,
                                    &ki,
                                    &alpha,
                                    a.as_ptr(),
                                    &ldai,
                                    &beta,
                                    c.as_mut_ptr(),
                                    &ldci,
                                );
                            }
                            let scale =
                                (k as f64) * fro(opa.as_ref()).powi(2) + fro(expect.as_ref());
                            check_triangle(
                                &c,
                                n,
                                ldc,
                                upper,
                                &expect,
                                scale,
                                &format!(
                                    "dsyrk {} {} n={n} k={k} a={alpha} b={beta}",
                                    uplo as char, trans as char
                                ),
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn dsyrk_clarabel_example() {
    // Clarabel's syrk unit test: A = [1 2 3; 4 5 6]
    let a = [1.0, 4.0, 2.0, 5.0, 3.0, 6.0];
    let mut c = [0.0; 4];
    unsafe {
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &2,
            &3,
            &1.0,
            a.as_ptr(),
            &2,
            &0.0,
            c.as_mut_ptr(),
            &2,
        )
    };
    assert_eq!(c, [14.0, 0.0, 32.0, 77.0]);
    let mut c = [1.0; 9];
    unsafe {
        dsyrk_(
            &ch(b'U'),
            &ch(b'T'),
            &3,
            &2,
            &2.0,
            a.as_ptr(),
            &2,
            &1.0,
            c.as_mut_ptr(),
            &3,
        )
    };
    assert_eq!(c, [35.0, 1.0, 1.0, 45.0, 59.0, 1.0, 55.0, 73.0, 91.0]);
}

#[test]
fn dsyr2k_matches_faer_on_one_triangle() {
    let mut r = rng(3);
    for &(n, k, _) in &SHAPES {
        for uplo in [b'U', b'L'] {
            for trans in [b'N', b'T'] {
                for &alpha in &ALPHAS {
                    for &beta in &BETAS {
                        for pad in [0usize, 1] {
                            let upper = uplo == b'U';
                            let tr = trans == b'T';
                            let (ar, ac) = if tr { (k, n) } else { (n, k) };
                            let (lda, ldb, ldc) =
                                (ar.max(1) + pad, ar.max(1) + 2 * pad, n.max(1) + pad);
                            let mut a = rand_buf(&mut r, ar, ac, lda, f64::NAN);
                            let mut b = rand_buf(&mut r, ar, ac, ldb, f64::NAN);
                            if alpha == 0.0 {
                                a.iter_mut().for_each(|x| *x = f64::NAN);
                                b.iter_mut().for_each(|x| *x = f64::NAN);
                            }
                            let c0 = rand_sym(&mut r, n);
                            let mut c = vec![SENT; ldc * n.max(1)];
                            for j in 0..n {
                                for i in 0..n {
                                    if if upper { i <= j } else { i >= j } {
                                        c[i + j * ldc] = if beta == 0.0 {
                                            f64::INFINITY
                                        } else {
                                            c0[(i, j)]
                                        };
                                    }
                                }
                            }
                            let opa = op(&mat(&a, ar, ac, lda), tr);
                            let opb = op(&mat(&b, ar, ac, ldb), tr);
                            let mut expect = if beta == 0.0 {
                                Mat::zeros(n, n)
                            } else {
                                beta * &c0
                            };
                            if alpha != 0.0 && k != 0 {
                                expect += alpha * (&opa * opb.transpose() + &opb * opa.transpose());
                            }
                            let (ni, ki, ldai, ldbi, ldci) =
                                (n as i32, k as i32, lda as i32, ldb as i32, ldc as i32);
                            unsafe {
                                dsyr2k_(
                                    &ch(uplo),
                                    &ch(trans),
                                    &ni,
                                    &ki,
                                    &alpha,
                                    a.as_ptr(),
                                    &ldai,
                                    b.as_ptr(),
                                    &ldbi,
                                    &beta,
                                    c.as_mut_ptr(),
                                    &ldci,
                                );
                            }
                            let scale = 2.0 * (k as f64) * fro(opa.as_ref()) * fro(opb.as_ref())
                                + fro(expect.as_ref());
                            check_triangle(
                                &c,
                                n,
                                ldc,
                                upper,
                                &expect,
                                scale,
                                &format!(
                                    "dsyr2k {} {} n={n} k={k} a={alpha} b={beta}",
                                    uplo as char, trans as char
                                ),
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn dsyr2k_clarabel_example() {
    // Clarabel's syr2k unit test (only the upper triangle is modified)
    let a = [1.0, -4.0, 2.0, -5.0, 3.0, 6.0];
    let b = [4.0, 2.0, -3.0, 5.0, -2.0, -2.0];
    let mut c = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    unsafe {
        dsyr2k_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &2,
            &2.0,
            a.as_ptr(),
            &3,
            b.as_ptr(),
            &3,
            &1.0,
            c.as_mut_ptr(),
            &3,
        );
    }
    assert_eq!(c, [-83.0, 0.0, 0.0, 22.0, -55.0, 0.0, 90.0, -4.0, -71.0]);
}

#[test]
fn dsyrk_dsyr2k_illegal_arguments() {
    let a = [1.0; 16];
    let mut c = [7.0; 16];
    unsafe {
        dsyrk_(
            &ch(b'X'),
            &ch(b'N'),
            &2,
            &2,
            &1.0,
            a.as_ptr(),
            &2,
            &0.0,
            c.as_mut_ptr(),
            &2,
        );
        dsyrk_(
            &ch(b'U'),
            &ch(b'X'),
            &2,
            &2,
            &1.0,
            a.as_ptr(),
            &2,
            &0.0,
            c.as_mut_ptr(),
            &2,
        );
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &2,
            &1.0,
            a.as_ptr(),
            &2,
            &0.0,
            c.as_mut_ptr(),
            &3,
        );
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &2,
            &1.0,
            a.as_ptr(),
            &3,
            &0.0,
            c.as_mut_ptr(),
            &2,
        );
        dsyr2k_(
            &ch(b'U'),
            &ch(b'N'),
            &3,
            &2,
            &1.0,
            a.as_ptr(),
            &3,
            a.as_ptr(),
            &2,
            &0.0,
            c.as_mut_ptr(),
            &3,
        );
        dsyr2k_(
            &ch(b'U'),
            &ch(b'N'),
            &-1,
            &2,
            &1.0,
            a.as_ptr(),
            &3,
            a.as_ptr(),
            &3,
            &0.0,
            c.as_mut_ptr(),
            &3,
        );
    }
    assert!(c.iter().all(|&x| x == 7.0));
}

/// Strided BLAS vector of logical length `len` with increment `inc`.
fn strided(r: &mut rand::rngs::StdRng, len: usize, inc: i32) -> (Vec<f64>, Vec<f64>) {
    let logical: Vec<f64> = rand_buf(r, len, 1, len.max(1), 0.0)[..len].to_vec();
    let step = inc.unsigned_abs() as usize;
    let mut storage = vec![SENT; 1 + len.saturating_sub(1) * step];
    for (i, &x) in logical.iter().enumerate() {
        let pos = if inc > 0 {
            i * step
        } else {
            (len - 1 - i) * step
        };
        storage[pos] = x;
    }
    (logical, storage)
}

fn read_strided(storage: &[f64], len: usize, inc: i32) -> Vec<f64> {
    let step = inc.unsigned_abs() as usize;
    (0..len)
        .map(|i| {
            storage[if inc > 0 {
                i * step
            } else {
                (len - 1 - i) * step
            }]
        })
        .collect()
}

#[test]
fn dgemv_dsymv_match_faer() {
    let mut r = rng(4);
    for &(m, n, _) in &SHAPES {
        for trans in [b'N', b'T'] {
            for (incx, incy) in [(1, 1), (2, -1), (-3, 2)] {
                for &alpha in &ALPHAS {
                    for &beta in &BETAS {
                        let tr = trans == b'T';
                        let lda = m.max(1) + 1;
                        let a = rand_buf(&mut r, m, n, lda, f64::NAN);
                        let (lx, ly) = if tr { (m, n) } else { (n, m) };
                        let (x, xs) = strided(&mut r, lx, incx);
                        let (y0, mut ys) = strided(&mut r, ly, incy);
                        let am = op(&mat(&a, m, n, lda), tr);
                        let xm = Mat::from_fn(lx, 1, |i, _| x[i]);
                        let y0m = Mat::from_fn(ly, 1, |i, _| y0[i]);
                        if beta == 0.0 {
                            // y is output only: garbage must be ignored
                            let step = incy.unsigned_abs() as usize;
                            for i in 0..ly {
                                ys[i * step] = f64::NAN;
                            }
                        }
                        let mut expect = if beta == 0.0 {
                            Mat::zeros(ly, 1)
                        } else {
                            beta * &y0m
                        };
                        if alpha != 0.0 && m * n != 0 {
                            expect += alpha * (&am * &xm);
                        }
                        if m * n == 0 {
                            // quick return: y untouched
                            expect = y0m.clone();
                            if beta == 0.0 {
                                continue;
                            }
                        }
                        let (mi, ni, ldai) = (m as i32, n as i32, lda as i32);
                        unsafe {
                            dgemv_(
                                &ch(trans),
                                &mi,
                                &ni,
                                &alpha,
                                a.as_ptr(),
                                &ldai,
                                xs.as_ptr(),
                                &incx,
                                &beta,
                                ys.as_mut_ptr(),
                                &incy,
                            );
                        }
                        let got = read_strided(&ys, ly, incy);
                        let step = incy.unsigned_abs() as usize;
                        assert!(
                            ys.iter()
                                .enumerate()
                                .all(|(p, &v)| p % step == 0 || is_sent(v)),
                            "dgemv wrote a gap"
                        );
                        let gotm = Mat::from_fn(ly, 1, |i, _| got[i]);
                        let scale = (lx as f64) * fro(am.as_ref()) * fro(xm.as_ref())
                            + fro(expect.as_ref());
                        assert_small(dist(gotm.as_ref(), expect.as_ref()), scale, 8.0, "dgemv");
                    }
                }
            }
        }
        // dsymv on the n × n leading block
        let n = n.max(m);
        for uplo in [b'U', b'L'] {
            for (incx, incy) in [(1, 1), (-2, 3)] {
                let s = rand_sym(&mut r, n);
                let lda = n.max(1) + 2;
                let mut a = vec![f64::NAN; lda * n.max(1)];
                for j in 0..n {
                    for i in 0..n {
                        if if uplo == b'U' { i <= j } else { i >= j } {
                            a[i + j * lda] = s[(i, j)];
                        }
                    }
                }
                let (x, xs) = strided(&mut r, n, incx);
                let (y0, mut ys) = strided(&mut r, n, incy);
                let (alpha, beta) = (0.8, -0.3);
                let xm = Mat::from_fn(n, 1, |i, _| x[i]);
                let expect = alpha * (&s * &xm) + beta * Mat::from_fn(n, 1, |i, _| y0[i]);
                let (ni, ldai) = (n as i32, lda as i32);
                unsafe {
                    dsymv_(
                        &ch(uplo),
                        &ni,
                        &alpha,
                        a.as_ptr(),
                        &ldai,
                        xs.as_ptr(),
                        &incx,
                        &beta,
                        ys.as_mut_ptr(),
                        &incy,
                    );
                }
                let got = read_strided(&ys, n, incy);
                let gotm = Mat::from_fn(n, 1, |i, _| got[i]);
                let scale = (n as f64) * fro(s.as_ref()) * fro(xm.as_ref()) + fro(expect.as_ref());
                assert_small(dist(gotm.as_ref(), expect.as_ref()), scale, 8.0, "dsymv");
            }
        }
    }
}
