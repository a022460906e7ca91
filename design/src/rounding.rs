//! How much accuracy a control law keeps when it runs in a shorter floating-point type
//! (the `f32` controllers of `coreg codegen --precision f32`): one figure per gain,
//! and the reason behind refusing a gain too ill-conditioned for the type.
//!
//! # The mathematics
//!
//! The control `u = K x` (K is n × k, k = n(m+3) for the augmented state of eq. 26)
//! computed in a floating-point type with unit roundoff `u` is, whatever the order of
//! the k products and additions of a row, `fl(K x) = (K + Δ) x` with
//! `|Δ| ≤ γ_k |K|` entrywise, `γ_k = k u / (1 − k u)` (Higham, *Accuracy and Stability of
//! Numerical Algorithms*, 2nd ed., §3.1 and Lemma 3.5). The rounding is therefore an
//! input disturbance `d = Δ x` of the loop `ẋ = (A + B K) x + B d`, whose map from
//! disturbance to state is `T(s) = (sI − A − BK)⁻¹ B`. The rounding closes a second loop
//! `x → Δ x → T → x` around it, with gain at most `‖Δ‖₂ ‖T‖_∞ ≤ F`,
//!
//! ```text
//! F = γ_k ‖ |K| ‖₂ ‖T‖_∞ .
//! ```
//!
//! By the small-gain theorem the loop with the worst rounding stays stable when `F < 1`,
//! and a state error from any other source is amplified by at most `1/(1 − F)`. `F` is
//! also the worst state error that the rounding of the control causes per unit of state
//! magnitude: it is scale-free, a property of the gain and the loop, not of the path.
//! `|K|` (entrywise absolute values) enters, not `K`: products that cancel in `K x` still
//! carry their own rounding.
//!
//! # What is computed, and what is estimated
//!
//! `γ_k` and `‖ |K| ‖₂` are computed (the latter from an SVD). `‖T‖_∞ = sup_ω σ_max(T(iω))`
//! is **estimated from below** by a dense logarithmic frequency grid spanning the
//! closed-loop pole magnitudes (and ω = 0) together with every pole's damped and natural
//! frequency (where a lightly damped mode's resonance sits, however narrow), refined by
//! golden-section search within a grid step of the best of them: the figure is a
//! conditioning measure for deciding whether a type is adequate, not a certificate (a
//! test checks that a resonance 1/25 of a grid step wide is found). The rounding of the compensator's own updates (observer, estimator,
//! internal model) is not part of `F`; it is measured by the closed-loop verification.

use crate::linalg::{eigenvalues, Complex};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat, MatRef};

/// Grid points per decade of frequency.
const POINTS_PER_DECADE: usize = 40;
/// Decades the grid extends below the smallest and above the largest pole magnitude.
const DECADES_BEYOND_POLES: f64 = 2.0;
/// Golden-section iterations of the refinement (the bracket shrinks by 0.618 each).
const REFINEMENT_STEPS: usize = 60;

/// The largest loop [`control_rounding`] evaluates, in states k: every frequency point is
/// a dense complex LU of k × k (about 8k³/3 real flops), and a figure takes about 600
/// points, so k = 600 is ≈ 3e11 flops, a minute on one core; larger loops are refused
/// ([`RoundingError::TooLarge`]) rather than left running.
pub const MAX_STATES: usize = 600;

/// The rounding figure of one gain ([`control_rounding`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlRounding {
    /// k, the products per row of `K x`.
    pub products_per_row: usize,
    /// `γ_k = k u / (1 − k u)`.
    pub gamma: f64,
    /// `‖ |K| ‖₂`.
    pub abs_gain_norm: f64,
    /// The estimate of `‖T‖_∞` (a lower bound of the supremum, module docs).
    pub peak_disturbance_gain: f64,
    /// The frequency (rad/s) where the estimate peaks.
    pub peak_frequency: f64,
    /// `F = γ_k ‖ |K| ‖₂ ‖T‖_∞`: the worst state error the rounded control causes per
    /// unit of state; the loop with the worst rounding is stable for `F < 1`.
    pub figure: f64,
}

