//! Small dense column-major kernels shared by the placement algorithms.
//!
//! The matrices handled here are tiny (the paper plant has 12 states), so call overhead
//! and allocation dominate over flop counts. These kernels work on a plain column-major
//! buffer [`Dense`], are generic over real and complex scalars ([`Scal`]), and let the
//! algorithms reuse their workspaces across iterations. Everything heavier (SVD,
//! eigenvalues) is delegated to faer.
//!
//! Index loops are the clearest notation for these kernels, hence the module-wide
//! `needless_range_loop` allowance.
#![allow(clippy::needless_range_loop)]

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use faer::{c64, Mat, MatRef};

use crate::linalg::{eigenvalues, sort_complex, EigenError};

/// Scalar field used by the kernels: `f64` or `c64`.
pub(crate) trait Scal:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// Embeds a real number.
    fn from_re(x: f64) -> Self;
    /// Converts a complex number; the real field keeps the real part.
    fn from_c(z: c64) -> Self;
    /// Converts to a complex number.
    fn to_c(self) -> c64;
    /// Complex conjugate (identity for reals).
    fn conj(self) -> Self;
    /// Squared modulus.
    fn abs2(self) -> f64;
    /// Real part.
    fn re(self) -> f64;
    /// Multiplication by a real number.
    fn scale(self, s: f64) -> Self;
    /// `self / |self|`, or one for zero.
    fn phase(self) -> Self;
    /// Modulus (without the overflow of `abs2().sqrt()` for complex entries).
    fn abs(self) -> f64;
}

impl Scal for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    #[inline]
    fn from_re(x: f64) -> Self {
        x
    }
    #[inline]
    fn from_c(z: c64) -> Self {
        z.re
    }
    #[inline]
    fn to_c(self) -> c64 {
        c64::new(self, 0.0)
    }
    #[inline]
    fn conj(self) -> Self {
        self
    }
    #[inline]
    fn abs2(self) -> f64 {
        self * self
    }
    #[inline]
    fn re(self) -> f64 {
        self
    }
    #[inline]
    fn scale(self, s: f64) -> Self {
        self * s
    }
    #[inline]
    fn phase(self) -> Self {
        if self < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
    #[inline]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
}

impl Scal for c64 {
    const ZERO: Self = c64::new(0.0, 0.0);
    const ONE: Self = c64::new(1.0, 0.0);
    #[inline]
    fn from_re(x: f64) -> Self {
        c64::new(x, 0.0)
    }
    #[inline]
    fn from_c(z: c64) -> Self {
        z
    }
    #[inline]
    fn to_c(self) -> c64 {
        self
    }
    #[inline]
    fn conj(self) -> Self {
        c64::new(self.re, -self.im)
    }
    #[inline]
    fn abs2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn scale(self, s: f64) -> Self {
        c64::new(self.re * s, self.im * s)
    }
    #[inline]
    fn phase(self) -> Self {
        let a = self.re.hypot(self.im);
        if a == 0.0 {
            Self::ONE
        } else {
            c64::new(self.re / a, self.im / a)
        }
    }
    #[inline]
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// A dense column-major matrix buffer.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Dense<T> {
    pub nrows: usize,
    pub ncols: usize,
    pub data: Vec<T>,
}

impl<T: Scal> Dense<T> {
    /// The `nrows × ncols` zero matrix.
    pub fn zeros(nrows: usize, ncols: usize) -> Self {
        Self {
            nrows,
            ncols,
            data: vec![T::ZERO; nrows * ncols],
        }
    }

    /// The identity of order `n`.
    pub fn identity(n: usize) -> Self {
        let mut m = Self::zeros(n, n);
        for i in 0..n {
            m.data[i * n + i] = T::ONE;
        }
        m
    }

    /// Entry `(i, j)`.
    #[inline(always)]
    pub fn at(&self, i: usize, j: usize) -> T {
        self.data[i + j * self.nrows]
    }

    /// Mutable entry `(i, j)`.
    #[inline(always)]
    pub fn at_mut(&mut self, i: usize, j: usize) -> &mut T {
        &mut self.data[i + j * self.nrows]
    }

