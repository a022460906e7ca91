//! Pole placement: robust multi-input eigenstructure assignment and single-input
//! (per-axis) placement.
//!
//! Convention throughout: state feedback `u = K x`, closed loop `A + B K` (plus sign).
//! Requested poles are a list of complex numbers, closed under conjugation (every
//! non-real pole's conjugate present with the same multiplicity, matched to a relative
//! `1e-12`; the pair is then treated as exactly conjugate using the member with positive
//! imaginary part) and finite. Gains are always real.
//!
//! # Robust multi-input placement ([`place`], [`place_with`])
//!
//! Kautsky, Nichols & Van Dooren, "Robust pole assignment in linear state feedback",
//! Int. J. Control 41 (1985), method 0, the algorithm behind `scipy.signal.place_poles`'s
//! `KNV0` option (whose implementation, unlike this one, rejects complex poles):
//!
//! 1. SVD `B = [U₀ U₁] [Σ_r 0; 0 0] [V_r V₂]ᵀ`, rank `r` (singular values above
//!    `max(n, m)·ε·σ₁`). `B K = M − A` is solvable iff `U₁ᵀ (M − A) = 0`, with
//!    `K = V_r Σ_r⁻¹ U₀ᵀ (M − A)`.
//! 2. For each distinct pole `λ_j`, an orthonormal basis `S_j` (`n × r`) of the null space
//!    of `U₁ᵀ (A − λ_j I)` (full QR of its adjoint): the admissible closed-loop
//!    eigenvectors for `λ_j`. Repeated poles (multiplicity `≤ r`) share `S_j` and get
//!    independent vectors from it, so the closed loop stays diagonalizable.
//! 3. Choose unit eigenvectors `x_j ∈ span S_j` making `X = [x_1 … x_n]` well conditioned:
//!    greedy start (each column as far as possible from the span of the previous ones),
//!    then sweeps of coordinate ascent on `|det X|`. Replacing column `j` multiplies
//!    `det X` by `r_j x` (`r_j` = row `j` of `X⁻¹`), maximised over unit `x ∈ span S_j` by
//!    `x ∝ S_j S_jᴴ r_jᴴ`. For a conjugate pair (`x`, `x̄` in columns `j, j+1`) the factor
//!    is `|r_j x|² − |r_j x̄|²`, a Hermitian form in the coordinates of `x`, maximised in
//!    modulus exactly by its extreme eigenvector (a 2×2 eigenproblem). `X⁻¹` is kept
//!    current by rank-one/rank-two Sherman–Morrison updates, `O(n²)` per column. Sweeps
//!    stop when `|det X|` grows by less than [`PlaceOptions::tolerance`] (relative) or
//!    after [`PlaceOptions::max_iterations`] sweeps.
//! 4. With the real form `X_r` (a pair contributes `Re x, Im x`) and `Λ_r` (a pair
//!    `a ± ib` contributes `[[a, b], [−b, a]]`), `M = X_r Λ_r X_r⁻¹` is real and
//!    `K = V_r Σ_r⁻¹ U₀ᵀ (X_r Λ_r − A X_r) X_r⁻¹`, computed by an LU solve with `X_r`.
//!
//! When `rank B = 1` there is no eigenvector freedom, and the gain is computed by the
//! single-input method below (applied to `σ₁ u₁`, then `K = v₁ kᵀ`), which is more
//! accurate than inverting the eigenvector matrix.
//!
//! Controllability is checked first by the staircase algorithm (Van Dooren 1981): the
//! orthogonal block-Hessenberg reduction of `(A, B)`, with rank decisions by SVD at the
//! tolerance `(n + m)·ε·max(‖A‖_F, ‖B‖_F)`. If it stops early, the eigenvalues of the
//! trailing block are the uncontrollable modes and are reported.
//!
//! # Single-input placement ([`place_single_input`])
//!
//! The pair is reduced to controller-Hessenberg form `H = Pᵀ A P`, `Pᵀ b = β e₁` by
//! Householder reflections (the subdiagonal entries double as the controllability test).
//! Poles are then deflated one at a time by unitary Givens sweeps: for pole `λ`, the
//! eigenvector of `H + β e₁ fᵀ` is determined by the `f`-independent rows `2..n`, a
//! rotation sequence maps it to `e₁`, the first entry of the transformed gain is fixed so
//! that `λ` splits off, and the trailing `(n−1)`-order pair is again in
//! controller-Hessenberg form. This is the deflation scheme of Miminis & Paige,
//! "An algorithm for pole assignment of time invariant linear systems", Int. J. Control 35
//! (1982), and Petkov, Christov & Konstantinov, IEEE TAC 29 (1984); it uses only unitary
//! transformations (no characteristic polynomial, no controllability matrix). Complex
//! pairs are deflated in complex arithmetic; the gain is unique for a single input, hence
//! real for a conjugation-closed set, and its rounding-level imaginary part is dropped.
//! Any multiplicity is allowed: the closed loop is then non-derogatory (one Jordan block
//! per distinct pole), so repeated poles are placed exactly in exact arithmetic but are
//! computed with the usual `ε^{1/k}` sensitivity of a `k`-fold defective eigenvalue.
//!
//! # Per-axis placement ([`place_per_axis`])
//!
//! The augmented plant of the paper (eqs. 24–26, docs/model.md §M6) with nominal agent
//! `p'' = γ₁ p + γ₂ v + γ₃ u` per axis is, after the state permutation
//! [`axis_permutation`], `n` identical single-input blocks of order `k = m + 3`:
//! state `(p, v, z₀ … z_m)`,
//! `A_axis = [[0, 1, 0], [γ₁, γ₂, 0], [e_{m+1}, 0, ξ]]`, `B_axis = [0; γ₃; 0]`.
//! [`place_per_axis`] splits the `n·k` requested poles into `n` valid groups, places each
//! with the single-input method, and [`assemble_block_gain`] builds the full
//! `n × (2n + n(m+1))` gain.
//!
//! # Balanced coordinates
//!
//! The closed loops these methods produce are often badly scaled: on the paper's
//! augmented plant with path order `m` the gain entries grow like `|λ|^{m+3}`, and a gain
//! designed in the plant's own coordinates then misses its poles by far more than the
//! problem's conditioning forces (relative error 1.7 at `m = 6` for the robust method,
//! an unstable loop from `m = 8`). Every method therefore works in two steps:
//!
//! 1. the gain `K₀` is designed in the given coordinates; if it misses its poles by more
//!    than `1e-9` relative (gains at least that accurate are kept unchanged),
//! 2. the closed loop `A + B K` of the best gain so far is balanced by a diagonal `D` of
//!    powers of two (Parlett–Reinsch, as LAPACK `dgebal`), the gain `K̃` is designed again
//!    for `(D⁻¹ A D, D⁻¹ B)`, and mapped back `K = K̃ D⁻¹` — exactly, since `D` holds powers
//!    of two. Up to three such rounds; the gain whose original-coordinate loop places the
//!    poles most accurately is returned.
//!
//! The achieved poles are always measured on the original-coordinate `A + B K` (the loop
//! that ships), after the same exact balancing, so the measurement carries the
//! eigensolver's error in balanced coordinates, not the much larger one of a badly scaled
//! matrix. The reported [`Placement::eigenvector_condition`] is that of the coordinates
//! the returned gain was designed in.
//!
//! # Extreme magnitudes
//!
//! Data far outside the unit range (entries or poles beyond about 10^±60) are first
//! scaled by powers of two, `A/σ`, `B/β`, `λ/σ`, which is exact; the gain maps back as
//! `(σ/β) K̃` and the poles as `σ μ̃` (`scale.rs`). Without it the placement's norms and
//! inner products overflowed from about 10¹⁵⁰ on and underflowed below about 10⁻¹⁵⁰,
//! and controllable pairs were reported uncontrollable. Data inside that range are
//! placed as they are.
//!
//! # Numerics and cost
//!
//! The inner loops run on small column-major buffers with preallocated workspaces (a
//! KNV sweep is `O(n³)`, a single-input placement `O(n³)`), in real arithmetic when every
//! pole is real; a re-design in balanced coordinates costs at most three more
//! placements. The reported `achieved_poles` are the eigenvalues of the balanced
//! `A + B K`, recomputed from scratch: nalgebra's Francis double-shift Schur iteration
//! with a bounded iteration count, falling back to faer's eigensolver if it does not
//! converge (for these sizes nalgebra is several times faster). The eigenvector condition
//! number uses nalgebra's SVD likewise. The reported pole error includes the
//! eigensolver's own error (of order `ε · ‖A + B K‖ · κ(λ)` in balanced coordinates).
//!
//! [`closed_loop_poles`] and [`worst_pole_match`] expose the same measurement and
//! matching for gains computed elsewhere (design checks every gain with them).
//!
//! # Failure modes
//!
//! Every function validates its input and returns a [`PlaceError`] instead of
//! panicking: dimension mismatch, non-finite data, wrong pole count, a set not closed
//! under conjugation, multiplicity above `rank B` (robust method only), an uncontrollable
//! pair (with the uncontrollable modes), `rank B = 0`, an unsplittable per-axis pole set,
//! and numerical breakdown (eigenvalue iteration failure, singular eigenvector matrix
//! for a numerically uncontrollable pair). Near-uncontrollable pairs and clustered poles
//! are not errors, but show up as a large [`Placement::eigenvector_condition`] and
//! [`Placement::max_relative_pole_error`].

