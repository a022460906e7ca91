//! The sampled-data controller law: the discretization every generated controller and
//! the reference implementation share, and the constant tables it needs.
//!
//! Each agent's compensator (eqs. 12, 15, 27) runs at sample instants `t_k` with step
//! `h = t_{k+1} − t_k` (given at run time), its inputs held over the step (zero-order
//! hold). Per axis `a`, with `ℓ = χ π^T ∈ R^{m+1}` (eq. 11), leader-path slot 0 of each
//! axis block being the path estimate `r_i = Π η_i`:
//!
//! ```text
//! ê_i      = ζ_i − r_i − r_fi                                   (eq. 27)
//! u_i      = K1 col(ζ_i, v_i) + K2 z_i                          (eq. 27, from the state at t_k)
//! η_{i,a} ← E(h) η_{i,a} + μ F(h) ℓ Σ_j a_ij (r_{j,a} − r_{i,a})   (eq. 12, j = 0..N)
//! ζ_i      ← ζ_i + h (v_i + μ' Σ_j a_ij (ζ_j − ζ_i − p_ji))         (eq. 15, j = 1..N)
//! z_{i,a}  ← E(h) z_{i,a} + g(h) ê_{i,a}                         (eq. 27)
//! ```
//!
//! where `E(h) = e^{ξ h}` (entries `h^{c−r}/(c−r)!` for `c ≥ r`), `F(h) = ∫_0^h e^{ξ s} ds`
//! (entries `h^{c−r+1}/(c−r+1)!`) and `g(h) = F(h) e_{m+1}`. Since ξ is nilpotent these
//! are polynomials in h: no transcendental function is needed at run time, so the
//! generated `no_std` code stays dependency-free.
//!
//! **Error order.** The internal model update is the *exact* zero-order-hold
//! discretization (error 0 for held ê). The observer update is exact for the leader's
//! free motion and first-order (exponential Euler) in the coupling: local error
//! O(h²), global O(h). The estimator update is forward Euler, global O(h); it is stable
//! for `h μ' d_i < 2` (d_i the agent's in-degree weight), which the sample times used here
//! (h ≤ 1e-2 with μ' d_i ≤ 30) satisfy with a wide margin. The control is held over the
//! step, as the plant's zero-order-hold input.

use crate::design::Design;
use crate::linalg::to_rows;

/// The constants of the sampled-data law, as plain numbers (what codegen formats).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerTables {
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// Number of agents N.
    pub agent_count: usize,
    /// Observer coupling μ.
    pub observer_mu: f64,
    /// Estimator gain μ'.
    pub estimator_mu: f64,
    /// The design's sample time (the generated crate's default step).
    pub sample_time: f64,
    /// `ℓ = χ π^T` (m+1 entries), the per-axis observer injection (eq. 11).
    pub observer_injection: Vec<f64>,
    /// `1/j!` for `j = 0..=m+1`, the coefficients of `E(h)` and `F(h)`.
    pub inverse_factorials: Vec<f64>,
    /// Distinct gain sets `(K1, K2)` as arrays of rows.
    pub gains: Vec<GainTable>,
    /// Per agent (index 0 = agent 1): which entry of `gains` it uses.
    pub agent_gain: Vec<usize>,
    /// Per agent: the formation offset `r_fi`.
    pub offsets: Vec<Vec<f64>>,
}

/// One gain set `K = [K1 K2]`.
#[derive(Debug, Clone, PartialEq)]
pub struct GainTable {
    /// `K1`, n × 2n, acting on `col(ζ, v)`.
    pub state_gain: Vec<Vec<f64>>,
    /// `K2`, n × n(m+1), acting on `z`.
    pub compensator_gain: Vec<Vec<f64>>,
}

impl ControllerTables {
    /// Extracts the tables from a design.
    pub fn from_design(design: &Design) -> Self {
        let m = design.order;
        let observer_injection = (0..=m).map(|r| design.chi[(r, 0)]).collect();
        let mut inverse_factorials = Vec::with_capacity(m + 2);
        let mut f = 1.0;
        for j in 0..=m + 1 {
            if j > 0 {
                f /= j as f64;
            }
            inverse_factorials.push(f);
        }
        let mut gains: Vec<GainTable> = Vec::new();
        let mut agent_gain = Vec::with_capacity(design.agents.len());
        for agent in &design.agents {
            let table = GainTable {
                state_gain: to_rows(agent.state_gain().as_ref()),
                compensator_gain: to_rows(agent.compensator_gain().as_ref()),
            };
            let index = match gains.iter().position(|g| *g == table) {
                Some(k) => k,
                None => {
                    gains.push(table);
                    gains.len() - 1
                }
            };
            agent_gain.push(index);
        }
        Self {
            dimension: design.dimension,
            order: m,
            agent_count: design.agents.len(),
            observer_mu: design.observer_mu,
            estimator_mu: design.estimator_mu,
            sample_time: design.sample_time,
            observer_injection,
            inverse_factorials,
            gains,
            agent_gain,
            offsets: design.offsets.clone(),
        }
    }
}

/// `E(h) = e^{ξ h}` and `F(h) = ∫_0^h e^{ξ s} ds` for path order m, as dense
/// (m+1)×(m+1) arrays of rows (reference form of the polynomials above).
pub fn transition_matrices(order: usize, h: f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let k = order + 1;
    let mut powers = vec![1.0; k + 1];
    let mut inv_fact = vec![1.0; k + 1];
    for j in 1..=k {
        powers[j] = powers[j - 1] * h;
        inv_fact[j] = inv_fact[j - 1] / j as f64;
    }
    let e = (0..k)
        .map(|r| {
            (0..k)
                .map(|c| {
                    if c >= r {
                        powers[c - r] * inv_fact[c - r]
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let f = (0..k)
        .map(|r| {
            (0..k)
                .map(|c| {
                    if c >= r {
                        powers[c - r + 1] * inv_fact[c - r + 1]
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    (e, f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exosystem::shift_matrix;
    use crate::linalg::expm;
    use faer::Mat;

    #[test]
    fn transition_polynomials_match_the_matrix_exponential() {
        for m in 0..7 {
            let h = 0.37;
            let k = m + 1;
            let (e, f) = transition_matrices(m, h);
            // Van Loan: exp([[ξ, I], [0, 0]] h) = [[E, F], [0, I]].
            let xi = shift_matrix(m);
            let big = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
                (true, true) => xi[(i, j)] * h,
                (true, false) if i == j - k => h,
                _ => 0.0,
            });
            let ex = expm(big.as_ref());
            for r in 0..k {
                for c in 0..k {
                    assert!((ex[(r, c)] - e[r][c]).abs() <= 1e-14 * (1.0 + e[r][c].abs()));
                    assert!((ex[(r, c + k)] - f[r][c]).abs() <= 1e-14 * (1.0 + f[r][c].abs()));
                }
            }
        }
    }
}