    /// Column `j` as a slice.
    #[inline(always)]
    pub fn col(&self, j: usize) -> &[T] {
        &self.data[j * self.nrows..(j + 1) * self.nrows]
    }

    /// Column `j` as a mutable slice.
    #[inline(always)]
    pub fn col_mut(&mut self, j: usize) -> &mut [T] {
        let n = self.nrows;
        &mut self.data[j * n..(j + 1) * n]
    }

    /// Two distinct columns `j < k`, mutably.
    #[inline]
    pub fn two_cols_mut(&mut self, j: usize, k: usize) -> (&mut [T], &mut [T]) {
        debug_assert!(j < k);
        let n = self.nrows;
        let (lo, hi) = self.data.split_at_mut(k * n);
        (&mut lo[j * n..(j + 1) * n], &mut hi[..n])
    }

    /// Reshapes to `nrows × ncols` zeros, keeping the allocation when possible.
    pub fn reset(&mut self, nrows: usize, ncols: usize) {
        self.nrows = nrows;
        self.ncols = ncols;
        self.data.clear();
        self.data.resize(nrows * ncols, T::ZERO);
    }

    /// Copies `other` into `self` (same shape afterwards), reusing the allocation.
    pub fn assign(&mut self, other: &Self) {
        self.nrows = other.nrows;
        self.ncols = other.ncols;
        self.data.clear();
        self.data.extend_from_slice(&other.data);
    }

    /// `true` when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.data.iter().all(|x| {
            let c = x.to_c();
            c.re.is_finite() && c.im.is_finite()
        })
    }

    /// Frobenius norm.
    pub fn norm_fro(&self) -> f64 {
        self.data.iter().map(|x| x.abs2()).sum::<f64>().sqrt()
    }
}

impl Dense<f64> {
    /// Copies a faer matrix.
    pub fn from_mat(a: MatRef<'_, f64>) -> Self {
        let (nr, nc) = (a.nrows(), a.ncols());
        let mut d = Self::zeros(nr, nc);
        for j in 0..nc {
            for i in 0..nr {
                d.data[i + j * nr] = a[(i, j)];
            }
        }
        d
    }

    /// Converts to a faer matrix.
    pub fn to_mat(&self) -> Mat<f64> {
        Mat::from_fn(self.nrows, self.ncols, |i, j| self.at(i, j))
    }
}

/// Dot product without conjugation, `Σ x_i y_i`.
#[inline]
pub(crate) fn dotu<T: Scal>(x: &[T], y: &[T]) -> T {
    let mut s = T::ZERO;
    for (a, b) in x.iter().zip(y) {
        s += *a * *b;
    }
    s
}

/// Hermitian dot product `x^H y = Σ conj(x_i) y_i`.
#[inline]
pub(crate) fn dotc<T: Scal>(x: &[T], y: &[T]) -> T {
    let mut s = T::ZERO;
    for (a, b) in x.iter().zip(y) {
        s += a.conj() * *b;
    }
    s
}

/// Euclidean norm.
#[inline]
pub(crate) fn norm2<T: Scal>(x: &[T]) -> f64 {
    x.iter().map(|v| v.abs2()).sum::<f64>().sqrt()
}

/// `y += alpha * x`.
#[inline]
pub(crate) fn axpy<T: Scal>(alpha: T, x: &[T], y: &mut [T]) {
    for (a, b) in x.iter().zip(y.iter_mut()) {
        *b += alpha * *a;
    }
}

/// Turns `x` into a Householder vector `w` and returns `(tau, beta)` such that the
/// Hermitian reflector `H = I - tau w w^H` maps the original `x` to `beta e_0`
/// (`|beta| = ||x||`). `tau = 0` (identity) for a zero vector.
pub(crate) fn householder<T: Scal>(x: &mut [T]) -> (f64, T) {
    let sigma = norm2(x);
    if sigma == 0.0 || x.is_empty() {
        return (0.0, T::ZERO);
    }
    let alpha = x[0];
    let beta = -(alpha.phase().scale(sigma));
    x[0] -= beta;
    // w^H w = 2 sigma (sigma + |alpha|)
    let wtw = 2.0 * sigma * (sigma + alpha.abs());
    (2.0 / wtw, beta)
}