mod kernels;
mod poles;
mod robust;
mod scale;
mod single_input;
#[cfg(test)]
mod tests;

use faer::{c64, Mat, MatRef};

use crate::linalg::{sort_complex, Complex, EigenError};
use kernels::{balance, eigenvalues_balanced, eigenvalues_fast, matmul, matmul_tn, Dense};
pub use poles::PoleMatch;

/// Checks that `poles` are finite and closed under conjugation by the placement's rule
/// (each non-real pole matched to the nearest unused conjugate within a relative
/// `1e-12`): `Ok` with nothing else to say, or the first unmatched pole.
///
/// # Errors
/// [`PlaceError::NonFinite`], [`PlaceError::NotConjugateClosed`].
pub fn conjugate_pairs(poles: &[Complex]) -> Result<(), PlaceError> {
    classify(poles).map(|_| ())
}
use poles::{
    classify, expand, max_relative_error, multiplicities, split_axes, worst_match, PoleItem,
};
use robust::{knv, RobustSetup};
use scale::Prescale;
use single_input::{eigenvector_condition, hessenberg_form, Deflation, HessenbergForm};

/// Formats a complex number as `a+bi` / `a-bi` (or `a` when real).
fn fmt_c(z: &Complex) -> String {
    if z.im == 0.0 {
        format!("{}", z.re)
    } else if z.im > 0.0 {
        format!("{}+{}i", z.re, z.im)
    } else {
        format!("{}-{}i", z.re, -z.im)
    }
}

