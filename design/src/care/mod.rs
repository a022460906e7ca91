//! Continuous-time algebraic Riccati equations (CARE) and Lyapunov equations.
//!
//! # The equation
//!
//! For `A ∈ ℝⁿˣⁿ`, `B ∈ ℝⁿˣᵐ`, symmetric `Q ∈ ℝⁿˣⁿ` and symmetric positive definite
//! `R ∈ ℝᵐˣᵐ`, [`solve_care`] computes the *stabilizing* solution `X = Xᵀ` of
//!
//! ```text
//!     AᵀX + XA − X G X + Q = 0,        G = B R⁻¹ Bᵀ  (⪰ 0),
//! ```
//!
//! i.e. the one for which the closed loop `A − G X = A − B K`, `K = R⁻¹BᵀX`, is Hurwitz.
//! It exists, and is then unique, if and only if `(A, B)` is stabilizable and the
//! Hamiltonian matrix
//!
//! ```text
//!     H = [  A   −G  ]
//!         [ −Q   −Aᵀ ]
//! ```
//!
//! has no eigenvalue on the imaginary axis (Zhou, Doyle & Glover, *Robust and Optimal
//! Control*, 1996, Thm. 13.7; `Q` may be indefinite). For `Q = CᵀC ⪰ 0` the second
//! condition means that `(C, A)` has no unobservable mode on the imaginary axis, and
//! `X ⪰ 0`; if `(C, A)` is detectable, `X` is also the unique positive semidefinite
//! solution. The spectrum of `H` is the closed-loop spectrum together with its mirror
//! image `−λ̄`, and the stable invariant subspace of `H` is `range [I; X]`.
//!
//! [`solve_generalized_care`] solves the form with a cross term S and a nonsingular
//! descriptor matrix E, `AᵀXE + EᵀXA − (EᵀXB + S)R⁻¹(BᵀXE + Sᵀ) + Q = 0`, by reduction
//! to this one (`general`).
//!
//! # Method
//!
//! 1. **Validation**: shapes, finiteness, symmetry of `Q` and `R` (to `100 n ε ‖·‖_F`,
//!    then symmetrized), `R ≻ 0` by Cholesky `R = LLᵀ`; `G = WWᵀ` with `W = B L⁻ᵀ`, so `G`
//!    is exactly symmetric positive semidefinite.
//! 2. **Scaling**: `X = ρ X̂` with `ρ` the power of four nearest `√(‖Q‖/‖G‖)`; the
//!    scaled CARE has `Ĝ = ρG`, `Q̂ = Q/ρ` of about equal norm (exact in floating point).
//!    **Balancing** (`balance`): a diagonal change of state coordinates `x = T x̃` by
//!    powers of two, chosen to minimize the Frobenius norm of the Hamiltonian (a
//!    symplectic similarity, so the spectrum and the Hamiltonian structure are kept);
//!    every later step works on `Ã = T⁻¹AT`, `G̃ = T⁻¹ĜT⁻¹`, `Q̃ = TQ̂T`, and
//!    `X̂ = T⁻¹X̃T⁻¹` is exact. Data whose states are in very different units (CAREX
//!    4.4: `‖Ĥ‖_F = 8.6·10¹¹`, balanced `2.5·10⁶`) thereby gets tolerances that reflect
//!    the problem, not the units.
//! 3. **Solvability test** (`axis`): eigenvalues of the balanced `H̃` (faer's QR
//!    algorithm); an eigenvalue is on the imaginary axis to working precision when
//!    `|Re λ| ≤ 2n · ε · ‖H̃‖_F · κ(λ)`, `κ(λ)` its condition number (computed only for
//!    eigenvalues within `100 · 2n · ε · ‖H̃‖_F` of the axis), and the equation then has no
//!    stabilizing solution ([`CareError::HamiltonianEigenvaluesOnImaginaryAxis`], which
//!    names the mode: uncontrollable, unobservable, both, or coupled through an
//!    indefinite `Q`). So a well-conditioned eigenvalue at `|Re λ| = 5·10⁻¹³` (CAREX 2.8,
//!    ε = 10⁻⁶) is solved, and a defective axis eigenvalue, which rounding splits by up
//!    to `O(√ε ‖H̃‖)` but whose `κ` is huge, is refused. If a later step breaks down (no
//!    convergence, unstable closed loop, residual too large) while some
//!    `|Re λ| ≤ √ε ‖H̃‖_F`, that breakdown is reported as the same error.
//! 4. **Matrix sign function** (Roberts 1980; structure-preserving form of Byers 1987):
//!    Newton's iteration `Z ← (Z/c + c Z⁻¹)/2`, `Z₀ = H̃`, run on the symmetric matrix
//!    `W = JZ` (`J = [0 I; −I 0]`) as `W ← (W/c + c·J W⁻¹ J)/2`, symmetrized every step
//!    so every iterate is exactly Hamiltonian. Determinant scaling
//!    `c = |det Z|^{1/2n}` while the relative change exceeds 10⁻²; stop once it is below
//!    `√ε` (plus one quadratically convergent step) or stagnates at roundoff level.
//! 5. **Subspace**: with `S = sign(H̃)`, the stable subspace is `ker(S + I)`, so `X̃`
//!    solves the overdetermined consistent system `[S₁₂; S₂₂ + I] X̃ = −[S₁₁ + I; S₂₁]`,
//!    solved by Householder QR least squares and symmetrized.
//! 6. **Refinement**: Newton–Kleinman steps (Kleinman 1968) in correction form on the
//!    balanced data, `(Ã − G̃X̃)ᵀN + N(Ã − G̃X̃) = −Res(X̃)`, `X̃ ← X̃ + N`, each a Lyapunov
//!    equation solved by [`solve_lyapunov`] (Bartels & Stewart 1972, on a real Schur
//!    form), accepted only while the residual decreases, stopped when it stops
//!    decreasing by at least a factor 2; then `X = ρ T⁻¹X̃T⁻¹`.
//! 7. **Verification**: relative residual (see [`care_relative_residual`]) at most
//!    [`CareOptions::residual_tolerance`] and closed-loop eigenvalues of `A − GX`
//!    strictly in the left half plane.
//!
//! # Failure modes
//!
//! Every failure is a typed [`CareError`]; no input panics. The method needs `(A, B)`
//! stabilizable and `H` free of imaginary-axis eigenvalues; problems *near* those limits
//! (closed-loop eigenvalues within `≈ √ε ‖H‖` of the axis, `‖X‖ ≫ 1/ε`) are
//! ill-conditioned: the residual stays small but the forward error of `X` grows like
//! `ε · cond(CARE)`.
//!
//! # Cost
//!
//! `O(n³)` flops: balancing `O(n²)` per sweep (a few sweeps), the eigenvalue test ≈ `80 n³`
//! (plus ≈ `(16/3)(2n)³` complex flops per eigenvalue within the coarse bound of the
//! axis), each sign step ≈ `16 n³` (typically
//! 6–12 steps), the least-squares solve ≈ `10 n³`, each Newton–Kleinman step ≈ `35 n³`
//! (typically 0–2 steps). Memory `O(n²)`.
//!
//! # References
//! - J. D. Roberts, *Linear model reduction and solution of the algebraic Riccati
//!   equation by use of the sign function*, Int. J. Control 32 (1980) 677–687.
//! - R. Byers, *Solving the algebraic Riccati equation with the matrix sign function*,
//!   Linear Algebra Appl. 85 (1987) 267–279.
//! - D. L. Kleinman, *On an iterative technique for Riccati equation computations*,
//!   IEEE Trans. Autom. Control 13 (1968) 114–115.
//! - R. H. Bartels & G. W. Stewart, *Solution of the matrix equation AX + XB = C*,
//!   Comm. ACM 15 (1972) 820–826.
//! - J. Abels & P. Benner, *CAREX — a collection of benchmark examples for
//!   continuous-time algebraic Riccati equations (version 2.0)*, SLICOT Working Note
//!   1999-14 (test data).