/// Applies `I - tau w w^H` to `y` in place.
#[inline]
pub(crate) fn apply_reflector<T: Scal>(w: &[T], tau: f64, y: &mut [T]) {
    if tau == 0.0 {
        return;
    }
    let s = dotc(w, y).scale(tau);
    axpy(-s, w, y);
}

/// Orthonormal basis of the null space of `N` (`p × n`, `p ≤ n`), given `nh = N^H`
/// (`n × p`, overwritten). Writes the `n × (n - p)` basis into `out`.
///
/// Computes the full QR factorisation `N^H = Q R` by Householder reflections; the
/// last `n - p` columns of `Q` span `null(N)` whenever `N` has full row rank.
pub(crate) fn null_space_of_adjoint<T: Scal>(
    nh: &mut Dense<T>,
    taus: &mut Vec<f64>,
    out: &mut Dense<T>,
) {
    let n = nh.nrows;
    let p = nh.ncols;
    taus.clear();
    for k in 0..p {
        let (tau, _beta) = householder(&mut nh.col_mut(k)[k..]);
        taus.push(tau);
        // apply to the remaining columns
        for j in k + 1..p {
            let (ck, cj) = nh.two_cols_mut(k, j);
            apply_reflector(&ck[k..], tau, &mut cj[k..]);
        }
    }
    let r = n - p;
    out.reset(n, r);
    for c in 0..r {
        *out.at_mut(p + c, c) = T::ONE;
    }
    for k in (0..p).rev() {
        let w = &nh.col(k)[k..];
        let tau = taus[k];
        for c in 0..r {
            apply_reflector(w, tau, &mut out.col_mut(c)[k..]);
        }
    }
}

/// LU factorisation with partial pivoting, in place (of equal candidates the first row
/// is the pivot, as LAPACK's `idamax` chooses). Returns `false` on an exactly zero or
/// non-finite pivot.
pub(crate) fn lu_factor<T: Scal>(a: &mut Dense<T>, piv: &mut Vec<usize>) -> bool {
    let n = a.nrows;
    piv.clear();
    for k in 0..n {
        let mut best = k;
        let mut bv = a.at(k, k).abs2();
        for i in k + 1..n {
            let v = a.at(i, k).abs2();
            if v > bv {
                bv = v;
                best = i;
            }
        }
        piv.push(best);
        if bv == 0.0 || !bv.is_finite() {
            return false;
        }
        if best != k {
            for j in 0..n {
                a.data.swap(k + j * n, best + j * n);
            }
        }
        let inv = T::ONE / a.at(k, k);
        for i in k + 1..n {
            *a.at_mut(i, k) *= inv;
        }
        for j in k + 1..n {
            let f = a.at(k, j);
            if f == T::ZERO {
                continue;
            }
            let (ck, cj) = a.two_cols_mut(k, j);
            for i in k + 1..n {
                cj[i] -= ck[i] * f;
            }
        }
    }
    true
}

/// Solves `A x = b` in place given the output of [`lu_factor`].
pub(crate) fn lu_solve<T: Scal>(lu: &Dense<T>, piv: &[usize], b: &mut [T]) {
    let n = lu.nrows;
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for k in 0..n {
        let bk = b[k];
        if bk != T::ZERO {
            let col = lu.col(k);
            for i in k + 1..n {
                b[i] -= col[i] * bk;
            }
        }
    }
    for k in (0..n).rev() {
        let col = lu.col(k);
        b[k] = b[k] / col[k];
        let bk = b[k];
        if bk != T::ZERO {
            for i in 0..k {
                b[i] -= col[i] * bk;
            }
        }
    }
}

