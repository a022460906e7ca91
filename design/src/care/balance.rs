//! Symplectic diagonal balancing of the CARE's Hamiltonian: an exact change of state
//! coordinates that makes the Hamiltonian's norm, and with it every roundoff-based
//! tolerance, reflect the problem rather than the units of its states.
//!
//! # The mathematics
//!
//! A change of state coordinates `x = T x̃`, `T = diag(t₁, …, tₙ)`, turns the CARE data
//! into `Ã = T⁻¹AT`, `G̃ = T⁻¹GT⁻¹`, `Q̃ = TQT`, and its stabilizing solution into
//! `X̃ = TXT`. The Hamiltonian becomes `H̃ = D⁻¹HD` with the *symplectic* diagonal
//! `D = diag(T, T⁻¹)`, so `H̃` is again Hamiltonian with the same spectrum. Entry
//! `H_ij` is multiplied by `d_j/d_i`; for the pair `(k, n+k)` and `t = t_k`, the squared
//! Frobenius norm of `H̃` depends on `t` as
//!
//! ```text
//!     f(t) = 2t²(‖Ã₍·,k₎‖² + ‖Q̃₍·,k₎‖²) + 2t⁻²(‖Ã₍k,·₎‖² + ‖G̃₍k,·₎‖²) + t⁴Q̃ₖₖ² + t⁻⁴G̃ₖₖ² + c,
//! ```
//!
//! (column and row norms without the diagonal entry `k`), a convex function of `log t`.
//! In the manner of LAPACK's `gebal` (Parlett & Reinsch 1969) and of Benner's
//! symplectic balancing (Benner 2000), sweeps over `k` multiply `t_k` by the power of
//! two that decreases `f` by at least 5 %, until a sweep changes nothing. Powers of two
//! make every scaled entry, and the back-transformation `X = T⁻¹X̃T⁻¹`, exact in
//! floating point (short of overflow or underflow, which is checked where `X` is
//! formed).
//!
//! A pair whose `t`-growing or `t`-shrinking terms all vanish has no finite minimizer
//! (the state is decoupled on one side) and is left unscaled; so is everything when
//! `n = 0`.
//!
//! # References
//! - B. N. Parlett & C. Reinsch, *Balancing a matrix for calculation of eigenvalues and
//!   eigenvectors*, Numer. Math. 13 (1969) 293–304.
//! - P. Benner, *Symplectic balancing of Hamiltonian matrices*, SIAM J. Sci. Comput. 22
//!   (2000) 1885–1904.

use faer::{Mat, MatRef};

/// The balanced CARE data `Ã = T⁻¹AT`, `G̃ = T⁻¹GT⁻¹`, `Q̃ = TQT` and the scaling `T`.
pub(super) struct Balanced {
    /// `Ã`.
    pub(super) a: Mat<f64>,
    /// `G̃` (symmetric, as `G`).
    pub(super) g: Mat<f64>,
    /// `Q̃` (symmetric, as `Q`).
    pub(super) q: Mat<f64>,
    /// The diagonal of `T`, powers of two.
    pub(super) t: Vec<f64>,
}

/// Largest number of sweeps; each sweep that changes anything lowers `‖H̃‖_F²` by at
/// least 5 % of one pair's share, so the limit is a guard, not a tuning parameter.
const MAX_SWEEPS: usize = 200;

/// `|log₂ t_k|` never exceeds this, so that `t⁴` and `t⁻⁴` stay far inside the range
/// of `f64` whatever the data.
const MAX_EXPONENT: i32 = 128;