mod axis;
mod balance;
mod general;
mod lyapunov;
mod schur;
mod sign;
#[cfg(test)]
mod tests;

pub use axis::AxisModeCause;
pub use general::{solve_generalized_care, GeneralizedCareSolution};
pub use lyapunov::{solve_lyapunov, LyapunovError};

use crate::linalg::symmetric_part;
use faer::{Mat, MatRef, Side};

use crate::linalg::{eigenvalues, Complex, EigenError};
use axis::hamiltonian_gap;
use balance::Balanced;
use sign::sign_function_solution;

/// The stabilizing solution of a CARE, with its quality measures.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// The stabilizing solution `X` (exactly symmetric).
    pub x: Mat<f64>,
    /// The optimal state-feedback gain `K = R⁻¹BᵀX` (`m×n`); `A − BK` is Hurwitz.
    pub gain: Mat<f64>,
    /// Relative residual of `x`, as defined by [`care_relative_residual`].
    pub relative_residual: f64,
    /// Eigenvalues of the closed loop `A − BR⁻¹BᵀX`, sorted by real then imaginary part;
    /// all have negative real part.
    pub closed_loop_eigenvalues: Vec<Complex>,
    /// Number of Newton sign-function iterations performed.
    pub sign_iterations: usize,
    /// Number of accepted Newton–Kleinman refinement steps.
    pub refinement_steps: usize,
    /// The scaling `ρ` (a power of four) used internally: `X = ρ X̂`.
    pub scaling: f64,
    /// The diagonal of the balancing `T` (powers of two) used internally:
    /// `X̂ = T⁻¹X̃T⁻¹` (see the [module documentation](self), step 2).
    pub state_scaling: Vec<f64>,
}

