//! Single-input pole placement by orthogonal deflation of the controller-Hessenberg form.
//!
//! 1. An orthogonal `P` (Householder reflections) brings `(A, b)` to controller-Hessenberg
//!    form: `H = Pᵀ A P` upper Hessenberg, `Pᵀ b = β e₁`. The pair is controllable iff
//!    `β ≠ 0` and every subdiagonal entry `h_{i+1,i} ≠ 0` (tested against a tolerance);
//!    otherwise the trailing block's eigenvalues are the uncontrollable modes.
//! 2. For the closed loop `F = H + β e₁ fᵀ` only the first row depends on `f`. For a pole
//!    `λ`, Givens rotations applied from the right to rows `2..n` of `H − λI` (bottom to
//!    top) give a unitary `Q` whose first column spans the eigenvector of `F` for `λ`,
//!    whatever `f` is. With `ψ = Qᵀ f`, choosing `ψ₁ = −ρ/β` (where `ρ` is the `(1,1)`
//!    entry of `(H − λI)Q`) makes `Qᴴ F Q = [[λ, *], [0, F₂]]`, and `F₂ = H₂ + β₂ e₁ ψ₂ᵀ`
//!    is again a controller-Hessenberg pair of order `n − 1` with `β₂ = β·q₂₁`.
//! 3. Recursing over the poles yields `Q_totᴴ F Q_tot` upper triangular with the
//!    requested diagonal; `f = conj(Q_tot) ψ` and `k = P f`.
//!
//! Every transformation is unitary, so the method is backward stable in the sense of
//! Miminis & Paige (1982) and Petkov, Christov & Konstantinov (1984), whose algorithms
//! deflate the same way. Complex pairs are handled in complex arithmetic: because the
//! single-input gain is unique and the requested set is conjugation-closed, the exact
//! gain is real and the computed imaginary part is rounding noise, which is dropped.
//! Repeated poles need no special treatment (the closed loop is then non-derogatory,
//! i.e. has one Jordan block per distinct pole).
#![allow(clippy::needless_range_loop)]

use super::kernels::eigenvalues_fast;
use super::kernels::{apply_reflector, householder, Dense, Scal};
use super::PlaceError;
use crate::linalg::Complex;

/// Controller-Hessenberg form `H = Pᵀ A P`, `Pᵀ b = β e₁` of a controllable pair.
#[derive(Clone, Debug)]
pub(crate) struct HessenbergForm {
    pub h: Dense<f64>,
    pub p: Dense<f64>,
    pub beta: f64,
}

/// Reduces `(a, b)` to controller-Hessenberg form and checks controllability.
///
/// Errors: [`PlaceError::ZeroInputRank`] if `b = 0`, [`PlaceError::Uncontrollable`] if a
/// subdiagonal entry is negligible (`≤ 10·n·ε·max(‖A‖_F, ‖b‖)`).
pub(crate) fn hessenberg_form(a: &Dense<f64>, b: &[f64]) -> Result<HessenbergForm, PlaceError> {
    let n = a.nrows;
    let mut h = a.clone();
    let mut p = Dense::<f64>::identity(n);
    let mut w: Vec<f64> = b.to_vec();
    let (tau, beta) = householder(&mut w);
    if tau == 0.0 && beta == 0.0 {
        return Err(PlaceError::ZeroInputRank);
    }
    reflect_both(&mut h, &mut p, &w, tau, 0);
    for j in 0..n.saturating_sub(2) {
        let mut x: Vec<f64> = h.col(j)[j + 1..].to_vec();
        let (tau, _) = householder(&mut x);
        reflect_both(&mut h, &mut p, &x, tau, j + 1);
        for i in j + 2..n {
            *h.at_mut(i, j) = 0.0;
        }
    }
    let scale = a.norm_fro().max(beta.abs());
    let tol = 10.0 * (n.max(1) as f64) * f64::EPSILON * scale;
    for i in 1..n {
        if h.at(i, i - 1).abs() <= tol {
            let mut rest = Dense::<f64>::zeros(n - i, n - i);
            for c in 0..n - i {
                for r in 0..n - i {
                    *rest.at_mut(r, c) = h.at(i + r, i + c);
                }
            }
            let modes = eigenvalues_fast(rest.to_mat().as_ref())?;
            return Err(PlaceError::Uncontrollable {
                controllable_dim: i,
                state_dim: n,
                modes,
            });
        }
    }
    Ok(HessenbergForm { h, p, beta })
}

