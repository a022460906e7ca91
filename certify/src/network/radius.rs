//! Spectral radius of a monodromy: exact dense eigenvalues for small sizes, otherwise the
//! rigorous sparse bound `ρ(Φ) ≤ (‖Φ^p‖_∞ + ε_p)^{1/p}` (parent docs).

use super::sparse::{gamma, Tracked, UNIT_ROUNDOFF};
use super::{RadiusFigure, RadiusMethod};
use coreg_design::linalg::{eigenvalues, EigenError};
use faer::Mat;

/// Limits of the radius computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RadiusLimits {
    pub(crate) exact_max_states: usize,
    pub(crate) max_nonzeros: usize,
    pub(crate) max_work: usize,
    pub(crate) max_power: usize,
}

/// The relative margin of a computed `2^{s/p} x^{1/p}`: `exp2` and `powf` are each
/// accurate to a few ulps and their product adds one rounding, which `16u` covers. One
/// margin per figure, so a test of a case with an exactly known radius sees it.
const ROOT_MARGIN: f64 = 16.0 * UNIT_ROUNDOFF;

/// `2^{log2_scale/p} x^{1/p}` rounded up.
fn root_up(x: f64, log2_scale: f64, p: usize) -> f64 {
    (log2_scale / p as f64).exp2() * x.powf(1.0 / p as f64) * (1.0 + ROOT_MARGIN)
}

/// `2^{log2_scale/p} x^{1/p}` rounded down.
fn root_down(x: f64, log2_scale: f64, p: usize) -> f64 {
    (log2_scale / p as f64).exp2() * x.powf(1.0 / p as f64) * (1.0 - ROOT_MARGIN)
}

/// The radius of `phi` (of `Φ` restricted away from the consensus mode when `deflate`:
/// Brauer, `Φ 1 = 1` assumed), exact when small, otherwise bounded.
///
/// # Errors
/// [`EigenError`] if the dense eigenvalue iteration fails.
pub(crate) fn radius(
    phi: &Tracked,
    deflate: bool,
    limits: &RadiusLimits,
) -> Result<RadiusFigure, EigenError> {
    let n = phi.m.dim();
    if n <= limits.exact_max_states {
        exact(phi, deflate)
    } else {
        Ok(norm_bound(phi, deflate, limits))
    }
}

/// Exact dense eigenvalues of `Φ` (or of `Φ − 1vᵀ`, `v = 1/n`, Brauer).
pub(crate) fn exact(phi: &Tracked, deflate: bool) -> Result<RadiusFigure, EigenError> {
    let n = phi.m.dim();
    let mut d = phi.m.to_dense();
    // (For n = 0 the matrix is empty and there is nothing to deflate.)
    if deflate {
        let v = 1.0 / n as f64;
        d = Mat::from_fn(n, n, |i, j| d[(i, j)] - v);
    }
    let rho = eigenvalues(d.as_ref())?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    Ok(RadiusFigure {
        upper: rho,
        lower: rho,
        method: RadiusMethod::ExactDense,
        allowance: 0.0,
    })
}

/// The sparse norm bound: `Φ^p` by repeated squaring (p = 1, 2, 4, …) while the bound
/// improves and the product fits the limits; the best (smallest) bound is kept.
///
/// With `deflate` (Brauer applied to `Φ^p`, whose eigenvector 1 has eigenvalue 1): for
/// any v with `vᵀ1 = 1` the eigenvalues of `Φ^p − 1vᵀ` are `{0} ∪ {λ^p}` over the other
/// eigenvalues λ of Φ, so `ρ₂^p ≤ ‖Φ^p − 1vᵀ‖_∞`; v is the mean row of `Φ^p`.
///
/// Lower bound from the trace: `|tr Φ^p − c| ≤ n' ρ^p` (`c = 1, n' = n − 1` deflated,
/// else `c = 0, n' = n`), with `|tr(computed) − tr(exact)| ≤ n ε_p`.
pub(crate) fn norm_bound(phi: &Tracked, deflate: bool, limits: &RadiusLimits) -> RadiusFigure {
    let n = phi.m.dim();
    let (shift, dims) = if deflate {
        (1.0, n.saturating_sub(1))
    } else {
        (0.0, n)
    };
    let mut best = RadiusFigure {
        upper: f64::INFINITY,
        lower: 0.0,
        method: RadiusMethod::NormBound { power: 1 },
        allowance: 0.0,
    };
    if dims == 0 {
        best.upper = 0.0;
        return best;
    }
    // `current` holds Φ^p / 2^log2_scale (rescaled by exact powers of two after every
    // squaring, so nothing under- or overflows), its error bound in the same units.
    let mut current = phi.clone();
    let mut log2_scale = 0.0f64;
    let mut p = 1usize;
    let mut misses = 0;
    loop {
        let norm = if deflate {
            // Brauer on Φ^p needs vᵀ1 = 1, i.e. Σ v = 2^{-log} in scaled units; the
            // computed mean row misses it by `defect`, and moving v by defect/n·1 changes
            // the norm by at most |defect| (plus the rounding of the sum).
            let v = current.m.row_mean();
            let sum: f64 = v.iter().sum();
            let abs: f64 = v.iter().map(|x| x.abs()).sum();
            let defect = (sum - (-log2_scale).exp2()).abs() + gamma(n) * abs;
            current.m.deflated_norm_inf_upper(&v) + defect
        } else {
            current.m.norm_inf_upper()
        } + current.err;
        let upper = root_up(norm, log2_scale, p);
        if upper < best.upper {
            best.upper = upper;
            best.method = RadiusMethod::NormBound { power: p };
            best.allowance = current.err / (norm - current.err).max(f64::MIN_POSITIVE);
            misses = 0;
        } else {
            misses += 1;
        }
        let (tr, abs_diag) = current.m.trace();
        let slack = n as f64 * current.err + gamma(n) * abs_diag;
        let excess = (tr - shift * (-log2_scale).exp2()).abs() - slack;
        if excess > 0.0 {
            best.lower = best
                .lower
                .max(root_down(excess / dims as f64, log2_scale, p));
        }
        if !norm.is_finite() || norm == 0.0 || misses >= 2 || p.saturating_mul(2) > limits.max_power
        {
            break;
        }
        if current.m.product_work(&current.m) > limits.max_work {
            break;
        }
        match current.mul_within(&current, limits.max_nonzeros, usize::MAX) {
            Some(mut next) => {
                p *= 2;
                log2_scale *= 2.0;
                // Rescale so that the ∞-norm is about 1 (an exact power of two).
                let e = next.m.norm_inf_upper().log2().floor();
                if e.is_finite() && e != 0.0 {
                    let f = (-e).exp2();
                    next.m.scale(f);
                    next.err *= f;
                    log2_scale += e;
                }
                current = next;
            }
            None => break,
        }
    }
    best.lower = best.lower.min(best.upper);
    best
}