/// Tuning parameters of [`solve_care_with_options`]; [`Default`] suits almost all uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CareOptions {
    /// Maximum number of sign-function iterations (default 100).
    pub max_sign_iterations: usize,
    /// Maximum number of Newton–Kleinman refinement steps (default 10).
    pub max_refinement_steps: usize,
    /// Largest accepted relative residual of the result (default `1e-10`).
    pub residual_tolerance: f64,
}

impl Default for CareOptions {
    fn default() -> Self {
        Self {
            max_sign_iterations: 100,
            max_refinement_steps: 10,
            residual_tolerance: 1e-10,
        }
    }
}

/// A malformed matrix argument of the Riccati or Lyapunov solver (the checks both run
/// before any arithmetic; [`CareError::Argument`], [`LyapunovError::Argument`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArgumentError {
    /// A matrix has the wrong shape: the required size is stated with each solver.
    #[error("{which} must be {expected_rows}×{expected_cols}, got {rows}×{cols}")]
    DimensionMismatch {
        /// Name of the offending argument (`"A"`, `"B"`, `"Q"`, `"R"` or `"X"`).
        which: &'static str,
        /// Required number of rows.
        expected_rows: usize,
        /// Required number of columns.
        expected_cols: usize,
        /// Actual number of rows.
        rows: usize,
        /// Actual number of columns.
        cols: usize,
    },
    /// An input entry is NaN or infinite.
    #[error("{which} has a non-finite entry")]
    NonFinite {
        /// Name of the offending argument.
        which: &'static str,
    },
}

