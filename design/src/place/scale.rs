//! Exact power-of-two prescaling of placement problems whose data lie far outside the
//! unit range.
//!
//! `A + B K` has the eigenvalues `λ` iff `A/σ + (B/β)(β K/σ)` has the eigenvalues `λ/σ`,
//! with the same eigenvectors. With σ and β powers of two every scaled entry is exact
//! (barring subnormal results), so the scaled problem is the same problem: its gain
//! maps back as `K = (σ/β) K̃`, its poles as `σ μ̃`, and relative pole errors and the
//! eigenvector condition are unchanged. Without it, the norms and inner products of the
//! placement overflow for entries beyond about 10¹⁵⁰ (or underflow for entries below
//! about 10⁻¹⁵⁰), and a controllable pair was reported uncontrollable.
//!
//! The scale of `B` matters too, although controllability does not depend on it: the
//! controllability tests compare the Hessenberg (or staircase) subdiagonals of A with
//! `n·ε·max(‖A‖, ‖B‖)`, so a B ten orders of magnitude larger than A makes a well
//! controllable pair look uncontrollable.
//!
//! Let `e_A` be the exponent of the power of two nearest `max(max|a_ij|, max|λ|)` and
//! `e_B` that of `max|b_ij|` (0 for zero data). The problem is prescaled, with
//! `σ = 2^e_A` and `β = 2^e_B` (both brought to about 1), when `|e_A| > SAFE_EXPONENT`,
//! `|e_B| > SAFE_EXPONENT` or `|e_A − e_B| > RELATIVE_EXPONENT`; otherwise it is placed
//! as it is, so the designs of ordinary data are bit for bit those of the unscaled
//! methods.

use super::{PerAxisPlacement, PlaceError, Placement};
use crate::linalg::Complex;
use faer::{Mat, MatRef};

/// Magnitudes within `2^±SAFE_EXPONENT` (about 10^±60) are placed as they are: their
/// squares and the products of a few of them stay far inside the range of f64.
const SAFE_EXPONENT: i32 = 200;

/// A and B within a factor `2^RELATIVE_EXPONENT` (about 10⁶) of each other are placed as
/// they are; the controllability tolerances then misjudge a subdiagonal by at most that
/// factor times `n·ε`, far below any subdiagonal that matters.
const RELATIVE_EXPONENT: i32 = 20;

/// Exponents of the scale factors are clamped to this, so that `2^e` and `2^−e` are
/// both normal numbers.
const MAX_EXPONENT: i32 = 1000;

/// The factors σ (for A and the poles) and β (for B) of a prescaled problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Prescale {
    /// `log₂ σ`.
    a_exponent: i32,
    /// `log₂ β`.
    b_exponent: i32,
}

/// The largest |entry| of a matrix (0 for an empty one); no overflow, unlike a norm.
fn max_abs(m: MatRef<'_, f64>) -> f64 {
    let mut top = 0.0_f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            top = top.max(m[(i, j)].abs());
        }
    }
    top
}

/// The exponent of the power of two nearest `x` (in the log sense), clamped to
/// `±MAX_EXPONENT`; 0 when `x` is 0.
fn exponent_of(x: f64) -> i32 {
    if x == 0.0 || !x.is_finite() {
        return 0;
    }
    // |log₂ x| ≤ 1075 for finite nonzero x, so the cast is exact.
    (x.log2().round() as i32).clamp(-MAX_EXPONENT, MAX_EXPONENT)
}

fn pow2(e: i32) -> f64 {
    2.0_f64.powi(e)
}

/// A placement result that maps back from the prescaled problem to the original.
pub(crate) trait MapBack: Sized {
    /// The result for the original data.
    ///
    /// # Errors
    /// [`PlaceError::Breakdown`] if a gain overflows or underflows f64.
    fn map_back(self, s: &Prescale) -> Result<Self, PlaceError>;
}

impl MapBack for Placement {
    fn map_back(self, s: &Prescale) -> Result<Self, PlaceError> {
        s.placement_back(self)
    }
}

impl MapBack for PerAxisPlacement {
    fn map_back(self, s: &Prescale) -> Result<Self, PlaceError> {
        s.per_axis_back(self)
    }
}

impl Prescale {
    /// Places the scaled problem `(A/σ, B/β, λ/σ)` with `place` and maps its result, or
    /// its error, back to the units of the original.
    ///
    /// # Errors
    /// `place`'s errors (modes and poles in the original units), and
    /// [`PlaceError::Breakdown`] if a gain overflows or underflows f64.
    pub fn place<T: MapBack>(
        &self,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        poles: &[Complex],
        place: impl FnOnce(MatRef<'_, f64>, MatRef<'_, f64>, &[Complex]) -> Result<T, PlaceError>,
    ) -> Result<T, PlaceError> {
        place(self.a(a).as_ref(), self.b(b).as_ref(), &self.poles(poles))
            .map_err(|e| self.error_back(e))
            .and_then(|r| r.map_back(self))
    }

