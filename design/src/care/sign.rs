//! The Hamiltonian matrix of the CARE: distance of its spectrum from the imaginary
//! axis, and its stable invariant subspace by the matrix sign function.

use crate::linalg::symmetric_part;
use faer::linalg::solvers::{DenseSolveCore, SolveLstsq};
use faer::{Mat, MatRef};

use super::{CareError, CareOptions};
use crate::linalg::eigenvalues;

/// Distance of the Hamiltonian spectrum from the imaginary axis, with the tolerances
/// it is judged by.
pub(super) struct HamiltonianGap {
    /// `min |Re λ(H)|` (0 if the stable eigenvalue count is not `n`).
    pub(super) min_abs_real_part: f64,
    /// `100 · 2n · ε · ‖H‖_F`: at or below, eigenvalues are on the axis.
    pub(super) tolerance: f64,
    /// `√ε · ‖H‖_F`: below, a defective axis eigenvalue perturbed by roundoff cannot be
    /// told from a genuine one, so a breakdown is attributed to the axis.
    pub(super) ambiguous_below: f64,
}

impl HamiltonianGap {
    pub(super) fn axis_error(&self, tolerance: f64) -> CareError {
        CareError::HamiltonianEigenvaluesOnImaginaryAxis {
            min_abs_real_part: self.min_abs_real_part,
            tolerance,
        }
    }
}

/// Eigenvalues of the Hamiltonian `[A −G; −Q −Aᵀ]` and their distance to the axis.
pub(super) fn hamiltonian_gap(
    a: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Result<HamiltonianGap, CareError> {
    let n = a.nrows();
    let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    });
    let h_norm = h.norm_l2();
    if !h_norm.is_finite() {
        return Err(CareError::Overflow {
            what: "the scaled Hamiltonian",
        });
    }
    let spectrum = eigenvalues(h.as_ref())?;
    let stable = spectrum.iter().filter(|z| z.re < 0.0).count();
    let min_abs_real_part = if stable == n {
        spectrum
            .iter()
            .map(|z| z.re.abs())
            .fold(f64::INFINITY, f64::min)
    } else {
        0.0
    };
    Ok(HamiltonianGap {
        min_abs_real_part,
        tolerance: 100.0 * (2 * n) as f64 * f64::EPSILON * h_norm,
        ambiguous_below: f64::EPSILON.sqrt() * h_norm,
    })
}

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