/// Why [`solve_care`] (or [`care_relative_residual`]) could not return a result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CareError {
    /// A matrix argument has the wrong shape (`A` is `n×n`, `B` is `n×m`, `Q` is `n×n`,
    /// `R` is `m×m`, and `X`, for [`care_relative_residual`], is `n×n`) or a non-finite
    /// entry.
    #[error(transparent)]
    Argument(#[from] ArgumentError),
    /// `Q` or `R` is not symmetric: `‖M − Mᵀ‖_F > tolerance`.
    #[error("{which} is not symmetric: ‖M − Mᵀ‖_F = {asymmetry:e} > {tolerance:e}")]
    NotSymmetric {
        /// Name of the offending argument (`"Q"` or `"R"`).
        which: &'static str,
        /// `‖M − Mᵀ‖_F`.
        asymmetry: f64,
        /// The scaled tolerance `100 · max(n, 1) · ε · ‖M‖_F`.
        tolerance: f64,
    },
    /// An argument of [`solve_generalized_care`] has the wrong shape.
    #[error("{which} must be {}×{}, got {}×{}", expected.0, expected.1, found.0, found.1)]
    GeneralShape {
        /// `"A"`, `"B"`, `"R"`, `"S"` or `"E"`.
        which: &'static str,
        /// The shape it must have.
        expected: (usize, usize),
        /// The shape it has.
        found: (usize, usize),
    },
    /// An argument of [`solve_generalized_care`] has a non-finite entry.
    #[error("{which} has a non-finite entry")]
    GeneralNotFinite {
        /// The argument.
        which: &'static str,
    },
    /// `E` of the generalized CARE is singular to working precision
    /// (`σ_min/σ_max ≤ n·ε`): a descriptor system, which the reduction to a standard
    /// CARE cannot solve.
    #[error(
        "E is singular to working precision (σ_min/σ_max = {reciprocal_condition:e}); the \
         generalized CARE is solved only for nonsingular E"
    )]
    SingularE {
        /// `σ_min(E)/σ_max(E)`.
        reciprocal_condition: f64,
    },
    /// The Cholesky factorization of `R` failed: `R` is not positive definite.
    #[error("R is not positive definite")]
    RNotPositiveDefinite,
    /// The Hamiltonian matrix has an eigenvalue on the imaginary axis to working
    /// precision, so no stabilizing solution exists (or the problem is within roundoff
    /// of one without): `(A, B)` has an uncontrollable mode or `(Q, A)` an unobservable
    /// mode on the imaginary axis, or an indefinite `Q` puts the Hamiltonian there.
    #[error(
        "no stabilizing solution: the Hamiltonian eigenvalues ±{min_abs_real_part:.3e} ± \
         {frequency:.6e}i are on the imaginary axis to working precision (|Re λ| ≤ \
         {tolerance:.3e}, the rounding bound scaled by the eigenvalue's condition number): \
         {cause} at frequency ω = {frequency:.6e}"
    )]
    HamiltonianEigenvaluesOnImaginaryAxis {
        /// `|Re λ|` of the critical eigenvalue of the (balanced, scaled) Hamiltonian.
        min_abs_real_part: f64,
        /// The bound it was compared with: `2n ε ‖H̃‖_F κ(λ)`, or `√ε ‖H̃‖_F` when a
        /// later step broke down near the axis.
        tolerance: f64,
        /// `ω = |Im λ|` of that eigenvalue: the frequency of the mode on the axis, in
        /// the reciprocal time unit of `A`.
        frequency: f64,
        /// Which property of the data puts the eigenvalue there.
        cause: AxisModeCause,
    },
    /// The stable invariant subspace of the Hamiltonian is not of the form `range [I; X]`:
    /// `(A, B)` is not stabilizable (an uncontrollable mode in the open right half
    /// plane); the computed candidate leaves the closed loop unstable.
    #[error(
        "(A, B) is not stabilizable: the closed loop of the computed solution has \
         spectral abscissa {closed_loop_spectral_abscissa:e} ≥ 0"
    )]
    NotStabilizable {
        /// `max Re λ(A − GX)` of the best candidate (`+∞` if none could be formed).
        closed_loop_spectral_abscissa: f64,
    },
    /// The sign-function iteration did not converge.
    #[error("matrix sign iteration did not converge in {iterations} iterations")]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
    },
    /// The refined solution still violates the equation by more than the tolerance.
    #[error("relative residual {relative_residual:e} exceeds the tolerance {tolerance:e}")]
    InaccurateSolution {
        /// Relative residual reached.
        relative_residual: f64,
        /// [`CareOptions::residual_tolerance`].
        tolerance: f64,
    },
    /// An intermediate quantity overflowed (data near the limits of `f64`); rescale the
    /// problem (e.g. states or time) and retry.
    #[error("{what} overflowed; rescale the data")]
    Overflow {
        /// The quantity that overflowed.
        what: &'static str,
    },
    /// An eigenvalue computation (faer's QR algorithm) failed.
    #[error(transparent)]
    Eigen(#[from] EigenError),
}