/// Balances `(A, G, Q)` (all `n×n`, `G` and `Q` symmetric) as described in the module
/// documentation.
pub(super) fn balance(a: MatRef<'_, f64>, g: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Balanced {
    let n = a.nrows();
    let (mut a, mut g, mut q) = (a.to_owned(), g.to_owned(), q.to_owned());
    let mut exponent = vec![0_i32; n];
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for k in 0..n {
            let off = |m: &Mat<f64>, column: bool| -> f64 {
                (0..n)
                    .filter(|&i| i != k)
                    .map(|i| {
                        let v = if column { m[(i, k)] } else { m[(k, i)] };
                        v * v
                    })
                    .sum()
            };
            let grow = 2.0 * (off(&a, true) + off(&q, true));
            let shrink = 2.0 * (off(&a, false) + off(&g, false));
            let (grow4, shrink4) = (q[(k, k)].powi(2), g[(k, k)].powi(2));
            if grow + grow4 == 0.0 || shrink + shrink4 == 0.0 {
                continue;
            }
            let f = |e: i32| {
                let t2 = 2f64.powi(2 * e);
                grow * t2 + shrink / t2 + grow4 * t2 * t2 + shrink4 / (t2 * t2)
            };
            // Steps that keep the exponent within ±MAX_EXPONENT.
            let (most, least) = (MAX_EXPONENT - exponent[k], -MAX_EXPONENT - exponent[k]);
            let mut step = 0_i32;
            while step < most && f(step + 1) < 0.95 * f(step) {
                step += 1;
            }
            if step == 0 {
                while step > least && f(step - 1) < 0.95 * f(step) {
                    step -= 1;
                }
            }
            if step != 0 {
                changed = true;
                exponent[k] += step;
                let t = 2f64.powi(step);
                scale_pair(&mut a, &mut g, &mut q, k, t);
            }
        }
        if !changed {
            break;
        }
    }
    Balanced {
        a,
        g,
        q,
        t: exponent.iter().map(|&e| 2f64.powi(e)).collect(),
    }
}

/// Applies `t_k ← t_k · t` to the data: column `k` of `Ã` times `t`, row `k` divided
/// by `t`; row and column `k` of `G̃` divided by `t`, of `Q̃` multiplied by `t`.
fn scale_pair(a: &mut Mat<f64>, g: &mut Mat<f64>, q: &mut Mat<f64>, k: usize, t: f64) {
    let n = a.nrows();
    for i in 0..n {
        a[(i, k)] *= t;
        g[(i, k)] /= t;
        q[(i, k)] *= t;
    }
    for j in 0..n {
        a[(k, j)] /= t;
        g[(k, j)] /= t;
        q[(k, j)] *= t;
    }
}

/// `T⁻¹ M` (rows divided by `t`), for `W̃ = T⁻¹W`.
pub(super) fn rows_divided(t: &[f64], m: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] / t[i])
}