/// `h ← R h R`, `p ← p R` for the reflector `R = I − τ w wᵀ` acting on indices `off..`.
fn reflect_both(h: &mut Dense<f64>, p: &mut Dense<f64>, w: &[f64], tau: f64, off: usize) {
    if tau == 0.0 {
        return;
    }
    let n = h.nrows;
    // left: rows off.. of every column
    for j in 0..n {
        apply_reflector(w, tau, &mut h.col_mut(j)[off..]);
    }
    // right: columns off.. of every row
    let mut row = vec![0.0; w.len()];
    for target in [h, p] {
        for i in 0..n {
            for (k, v) in row.iter_mut().enumerate() {
                *v = target.at(i, off + k);
            }
            apply_reflector(w, tau, &mut row);
            for (k, v) in row.iter().enumerate() {
                *target.at_mut(i, off + k) = *v;
            }
        }
    }
}

/// A plane rotation `G = [[s, conj(c)], [−c, conj(s)]]` (columns `i−1, i`), where
/// `(c, s)` are the normalised entries `(m_{i,i−1}, m_{i,i})` it annihilates.
#[derive(Clone, Copy, Debug)]
struct Rot<T> {
    c: T,
    s: T,
}

impl<T: Scal> Rot<T> {
    /// Rotation with `[a, b] G = [0, ν]`.
    fn zeroing(a: T, b: T) -> Self {
        let nu = (a.abs2() + b.abs2()).sqrt();
        if nu == 0.0 || !nu.is_finite() {
            Rot {
                c: T::ZERO,
                s: T::ONE,
            }
        } else {
            Rot {
                c: a.scale(1.0 / nu),
                s: b.scale(1.0 / nu),
            }
        }
    }

    /// `(x, y) ← (x, y) G` for a row vector's entries.
    #[inline]
    fn right(self, x: T, y: T) -> (T, T) {
        (
            x * self.s - y * self.c,
            x * self.c.conj() + y * self.s.conj(),
        )
    }

    /// `(x; y) ← Gᴴ (x; y)` for a column vector's entries.
    #[inline]
    fn left_adj(self, x: T, y: T) -> (T, T) {
        (
            self.s.conj() * x - self.c.conj() * y,
            self.c * x + self.s * y,
        )
    }
}

/// Deflation workspace, reusable across calls of the same order.
pub(crate) struct Deflation<T> {
    w: Dense<T>,
    m: Dense<T>,
    rots: Vec<Rot<T>>,
    psi: Vec<T>,
}

impl<T: Scal> Deflation<T> {
    pub fn new() -> Self {
        Self {
            w: Dense::zeros(0, 0),
            m: Dense::zeros(0, 0),
            rots: Vec::new(),
            psi: Vec::new(),
        }
    }