    /// The prescaling a validated problem needs, or `None` when its data are in the safe
    /// range (then it is placed unscaled).
    pub fn needed(a: MatRef<'_, f64>, b: MatRef<'_, f64>, poles: &[Complex]) -> Option<Self> {
        let pole_top = poles
            .iter()
            .map(|z| z.re.abs().max(z.im.abs()))
            .fold(0.0, f64::max);
        let a_exponent = exponent_of(max_abs(a).max(pole_top));
        let b_exponent = exponent_of(max_abs(b));
        let needed = a_exponent.abs() > SAFE_EXPONENT
            || b_exponent.abs() > SAFE_EXPONENT
            || (a_exponent - b_exponent).abs() > RELATIVE_EXPONENT;
        needed.then_some(Self {
            a_exponent,
            b_exponent,
        })
    }

    /// `A/σ`.
    fn a(&self, a: MatRef<'_, f64>) -> Mat<f64> {
        let f = pow2(-self.a_exponent);
        Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * f)
    }

    /// `B/β`.
    fn b(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        let f = pow2(-self.b_exponent);
        Mat::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)] * f)
    }

    /// `λ/σ`.
    fn poles(&self, poles: &[Complex]) -> Vec<Complex> {
        let f = pow2(-self.a_exponent);
        poles
            .iter()
            .map(|z| Complex::new(z.re * f, z.im * f))
            .collect()
    }

    fn pole_back(&self, z: Complex) -> Complex {
        let f = pow2(self.a_exponent);
        Complex::new(z.re * f, z.im * f)
    }

    /// `K = (σ/β) K̃` (in two exact steps: σ/β itself may not be representable); a
    /// [`PlaceError::Breakdown`] when the true gain overflows f64 or a nonzero entry
    /// underflows to a subnormal or zero (the gain would then not place the poles).
    fn gain_back(&self, k: &Mat<f64>) -> Result<Mat<f64>, PlaceError> {
        let (up, down) = (pow2(self.a_exponent), pow2(-self.b_exponent));
        let gain = Mat::from_fn(k.nrows(), k.ncols(), |i, j| k[(i, j)] * up * down);
        let mut what = None;
        for j in 0..k.ncols() {
            for i in 0..k.nrows() {
                let g = gain[(i, j)];
                if !g.is_finite() {
                    what = Some("the gain overflows f64");
                } else if k[(i, j)] != 0.0 && g.abs() < f64::MIN_POSITIVE {
                    what = what.or(Some("the gain underflows f64"));
                }
            }
        }
        match what {
            None => Ok(gain),
            Some(what) => Err(PlaceError::Breakdown {
                what: what.to_string(),
            }),
        }
    }

    /// The placement of the original problem from that of the scaled one.
    ///
    /// # Errors
    /// [`PlaceError::Breakdown`] if the gain overflows f64.
    fn placement_back(&self, p: Placement) -> Result<Placement, PlaceError> {
        Ok(Placement {
            gain: self.gain_back(&p.gain)?,
            achieved_poles: p
                .achieved_poles
                .iter()
                .map(|&z| self.pole_back(z))
                .collect(),
            ..p
        })
    }

    /// The per-axis placement of the original problem from that of the scaled one.
    ///
    /// # Errors
    /// [`PlaceError::Breakdown`] if a gain overflows f64.
    fn per_axis_back(&self, p: PerAxisPlacement) -> Result<PerAxisPlacement, PlaceError> {
        let back = |v: &[Complex]| v.iter().map(|&z| self.pole_back(z)).collect::<Vec<_>>();
        Ok(PerAxisPlacement {
            axis_gains: p
                .axis_gains
                .iter()
                .map(|k| self.gain_back(k))
                .collect::<Result<_, _>>()?,
            axis_poles: p.axis_poles.iter().map(|v| back(v)).collect(),
            achieved_poles: back(&p.achieved_poles),
            ..p
        })
    }

    /// An error of the scaled problem in the units of the original: the modes and
    /// poles it names are multiplied by σ.
    fn error_back(&self, e: PlaceError) -> PlaceError {
        match e {
            PlaceError::Uncontrollable {
                controllable_dim,
                state_dim,
                modes,
            } => PlaceError::Uncontrollable {
                controllable_dim,
                state_dim,
                modes: modes.into_iter().map(|z| self.pole_back(z)).collect(),
            },
            PlaceError::NotConjugateClosed { pole } => PlaceError::NotConjugateClosed {
                pole: self.pole_back(pole),
            },
            PlaceError::MultiplicityExceedsRank {
                pole,
                multiplicity,
                rank,
            } => PlaceError::MultiplicityExceedsRank {
                pole: self.pole_back(pole),
                multiplicity,
                rank,
            },
            other => other,
        }
    }
}
