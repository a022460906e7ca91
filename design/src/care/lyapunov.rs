//! Continuous-time Lyapunov equations `AᵀX + XA + Q = 0` by the Bartels–Stewart method.

use crate::linalg::symmetric_part;
use faer::{Mat, MatRef};

use super::schur::{real_schur, RealSchur};
use super::ArgumentError;

/// Why [`solve_lyapunov`] could not return a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LyapunovError {
    /// A matrix argument has the wrong shape (`a` must be square, `q` the same size as
    /// `a`) or a non-finite entry.
    #[error(transparent)]
    Argument(#[from] ArgumentError),
    /// The QR iteration for the real Schur form of `A` did not converge.
    #[error("real Schur iteration did not converge for a {dim}×{dim} matrix")]
    SchurNoConvergence {
        /// Dimension of `A`.
        dim: usize,
    },
    /// The equation is singular to working precision: `A` has eigenvalues `λᵢ, λⱼ` with
    /// `|λᵢ + λⱼ| ≤ ε‖A‖` (for instance an eigenvalue on the imaginary axis, or a pair
    /// `±λ`), or the solution overflows.
    #[error("Lyapunov operator is singular to working precision (A has eigenvalues λi + λj ≈ 0)")]
    Singular,
}

/// Solves the continuous-time Lyapunov equation `AᵀX + XA + Q = 0` for `X`.
///
/// The solution exists and is unique exactly when no two eigenvalues of `A` (counted
/// with multiplicity, a coincidence allowed) satisfy `λᵢ + λⱼ = 0`; in particular when
/// `A` is Hurwitz, in which case `X = ∫₀^∞ e^{Aᵀt} Q e^{At} dt`, and `Q ⪰ 0 ⇒ X ⪰ 0`.
/// `Q` need not be symmetric; if it is exactly symmetric the returned `X` is exactly
/// symmetric too. (Certification use: `P = solve_lyapunov(M, I)` with `M` Hurwitz gives
/// `P ≻ 0` with `MᵀP + PM = −I`.)
///
/// Method (Bartels & Stewart 1972): real Schur form `A = U T Uᵀ`; with `Y = UᵀXU` and
/// `F = −UᵀQU` the equation becomes `TᵀY + YT = F`, solved for the 1×1/2×2 diagonal
/// blocks of `T` in order by forward substitution, each block a Kronecker system of size
/// ≤ 4 solved by Gaussian elimination with complete pivoting; finally `X = U Y Uᵀ`.
/// Backward stable in the sense of the Schur reduction; cost ≈ `30 n³` flops.
/// The relative error of `X` is bounded by about `ε · ‖A‖ / sep`, where
/// `sep = σ_min(I ⊗ Aᵀ + Aᵀ ⊗ I)` (≤ `2 min |Re λ(A)|` for Hurwitz `A`).
///
/// # Errors
/// - [`LyapunovError::Argument`] if `a` is not square, `q` is not `n×n`, or an entry of
///   `a` or `q` is NaN or infinite;
/// - [`LyapunovError::SchurNoConvergence`] if the Schur iteration fails (not observed
///   in practice);
/// - [`LyapunovError::Singular`] if some `λᵢ + λⱼ` vanishes to working precision or
///   the solution is not finite.
pub fn solve_lyapunov(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>, LyapunovError> {
    let n = a.nrows();
    for (which, m) in [("A", a), ("Q", q)] {
        super::check_shape(which, m, n, n)?;
        super::check_finite(which, m)?;
    }
    let symmetric = (0..n).all(|j| (0..j).all(|i| q[(i, j)] == q[(j, i)]));
    lyapunov_unchecked(a, q, symmetric)
}

/// [`solve_lyapunov`] for validated input (square, same size, finite). If `symmetric`,
/// the result is averaged with its transpose.
pub(super) fn lyapunov_unchecked(
    a: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    symmetric: bool,
) -> Result<Mat<f64>, LyapunovError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let RealSchur { t, u } =
        real_schur(a).map_err(|_| LyapunovError::SchurNoConvergence { dim: n })?;
    let mut y = -(u.transpose() * q * &u);
    solve_quasi_triangular(&t, &mut y)?;
    let mut x = &u * &y * u.transpose();
    if symmetric {
        x = symmetric_part(x.as_ref());
    }
    if !x.is_all_finite() {
        return Err(LyapunovError::Singular);
    }
    Ok(x)
}