/// Inverse of a square matrix into `out`; `false` if it is singular to working
/// precision (zero pivot) or the result is not finite.
pub(crate) fn invert<T: Scal>(
    a: &Dense<T>,
    lu: &mut Dense<T>,
    piv: &mut Vec<usize>,
    out: &mut Dense<T>,
) -> bool {
    let n = a.nrows;
    lu.assign(a);
    if !lu_factor(lu, piv) {
        return false;
    }
    out.reset(n, n);
    for j in 0..n {
        let col = out.col_mut(j);
        col[j] = T::ONE;
        lu_solve(lu, piv, col);
    }
    out.is_finite()
}

/// `c = a * b`.
pub(crate) fn matmul<T: Scal>(a: &Dense<T>, b: &Dense<T>, c: &mut Dense<T>) {
    debug_assert_eq!(a.ncols, b.nrows);
    c.reset(a.nrows, b.ncols);
    for j in 0..b.ncols {
        for k in 0..a.ncols {
            let f = b.at(k, j);
            if f == T::ZERO {
                continue;
            }
            let ak = a.col(k);
            let cj = c.col_mut(j);
            for i in 0..ak.len() {
                cj[i] += ak[i] * f;
            }
        }
    }
}

/// `c = a^T * b` (real matrices).
pub(crate) fn matmul_tn(a: &Dense<f64>, b: &Dense<f64>, c: &mut Dense<f64>) {
    debug_assert_eq!(a.nrows, b.nrows);
    c.reset(a.ncols, b.ncols);
    for j in 0..b.ncols {
        let bj = b.col(j);
        for i in 0..a.ncols {
            *c.at_mut(i, j) = dotu(a.col(i), bj);
        }
    }
}

/// Largest singular value divided by the smallest of a real matrix (`inf` if singular,
/// `1` for an empty matrix).
///
/// Fast path: nalgebra's bidiagonal SVD with a bounded iteration count (much cheaper
/// than faer's for the tiny matrices here); faer's SVD if that does not converge.
pub(crate) fn condition_number(a: &Dense<f64>) -> f64 {
    if a.nrows == 0 || a.ncols == 0 {
        return 1.0;
    }
    if !a.is_finite() {
        return f64::INFINITY;
    }
    let nm = nalgebra::DMatrix::from_column_slice(a.nrows, a.ncols, &a.data);
    let max_niter = 100 * a.nrows.max(a.ncols);
    let sv: Vec<f64> =
        match nalgebra::linalg::SVD::try_new(nm, false, false, f64::EPSILON, max_niter) {
            Some(svd) if svd.singular_values.iter().all(|x| x.is_finite()) => {
                svd.singular_values.iter().copied().collect()
            }
            _ => match a.to_mat().singular_values() {
                Ok(s) => s,
                Err(_) => return f64::INFINITY,
            },
        };
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    if smin > 0.0 && smax.is_finite() {
        smax / smin
    } else {
        f64::INFINITY
    }
}

/// Eigenvalues of a real square matrix, sorted by (real part, imaginary part).
///
/// Fast path: nalgebra's Francis double-shift Schur iteration, capped at `30·n` sweeps;
/// if it hits the cap or returns non-finite values, faer's eigensolver
/// ([`crate::linalg::eigenvalues`]) is used instead.
///
/// # Errors
/// [`EigenError`] if neither converges, or if `a` has a non-finite entry.
pub(crate) fn eigenvalues_fast(a: MatRef<'_, f64>) -> Result<Vec<c64>, EigenError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    if !a.is_all_finite() {
        return Err(EigenError { dim: n });
    }
    let nm = nalgebra::DMatrix::from_fn(n, n, |i, j| a[(i, j)]);
    if let Some(schur) = nalgebra::linalg::Schur::try_new(nm, f64::EPSILON, 30 * n) {
        let ev = schur.complex_eigenvalues();
        if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            let mut v: Vec<c64> = ev.iter().map(|z| c64::new(z.re, z.im)).collect();
            sort_complex(&mut v);
            return Ok(v);
        }
    }
    eigenvalues(a)
}

