//! Internal model and augmented nominal plant (docs/model.md §M6, eqs. 24–26), and the agent
//! model matrices (docs/model.md §M1, eqs. 1–2).
//!
//! Agent i (position dimension n): `x_i = col(p_i, v_i)`,
//!
//! ```text
//! A_i = [[0, I_n], [γ1 I_n, γ2 I_n]],  B_i = [[0], [γ3 I_n]],  C_i = [I_n, 0].
//! ```
//!
//! The internal model of the order-m path is `G1 = ξ` (upper shift, (m+1)×(m+1)) and
//! `G2 = e_{m+1}`; stacked over the axes `𝒢1 = I_n ⊗ G1`, `𝒢2 = I_n ⊗ G2`. The compensator
//! `z' = 𝒢1 z + 𝒢2 e` feeds the tracking error into a chain of m+1 integrators per axis.
//! The augmented plant (state `col(p, v, z)`, size `2n + n(m+1)`) is
//!
//! ```text
//! Ā = [[A, 0], [𝒢2 C, 𝒢1]],   B̄ = [[B], [0]].
//! ```
//!
//! The same constructors take the *true* parameters `γ° + w` for the robustness checks
//! (docs/model.md §M7): `Ā(w) + B̄(w) K` is affine in w.

use crate::exosystem::shift_matrix;
use crate::linalg::block_diag_repeat;
use faer::Mat;
use serde::{Deserialize, Serialize};

/// The three scalar parameters `(γ1, γ2, γ3)` of a second-order agent `v' = γ1 p + γ2 v + γ3 u`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AgentParameters {
    /// Position coefficient γ1.
    pub g1: f64,
    /// Velocity coefficient γ2.
    pub g2: f64,
    /// Input coefficient γ3 (non-zero for a controllable agent).
    pub g3: f64,
}

impl AgentParameters {
    /// `self + w` with `w = (Δγ1, Δγ2, Δγ3)`.
    pub fn perturbed(self, w: [f64; 3]) -> Self {
        Self {
            g1: self.g1 + w[0],
            g2: self.g2 + w[1],
            g3: self.g3 + w[2],
        }
    }
}

/// The internal model `G1 = ξ`, `G2 = e_{m+1}` and its stacked form `𝒢1, 𝒢2` (eq. 24).
#[derive(Debug, Clone, PartialEq)]
pub struct InternalModel {
    /// `G1 = ξ`, (m+1)×(m+1).
    pub g1: Mat<f64>,
    /// `G2 = e_{m+1}`, (m+1)×1.
    pub g2: Mat<f64>,
    /// `𝒢1 = I_n ⊗ G1`.
    pub stacked_g1: Mat<f64>,
    /// `𝒢2 = I_n ⊗ G2`.
    pub stacked_g2: Mat<f64>,
}

impl InternalModel {
    /// The internal model for position dimension `n` and path order `m`.
    pub fn new(n: usize, m: usize) -> Self {
        let g1 = shift_matrix(m);
        let g2 = Mat::from_fn(m + 1, 1, |i, _| if i == m { 1.0 } else { 0.0 });
        let stacked_g1 = block_diag_repeat(n, g1.as_ref());
        let stacked_g2 = block_diag_repeat(n, g2.as_ref());
        Self {
            g1,
            g2,
            stacked_g1,
            stacked_g2,
        }
    }
}

/// `(A, B, C)` of one agent (eq. 2) for dimension `n`.
pub fn agent_matrices(n: usize, params: AgentParameters) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            if j == i + n {
                1.0
            } else {
                0.0
            }
        } else if j == i - n {
            params.g1
        } else if j == i {
            params.g2
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(2 * n, n, |i, j| if i == j + n { params.g3 } else { 0.0 });
    let c = Mat::from_fn(n, 2 * n, |i, j| if i == j { 1.0 } else { 0.0 });
    (a, b, c)
}

