//! The CARE's solvability test: does the Hamiltonian have an eigenvalue on the imaginary
//! axis, to working precision — and if so, which mode of the data puts it there.
//!
//! # The test
//!
//! The stabilizing solution exists only if `H = [A −G; −Q −Aᵀ]` has no eigenvalue on
//! the imaginary axis. Computed eigenvalues carry rounding errors: a backward stable
//! QR algorithm returns the exact eigenvalues of `H + E`, `‖E‖ ≲ p(2n) ε ‖H‖`, and a
//! simple eigenvalue `λ` moves by at most `κ(λ)‖E‖` to first order, where
//! `κ(λ) = ‖x‖‖y‖/|yᴴx|` is its condition number (`x`, `y` its right and left
//! eigenvectors; Wilkinson 1965). So `λ` is *on the axis to working precision* when
//!
//! ```text
//!     |Re λ| ≤ 2n · ε · ‖H‖_F · κ(λ),
//! ```
//!
//! and distinguishable from it otherwise — however small `|Re λ|` is in absolute terms.
//! The test runs on the balanced, scaled Hamiltonian (`balance`, `ρ`), whose norm is a
//! property of the problem rather than of its units. It costs nothing extra when the
//! spectrum is far from the axis: `κ(λ)` (one complex LU of `H − λI` and two steps of
//! inverse iteration for `x` and `y`) is computed only for eigenvalues with
//! `|Re λ| ≤ 100 · 2n · ε · ‖H‖_F`. A defective axis eigenvalue (a Jordan pair, the
//! signature of an uncontrollable or unobservable axis mode) is split by rounding to
//! `O(√(ε‖H‖))` but has `κ ≈ 1/√ε` or larger, so it is still recognised; and if the
//! computed spectrum does not split into `n` stable and `n` unstable eigenvalues, the
//! rounding has already crossed the axis and the test refuses.
//!
//! # The mode
//!
//! For the eigenvalue `λ = δ + iω` that fails, the Popov–Belevitch–Hautus tests at
//! `s = iω` say why: `[A − iωI, B]` (numerically) rank deficient is an uncontrollable
//! mode, `[A − iωI; Q]` rank deficient an unobservable one (relative smallest singular
//! value `≤ √ε`). With `Q ⪰ 0` one of the two always holds for an eigenvalue exactly on
//! the axis (Zhou, Doyle & Glover 1996, Thm. 13.7); for one within roundoff of it, the
//! mode is *nearly* uncontrollable or unobservable, and the test with the smaller
//! relative singular value names it. With indefinite `Q`, the Hamiltonian can reach the
//! axis for controllable and observable data (an H∞-type problem at its optimal level):
//! when neither test holds, the cause is then [`AxisModeCause::Coupled`].

use std::fmt;

use faer::linalg::solvers::Solve;
use faer::{c64, Mat, MatRef};

use super::CareError;
use crate::linalg::{eigenvalues, Complex};

/// Why an eigenvalue of the Hamiltonian is on the imaginary axis
/// ([`CareError::HamiltonianEigenvaluesOnImaginaryAxis`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisModeCause {
    /// `(A, B)` has an uncontrollable mode at `iω`: no feedback can move it.
    Uncontrollable,
    /// `(Q, A)` has an unobservable mode at `iω`: the cost does not see it, so the
    /// optimal feedback leaves it where it is.
    Unobservable,
    /// Both: a mode at `iω` that neither the input reaches nor the cost sees.
    UncontrollableAndUnobservable,
    /// Neither test alone finds the mode: the coupling of `G` and an indefinite `Q` puts
    /// the Hamiltonian eigenvalue on the axis.
    Coupled,
}

impl fmt::Display for AxisModeCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Uncontrollable => "an uncontrollable mode of (A, B)",
            Self::Unobservable => "an unobservable mode of (Q, A)",
            Self::UncontrollableAndUnobservable => {
                "a mode of A both uncontrollable by B and unobservable by Q"
            }
            Self::Coupled => {
                "a Hamiltonian eigenvalue on the axis though the mode is controllable and \
                 observable (indefinite Q)"
            }
        })
    }
}