/// Why [`control_rounding`] has no figure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoundingError {
    /// The matrices do not fit together (`a` k × k, `b` k × n, `gain` n × k).
    #[error("control rounding: {0}")]
    Shape(String),
    /// The unit roundoff is not in `(0, 1/k)` (γ_k would be undefined).
    #[error("control rounding: the unit roundoff {unit_roundoff:e} must be in (0, 1/{products})")]
    UnitRoundoff {
        /// The value given.
        unit_roundoff: f64,
        /// k.
        products: usize,
    },
    /// A matrix has a NaN or infinite entry.
    #[error("control rounding: {0} has a non-finite entry")]
    NonFinite(&'static str),
    /// `A + BK` is not Hurwitz (largest real part given): `T` is unbounded.
    #[error("control rounding: the loop A + BK is not Hurwitz (spectral abscissa {0:e})")]
    NotHurwitz(f64),
    /// An eigenvalue or singular value computation failed.
    #[error("control rounding: {0}")]
    Numerics(String),
    /// The loop has more than [`MAX_STATES`] states.
    #[error(
        "control rounding: a loop of {states} states is beyond the {limit} this figure evaluates"
    )]
    TooLarge {
        /// k.
        states: usize,
        /// [`MAX_STATES`].
        limit: usize,
    },
}

/// The rounding figure of the control `u = gain · x` for the plant `ẋ = a x + b u`,
/// computed in a type of unit roundoff `unit_roundoff` (module docs).
///
/// # Errors
/// [`RoundingError`] for mismatched shapes, a loop of more than [`MAX_STATES`] states, a
/// unit roundoff outside `(0, 1/k)`, non-finite entries, a loop that is not Hurwitz, or
/// a failed decomposition.
pub fn control_rounding(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    gain: MatRef<'_, f64>,
    unit_roundoff: f64,
) -> Result<ControlRounding, RoundingError> {
    let k = a.nrows();
    if k == 0 || a.ncols() != k || b.nrows() != k || gain.nrows() != b.ncols() || gain.ncols() != k
    {
        return Err(RoundingError::Shape(format!(
            "a is {}×{}, b {}×{}, gain {}×{}: expected k×k, k×n, n×k with k ≥ 1",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            gain.nrows(),
            gain.ncols()
        )));
    }
    if k > MAX_STATES {
        return Err(RoundingError::TooLarge {
            states: k,
            limit: MAX_STATES,
        });
    }
    let ku = k as f64 * unit_roundoff;
    if !(unit_roundoff > 0.0 && ku < 1.0) {
        return Err(RoundingError::UnitRoundoff {
            unit_roundoff,
            products: k,
        });
    }
    for (what, m) in [("a", a), ("b", b), ("the gain", gain)] {
        if !m.is_all_finite() {
            return Err(RoundingError::NonFinite(what));
        }
    }
    let gamma = ku / (1.0 - ku);
    let closed = a + b * gain;
    let poles = eigenvalues(closed.as_ref()).map_err(|e| RoundingError::Numerics(e.to_string()))?;
    let abscissa = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    // A NaN abscissa (no eigenvalue) is refused too.
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(RoundingError::NotHurwitz(abscissa));
    }
    let abs_gain = Mat::<f64>::from_fn(gain.nrows(), k, |i, j| gain[(i, j)].abs());
    let abs_gain_norm = largest_singular_value(abs_gain.as_ref())?;
    let (peak_frequency, peak_disturbance_gain) = peak_gain(closed.as_ref(), b, &poles)?;
    Ok(ControlRounding {
        products_per_row: k,
        gamma,
        abs_gain_norm,
        peak_disturbance_gain,
        peak_frequency,
        figure: gamma * abs_gain_norm * peak_disturbance_gain,
    })
}

fn largest_singular_value(m: MatRef<'_, f64>) -> Result<f64, RoundingError> {
    let s = m
        .singular_values()
        .map_err(|e| RoundingError::Numerics(format!("singular values: {e:?}")))?;
    Ok(s.iter().copied().fold(0.0, f64::max))
}

