//! The stable invariant subspace of the CARE's Hamiltonian by the matrix sign function,
//! and the solution `X` it defines.

use crate::linalg::symmetric_part;
use faer::linalg::solvers::{DenseSolveCore, SolveLstsq};
use faer::{Mat, MatRef};

use super::{CareError, CareOptions};

/// Steps 4–5 of the method (see the module documentation of [`super`]): Newton's sign
/// iteration on `W = JH`, then `X` from the least-squares solution of
/// `(S + I) [I; X] = 0`, symmetrized. Returns `X` (possibly non-finite when the stable
/// subspace is not a graph) and the number of iterations.
///
/// # Errors
/// [`CareError::NoConvergence`] if the iteration does not converge, meets a singular
/// iterate or overflows.
pub(super) fn sign_function_solution(
    a: MatRef<'_, f64>,
    g: &Mat<f64>,
    q: &Mat<f64>,
    options: &CareOptions,
) -> Result<(Mat<f64>, usize), CareError> {
    let n = a.nrows();
    let nn = 2 * n;
    // W₀ = J H = [−Q −Aᵀ; −A G], symmetric.
    let mut w = Mat::from_fn(nn, nn, |i, j| match (i < n, j < n) {
        (true, true) => -q[(i, j)],
        (true, false) => -a[(j - n, i)],
        (false, true) => -a[(i - n, j)],
        (false, false) => g[(i - n, j - n)],
    });
    let sqrt_eps = f64::EPSILON.sqrt();
    let mut previous_change = f64::INFINITY;
    let mut finishing = false;
    let mut iterations = 0;
    loop {
        if iterations >= options.max_sign_iterations {
            return Err(CareError::NoConvergence { iterations });
        }
        iterations += 1;
        let lu = w.partial_piv_lu();
        let log_abs_det: f64 = (0..nn).map(|i| lu.U()[(i, i)].abs().ln()).sum();
        if !log_abs_det.is_finite() {
            // Singular iterate: an eigenvalue of the iterate at (numerically) zero.
            return Err(CareError::NoConvergence { iterations });
        }
        let v = lu.inverse();
        // Determinant scaling c = |det Z|^{1/2n} (det J = 1, so det W = det Z).
        let c = if previous_change > 1e-2 {
            (log_abs_det / nn as f64).exp()
        } else {
            1.0
        };
        // J V J = [−V₂₂ V₂₁; V₁₂ −V₁₁] for V = W⁻¹.
        let jvj = Mat::from_fn(nn, nn, |i, j| {
            let vij = |r: usize, s: usize| 0.5 * (v[(r, s)] + v[(s, r)]);
            match (i < n, j < n) {
                (true, true) => -vij(i + n, j + n),
                (true, false) => vij(i + n, j - n),
                (false, true) => vij(i - n, j + n),
                (false, false) => -vij(i - n, j - n),
            }
        });
        let mut next = (&w * (0.5 / c)) + (&jvj * (0.5 * c));
        next = symmetric_part(next.as_ref());
        if !next.is_all_finite() {
            return Err(CareError::NoConvergence { iterations });
        }
        let change = (&next - &w).norm_l2() / next.norm_l2();
        w = next;
        if finishing {
            break;
        }
        if change <= sqrt_eps {
            finishing = true;
        } else if change < 1e-4 && change > 0.5 * previous_change {
            // Stagnation at roundoff level.
            break;
        }
        previous_change = change;
    }
    // S = −J W = [−W₂₁ −W₂₂; W₁₁ W₁₂]; solve [S₁₂; S₂₂ + I] X = −[S₁₁ + I; S₂₁].
    let lhs = Mat::from_fn(nn, n, |i, j| {
        if i < n {
            -w[(i + n, j + n)]
        } else {
            w[(i - n, j + n)] + f64::from(u8::from(i - n == j))
        }
    });
    let mut rhs = Mat::from_fn(nn, n, |i, j| {
        if i < n {
            w[(i + n, j)] - f64::from(u8::from(i == j))
        } else {
            -w[(i - n, j)]
        }
    });
    lhs.qr().solve_lstsq_in_place(rhs.as_mut());
    let x = rhs.subrows(0, n);
    Ok((symmetric_part(x), iterations))
}