fn fmt_list(v: &[Complex]) -> String {
    let parts: Vec<String> = v.iter().map(fmt_c).collect();
    format!("[{}]", parts.join(", "))
}

/// Why a placement could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaceError {
    /// Matrix shapes are inconsistent (non-square `A`, `B` with the wrong number of rows,
    /// a per-axis gain of the wrong size, …).
    #[error("dimension mismatch: {what}")]
    DimensionMismatch {
        /// What did not fit.
        what: String,
    },
    /// An input contains NaN or an infinity.
    #[error("non-finite entry in {what}")]
    NonFinite {
        /// Which input (`"A"`, `"B"`, `"poles"`).
        what: &'static str,
    },
    /// The number of requested poles differs from the state dimension.
    #[error("wrong number of poles: expected {expected}, got {got}")]
    WrongPoleCount {
        /// The state dimension (`n_axes · k` for per-axis placement).
        expected: usize,
        /// The number supplied.
        got: usize,
    },
    /// A non-real pole has no matching conjugate.
    #[error("pole set is not closed under conjugation: {} has no conjugate partner", fmt_c(.pole))]
    NotConjugateClosed {
        /// The unpaired pole.
        pole: Complex,
    },
    /// A pole is requested more often than `rank B` (a diagonalizable closed loop cannot
    /// have an eigenvalue of geometric multiplicity above `rank B`).
    #[error(
        "pole {} requested with multiplicity {multiplicity}, but rank(B) = {rank} bounds it",
        fmt_c(.pole)
    )]
    MultiplicityExceedsRank {
        /// The pole (for a pair, the member with positive imaginary part).
        pole: Complex,
        /// Its requested multiplicity.
        multiplicity: usize,
        /// The numerical rank of `B`.
        rank: usize,
    },
    /// `(A, B)` is not controllable (to working precision).
    #[error(
        "(A, B) is not controllable: the controllable subspace has dimension \
         {controllable_dim} of {state_dim}; uncontrollable modes {}",
        fmt_list(.modes)
    )]
    Uncontrollable {
        /// Dimension of the controllable subspace.
        controllable_dim: usize,
        /// State dimension.
        state_dim: usize,
        /// Eigenvalues of the uncontrollable part (sorted).
        modes: Vec<Complex>,
    },
    /// `B` is zero (or has no columns), so no pole can be moved.
    #[error("rank(B) = 0: the input matrix is zero, no pole can be moved")]
    ZeroInputRank,
    /// The requested poles cannot be dealt into valid per-axis groups.
    #[error("cannot split the poles into per-axis groups: {reason}")]
    CannotSplit {
        /// Why.
        reason: String,
    },
    /// An eigenvalue computation did not converge.
    #[error(transparent)]
    Eigen(#[from] EigenError),
    /// A numerical breakdown (SVD failure, singular eigenvector matrix, non-finite gain).
    #[error("numerical breakdown in pole placement: {what}")]
    Breakdown {
        /// What failed.
        what: String,
    },
}

/// Iteration controls of the robust method ([`place_with`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaceOptions {
    /// Maximum number of sweeps over all eigenvectors (default 100).
    pub max_iterations: usize,
    /// Stop when a sweep increases `|det X|` by a relative amount below this
    /// (default `1e-6`).
    pub tolerance: f64,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-6,
        }
    }
}

/// Result of a placement on one pair `(A, B)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The gain `K` (`m × n`); the closed loop is `A + B K`.
    pub gain: Mat<f64>,
    /// Eigenvalues of `A + B K`, recomputed, sorted by (real, imaginary part).
    pub achieved_poles: Vec<Complex>,
    /// `cond₂(X)` of the closed-loop eigenvector matrix with unit columns (complex
    /// eigenvectors, so a pair contributes `x` and `x̄`), in the coordinates the gain was
    /// designed in (the given ones, or balanced ones after a re-design: module docs,
    /// "Balanced coordinates"); `inf` when the closed loop is defective (repeated poles in
    /// single-input placement).
    pub eigenvector_condition: f64,
    /// Largest `|μ − λ| / |λ|` over requested `λ` matched to achieved `μ` (greedy
    /// nearest matching; `|λ|` replaced by the largest requested modulus when `λ = 0`).
    pub max_relative_pole_error: f64,
    /// Number of robust-assignment sweeps performed (0 for single-input methods).
    pub iterations: usize,
}

