//! The generalized CARE with a cross term and a descriptor matrix (the form MATLAB's
//! `care`/`icare` and scipy's `solve_continuous_are` accept):
//!
//! ```text
//!     AᵀXE + EᵀXA − (EᵀXB + S) R⁻¹ (BᵀXE + Sᵀ) + Q = 0,
//! ```
//!
//! stabilizing when the pencil `(A − BK, E)`, `K = R⁻¹(BᵀXE + Sᵀ)`, has all its
//! eigenvalues in the open left half plane.
//!
//! **Reduction** (E nonsingular). With `X̃ = EᵀXE`, `Â = E⁻¹A`, `B̂ = E⁻¹B`
//! (`AᵀXE = ÂᵀX̃`, `EᵀXB = X̃B̂`) the equation is the CARE with cross term
//! `ÂᵀX̃ + X̃Â − (X̃B̂ + S)R⁻¹(B̂ᵀX̃ + Sᵀ) + Q = 0`, and with `A_s = Â − B̂R⁻¹Sᵀ`,
//! `Q_s = Q − SR⁻¹Sᵀ` it is the standard CARE `A_sᵀX̃ + X̃A_s − X̃B̂R⁻¹B̂ᵀX̃ + Q_s = 0`,
//! solved by [`super::solve_care`]; then `X = E⁻ᵀX̃E⁻¹` and `K = R⁻¹(B̂ᵀX̃ + Sᵀ)`. The
//! closed-loop pencil's eigenvalues are those of `A_s − B̂R⁻¹B̂ᵀX̃ = E⁻¹(A − BK)`. E is
//! factored once (LU with partial pivoting) and refused when
//! `σ_min(E) ≤ n·ε·σ_max(E)` ([`CareError::SingularE`]): a singular E (a genuine
//! descriptor system) needs a pencil method this reduction does not have. The
//! residual is measured on the original equation.

use super::{solve_care, CareError};
use crate::linalg::{eigenvalues, Complex};
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};

/// The stabilizing solution of the generalized CARE.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralizedCareSolution {
    /// X (exactly symmetric).
    pub x: Mat<f64>,
    /// `K = R⁻¹(BᵀXE + Sᵀ)`, m × n; `(A − BK, E)` is stable.
    pub gain: Mat<f64>,
    /// `‖Res(X)‖_F / (‖AᵀXE‖_F + ‖EᵀXA‖_F + ‖(EᵀXB + S)R⁻¹(BᵀXE + Sᵀ)‖_F + ‖Q‖_F)`.
    pub relative_residual: f64,
    /// Eigenvalues of `E⁻¹(A − BK)`, sorted; all in the open left half plane.
    pub closed_loop_eigenvalues: Vec<Complex>,
}

fn shape(
    which: &'static str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), CareError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(CareError::GeneralShape {
            which,
            expected: (rows, cols),
            found: (m.nrows(), m.ncols()),
        });
    }
    if (0..rows).any(|i| (0..cols).any(|j| !m[(i, j)].is_finite())) {
        return Err(CareError::GeneralNotFinite { which });
    }
    Ok(())
}

/// Solves `AᵀXE + EᵀXA − (EᵀXB + S)R⁻¹(BᵀXE + Sᵀ) + Q = 0` for its stabilizing
/// solution; `s = None` is `S = 0`, `e = None` is `E = I`.
///
/// # Errors
/// [`CareError::GeneralShape`] / [`CareError::GeneralNotFinite`] for a wrong shape or a
/// non-finite entry of S or E, [`CareError::SingularE`], [`CareError::RNotPositiveDefinite`],
/// and every error of [`solve_care`] on the reduced equation.
pub fn solve_generalized_care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: Option<MatRef<'_, f64>>,
    e: Option<MatRef<'_, f64>>,
) -> Result<GeneralizedCareSolution, CareError> {
    let (n, m) = (a.nrows(), b.ncols());
    shape("A", a, n, n)?;
    shape("B", b, n, m)?;
    shape("R", r, m, m)?;
    let s = match s {
        Some(s) => {
            shape("S", s, n, m)?;
            s.to_owned()
        }
        None => Mat::zeros(n, m),
    };
    let e = match e {
        Some(e) => {
            shape("E", e, n, n)?;
            e.to_owned()
        }
        None => Mat::identity(n, n),
    };
    if n > 0 {
        let sv = e.singular_values().map_err(|_| CareError::SingularE {
            reciprocal_condition: 0.0,
        })?;
        let reciprocal_condition = sv[n - 1] / sv[0];
        // NaN (a failed SVD entry) is singular too.
        let regular = reciprocal_condition > n as f64 * f64::EPSILON;
        if !regular {
            return Err(CareError::SingularE {
                reciprocal_condition,
            });
        }
    }
    let r_sym = Mat::from_fn(m, m, |i, j| 0.5 * (r[(i, j)] + r[(j, i)]));
    let r_chol = r_sym
        .llt(Side::Lower)
        .map_err(|_| CareError::RNotPositiveDefinite)?;
    let e_lu = e.partial_piv_lu();
    let a_hat = e_lu.solve(a);
    let b_hat = e_lu.solve(b);
    // R⁻¹Sᵀ, m × n.
    let r_inv_st = r_chol.solve(s.transpose());
    let a_s = &a_hat - &b_hat * &r_inv_st;
    let q_s = q.to_owned() - &s * &r_inv_st;
    let q_s = Mat::from_fn(n, n, |i, j| 0.5 * (q_s[(i, j)] + q_s[(j, i)]));
    let reduced = solve_care(a_s.as_ref(), b_hat.as_ref(), q_s.as_ref(), r_sym.as_ref())?;
    let x_tilde = reduced.x;
    // X = E⁻ᵀ X̃ E⁻¹: solve Eᵀ Y = X̃, then X = Y E⁻¹ = (E⁻ᵀ Yᵀ)ᵀ.
    let y = e_lu.solve_transpose(&x_tilde);
    let x = e_lu.solve_transpose(y.transpose()).transpose().to_owned();
    let x = Mat::from_fn(n, n, |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
    let gain = r_chol.solve(b_hat.transpose() * &x_tilde + s.transpose());
    // The residual of the original equation.
    let axe = a.transpose() * &x * &e;
    let exa = e.transpose() * &x * a;
    let coupling = e.transpose() * &x * b + &s;
    let quadratic = &coupling * r_chol.solve(coupling.transpose());
    let residual = &axe + &exa - &quadratic + q;
    let scale = axe.norm_l2() + exa.norm_l2() + quadratic.norm_l2() + q.norm_l2();
    let relative_residual = if scale > 0.0 {
        residual.norm_l2() / scale
    } else {
        residual.norm_l2()
    };
    let closed = e_lu.solve(a.to_owned() - b * &gain);
    let closed_loop_eigenvalues = eigenvalues(closed.as_ref())?;
    Ok(GeneralizedCareSolution {
        x,
        gain,
        relative_residual,
        closed_loop_eigenvalues,
    })
}