/// Solves `AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0` for its stabilizing solution, with
/// [`CareOptions::default`]. See the [module documentation](self) for the mathematics.
///
/// Shapes: `a` is `n×n`, `b` is `n×m`, `q` is `n×n` symmetric, `r` is `m×m` symmetric
/// positive definite (`n = 0` and `m = 0` are allowed; with `m = 0` the CARE is the
/// Lyapunov equation `AᵀX + XA + Q = 0` and needs `A` Hurwitz).
///
/// # Errors
/// [`CareError::Argument`] (a wrong shape or a non-finite entry),
/// [`CareError::NotSymmetric`], [`CareError::RNotPositiveDefinite`] for invalid input;
/// [`CareError::HamiltonianEigenvaluesOnImaginaryAxis`] and
/// [`CareError::NotStabilizable`] when no stabilizing solution exists;
/// [`CareError::NoConvergence`], [`CareError::InaccurateSolution`],
/// [`CareError::Overflow`] and [`CareError::Eigen`] for numerical breakdown.
pub fn solve_care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<CareSolution, CareError> {
    solve_care_with_options(a, b, q, r, &CareOptions::default())
}

/// [`solve_care`] with explicit [`CareOptions`].
///
/// # Errors
/// As [`solve_care`].
pub fn solve_care_with_options(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &CareOptions,
) -> Result<CareSolution, CareError> {
    let data = CareData::new(a, b, q, r)?;
    let n = data.n;
    if n == 0 {
        return Ok(CareSolution {
            x: Mat::zeros(0, 0),
            gain: Mat::zeros(data.w.ncols(), 0),
            relative_residual: 0.0,
            closed_loop_eigenvalues: Vec::new(),
            sign_iterations: 0,
            refinement_steps: 0,
            scaling: 1.0,
            state_scaling: Vec::new(),
        });
    }
    let balanced = balance::balance(a, data.g_hat.as_ref(), data.q_hat.as_ref());
    let w_balanced = balance::rows_divided(&balanced.t, (&data.w * data.rho.sqrt()).as_ref());
    let gap = hamiltonian_gap(
        balanced.a.as_ref(),
        balanced.g.as_ref(),
        balanced.q.as_ref(),
    )?;
    let axis_error = |tolerance| {
        gap.axis_error(
            tolerance,
            balanced.a.as_ref(),
            w_balanced.as_ref(),
            balanced.q.as_ref(),
        )
    };
    if let Some(tolerance) = gap.on_axis {
        return Err(axis_error(tolerance));
    }
    match solve_validated(a, &data, &balanced, w_balanced.as_ref(), options) {
        // A breakdown while H has eigenvalues within √ε‖H‖ of the imaginary axis is
        // attributed to them: the problem is within roundoff of having such eigenvalues.
        Err(
            CareError::NoConvergence { .. }
            | CareError::NotStabilizable { .. }
            | CareError::InaccurateSolution { .. },
        ) if gap.min_abs_real_part <= gap.ambiguous_below => Err(axis_error(gap.ambiguous_below)),
        result => result,
    }
}

/// Steps 4–7 of the method for validated, scaled data and its balanced form
/// (`w_balanced` = `T⁻¹ W √ρ`, so `G̃ = W̃W̃ᵀ`).
fn solve_validated(
    a: MatRef<'_, f64>,
    data: &CareData,
    balanced: &Balanced,
    w_balanced: MatRef<'_, f64>,
    options: &CareOptions,
) -> Result<CareSolution, CareError> {
    let (x0, sign_iterations) =
        sign_function_solution(balanced.a.as_ref(), &balanced.g, &balanced.q, options)?;
    if !x0.is_all_finite() {
        return Err(CareError::NotStabilizable {
            closed_loop_spectral_abscissa: f64::INFINITY,
        });
    }
    let rho = data.rho;
    let scaled = ResidualParts {
        a: balanced.a.as_ref(),
        w: w_balanced,
        q: balanced.q.as_ref(),
    };
    let (x_balanced, refinement_steps) = newton_kleinman(&scaled, x0, options.max_refinement_steps);
    let x = balance::unbalanced_solution(&balanced.t, x_balanced.as_ref()) * rho;
    if !x.is_all_finite() {
        return Err(CareError::Overflow {
            what: "the solution X in the original coordinates",
        });
    }

    let parts = ResidualParts {
        a,
        w: data.w.as_ref(),
        q: data.q.as_ref(),
    };
    let relative_residual = parts.relative_residual(x.as_ref());
    // K = R⁻¹BᵀX = L⁻ᵀ Wᵀ X; the closed loop is A − BK = A − GX.
    let mut gain = data.w.transpose() * &x;
    data.chol_l
        .transpose()
        .solve_upper_triangular_in_place(gain.as_mut());
    let closed_loop = a - &data.w * (data.w.transpose() * &x);
    let closed_loop_eigenvalues = eigenvalues(closed_loop.as_ref())?;
    let abscissa = closed_loop_eigenvalues
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(CareError::NotStabilizable {
            closed_loop_spectral_abscissa: abscissa,
        });
    }
    let within_tolerance = matches!(
        relative_residual.partial_cmp(&options.residual_tolerance),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    );
    if !within_tolerance {
        return Err(CareError::InaccurateSolution {
            relative_residual,
            tolerance: options.residual_tolerance,
        });
    }
    Ok(CareSolution {
        x,
        gain,
        relative_residual,
        closed_loop_eigenvalues,
        sign_iterations,
        refinement_steps,
        scaling: rho,
        state_scaling: balanced.t.clone(),
    })
}

