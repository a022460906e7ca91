//! Test helpers: seeded random column-major buffers with padded leading
//! dimensions, and faer views of them.
#![allow(dead_code)]

use faer::{Mat, MatRef};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

pub const EPS: f64 = f64::EPSILON;

/// Finite sentinel for memory a routine must neither read nor write (the
/// other triangle, padding rows below the leading dimension). It is finite
/// on purpose: a routine that *updates* such memory (`x = x * a + b`) would
/// keep a NaN sentinel NaN and go unnoticed, and one that reads it gets
/// visibly wrong results.
pub const SENT: f64 = -3.25e7;

pub fn is_sent(x: f64) -> bool {
    x.to_bits() == SENT.to_bits()
}

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Column-major `m × n` array with leading dimension `ld >= m`; entries
/// uniform in [-1, 1), padding rows (`m..ld`) set to `pad`.
pub fn rand_buf(r: &mut StdRng, m: usize, n: usize, ld: usize, pad: f64) -> Vec<f64> {
    assert!(ld >= m.max(1));
    let mut v = vec![pad; ld * n.max(1)];
    for j in 0..n {
        for i in 0..m {
            v[i + j * ld] = r.random_range(-1.0..1.0);
        }
    }
    v
}

/// Column-major buffer from a faer matrix with leading dimension `ld`,
/// padding `pad`.
pub fn buf_from(a: MatRef<'_, f64>, ld: usize, pad: f64) -> Vec<f64> {
    let (m, n) = a.shape();
    assert!(ld >= m.max(1));
    let mut v = vec![pad; ld * n.max(1)];
    for j in 0..n {
        for i in 0..m {
            v[i + j * ld] = a[(i, j)];
        }
    }
    v
}

/// Owned copy of the `m × n` matrix stored in `buf` with leading dim `ld`.
pub fn mat(buf: &[f64], m: usize, n: usize, ld: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |i, j| buf[i + j * ld])
}

/// Random symmetric positive definite `n × n` matrix `B B^T + n I`.
pub fn rand_spd(r: &mut StdRng, n: usize) -> Mat<f64> {
    let b = mat(&rand_buf(r, n, n, n.max(1), 0.0), n, n, n.max(1));
    let mut a = &b * b.transpose();
    for i in 0..n {
        a[(i, i)] += n as f64;
    }
    a
}

/// Random symmetric `n × n` matrix.
pub fn rand_sym(r: &mut StdRng, n: usize) -> Mat<f64> {
    let b = mat(&rand_buf(r, n, n, n.max(1), 0.0), n, n, n.max(1));
    Mat::from_fn(n, n, |i, j| b[(i, j)] + b[(j, i)])
}

pub fn fro(a: MatRef<'_, f64>) -> f64 {
    a.norm_l2()
}

/// `‖a - b‖_F`
pub fn dist(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    (a - b).norm_l2()
}

/// `‖Q^T Q - I‖_F` for a matrix with orthonormal columns.
pub fn orth_err(q: MatRef<'_, f64>) -> f64 {
    let g = q.transpose() * q;
    let k = g.nrows();
    dist(g.as_ref(), Mat::<f64>::identity(k, k).as_ref())
}

/// Asserts `err <= c * eps * scale`, with a readable message.
#[track_caller]
pub fn assert_small(err: f64, scale: f64, c: f64, what: &str) {
    let tol = c * EPS * scale.max(1.0);
    assert!(err <= tol, "{what}: error {err:e} > tolerance {tol:e}");
}

/// Fortran character argument.
pub fn ch(c: u8) -> core::ffi::c_char {
    c as core::ffi::c_char
}
