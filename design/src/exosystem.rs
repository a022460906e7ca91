//! The virtual leader (exosystem) that generates the polynomial path (docs/model.md §M2, eqs. 5–7).
//!
//! The path of order m is `r_0(t) = a_m t^m + … + a_1 t + a_0` with `a_k ∈ R^n`. Per axis
//! the leader state is `(r, r', …, r^(m))`, which obeys `η' = ξ η`, `r = π η` with
//!
//! - `ξ ∈ R^{(m+1)×(m+1)}`: the upper shift matrix (ones on the superdiagonal),
//! - `π = e_1^T ∈ R^{1×(m+1)}`.
//!
//! The full leader is `η_0' = Ξ η_0`, `r_0 = Π η_0` with `Ξ = I_n ⊗ ξ`, `Π = I_n ⊗ π`, the
//! state being axis-major: slot `a(m+1) + k` holds `r^(k)` of axis `a`. At `t = 0`,
//! `r^(k)(0) = k! a_k`, which is [`Exosystem::initial_state`].

use crate::linalg::block_diag_repeat;
use faer::Mat;

/// The leader system of the path: `ξ, π, Ξ, Π` and `η_0(0)` (eqs. 5–7).
#[derive(Debug, Clone, PartialEq)]
pub struct Exosystem {
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// `ξ`, (m+1)×(m+1) upper shift matrix.
    pub xi: Mat<f64>,
    /// `π = e_1^T`, 1×(m+1).
    pub pi: Mat<f64>,
    /// `Ξ = I_n ⊗ ξ`, n(m+1)×n(m+1).
    pub big_xi: Mat<f64>,
    /// `Π = I_n ⊗ π`, n×n(m+1).
    pub big_pi: Mat<f64>,
    /// `η_0(0)`: slot `a(m+1)+k` holds `k! a_k[a]`.
    pub initial_state: Vec<f64>,
}

/// The (m+1)×(m+1) upper shift matrix `ξ` (ones on the superdiagonal).
pub fn shift_matrix(order: usize) -> Mat<f64> {
    let k = order + 1;
    Mat::from_fn(k, k, |i, j| if j == i + 1 { 1.0 } else { 0.0 })
}

impl Exosystem {
    /// Builds the leader from the path coefficients `a_0, …, a_m` (each of length n).
    ///
    /// The caller (the scenario validator) guarantees at least one coefficient and equal
    /// lengths; with ragged input the shorter vectors are read as zero-padded.
    pub fn from_coefficients(coefficients: &[Vec<f64>]) -> Self {
        let order = coefficients.len().saturating_sub(1);
        let dimension = coefficients.iter().map(Vec::len).max().unwrap_or(0);
        let xi = shift_matrix(order);
        let pi = Mat::from_fn(1, order + 1, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let big_xi = block_diag_repeat(dimension, xi.as_ref());
        let big_pi = block_diag_repeat(dimension, pi.as_ref());
        let mut initial_state = vec![0.0; dimension * (order + 1)];
        let mut factorial = 1.0;
        for (k, a_k) in coefficients.iter().enumerate() {
            if k > 0 {
                factorial *= k as f64;
            }
            for (axis, value) in a_k.iter().enumerate() {
                initial_state[axis * (order + 1) + k] = factorial * value;
            }
        }
        Self {
            dimension,
            order,
            xi,
            pi,
            big_xi,
            big_pi,
            initial_state,
        }
    }

    /// The path `r_0(t)` evaluated directly from the coefficients (Horner per axis).
    pub fn path_at(coefficients: &[Vec<f64>], t: f64) -> Vec<f64> {
        let n = coefficients.iter().map(Vec::len).max().unwrap_or(0);
        (0..n)
            .map(|axis| {
                coefficients.iter().rev().fold(0.0, |acc, a_k| {
                    acc * t + a_k.get(axis).copied().unwrap_or(0.0)
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Leader state at time t from the exact exponential of the nilpotent ξ:
    /// `exp(ξ t)` has entries `t^(j-i)/(j-i)!` above the diagonal.
    fn leader_state_at(exo: &Exosystem, t: f64) -> Vec<f64> {
        let k = exo.order + 1;
        let mut out = vec![0.0; exo.initial_state.len()];
        for axis in 0..exo.dimension {
            for i in 0..k {
                let mut term = 1.0;
                let mut acc = 0.0;
                for j in i..k {
                    if j > i {
                        term *= t / (j - i) as f64;
                    }
                    acc += term * exo.initial_state[axis * k + j];
                }
                out[axis * k + i] = acc;
            }
        }
        out
    }

    #[test]
    fn leader_output_reproduces_the_polynomial() {
        let coefficients = vec![
            vec![-10.0, 5.0, 0.0],
            vec![2.0, -4.0, 1.0],
            vec![1.0, 2.0, 0.0],
            vec![0.5, 0.0, -0.25],
        ];
        let exo = Exosystem::from_coefficients(&coefficients);
        assert_eq!((exo.dimension, exo.order), (3, 3));
        for &t in &[0.0, 0.3, 1.7, 4.0] {
            let eta = leader_state_at(&exo, t);
            let r = Exosystem::path_at(&coefficients, t);
            for (axis, &r_axis) in r.iter().enumerate() {
                let r_from_eta: f64 = (0..exo.big_pi.ncols())
                    .map(|j| exo.big_pi[(axis, j)] * eta[j])
                    .sum();
                assert!((r_from_eta - r_axis).abs() <= 1e-12 * (1.0 + r_axis.abs()));
            }
        }
    }

    #[test]
    fn shapes_and_nilpotency() {
        let exo = Exosystem::from_coefficients(&[vec![1.0, 2.0], vec![3.0, 4.0]]);
        assert_eq!((exo.big_xi.nrows(), exo.big_xi.ncols()), (4, 4));
        assert_eq!((exo.big_pi.nrows(), exo.big_pi.ncols()), (2, 4));
        let xi2 = &exo.xi * &exo.xi;
        assert_eq!(xi2.norm_l2(), 0.0);
        assert_eq!(exo.initial_state, vec![1.0, 3.0, 2.0, 4.0]);
    }

    #[test]
    fn constant_path_has_zero_order() {
        let exo = Exosystem::from_coefficients(&[vec![7.0]]);
        assert_eq!(exo.order, 0);
        assert_eq!(exo.xi[(0, 0)], 0.0);
        assert_eq!(exo.initial_state, vec![7.0]);
    }
}
