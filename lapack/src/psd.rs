//! Clarabel's vectorisation of symmetric matrices for
//! [`PSDTriangleConeT`](clarabel::solver::PSDTriangleConeT).
//!
//! A symmetric `n × n` matrix `X` is stored as the vector of length
//! `n (n + 1) / 2` holding its **upper triangle, column by column**, with
//! every **off-diagonal entry multiplied by √2**:
//!
//! ```text
//! svec(X) = [X00, √2·X01, X11, √2·X02, √2·X12, X22, √2·X03, ...]
//! ```
//!
//! (equivalently: the lower triangle row by row). Entry `(i, j)`, `i <= j`,
//! sits at index `j (j + 1) / 2 + i`. The √2 scaling makes `svec` an
//! isometry: `<svec(X), svec(Y)> = trace(X Y)` and
//! `‖svec(X)‖₂ = ‖X‖_F`, so a linear objective `trace(C X)` is
//! `svec(C) · svec(X)` and a cone constraint "`M(x) ⪰ 0`" with affine
//! `M(x) = M0 + Σ x_k M_k` is written for Clarabel as `s = b − A x` with
//! `b = svec(M0)` and column `k` of `A` equal to `−svec(M_k)`.

use faer::{Mat, MatRef};

/// Length of `svec` of an `n × n` symmetric matrix: `n (n + 1) / 2`.
pub const fn svec_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Position of entry `(i, j)` (either order) in `svec`.
pub const fn svec_index(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    j * (j + 1) / 2 + i
}

/// Side length `n` with `svec_len(n) == len`, if there is one.
pub fn svec_side(len: usize) -> Option<usize> {
    let mut n = 0;
    while svec_len(n) < len {
        n += 1;
    }
    (svec_len(n) == len).then_some(n)
}

/// `svec(X)` of the symmetric part `(X + X^T) / 2` of a square matrix (for a
/// symmetric `X` this is exactly Clarabel's scaled upper-triangle
/// vectorisation described in the [module docs](self)).
///
/// # Panics
/// If `x` is not square.
pub fn svec(x: MatRef<'_, f64>) -> Vec<f64> {
    assert_eq!(x.nrows(), x.ncols(), "svec: matrix must be square");
    let n = x.nrows();
    let mut v = Vec::with_capacity(svec_len(n));
    for j in 0..n {
        for i in 0..=j {
            if i == j {
                v.push(x[(i, i)]);
            } else {
                v.push(core::f64::consts::SQRT_2 * 0.5 * (x[(i, j)] + x[(j, i)]));
            }
        }
    }
    v
}

/// Inverse of [`svec`]: the symmetric matrix with `svec(smat(v)) == v`.
///
/// # Panics
/// If `v.len()` is not a triangular number.
pub fn smat(v: &[f64]) -> Mat<f64> {
    let n = svec_side(v.len()).expect("smat: length is not n(n+1)/2");
    Mat::from_fn(n, n, |i, j| {
        let x = v[svec_index(i, j)];
        if i == j {
            x
        } else {
            x * core::f64::consts::FRAC_1_SQRT_2
        }
    })
}