/// The distance of the Hamiltonian's spectrum from the imaginary axis, judged.
pub(super) struct HamiltonianGap {
    /// `min |Re λ(H)|`.
    pub(super) min_abs_real_part: f64,
    /// The eigenvalue (with `Im ≥ 0`) the verdict is about: the one that failed the
    /// test, or else the one nearest the axis.
    pub(super) critical: Complex,
    /// `Some(bound)` when `critical` is on the axis to working precision, `bound`
    /// being `2n ε ‖H‖_F κ(λ)` (or the coarse bound, if the spectrum does not split).
    pub(super) on_axis: Option<f64>,
    /// `√ε · ‖H‖_F`: below it, a breakdown of the later steps is attributed to the
    /// axis (the problem is then within roundoff of one without a solution).
    pub(super) ambiguous_below: f64,
}

impl HamiltonianGap {
    /// The refusal for the critical eigenvalue, compared with `tolerance`, naming its
    /// mode (the Popov–Belevitch–Hautus tests on the data `a`, `w` (`G = WWᵀ`), `q`).
    pub(super) fn axis_error(
        &self,
        tolerance: f64,
        a: MatRef<'_, f64>,
        w: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
    ) -> CareError {
        let frequency = self.critical.im.abs();
        CareError::HamiltonianEigenvaluesOnImaginaryAxis {
            min_abs_real_part: self.critical.re.abs(),
            tolerance,
            frequency,
            cause: axis_mode_cause(a, w, q, frequency),
        }
    }
}

/// Eigenvalues of the Hamiltonian `[A −G; −Q −Aᵀ]` of (balanced, scaled) data and the
/// verdict of the test in the module documentation.
///
/// # Errors
/// [`CareError::Overflow`] if `‖H‖_F` overflows, [`CareError::Eigen`] if the QR
/// algorithm fails.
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
    let nearest = spectrum
        .iter()
        .copied()
        .filter(|z| z.im >= 0.0)
        .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
        .unwrap_or(c64::new(f64::INFINITY, 0.0));
    let rounding = (2 * n) as f64 * f64::EPSILON * h_norm;
    let coarse = 100.0 * rounding;
    let mut gap = HamiltonianGap {
        min_abs_real_part: nearest.re.abs(),
        critical: nearest,
        on_axis: None,
        ambiguous_below: f64::EPSILON.sqrt() * h_norm,
    };
    let stable = spectrum.iter().filter(|z| z.re < 0.0).count();
    if stable != n {
        gap.on_axis = Some(coarse.max(gap.min_abs_real_part));
        return Ok(gap);
    }
    // The worst offender: the largest ratio of bound to distance.
    let mut worst_ratio = 1.0;
    for &z in spectrum
        .iter()
        .filter(|z| z.im >= 0.0 && z.re.abs() <= coarse)
    {
        let bound = rounding * eigenvalue_condition(h.as_ref(), z, h_norm);
        let ratio = bound / z.re.abs();
        if ratio >= worst_ratio {
            worst_ratio = ratio;
            gap.critical = z;
            gap.on_axis = Some(bound);
        }
    }
    Ok(gap)
}

/// `κ(λ) = ‖x‖‖y‖/|yᴴx|` for the eigenvalue `lambda` of `h`, with `x`, `y` from
/// inverse iteration on `H − λ̃I`, `λ̃ = λ + ε‖H‖` (the shift keeps the factorization
/// finite when `λ` is exact); `+∞` when the vectors are (numerically) orthogonal or
/// the iteration fails (a defective eigenvalue).
fn eigenvalue_condition(h: MatRef<'_, f64>, lambda: Complex, h_norm: f64) -> f64 {
    let nn = h.nrows();
    let shift = lambda + c64::new(f64::EPSILON * h_norm, 0.0);
    let shifted = Mat::<c64>::from_fn(nn, nn, |i, j| {
        let d = if i == j { shift } else { c64::new(0.0, 0.0) };
        c64::new(h[(i, j)], 0.0) - d
    });
    let lu = shifted.partial_piv_lu();
    // A fixed start with no special relation to any eigenvector.
    let start = Mat::<c64>::from_fn(nn, 1, |i, _| {
        let t = i as f64 + 1.0;
        c64::new((0.7 * t).sin() + 1.5, (1.3 * t).cos())
    });
    let normalized = |v: Mat<c64>| -> Option<Mat<c64>> {
        let norm = v.norm_l2();
        (norm.is_finite() && norm > 0.0)
            .then(|| Mat::from_fn(v.nrows(), 1, |i, _| v[(i, 0)] / norm))
    };
    let (mut x, mut y) = (start.clone(), start);
    for _ in 0..3 {
        let (Some(nx), Some(ny)) = (normalized(lu.solve(&x)), normalized(lu.solve_adjoint(&y)))
        else {
            return f64::INFINITY;
        };
        (x, y) = (nx, ny);
    }
    let overlap = (y.adjoint() * &x)[(0, 0)].norm();
    if overlap > 0.0 {
        1.0 / overlap
    } else {
        f64::INFINITY
    }
}