/// Relative residual of a candidate solution `x` of the CARE:
///
/// ```text
///     ‖AᵀX + XA − XGX + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F),   G = BR⁻¹Bᵀ,
/// ```
///
/// a backward-error-like measure in `[0, 1]` (0 when the denominator vanishes).
/// A backward stable solver achieves a small multiple of `n ε`.
///
/// # Errors
/// The input validation errors of [`solve_care`] ([`CareError::Argument`],
/// [`CareError::NotSymmetric`],
/// [`CareError::RNotPositiveDefinite`], [`CareError::Overflow`]); `x` must be finite and
/// `n×n` but need not be symmetric. If the residual itself overflows the result is
/// NaN or infinite.
pub fn care_relative_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
) -> Result<f64, CareError> {
    let data = CareData::new(a, b, q, r)?;
    check_shape("X", x, data.n, data.n)?;
    check_finite("X", x)?;
    let parts = ResidualParts {
        a,
        w: data.w.as_ref(),
        q: data.q.as_ref(),
    };
    Ok(parts.relative_residual(x))
}

/// Validated CARE data: symmetrized `Q`, Cholesky factor `L` of `R`, `W = B L⁻ᵀ`
/// (so `G = WWᵀ`), and the scaled `Ĝ = ρG`, `Q̂ = Q/ρ`.
struct CareData {
    n: usize,
    q: Mat<f64>,
    chol_l: Mat<f64>,
    w: Mat<f64>,
    rho: f64,
    g_hat: Mat<f64>,
    q_hat: Mat<f64>,
}

impl CareData {
    fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
    ) -> Result<Self, CareError> {
        let n = a.nrows();
        let m = b.ncols();
        check_shape("A", a, n, n)?;
        check_shape("B", b, n, m)?;
        check_shape("Q", q, n, n)?;
        check_shape("R", r, m, m)?;
        for (which, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
            check_finite(which, mat)?;
        }
        let q = symmetrized("Q", q)?;
        let r = symmetrized("R", r)?;
        let chol_l = if m == 0 {
            Mat::zeros(0, 0)
        } else {
            let llt = r
                .llt(Side::Lower)
                .map_err(|_| CareError::RNotPositiveDefinite)?;
            llt.L().to_owned()
        };
        // Wᵀ = L⁻¹ Bᵀ.
        let mut wt = b.transpose().to_owned();
        chol_l.solve_lower_triangular_in_place(wt.as_mut());
        let w = wt.transpose().to_owned();
        if !chol_l.is_all_finite() {
            return Err(CareError::RNotPositiveDefinite);
        }
        if !w.is_all_finite() {
            return Err(CareError::Overflow { what: "B R^(-1/2)" });
        }
        let g = &w * w.transpose();
        let (q_norm, g_norm) = (q.norm_l2(), g.norm_l2());
        if !(q_norm.is_finite() && g_norm.is_finite() && a.norm_l2().is_finite()) {
            return Err(CareError::Overflow {
                what: "the norm of A, G or Q",
            });
        }
        let rho = scaling_factor(q_norm, g_norm);
        let g_hat = g * rho;
        let q_hat = &q * (1.0 / rho);
        Ok(Self {
            n,
            q,
            chol_l,
            w,
            rho,
            g_hat,
            q_hat,
        })
    }
}