    /// Gain `k` (length `n`, closed loop `A + b kᵀ`) placing `poles` (length `n`,
    /// conjugate pairs adjacent when `T` is complex; real poles when `T = f64`).
    ///
    /// Errors: [`PlaceError::Breakdown`] if the result is not finite.
    pub fn gain(&mut self, form: &HessenbergForm, poles: &[T]) -> Result<Vec<f64>, PlaceError> {
        let n = form.h.nrows;
        self.w.reset(n, n);
        for (d, s) in self.w.data.iter_mut().zip(&form.h.data) {
            *d = T::from_re(*s);
        }
        self.rots.clear();
        self.psi.clear();
        let mut beta = T::from_re(form.beta);
        for (level, &lam) in poles.iter().enumerate() {
            let k = n - level;
            let o = level;
            // Pass 1: rotations from rows 1..k of (W − λI), applied from the right.
            self.m.reset(k, k);
            for c in 0..k {
                for r in 0..k.min(c + 2) {
                    *self.m.at_mut(r, c) = self.w.at(o + r, o + c);
                }
                *self.m.at_mut(c, c) -= lam;
            }
            let first_rot = self.rots.len();
            for i in (1..k).rev() {
                let g = Rot::zeroing(self.m.at(i, i - 1), self.m.at(i, i));
                for r in 0..=i {
                    let (x, y) = g.right(self.m.at(r, i - 1), self.m.at(r, i));
                    *self.m.at_mut(r, i - 1) = x;
                    *self.m.at_mut(r, i) = y;
                }
                self.rots.push(g);
            }
            let rho = self.m.at(0, 0);
            self.psi.push(-(rho / beta));
            if k == 1 {
                break;
            }
            // Pass 2: W ← Qᴴ W Q on the trailing block.
            for (idx, i) in (1..k).rev().enumerate() {
                let g = self.rots[first_rot + idx];
                for r in 0..k {
                    let (x, y) = g.right(self.w.at(o + r, o + i - 1), self.w.at(o + r, o + i));
                    *self.w.at_mut(o + r, o + i - 1) = x;
                    *self.w.at_mut(o + r, o + i) = y;
                }
            }
            for (idx, i) in (1..k).rev().enumerate() {
                let g = self.rots[first_rot + idx];
                for c in 0..k {
                    let (x, y) = g.left_adj(self.w.at(o + i - 1, o + c), self.w.at(o + i, o + c));
                    *self.w.at_mut(o + i - 1, o + c) = x;
                    *self.w.at_mut(o + i, o + c) = y;
                }
            }
            // β₂ = β · (Qᴴ e₁)₂ = β · c of the last rotation (columns 0, 1).
            let g1 = self.rots[self.rots.len() - 1];
            beta *= g1.c;
        }
        // fᵀ = ψᵀ Q_totᴴ: undo the levels from the last to the first.
        let mut f = std::mem::take(&mut self.psi);
        let mut end = self.rots.len();
        for level in (0..n.saturating_sub(1)).rev() {
            let k = n - level;
            let start = end - (k - 1);
            // Q = G_{k−1} ⋯ G_1, stored in that order; Qᴴ = G_1ᴴ ⋯ G_{k−1}ᴴ.
            // Row vector times Qᴴ: apply G_1ᴴ first.
            for idx in (start..end).rev() {
                let i = k - 1 - (idx - start); // plane (i−1, i), local
                let g = self.rots[idx];
                let (x, y) = (f[level + i - 1], f[level + i]);
                // [x, y] Gᴴ with Gᴴ = [[conj(s), −conj(c)], [c, s]]
                let nx = x * g.s.conj() + y * g.c;
                let ny = y * g.s - x * g.c.conj();
                f[level + i - 1] = nx;
                f[level + i] = ny;
            }
            end = start;
        }
        // k = P f, real part.
        let mut gain = vec![0.0; n];
        for (i, gi) in gain.iter_mut().enumerate() {
            let mut s = T::ZERO;
            for j in 0..n {
                s += f[j].scale(form.p.at(i, j));
            }
            *gi = s.re();
        }
        self.psi = f;
        if gain.iter().all(|x| x.is_finite()) {
            Ok(gain)
        } else {
            Err(PlaceError::Breakdown {
                what: "single-input deflation produced a non-finite gain (the pair is \
                       numerically uncontrollable)"
                    .to_string(),
            })
        }
    }
}

/// Condition number of the unit-norm eigenvector matrix of `H + β e₁ fᵀ` for distinct
/// `poles` (upper members only for pairs: `items_upper` with `is_pair` flags), computed
/// from the `f`-independent rows `2..n` by back substitution. The value equals that of
/// `A + b kᵀ` since `P` is orthogonal.
pub(crate) fn eigenvector_condition(form: &HessenbergForm, poles: &[(Complex, bool)]) -> f64 {
    let n = form.h.nrows;
    let mut xr = Dense::<f64>::zeros(n, n);
    let mut col = 0;
    let mut x = vec![Complex::new(0.0, 0.0); n];
    for &(lam, is_pair) in poles {
        if n == 0 {
            break;
        }
        x.iter_mut().for_each(|v| *v = Complex::new(0.0, 0.0));
        x[n - 1] = Complex::new(1.0, 0.0);
        for i in (1..n).rev() {
            let mut s = Complex::new(0.0, 0.0);
            for j in i..n {
                let hij = if i == j {
                    Complex::new(form.h.at(i, j), 0.0) - lam
                } else {
                    Complex::new(form.h.at(i, j), 0.0)
                };
                s += hij * x[j];
            }
            x[i - 1] = -s / form.h.at(i, i - 1);
            let big = x[i - 1].norm();
            if big > 1e100 {
                x.iter_mut().for_each(|v| *v /= big);
            }
        }
        let nrm = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return f64::INFINITY;
        }
        if is_pair {
            // columns √2·Re x, √2·Im x have the singular values of [x, x̄]
            let s = std::f64::consts::SQRT_2 / nrm;
            for i in 0..n {
                *xr.at_mut(i, col) = x[i].re * s;
                *xr.at_mut(i, col + 1) = x[i].im * s;
            }
            col += 2;
        } else {
            for i in 0..n {
                *xr.at_mut(i, col) = x[i].re / nrm;
            }
            col += 1;
        }
    }
    super::kernels::condition_number(&xr)
}