/// Result of [`place_per_axis`].
#[derive(Debug, Clone, PartialEq)]
pub struct PerAxisPlacement {
    /// Gain of each axis (`1 × k`); axis `a` uses `u_a = axis_gains[a] · x_a`.
    pub axis_gains: Vec<Mat<f64>>,
    /// The requested poles dealt to each axis, sorted.
    pub axis_poles: Vec<Vec<Complex>>,
    /// Eigenvalues of all axis closed loops together (the spectrum of the block-diagonal
    /// closed loop), sorted.
    pub achieved_poles: Vec<Complex>,
    /// Largest relative pole error over all axes (as in [`Placement`]).
    pub max_relative_pole_error: f64,
    /// Worst `cond₂` of the unit-column eigenvector matrices over the axes; `None` if some
    /// axis received a repeated pole (its closed loop is then defective).
    pub eigenvector_condition: Option<f64>,
}

fn mismatch(what: String) -> PlaceError {
    PlaceError::DimensionMismatch { what }
}

fn check_finite(m: MatRef<'_, f64>, what: &'static str) -> Result<(), PlaceError> {
    if m.is_all_finite() {
        Ok(())
    } else {
        Err(PlaceError::NonFinite { what })
    }
}

fn closed_loop(a: MatRef<'_, f64>, b: MatRef<'_, f64>, k: MatRef<'_, f64>) -> Mat<f64> {
    a.to_owned() + b * k
}

/// Robust pole placement with default [`PlaceOptions`]; see [`place_with`].
///
/// # Errors
/// As [`place_with`].
pub fn place(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    poles: &[Complex],
) -> Result<Placement, PlaceError> {
    place_with(a, b, poles, &PlaceOptions::default())
}

/// Robust pole placement (KNV method 0, see the module docs): a real `K` (`m × n`) such
/// that `A + B K` has eigenvalues `poles` and a well-conditioned eigenvector matrix.
///
/// Contract: `a` is `n × n`, `b` is `n × m`, `poles` has `n` finite entries, closed under
/// conjugation, no pole more often than `rank B`, `(A, B)` controllable. `n = 0` gives an
/// empty `m × 0` gain.
///
/// # Errors
/// [`PlaceError::DimensionMismatch`], [`PlaceError::NonFinite`],
/// [`PlaceError::WrongPoleCount`], [`PlaceError::NotConjugateClosed`],
/// [`PlaceError::ZeroInputRank`], [`PlaceError::MultiplicityExceedsRank`],
/// [`PlaceError::Uncontrollable`], [`PlaceError::Eigen`], [`PlaceError::Breakdown`].
pub fn place_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    poles: &[Complex],
    opts: &PlaceOptions,
) -> Result<Placement, PlaceError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(mismatch(format!("A is {}×{}, not square", n, a.ncols())));
    }
    if b.nrows() != n {
        return Err(mismatch(format!("B has {} rows, A has {n}", b.nrows())));
    }
    let m = b.ncols();
    check_finite(a, "A")?;
    check_finite(b, "B")?;
    if poles.len() != n {
        return Err(PlaceError::WrongPoleCount {
            expected: n,
            got: poles.len(),
        });
    }
    let items = classify(poles)?;
    if let Some(s) = Prescale::needed(a, b, poles) {
        // One level deep: the scaled data lie in the safe range (`scale.rs`).
        return s.place(a, b, poles, |a, b, p| place_with(a, b, p, opts));
    }
    if n == 0 {
        return Ok(Placement {
            gain: Mat::zeros(m, 0),
            achieved_poles: Vec::new(),
            eigenvector_condition: 1.0,
            max_relative_pole_error: 0.0,
            iterations: 0,
        });
    }
    if m == 0 {
        return Err(PlaceError::ZeroInputRank);
    }
    let (gain, condition, iterations) = robust_gain(a, b, &items, opts)?;
    let first = finish(a, b, gain, &items, condition, iterations)?;
    refine_in_balanced_coordinates(a, b, first, &items, |sa, sb| {
        robust_gain(sa, sb, &items, opts)
    })
}