/// The Popov–Belevitch–Hautus classification of the mode at `s = iω` (module docs): each
/// rank test is relative to the scale `‖A‖_F + ω + ‖W‖_F` (resp. `‖Q‖_F`), an upper
/// bound of the tested matrix's norm up to `√n`.
pub(super) fn axis_mode_cause(
    a: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    frequency: f64,
) -> AxisModeCause {
    let n = a.nrows();
    let tolerance = f64::EPSILON.sqrt();
    let a_norm = a.norm_l2() + frequency;
    // [A − iωI, W] and [A − iωI; Q], as real embeddings [Re −Im; Im Re].
    let pencil = |i: usize, j: usize| if i == j { frequency } else { 0.0 };
    let m = w.ncols();
    let reach = Mat::from_fn(2 * n, 2 * (n + m), |i, j| {
        let (bi, ri) = (i / n, i % n);
        let (bj, cj) = (j / (n + m), j % (n + m));
        let re = if cj < n { a[(ri, cj)] } else { w[(ri, cj - n)] };
        let im = if cj < n { -pencil(ri, cj) } else { 0.0 };
        match (bi, bj) {
            (0, 0) | (1, 1) => re,
            (0, _) => -im,
            _ => im,
        }
    });
    let see = Mat::from_fn(4 * n, 2 * n, |i, j| {
        let (bi, ri) = (i / (2 * n), i % (2 * n));
        let (bj, cj) = (j / n, j % n);
        let re = if ri < n { a[(ri, cj)] } else { q[(ri - n, cj)] };
        let im = if ri < n { -pencil(ri, cj) } else { 0.0 };
        match (bi, bj) {
            (0, 0) | (1, 1) => re,
            (0, _) => -im,
            _ => im,
        }
    });
    let reach_margin = relative_smallest_singular_value(&reach, a_norm + w.norm_l2());
    let see_margin = relative_smallest_singular_value(&see, a_norm + q.norm_l2());
    let (mut uncontrollable, mut unobservable) =
        (reach_margin <= tolerance, see_margin <= tolerance);
    if !uncontrollable && !unobservable && positive_semidefinite(q) {
        // Near the axis only: the nearer of the two rank deficiencies.
        uncontrollable = reach_margin <= see_margin;
        unobservable = !uncontrollable;
    }
    match (uncontrollable, unobservable) {
        (true, true) => AxisModeCause::UncontrollableAndUnobservable,
        (true, false) => AxisModeCause::Uncontrollable,
        (false, true) => AxisModeCause::Unobservable,
        (false, false) => AxisModeCause::Coupled,
    }
}

/// `σ_min(m) / scale` (0 when the SVD fails or `scale` vanishes: treated as deficient).
fn relative_smallest_singular_value(m: &Mat<f64>, scale: f64) -> f64 {
    match m.singular_values().ok().and_then(|s| s.last().copied()) {
        Some(smallest) if scale > 0.0 => smallest / scale,
        _ => 0.0,
    }
}

/// `Q ⪰ 0` to rounding: `λ_min(Q) ≥ −100 n ε ‖Q‖_F`.
fn positive_semidefinite(q: MatRef<'_, f64>) -> bool {
    let floor = -100.0 * q.nrows() as f64 * f64::EPSILON * q.norm_l2();
    q.self_adjoint_eigenvalues(faer::Side::Lower)
        .is_ok_and(|ev| ev.iter().all(|&v| v >= floor))
}