/// The augmented plant `(Ā, B̄)` of eq. 26 for the given agent parameters.
///
/// State ordering: `[p_1..p_n, v_1..v_n, z_1 (m+1 entries), …, z_n]`.
pub fn augmented_plant(
    n: usize,
    m: usize,
    params: AgentParameters,
    model: &InternalModel,
) -> (Mat<f64>, Mat<f64>) {
    let (a, b, c) = agent_matrices(n, params);
    let nz = n * (m + 1);
    let size = 2 * n + nz;
    let g2c = &model.stacked_g2 * &c;
    let a_bar = Mat::from_fn(size, size, |i, j| match (i < 2 * n, j < 2 * n) {
        (true, true) => a[(i, j)],
        (true, false) => 0.0,
        (false, true) => g2c[(i - 2 * n, j)],
        (false, false) => model.stacked_g1[(i - 2 * n, j - 2 * n)],
    });
    let b_bar = Mat::from_fn(size, n, |i, j| if i < 2 * n { b[(i, j)] } else { 0.0 });
    (a_bar, b_bar)
}

/// The single-axis block of the augmented plant: state `(p, v, z_0..z_m)`, size m+3,
/// `A_axis = [[0, 1, 0], [γ1, γ2, 0], [e_{m+1}, 0, ξ]]`, `B_axis = [0; γ3; 0]`.
pub fn axis_plant(m: usize, params: AgentParameters) -> (Mat<f64>, Mat<f64>) {
    let (a, b) = augmented_plant(1, m, params, &InternalModel::new(1, m));
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: AgentParameters = AgentParameters {
        g1: 5.0,
        g2: -10.0,
        g3: 8.0,
    };

    #[test]
    fn augmented_plant_blocks_match_eq_26() {
        let (n, m) = (3, 1);
        let model = InternalModel::new(n, m);
        let (a_bar, b_bar) = augmented_plant(n, m, PAPER, &model);
        assert_eq!((a_bar.nrows(), a_bar.ncols(), b_bar.ncols()), (12, 12, 3));
        // p' = v
        assert_eq!(a_bar[(0, 3)], 1.0);
        // v' = 5 p − 10 v + 8 u
        assert_eq!(a_bar[(4, 1)], 5.0);
        assert_eq!(a_bar[(4, 4)], -10.0);
        assert_eq!(b_bar[(4, 1)], 8.0);
        // axis 1 internal model: z_{1,0}' = z_{1,1}, z_{1,1}' = p_1
        assert_eq!(a_bar[(8, 9)], 1.0);
        assert_eq!(a_bar[(9, 1)], 1.0);
        let nonzeros = (0..12)
            .flat_map(|i| (0..12).map(move |j| (i, j)))
            .filter(|&(i, j)| a_bar[(i, j)] != 0.0)
            .count();
        // 3 (p'=v) + 6 (γ1, γ2) + 3 (ξ) + 3 (e_{m+1} p)
        assert_eq!(nonzeros, 15);
    }

    #[test]
    fn internal_model_is_nilpotent_chain() {
        let model = InternalModel::new(2, 3);
        let mut power = model.g1.clone();
        for _ in 0..3 {
            power = &power * &model.g1;
        }
        assert_eq!(power.norm_l2(), 0.0);
        assert_eq!(model.g2[(3, 0)], 1.0);
        assert_eq!(model.stacked_g2.ncols(), 2);
    }

    #[test]
    fn augmented_nominal_plant_is_controllable_when_g3_nonzero() {
        // PBH at the internal-model eigenvalue 0: rank [Ā − 0 I, B̄] must be full.
        let (a, b) = axis_plant(2, PAPER);
        let k = a.nrows();
        let stacked = Mat::from_fn(k, k + 1, |i, j| if j < k { a[(i, j)] } else { b[(i, 0)] });
        let s = stacked.singular_values().unwrap();
        assert!(s.iter().all(|&x| x > 1e-8), "{s:?}");
    }
}