/// The gain, eigenvector condition and sweep count of the robust method on `(A, B)`
/// (validated: shapes, finiteness, `n ≥ 1`, `m ≥ 1`).
fn robust_gain(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    items: &[PoleItem],
    opts: &PlaceOptions,
) -> Result<(Mat<f64>, f64, usize), PlaceError> {
    let (n, m) = (a.nrows(), b.ncols());
    let svd = b.svd().map_err(|_| PlaceError::Breakdown {
        what: "SVD of B did not converge".to_string(),
    })?;
    let s = svd.S().column_vector();
    let smax = s[0];
    let rtol = (n.max(m) as f64) * f64::EPSILON * smax;
    // r = 0 exactly when B = 0: otherwise s[0] = smax > rtol, as max(n, m)·ε < 1.
    let r = (0..n.min(m)).filter(|&i| s[i] > rtol).count();
    if r == 0 {
        return Err(PlaceError::ZeroInputRank);
    }
    for (item, count) in multiplicities(items) {
        if count > r {
            return Err(PlaceError::MultiplicityExceedsRank {
                pole: item.upper(),
                multiplicity: count,
                rank: r,
            });
        }
    }
    let ad = Dense::from_mat(a);
    let u = Dense::from_mat(svd.U());
    let v = Dense::from_mat(svd.V());
    let all_real = items.iter().all(|i| matches!(i, PoleItem::Real(_)));

    let (gain, condition, iterations) = if r == 1 {
        let b1: Vec<f64> = u.col(0).iter().map(|x| x * smax).collect();
        let form = hessenberg_form(&ad, &b1)?;
        let (k, cond) = single_input_gain(&form, items, all_real)?;
        let gain = Mat::from_fn(m, n, |i, j| v.at(i, 0) * k[j]);
        (gain, cond, 0)
    } else {
        let scale = ad.norm_fro().max(b.norm_l2());
        let ut_a = {
            let mut t = Dense::zeros(0, 0);
            matmul_tn(&u, &ad, &mut t);
            t
        };
        check_controllable(&ut_a, &u, r, m, scale)?;
        let mut atu1 = Dense::<f64>::zeros(n, n - r);
        for c in 0..n - r {
            for i in 0..n {
                *atu1.at_mut(i, c) = ut_a.at(r + c, i);
            }
        }
        let setup = RobustSetup {
            a: ad,
            u,
            sigma: (0..r).map(|i| s[i]).collect(),
            v,
            atu1,
            r,
        };
        let res = if all_real {
            knv::<f64>(&setup, items, opts)?
        } else {
            knv::<c64>(&setup, items, opts)?
        };
        (res.gain.to_mat(), res.condition, res.iterations)
    };
    Ok((gain, condition, iterations))
}

/// The worst-placed pole when `achieved` is matched to `requested` (greedy nearest
/// matching in sorted order, as [`Placement::max_relative_pole_error`]); `None` when the
/// lists differ in length or are empty.
pub fn worst_pole_match(requested: &[Complex], achieved: &[Complex]) -> Option<PoleMatch> {
    worst_match(requested, achieved)
}

/// The eigenvalues of `A + B K`, sorted, computed after balancing by powers of two (an
/// exact similarity, so these are the spectrum of the loop in the given coordinates,
/// measured with the eigensolver's error in the balanced ones).
///
/// # Errors
/// [`PlaceError::DimensionMismatch`] for inconsistent shapes, [`PlaceError::Breakdown`]
/// if `A + B K` is not finite, [`PlaceError::Eigen`] if the eigensolver fails.
pub fn closed_loop_poles(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<Complex>, PlaceError> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n || k.nrows() != b.ncols() || k.ncols() != n {
        return Err(mismatch(format!(
            "A {}×{}, B {}×{}, K {}×{}",
            n,
            a.ncols(),
            b.nrows(),
            b.ncols(),
            k.nrows(),
            k.ncols()
        )));
    }
    let cl = closed_loop(a, b, k);
    if !cl.is_all_finite() {
        return Err(PlaceError::Breakdown {
            what: "the closed-loop matrix A + B K is not finite".to_string(),
        });
    }
    Ok(eigenvalues_balanced(cl.as_ref())?)
}

/// Re-designs in balanced coordinates at most this many times (each round balances the
/// best closed loop so far and places again in its coordinates).
const BALANCING_ROUNDS: usize = 3;

/// Below this relative pole error a re-design in balanced coordinates is not attempted:
/// a gain that already places its poles 1000 times more accurately than the default
/// `control.pole_tolerance` (1e-6) is kept as it is, so established designs (the shipped
/// scenarios' gains) do not change.
const REDESIGN_THRESHOLD: f64 = 1e-9;

/// Re-design in balanced coordinates (see the module docs, "Balanced coordinates"):
/// balance the closed loop `A + B K` of the best gain so far by powers of two `D`, solve
/// the placement again for `(D⁻¹ A D, D⁻¹ B)` with `solve`, map back `K = K̃ D⁻¹` (exact),
/// and keep whichever gain places the poles of the *original-coordinate* loop more
/// accurately. A failing re-design keeps the best result so far.
fn refine_in_balanced_coordinates<F>(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    first: Placement,
    items: &[PoleItem],
    mut solve: F,
) -> Result<Placement, PlaceError>
where
    F: FnMut(MatRef<'_, f64>, MatRef<'_, f64>) -> Result<(Mat<f64>, f64, usize), PlaceError>,
{
    let (n, m) = (a.nrows(), b.ncols());
    let mut best = first;
    let mut basis = best.gain.clone();
    for _ in 0..BALANCING_ROUNDS {
        if best.max_relative_pole_error <= REDESIGN_THRESHOLD {
            break;
        }
        let cl = closed_loop(a, b, basis.as_ref());
        if !cl.is_all_finite() {
            break;
        }
        let (_, d) = balance(cl.as_ref());
        if d.iter().all(|&x| x == 1.0) {
            break;
        }
        let sa = Mat::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
        let sb = Mat::from_fn(n, m, |i, j| b[(i, j)] / d[i]);
        if !(sa.is_all_finite() && sb.is_all_finite()) {
            break;
        }
        let Ok((sk, cond, iterations)) = solve(sa.as_ref(), sb.as_ref()) else {
            break;
        };
        let k = Mat::from_fn(m, n, |i, j| sk[(i, j)] / d[j]);
        let Ok(candidate) = finish(a, b, k, items, cond, iterations) else {
            break;
        };
        basis = candidate.gain.clone();
        if candidate.max_relative_pole_error < best.max_relative_pole_error {
            best = candidate;
        }
    }
    Ok(best)
}