/// `σ_max((iω I − closed)⁻¹ b)`; `+∞` if the solve is not finite.
fn disturbance_gain(closed: MatRef<'_, f64>, b: MatRef<'_, f64>, omega: f64) -> f64 {
    let k = closed.nrows();
    let shifted = Mat::<c64>::from_fn(k, k, |i, j| {
        let diagonal = if i == j {
            c64::new(0.0, omega)
        } else {
            c64::new(0.0, 0.0)
        };
        diagonal - c64::new(closed[(i, j)], 0.0)
    });
    let rhs = Mat::<c64>::from_fn(k, b.ncols(), |i, j| c64::new(b[(i, j)], 0.0));
    let response = shifted.partial_piv_lu().solve(&rhs);
    match response.singular_values() {
        Ok(s) => {
            let top = s.iter().copied().fold(0.0, f64::max);
            if top.is_finite() {
                top
            } else {
                f64::INFINITY
            }
        }
        Err(_) => f64::INFINITY,
    }
}

/// The estimate of `sup_ω σ_max(T(iω))` and where it peaks (module docs).
fn peak_gain(
    closed: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    poles: &[Complex],
) -> Result<(f64, f64), RoundingError> {
    // The poles of a Hurwitz loop (the caller's check) are at least one and all nonzero,
    // so the grid's ends are finite.
    let magnitudes = poles.iter().map(|z| z.norm());
    let smallest = magnitudes.clone().fold(f64::INFINITY, f64::min);
    let largest = magnitudes.fold(0.0, f64::max);
    let mut best = (0.0, disturbance_gain(closed, b, 0.0));
    // The candidates: the logarithmic grid, and every pole's damped and natural
    // frequency (a lightly damped mode's resonance, far narrower than a grid step, sits
    // there).
    let low = smallest.log10() - DECADES_BEYOND_POLES;
    let high = largest.log10() + DECADES_BEYOND_POLES;
    let count = ((high - low) * POINTS_PER_DECADE as f64).ceil() as usize + 1;
    let mut candidates: Vec<f64> = (0..count)
        .map(|i| 10f64.powf(low + (high - low) * i as f64 / (count - 1) as f64))
        .collect();
    // One of each conjugate pair, and no ω = 0 (the search starts there): each distinct
    // pole frequency is evaluated once (a complex LU of k × k each).
    for z in poles.iter().filter(|z| z.im >= 0.0) {
        candidates.push(z.norm());
        if z.im > 0.0 {
            candidates.push(z.im);
        }
    }
    // The largest gain seen and where; a NaN gain is never kept (it compares false).
    let keep = |best: &mut (f64, f64), omega: f64, gain: f64| {
        if gain > best.1 {
            *best = (omega, gain);
        }
    };
    for &omega in &candidates {
        keep(&mut best, omega, disturbance_gain(closed, b, omega));
    }
    // Golden-section refinement in log ω within one grid step either side of the best
    // candidate (none at ω = 0).
    if best.0 > 0.0 {
        let step = std::f64::consts::LN_10 / POINTS_PER_DECADE as f64;
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x0, mut x1) = (best.0.ln() - step, best.0.ln() + step);
        for _ in 0..REFINEMENT_STEPS {
            let c = x1 - ratio * (x1 - x0);
            let d = x0 + ratio * (x1 - x0);
            let (gc, gd) = (
                disturbance_gain(closed, b, c.exp()),
                disturbance_gain(closed, b, d.exp()),
            );
            keep(&mut best, c.exp(), gc);
            keep(&mut best, d.exp(), gd);
            if gc > gd {
                x1 = d;
            } else {
                x0 = c;
            }
        }
    }
    // A NaN or infinite gain anywhere it was kept (or at ω = 0, where the search starts)
    // is a numerical failure, not a figure.
    if !best.1.is_finite() {
        return Err(RoundingError::Numerics(format!(
            "the disturbance response is not finite at ω = {:e} rad/s",
            best.0
        )));
    }
    Ok(best)
}

#[cfg(test)]
mod tests;
