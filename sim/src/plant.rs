//! The true agents (docs/model.md §M1, eqs. 1–2) and their fixed-step RK4 integration.
//!
//! Agent i obeys, per axis, `p'' = γ_i1 p + γ_i2 v + γ_i3 u` with its *true* parameters
//! `γ_i = γ°_i + Δγ_i` (the simulation's `true_uncertainty`, unknown to the proposed
//! controller). The input u is held constant over each step (zero-order hold), so one
//! classical RK4 step of the linear ODE is exact to O(h^5) locally; the state is stored
//! flat, agent-major (`p[i*n + a]`). Nothing here allocates after construction.

use coreg_design::internal_model::AgentParameters;

/// Positions and velocities of all agents, with their true parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    n: usize,
    params: Vec<AgentParameters>,
    /// Positions, agent-major, N·n entries.
    pub positions: Vec<f64>,
    /// Velocities, agent-major, N·n entries.
    pub velocities: Vec<f64>,
}

impl Plant {
    /// A plant of `params.len()` agents in dimension `n` with the given initial state
    /// (flat, agent-major; the caller guarantees lengths N·n).
    pub fn new(
        n: usize,
        params: Vec<AgentParameters>,
        positions: Vec<f64>,
        velocities: Vec<f64>,
    ) -> Self {
        Self {
            n,
            params,
            positions,
            velocities,
        }
    }

    /// Position dimension n.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// Number of agents N.
    pub fn agents(&self) -> usize {
        self.params.len()
    }

    /// The true parameters of agent `i` (0-based).
    pub fn parameters(&self, i: usize) -> AgentParameters {
        self.params[i]
    }

    /// One RK4 step of length `h` with the held inputs `controls` (N·n entries).
    pub fn rk4_step(&mut self, controls: &[f64], h: f64) {
        let n = self.n;
        for (i, g) in self.params.iter().enumerate() {
            for a in 0..n {
                let k = i * n + a;
                let (p, v, u) = (self.positions[k], self.velocities[k], controls[k]);
                let acc = |p: f64, v: f64| g.g1 * p + g.g2 * v + g.g3 * u;
                let (k1p, k1v) = (v, acc(p, v));
                let (k2p, k2v) = (v + 0.5 * h * k1v, acc(p + 0.5 * h * k1p, v + 0.5 * h * k1v));
                let (k3p, k3v) = (v + 0.5 * h * k2v, acc(p + 0.5 * h * k2p, v + 0.5 * h * k2v));
                let (k4p, k4v) = (v + h * k3v, acc(p + h * k3p, v + h * k3v));
                self.positions[k] = p + h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
                self.velocities[k] = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
        }
    }

    /// `v' = γ1 p + γ2 v + γ3 u` of agent `i`, axis `a`, at the given values (used by the
    /// continuous-time reference, which integrates the plant jointly with the compensators).
    pub fn acceleration(&self, i: usize, p: f64, v: f64, u: f64) -> f64 {
        let g = self.params[i];
        g.g1 * p + g.g2 * v + g.g3 * u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_matches_the_exact_solution_of_a_stable_agent() {
        // p'' = −4p − 4v + 2u with u = 2: p_ss = 1, double pole at −2.
        // p(t) = 1 − (1 + 2t) e^{−2t} from p(0) = 0, v(0) = 0.
        let g = AgentParameters {
            g1: -4.0,
            g2: -4.0,
            g3: 2.0,
        };
        let mut plant = Plant::new(1, vec![g], vec![0.0], vec![0.0]);
        let h = 1e-2;
        for _ in 0..100 {
            plant.rk4_step(&[2.0], h);
        }
        let exact = 1.0 - 3.0 * (-2.0f64).exp();
        assert!(
            (plant.positions[0] - exact).abs() < 1e-9,
            "{}",
            plant.positions[0] - exact
        );
    }
}