/// Computes achieved poles and errors for a gain.
fn finish(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    gain: Mat<f64>,
    items: &[PoleItem],
    eigenvector_condition: f64,
    iterations: usize,
) -> Result<Placement, PlaceError> {
    let cl = closed_loop(a, b, gain.as_ref());
    if !cl.is_all_finite() {
        return Err(PlaceError::Breakdown {
            what: "the closed-loop matrix A + B K overflows".to_string(),
        });
    }
    let achieved_poles = eigenvalues_balanced(cl.as_ref())?;
    let mut requested = expand(items);
    sort_complex(&mut requested);
    let max_relative_pole_error = max_relative_error(&requested, &achieved_poles);
    Ok(Placement {
        gain,
        achieved_poles,
        eigenvector_condition,
        max_relative_pole_error,
        iterations,
    })
}

/// Staircase controllability test, starting from the SVD basis `u` of `B` (rank `r`).
/// `ut_a = Uᵀ A`.
fn check_controllable(
    ut_a: &Dense<f64>,
    u: &Dense<f64>,
    r: usize,
    m: usize,
    scale: f64,
) -> Result<(), PlaceError> {
    let n = u.nrows;
    let tol = ((n + m) as f64) * f64::EPSILON * scale;
    let mut t = Dense::zeros(0, 0);
    matmul(ut_a, u, &mut t);
    let mut done = r;
    let sub = |t: &Dense<f64>, r0: usize, c0: usize, nr: usize, nc: usize| {
        Mat::from_fn(nr, nc, |i, j| t.at(r0 + i, c0 + j))
    };
    let mut arem = sub(&t, r, r, n - r, n - r);
    let mut brem = sub(&t, r, 0, n - r, r);
    while done < n {
        let nr = arem.nrows();
        let svd = brem.svd().map_err(|_| PlaceError::Breakdown {
            what: "SVD in the controllability staircase did not converge".to_string(),
        })?;
        let sv = svd.S().column_vector();
        let rho = (0..sv.nrows()).filter(|&i| sv[i] > tol).count();
        if rho == 0 {
            let modes = eigenvalues_fast(arem.as_ref())?;
            return Err(PlaceError::Uncontrollable {
                controllable_dim: done,
                state_dim: n,
                modes,
            });
        }
        if rho == nr {
            return Ok(());
        }
        let q = svd.U();
        let t2 = q.transpose() * &arem * q;
        let t2 = Dense::from_mat(t2.as_ref());
        brem = sub(&t2, rho, 0, nr - rho, rho);
        arem = sub(&t2, rho, rho, nr - rho, nr - rho);
        done += rho;
    }
    Ok(())
}

/// Single-input gain vector and eigenvector condition for sorted `items`.
fn single_input_gain(
    form: &HessenbergForm,
    items: &[PoleItem],
    all_real: bool,
) -> Result<(Vec<f64>, f64), PlaceError> {
    let list = expand(items);
    let k = if all_real {
        let re: Vec<f64> = list.iter().map(|z| z.re).collect();
        Deflation::<f64>::new().gain(form, &re)?
    } else {
        Deflation::<c64>::new().gain(form, &list)?
    };
    let repeated = multiplicities(items).iter().any(|(_, c)| *c > 1);
    let cond = if repeated {
        f64::INFINITY
    } else {
        let eig: Vec<(Complex, bool)> = items
            .iter()
            .map(|it| (it.upper(), matches!(it, PoleItem::Pair { .. })))
            .collect();
        eigenvector_condition(form, &eig)
    };
    Ok((k, cond))
}

/// Single-input pole placement by orthogonal deflation (see the module docs): the
/// unique real `K` (`1 × n`) such that `A + b K` has eigenvalues `poles`.
///
/// Contract: `a` is `n × n`, `b` is `n × 1`, `poles` has `n` finite entries closed under
/// conjugation (any multiplicity), `(A, b)` controllable. `n = 0` gives a `1 × 0` gain.
/// [`Placement::eigenvector_condition`] is `inf` when a pole is repeated (the closed
/// loop is then defective), and `iterations` is 0.
///
/// # Errors
/// [`PlaceError::DimensionMismatch`], [`PlaceError::NonFinite`],
/// [`PlaceError::WrongPoleCount`], [`PlaceError::NotConjugateClosed`],
/// [`PlaceError::ZeroInputRank`] (`b = 0`), [`PlaceError::Uncontrollable`],
/// [`PlaceError::Eigen`], [`PlaceError::Breakdown`].
pub fn place_single_input(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    poles: &[Complex],
) -> Result<Placement, PlaceError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(mismatch(format!("A is {}×{}, not square", n, a.ncols())));
    }
    if b.nrows() != n || b.ncols() != 1 {
        return Err(mismatch(format!(
            "b is {}×{}, expected {n}×1",
            b.nrows(),
            b.ncols()
        )));
    }
    check_finite(a, "A")?;
    check_finite(b, "B")?;
    if poles.len() != n {
        return Err(PlaceError::WrongPoleCount {
            expected: n,
            got: poles.len(),
        });
    }
    let items = classify(poles)?;
    if let Some(s) = Prescale::needed(a, b, poles) {
        // One level deep: the scaled data lie in the safe range (`scale.rs`).
        return s.place(a, b, poles, place_single_input);
    }
    if n == 0 {
        return Ok(Placement {
            gain: Mat::zeros(1, 0),
            achieved_poles: Vec::new(),
            eigenvector_condition: 1.0,
            max_relative_pole_error: 0.0,
            iterations: 0,
        });
    }
    let (gain, cond, iterations) = single_input_solve(a, b, &items)?;
    let first = finish(a, b, gain, &items, cond, iterations)?;
    refine_in_balanced_coordinates(a, b, first, &items, |sa, sb| {
        single_input_solve(sa, sb, &items)
    })
}