/// Overwrites `f` with the solution `Y` of `TᵀY + YT = F`, `T` quasi-upper-triangular.
fn solve_quasi_triangular(t: &Mat<f64>, f: &mut Mat<f64>) -> Result<(), LyapunovError> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        let size = if k + 1 < n && t[(k + 1, k)] != 0.0 {
            2
        } else {
            1
        };
        blocks.push((k, size));
        k += size;
    }
    let smin = (f64::EPSILON * t.norm_max()).max(f64::MIN_POSITIVE);
    for &(c0, q) in &blocks {
        for &(r0, p) in &blocks {
            // Right-hand side: F_ij − Σ_{k<i} T_kiᵀ Y_kj − Σ_{l<j} Y_il T_lj.
            let mut rhs = [0.0_f64; 4];
            for b in 0..q {
                for a in 0..p {
                    let mut s = f[(r0 + a, c0 + b)];
                    for r in 0..r0 {
                        s -= t[(r, r0 + a)] * f[(r, c0 + b)];
                    }
                    for c in 0..c0 {
                        s -= f[(r0 + a, c)] * t[(c, c0 + b)];
                    }
                    rhs[a + p * b] = s;
                }
            }
            // Kronecker system (I_q ⊗ T_iiᵀ + T_jjᵀ ⊗ I_p) vec(Y_ij) = vec(rhs).
            let dim = p * q;
            let mut kmat = [[0.0_f64; 4]; 4];
            for b in 0..q {
                for a in 0..p {
                    let row = a + p * b;
                    for a2 in 0..p {
                        kmat[row][a2 + p * b] += t[(r0 + a2, r0 + a)];
                    }
                    for b2 in 0..q {
                        kmat[row][a + p * b2] += t[(c0 + b2, c0 + b)];
                    }
                }
            }
            let sol = solve_small(&mut kmat, &mut rhs, dim, smin)?;
            for b in 0..q {
                for a in 0..p {
                    f[(r0 + a, c0 + b)] = sol[a + p * b];
                }
            }
        }
    }
    Ok(())
}

/// Gaussian elimination with complete pivoting on a `dim×dim` (≤ 4) system; a pivot
/// below `smin` means the system is singular to working precision.
fn solve_small(
    k: &mut [[f64; 4]; 4],
    rhs: &mut [f64; 4],
    dim: usize,
    smin: f64,
) -> Result<[f64; 4], LyapunovError> {
    let mut col_perm = [0usize, 1, 2, 3];
    for step in 0..dim {
        let (mut pr, mut pc, mut best) = (step, step, -1.0);
        for (r, row) in k.iter().enumerate().take(dim).skip(step) {
            for (c, &v) in row.iter().enumerate().take(dim).skip(step) {
                if v.abs() > best {
                    (pr, pc, best) = (r, c, v.abs());
                }
            }
        }
        if best < smin {
            return Err(LyapunovError::Singular);
        }
        k.swap(step, pr);
        rhs.swap(step, pr);
        for row in k.iter_mut() {
            row.swap(step, pc);
        }
        col_perm.swap(step, pc);
        let pivot_row = k[step];
        for r in step + 1..dim {
            let factor = k[r][step] / pivot_row[step];
            for (entry, &p) in k[r].iter_mut().zip(&pivot_row).take(dim).skip(step) {
                *entry -= factor * p;
            }
            rhs[r] -= factor * rhs[step];
        }
    }
    let mut z = [0.0_f64; 4];
    for r in (0..dim).rev() {
        let mut s = rhs[r];
        for c in r + 1..dim {
            s -= k[r][c] * z[c];
        }
        z[r] = s / k[r][r];
    }
    let mut sol = [0.0_f64; 4];
    for (pos, &var) in col_perm.iter().enumerate().take(dim) {
        sol[var] = z[pos];
    }
    Ok(sol)
}