fn check_shape(
    which: &'static str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ArgumentError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(ArgumentError::DimensionMismatch {
            which,
            expected_rows: rows,
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

fn check_finite(which: &'static str, m: MatRef<'_, f64>) -> Result<(), ArgumentError> {
    if m.is_all_finite() {
        Ok(())
    } else {
        Err(ArgumentError::NonFinite { which })
    }
}

/// `(M + Mᵀ)/2` after checking `‖M − Mᵀ‖_F ≤ 100 · max(n, 1) · ε · ‖M‖_F`.
fn symmetrized(which: &'static str, m: MatRef<'_, f64>) -> Result<Mat<f64>, CareError> {
    let asymmetry = (m - m.transpose()).norm_l2();
    let tolerance = 100.0 * m.nrows().max(1) as f64 * f64::EPSILON * m.norm_l2();
    if asymmetry > tolerance {
        return Err(CareError::NotSymmetric {
            which,
            asymmetry,
            tolerance,
        });
    }
    Ok(symmetric_part(m))
}

/// The power of four nearest `√(‖Q‖/‖G‖)` (1 if either norm vanishes). A power of
/// four keeps both `ρ` and `√ρ` exact, so scaling introduces no rounding.
fn scaling_factor(q_norm: f64, g_norm: f64) -> f64 {
    if q_norm > 0.0 && g_norm > 0.0 {
        let half_exponent = (0.25 * (q_norm.log2() - g_norm.log2())).round();
        // Keep the scaled data well inside the floating-point range.
        4.0_f64.powi(half_exponent.clamp(-250.0, 250.0) as i32)
    } else {
        1.0
    }
}

/// The CARE in factored form `G = WWᵀ`, for residual evaluation.
struct ResidualParts<'a> {
    a: MatRef<'a, f64>,
    w: MatRef<'a, f64>,
    q: MatRef<'a, f64>,
}

impl ResidualParts<'_> {
    /// Residual `AᵀX + XA − XGX + Q` and the norms `‖AᵀX‖ + ‖XA‖ + ‖XGX‖ + ‖Q‖`.
    fn residual(&self, x: MatRef<'_, f64>) -> (Mat<f64>, f64) {
        let atx = self.a.transpose() * x;
        let xa = x * self.a;
        let xw = x * self.w;
        let wtx = self.w.transpose() * x;
        let xgx = &xw * &wtx;
        let res = &atx + &xa - &xgx + self.q;
        let scale = atx.norm_l2() + xa.norm_l2() + xgx.norm_l2() + self.q.norm_l2();
        (res, scale)
    }

    fn relative_residual(&self, x: MatRef<'_, f64>) -> f64 {
        let (res, scale) = self.residual(x);
        if scale == 0.0 {
            0.0
        } else {
            res.norm_l2() / scale
        }
    }
}

/// Newton–Kleinman refinement in correction form; returns the best iterate and the
/// number of accepted steps.
fn newton_kleinman(parts: &ResidualParts<'_>, x0: Mat<f64>, max_steps: usize) -> (Mat<f64>, usize) {
    let mut x = x0;
    let (mut res, _) = parts.residual(x.as_ref());
    let mut res_norm = res.norm_l2();
    let mut accepted = 0;
    for _ in 0..max_steps {
        if res_norm == 0.0 {
            break;
        }
        let closed_loop = parts.a - parts.w * (parts.w.transpose() * &x);
        let sym_res = symmetric_part(res.as_ref());
        let Ok(correction) =
            lyapunov::lyapunov_unchecked(closed_loop.as_ref(), sym_res.as_ref(), true)
        else {
            break;
        };
        let candidate = &x + &correction;
        let (cand_res, _) = parts.residual(candidate.as_ref());
        let cand_norm = cand_res.norm_l2();
        if cand_norm.is_nan() || cand_norm >= res_norm {
            break;
        }
        let enough_progress = cand_norm <= 0.5 * res_norm;
        x = candidate;
        res = cand_res;
        res_norm = cand_norm;
        accepted += 1;
        if !enough_progress {
            break;
        }
    }
    (x, accepted)
}
