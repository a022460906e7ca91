//! The linear-quadratic regulator of an agent's nominal augmented plant (docs/model.md §M6).
//!
//! For `(Ā°, B̄°)` (eq. 26) and weights `Q ⪰ 0`, `R ≻ 0`, the gain minimizing
//! `∫ (xᵀQx + uᵀRu) dt` over `ẋ = Ā°x + B̄°u` is `u = Kx` with
//!
//! ```text
//! K = −R⁻¹B̄°ᵀX,   Ā°ᵀX + XĀ° − XB̄°R⁻¹B̄°ᵀX + Q = 0,   Ā° + B̄°K Hurwitz,
//! ```
//!
//! X the stabilizing solution of the CARE, computed by [`crate::care::solve_care`]. The
//! sign is the scheme's convention (the closed loop is `Ā° + B̄°K`); MATLAB's and
//! python-control's `lqr` return `−K` (their loop is `A − BK`). A stabilizing X exists
//! iff (Ā°, B̄°) is stabilizable and (Q, Ā°) has no unobservable mode on the imaginary
//! axis; the solver refuses the rest with a typed [`CareError`].

use crate::care::{solve_care, CareError};
use faer::{Mat, MatRef};

/// `K = −R⁻¹BᵀX`, n_u × n_x, for the stabilizing solution X of the CARE of `(a, b, q, r)`.
///
/// # Errors
/// [`CareError`] from [`solve_care`]: wrong shapes or non-finite entries, Q or R not
/// symmetric, R not positive definite, or no stabilizing solution.
pub fn lqr_gain(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<Mat<f64>, CareError> {
    let solution = solve_care(a, b, q, r)?;
    Ok(-solution.gain)
}

#[cfg(test)]
#[path = "lqr_tests.rs"]
mod tests;