/// `T⁻¹ X̃ T⁻¹`, the solution in the original coordinates.
pub(super) fn unbalanced_solution(t: &[f64], x: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / t[i] / t[j])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn hamiltonian_norm(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> f64 {
        (2.0 * a.squared_norm_l2() + g.squared_norm_l2() + q.squared_norm_l2()).sqrt()
    }

    /// The balanced data is exactly `T⁻¹AT`, `T⁻¹GT⁻¹`, `TQT` for the reported `T`
    /// (powers of two, so the identity holds bit for bit), and the norm does not grow.
    #[test]
    fn balancing_is_an_exact_symplectic_similarity_that_reduces_the_norm() {
        let mut rng = SplitMix64::new(0xba1a_0001);
        for n in [1, 2, 5, 12] {
            // Badly scaled states: x_i in units spanning 2^±20.
            let units: Vec<f64> = (0..n)
                .map(|i| 2f64.powi(((i * 7) % 41) as i32 - 20))
                .collect();
            let a = Mat::from_fn(n, n, |i, j| rng.normal() * units[i] / units[j]);
            let bq = Mat::from_fn(n, n, |i, _| rng.normal() / units[i]);
            let bg = Mat::from_fn(n, 2, |i, _| rng.normal() * units[i]);
            let q = &bq * bq.transpose();
            let g = &bg * bg.transpose();
            let b = balance(a.as_ref(), g.as_ref(), q.as_ref());
            assert!(b.t.iter().all(|t| t.log2().fract() == 0.0));
            for i in 0..n {
                for j in 0..n {
                    let (ti, tj) = (b.t[i], b.t[j]);
                    assert_eq!(b.a[(i, j)], a[(i, j)] * tj / ti, "n = {n}");
                    assert_eq!(b.g[(i, j)], g[(i, j)] / ti / tj, "n = {n}");
                    assert_eq!(b.q[(i, j)], q[(i, j)] * ti * tj, "n = {n}");
                }
            }
            let (before, after) = (
                hamiltonian_norm(&a, &g, &q),
                hamiltonian_norm(&b.a, &b.g, &b.q),
            );
            assert!(after <= before, "n = {n}: {after:e} > {before:e}");
            if n > 1 {
                // The units span 2^40: balancing removes almost all of it.
                assert!(after <= 1e-3 * before, "n = {n}: {after:e} vs {before:e}");
            }
        }
    }

    /// The contract of the sweeps, checked from the balanced data alone: no pair's
    /// scaling by 2 or by ½ lowers its part of ‖H̃‖_F² by 5 % or more (or the pair is
    /// one-sided, or at the exponent limit).
    fn assert_locally_optimal(b: &Balanced) {
        let n = b.a.nrows();
        for k in 0..n {
            let off = |m: &Mat<f64>, column: bool| -> f64 {
                (0..n)
                    .filter(|&i| i != k)
                    .map(|i| if column { m[(i, k)] } else { m[(k, i)] }.powi(2))
                    .sum()
            };
            let up = [
                2.0 * (off(&b.a, true) + off(&b.q, true)),
                b.q[(k, k)].powi(2),
            ];
            let down = [
                2.0 * (off(&b.a, false) + off(&b.g, false)),
                b.g[(k, k)].powi(2),
            ];
            if up == [0.0; 2] || down == [0.0; 2] || b.t[k].log2().abs() >= 128.0 {
                continue;
            }
            let f = |t2: f64| up[0] * t2 + down[0] / t2 + up[1] * t2 * t2 + down[1] / (t2 * t2);
            for t2 in [4.0, 0.25] {
                assert!(
                    f(t2) >= 0.95 * f(1.0),
                    "pair {k} can still improve: {:?}",
                    b.t
                );
            }
        }
    }

    /// Badly scaled chains whose Q and G touch only the ends (zero diagonals elsewhere), a
    /// pair whose two `t`-growing terms are equal, and random data: every result is a
    /// fixed point of the sweeps.
    #[test]
    fn balanced_data_admits_no_further_improving_step() {
        let n = 6;
        let a = Mat::from_fn(n, n, |i, j| match (i as i64 - j as i64, i) {
            (1, _) => 2f64.powi(3 * i as i32),
            (-1, _) => 2f64.powi(-3 * j as i32),
            _ => 0.0,
        });
        let q = Mat::from_fn(n, n, |i, j| if (i, j) == (0, 0) { 1.0 } else { 0.0 });
        let g = Mat::from_fn(
            n,
            n,
            |i, j| if (i, j) == (n - 1, n - 1) { 1.0 } else { 0.0 },
        );
        let b = balance(a.as_ref(), g.as_ref(), q.as_ref());
        assert!(b.t.iter().any(|&t| t != 1.0), "{:?}", b.t);
        assert_locally_optimal(&b);
        // Pair 0 with its two t-growing terms equal, 2(Ã₁₀² + Q̃₂₀²) = Q̃₀₀² = 4, and a
        // large G̃₀₀ pulling t₀ up, while pairs 1 and 2 are one-sided (so nothing else
        // moves and the equality persists); then the mirror case, the t-shrinking terms
        // equal (2(Ã₀₁² + G̃₀₂²) = G̃₀₀² = 4) and a large Q̃₀₀ pulling t₀ down.
        let big = 2f64.powi(20);
        let entries = |list: &[((usize, usize), f64)]| {
            Mat::from_fn(3, 3, |i, j| {
                list.iter()
                    .find(|(at, _)| *at == (i, j) || *at == (j, i))
                    .map_or(0.0, |&(_, v)| v)
            })
        };
        let a = Mat::from_fn(3, 3, |i, j| if (i, j) == (1, 0) { 1.0 } else { 0.0 });
        let q = entries(&[((0, 0), 2.0), ((0, 2), 1.0)]);
        let g = entries(&[((0, 0), big)]);
        let b = balance(a.as_ref(), g.as_ref(), q.as_ref());
        assert!(b.t[0] > 1.0 && b.t[1] == 1.0 && b.t[2] == 1.0, "{:?}", b.t);
        assert_locally_optimal(&b);
        let a = Mat::from_fn(3, 3, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        let q = entries(&[((0, 0), big)]);
        let g = entries(&[((0, 0), 2.0), ((0, 2), 1.0)]);
        let b = balance(a.as_ref(), g.as_ref(), q.as_ref());
        assert!(b.t[0] < 1.0 && b.t[1] == 1.0 && b.t[2] == 1.0, "{:?}", b.t);
        assert_locally_optimal(&b);
        let mut rng = SplitMix64::new(0xba1a_0002);
        for n in [1, 3, 8] {
            let a = Mat::from_fn(n, n, |_, _| {
                rng.normal() * 2f64.powi((rng.normal() * 10.0) as i32)
            });
            let bq = Mat::from_fn(n, 1, |_, _| rng.normal());
            let bg = Mat::from_fn(n, 1, |_, _| rng.normal());
            let b = balance(
                a.as_ref(),
                (&bg * bg.transpose()).as_ref(),
                (&bq * bq.transpose()).as_ref(),
            );
            assert_locally_optimal(&b);
        }
    }

    /// Data whose optimum lies beyond 2^±128 (Ã₀₁ = 2^300, Ã₁₀ = 2^−300 and nothing else
    /// want t₀/t₁ = 2^300): the exponents stop exactly at the limits, and the scaled data
    /// is still exact.
    #[test]
    fn the_scaling_stops_at_the_exponent_limit() {
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => 2f64.powi(300),
            (1, 0) => 2f64.powi(-300),
            _ => 0.0,
        });
        let zero = Mat::<f64>::zeros(2, 2);
        let b = balance(a.as_ref(), zero.as_ref(), zero.as_ref());
        let exponents: Vec<f64> = b.t.iter().map(|t| t.log2()).collect();
        assert!(exponents.iter().all(|e| e.abs() <= 128.0), "{exponents:?}");
        assert_eq!(exponents, vec![128.0, -128.0]);
        assert_eq!(b.a[(0, 1)], a[(0, 1)] * b.t[1] / b.t[0]);
        assert!(b.a.is_all_finite() && b.g.is_all_finite() && b.q.is_all_finite());
    }

    /// A pair with nothing on one side (a state with no coupling into Q or A's column)
    /// is left alone instead of being scaled without end.
    #[test]
    fn a_one_sided_pair_is_left_unscaled() {
        // State 1 drives state 0 (Ã₀₁ = 5) but nothing reaches it and G, Q ignore it.
        let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 5.0 } else { 0.0 });
        let g = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 0) { 1.0 } else { 0.0 });
        let q = Mat::<f64>::zeros(2, 2);
        let b = balance(a.as_ref(), g.as_ref(), q.as_ref());
        assert_eq!(b.t, vec![1.0, 1.0]);
        let empty = balance(
            Mat::<f64>::zeros(0, 0).as_ref(),
            Mat::<f64>::zeros(0, 0).as_ref(),
            Mat::<f64>::zeros(0, 0).as_ref(),
        );
        assert!(empty.t.is_empty());
    }

    #[test]
    fn back_transformations_divide_by_the_scaling() {
        let t = [2.0, 0.25];
        let m = Mat::from_fn(2, 2, |i, j| (1 + i + 2 * j) as f64);
        let rows = rows_divided(&t, m.as_ref());
        let x = unbalanced_solution(&t, m.as_ref());
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(rows[(i, j)], m[(i, j)] / t[i]);
                assert_eq!(x[(i, j)], m[(i, j)] / (t[i] * t[j]));
            }
        }
    }
}