/// The single-input gain (`1 × n`) and eigenvector condition on a validated `(A, b)`.
fn single_input_solve(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    items: &[PoleItem],
) -> Result<(Mat<f64>, f64, usize), PlaceError> {
    let n = a.nrows();
    let ad = Dense::from_mat(a);
    let bv: Vec<f64> = (0..n).map(|i| b[(i, 0)]).collect();
    let form = hessenberg_form(&ad, &bv)?;
    let all_real = items.iter().all(|i| matches!(i, PoleItem::Real(_)));
    let (k, cond) = single_input_gain(&form, items, all_real)?;
    Ok((Mat::from_fn(1, n, |_, j| k[j]), cond, 0))
}

/// Per-axis placement for a plant made of `n_axes` identical single-input blocks
/// `(axis_a, axis_b)` (`k × k`, `k × 1`), e.g. the augmented plant of docs/model.md §M6 after
/// [`axis_permutation`].
///
/// The `n_axes · k` poles are split by a deterministic rule that keeps conjugate pairs
/// together: real poles and pairs are each sorted by (real part, imaginary part); every
/// axis is allotted `k mod 2` real poles, the remaining real poles are allotted two at a
/// time round-robin over the axes (never more than `k` per axis), and the rest of each
/// axis is filled with pairs. The sorted real poles are then dealt round-robin to the
/// axes with room left, and likewise the sorted pairs. Dealing sorted poles spreads every
/// axis over the whole requested range and sends equal poles to different axes whenever
/// possible. Each group is placed by the single-input method.
///
/// # Errors
/// [`PlaceError::DimensionMismatch`] (shapes, `n_axes = 0`, `k = 0`),
/// [`PlaceError::NonFinite`], [`PlaceError::WrongPoleCount`] (not `n_axes · k`),
/// [`PlaceError::NotConjugateClosed`], [`PlaceError::CannotSplit`] (`k` odd and fewer
/// than `n_axes` real poles), [`PlaceError::ZeroInputRank`],
/// [`PlaceError::Uncontrollable`], [`PlaceError::Eigen`], [`PlaceError::Breakdown`].
pub fn place_per_axis(
    axis_a: MatRef<'_, f64>,
    axis_b: MatRef<'_, f64>,
    n_axes: usize,
    poles: &[Complex],
) -> Result<PerAxisPlacement, PlaceError> {
    let k = axis_a.nrows();
    if axis_a.ncols() != k || k == 0 {
        return Err(mismatch(format!(
            "axis A is {}×{}, expected square of order ≥ 1",
            k,
            axis_a.ncols()
        )));
    }
    if axis_b.nrows() != k || axis_b.ncols() != 1 {
        return Err(mismatch(format!(
            "axis b is {}×{}, expected {k}×1",
            axis_b.nrows(),
            axis_b.ncols()
        )));
    }
    if n_axes == 0 {
        return Err(mismatch("n_axes must be at least 1".to_string()));
    }
    check_finite(axis_a, "A")?;
    check_finite(axis_b, "B")?;
    let expected = n_axes
        .checked_mul(k)
        .ok_or_else(|| mismatch("n_axes · k overflows".to_string()))?;
    if poles.len() != expected {
        return Err(PlaceError::WrongPoleCount {
            expected,
            got: poles.len(),
        });
    }
    let items = classify(poles)?;
    if let Some(s) = Prescale::needed(axis_a, axis_b, poles) {
        // One level deep: the scaled data lie in the safe range (`scale.rs`).
        return s.place(axis_a, axis_b, poles, |a, b, p| {
            place_per_axis(a, b, n_axes, p)
        });
    }
    let groups = split_axes(&items, n_axes, k)?;
    let ad = Dense::from_mat(axis_a);
    let bv: Vec<f64> = (0..k).map(|i| axis_b[(i, 0)]).collect();
    let form = hessenberg_form(&ad, &bv)?;
    let mut axis_gains = Vec::with_capacity(n_axes);
    let mut axis_poles = Vec::with_capacity(n_axes);
    let mut achieved_poles = Vec::with_capacity(expected);
    let mut worst_err: f64 = 0.0;
    let mut worst_cond: Option<f64> = Some(1.0);
    for grp in &groups {
        let all_real = grp.iter().all(|i| matches!(i, PoleItem::Real(_)));
        let (g, cond) = single_input_gain(&form, grp, all_real)?;
        let gain = Mat::from_fn(1, k, |_, j| g[j]);
        let first = finish(axis_a, axis_b, gain, grp, cond, 0)?;
        let pl = refine_in_balanced_coordinates(axis_a, axis_b, first, grp, |sa, sb| {
            single_input_solve(sa, sb, grp)
        })?;
        let cond = pl.eigenvector_condition;
        worst_err = worst_err.max(pl.max_relative_pole_error);
        worst_cond = match worst_cond {
            Some(w) if cond.is_finite() => Some(w.max(cond)),
            _ => None,
        };
        let mut req = expand(grp);
        sort_complex(&mut req);
        axis_poles.push(req);
        achieved_poles.extend_from_slice(&pl.achieved_poles);
        axis_gains.push(pl.gain);
    }
    sort_complex(&mut achieved_poles);
    Ok(PerAxisPlacement {
        axis_gains,
        axis_poles,
        achieved_poles,
        max_relative_pole_error: worst_err,
        eigenvector_condition: worst_cond,
    })
}