/// Diagonal balancing of a square matrix (Parlett & Reinsch 1969, the scaling step of
/// LAPACK `dgebal`): powers of two `d` such that `D⁻¹ A D` (`D = diag(d)`) has, for every
/// index, off-diagonal row and column 1-norms within a factor of 2 of each other.
///
/// The scale factors are powers of two, so `D⁻¹ A D` is computed without rounding and has
/// exactly the eigenvalues of `A`; only the eigensolver's error changes (it is
/// backward stable in the balanced coordinates, where the eigenvalues of a
/// badly scaled matrix, e.g. a companion matrix with large coefficients, are far better
/// conditioned). Returns the balanced matrix and `d`. At most 100 sweeps; a zero row or
/// column, or a factor that would leave `[2⁻⁵⁰⁰, 2⁵⁰⁰]`, keeps its index unscaled.
pub(crate) fn balance(a: MatRef<'_, f64>) -> (Mat<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut m = a.to_owned();
    let mut d = vec![1.0f64; n];
    let (lo, hi) = (2f64.powi(-500), 2f64.powi(500));
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c.is_finite() && r.is_finite()) {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut cc = c;
            let g = r / 2.0;
            while cc < g && d[i] * f < hi {
                f *= 2.0;
                cc *= 4.0;
            }
            let g = r * 2.0;
            while cc >= g && d[i] * f > lo {
                f /= 2.0;
                cc /= 4.0;
            }
            if (cc + r) / f < 0.95 * s && f != 1.0 {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    (m, d)
}

/// Eigenvalues of `A` computed after [`balance`] (an exact similarity), sorted; the
/// accurate way to measure the spectrum a gain achieves on a badly scaled closed loop.
///
/// # Errors
/// [`EigenError`] if `A` is not finite or the eigensolver fails.
pub(crate) fn eigenvalues_balanced(a: MatRef<'_, f64>) -> Result<Vec<c64>, EigenError> {
    if !a.is_all_finite() {
        return Err(EigenError { dim: a.nrows() });
    }
    let (b, _) = balance(a);
    eigenvalues_fast(b.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_c(n: usize, m: usize, seed: u64) -> Dense<c64> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut d = Dense::zeros(n, m);
        for v in d.data.iter_mut() {
            *v = c64::new(next(), next());
        }
        d
    }

    #[test]
    fn null_space_is_orthonormal_and_annihilated() {
        let (n, p) = (7, 4);
        let nmat = sample_c(p, n, 3);
        let mut nh = Dense::zeros(n, p);
        for i in 0..p {
            for j in 0..n {
                *nh.at_mut(j, i) = nmat.at(i, j).conj();
            }
        }
        let mut taus = Vec::new();
        let mut s = Dense::zeros(0, 0);
        null_space_of_adjoint(&mut nh, &mut taus, &mut s);
        assert_eq!((s.nrows, s.ncols), (n, n - p));
        for a in 0..n - p {
            for b in 0..n - p {
                let g = dotc(s.col(a), s.col(b));
                let e = if a == b { 1.0 } else { 0.0 };
                assert!((g - c64::new(e, 0.0)).abs() < 1e-14);
            }
            for i in 0..p {
                let mut acc = c64::new(0.0, 0.0);
                for j in 0..n {
                    acc += nmat.at(i, j) * s.at(j, a);
                }
                assert!(acc.abs() < 1e-14);
            }
        }
    }

    #[test]
    fn inverse_times_matrix_is_identity() {
        let a = sample_c(6, 6, 9);
        let (mut lu, mut piv, mut inv) = (Dense::zeros(0, 0), Vec::new(), Dense::zeros(0, 0));
        assert!(invert(&a, &mut lu, &mut piv, &mut inv));
        let mut p = Dense::zeros(0, 0);
        matmul(&a, &inv, &mut p);
        for i in 0..6 {
            for j in 0..6 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((p.at(i, j) - c64::new(e, 0.0)).abs() < 1e-12);
            }
        }
        let z = Dense::<f64>::zeros(3, 3);
        let (mut lu, mut inv) = (Dense::zeros(0, 0), Dense::zeros(0, 0));
        assert!(!invert(&z, &mut lu, &mut piv, &mut inv));
    }
}