/// State permutation from the full augmented state to per-axis blocks.
///
/// The full augmented state (docs/model.md §M6) is `[p_1..p_n, v_1..v_n, z_1, …, z_n]` with each
/// `z_a` of length `m + 1`, of total length `n (m + 3)`. Axis `a`'s local state is
/// `(p_a, v_a, z_a)` of length `k = m + 3`. The returned `perm` has length `n·k` and
/// `perm[a·k + i]` is the full-state index of local state `i` of axis `a`:
/// `a` for `i = 0`, `n + a` for `i = 1`, `2n + a(m+1) + j` for `i = 2 + j`.
/// With `P = [e_{perm[0]} … e_{perm[nk−1]}]`, `Pᵀ Ā P = I_n ⊗ A_axis` and
/// `Pᵀ B̄ = I_n ⊗ B_axis`.
pub fn axis_permutation(n: usize, m: usize) -> Vec<usize> {
    let k = m + 3;
    let mut perm = Vec::with_capacity(n * k);
    for a in 0..n {
        perm.push(a);
        perm.push(n + a);
        for j in 0..=m {
            perm.push(2 * n + a * (m + 1) + j);
        }
    }
    perm
}

/// Full gain `K` (`n × n(m+3)`) of the augmented plant from per-axis gains: row `a` acts
/// on axis `a`'s state indices given by [`axis_permutation`], with
/// `K[a, perm[a·k + i]] = axis_gains[a][0, i]`, all other entries zero.
///
/// # Errors
/// [`PlaceError::DimensionMismatch`] if there are not `n` gains of size `1 × (m + 3)`.
pub fn assemble_block_gain(
    n: usize,
    m: usize,
    axis_gains: &[Mat<f64>],
) -> Result<Mat<f64>, PlaceError> {
    let k = m + 3;
    if axis_gains.len() != n {
        return Err(mismatch(format!(
            "{} axis gains for {n} axes",
            axis_gains.len()
        )));
    }
    if let Some((a, g)) = axis_gains
        .iter()
        .enumerate()
        .find(|(_, g)| g.nrows() != 1 || g.ncols() != k)
    {
        return Err(mismatch(format!(
            "axis gain {a} is {}×{}, expected 1×{k}",
            g.nrows(),
            g.ncols()
        )));
    }
    let perm = axis_permutation(n, m);
    let mut full = Mat::zeros(n, n * k);
    for (a, g) in axis_gains.iter().enumerate() {
        for i in 0..k {
            full[(a, perm[a * k + i])] = g[(0, i)];
        }
    }
    Ok(full)
}

/// The one axis gain `K_a` (1 × (m+3), read from axis 0) if `gain` is `I_n ⊗ K_a` in
/// the axis order (the inverse of [`assemble_block_gain`] with equal axis gains) to
/// rounding: every entry within `10⁻¹²·max|K_ij|` of it (a gain computed on the whole
/// plant, e.g. by the Riccati solver, has off-block entries of that size). `None` for
/// any other gain or a gain of the wrong size.
pub fn common_axis_gain(n: usize, m: usize, gain: &Mat<f64>) -> Option<Mat<f64>> {
    let k = m + 3;
    if n == 0 || gain.nrows() != n || gain.ncols() != n * k {
        return None;
    }
    let perm = axis_permutation(n, m);
    let axis = Mat::from_fn(1, k, |_, i| gain[(0, perm[i])]);
    let rebuilt = assemble_block_gain(n, m, &vec![axis.clone(); n]).ok()?;
    let largest = (0..n)
        .flat_map(|i| (0..n * k).map(move |j| (i, j)))
        .map(|(i, j)| gain[(i, j)].abs())
        .fold(0.0, f64::max);
    let tolerance = 1e-12 * largest;
    let close = (0..n)
        .flat_map(|i| (0..n * k).map(move |j| (i, j)))
        .all(|(i, j)| (rebuilt[(i, j)] - gain[(i, j)]).abs() <= tolerance);
    close.then_some(axis)
}
