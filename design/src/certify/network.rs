//! Network certification (SPEC §3 and the error dynamics after eqs. 12 and 15).
//!
//! **Assumptions.** On the union of the schedule's subgraphs (for a periodic schedule,
//! the union over one period is the union over every window of one period):
//! - Assumption 1: every agent is reachable from the leader (node 0) along directed
//!   edges `from → to`;
//! - Assumption 2: every agent–agent link is undirected (in each subgraph, `a_ij = a_ji`
//!   among agents) and the agents-only union is connected.
//!
//! **Floquet analysis.** The observer error obeys `η̃' = (I_N ⊗ Ξ − μ H_σ ⊗ (L Π)) η̃`.
//! Everything is `I_n ⊗ ·` over the axes, so one axis of size N(m+1) suffices:
//! `M_k = I_N ⊗ ξ − μ H_k ⊗ (χ π^T π)`. Over one period of the schedule the monodromy is
//! `Φ = e^{M_K τ} ⋯ e^{M_1 τ}` (τ the dwell time) and the error converges iff `ρ(Φ) < 1`;
//! the implied exponential rate is `−ln ρ(Φ) / T` per second, `T = K τ`.
//! The estimator error `ζ̃' = −μ' (L_σ ⊗ I_n) ζ̃` gives, per axis, the N×N monodromy
//! `Ψ = ∏ e^{−μ' L_k τ}`. Since `L_k 1 = 0`, `Ψ 1 = 1` always (the consensus mode, the
//! common constant c); convergence of the disagreement means every *other* eigenvalue
//! has modulus < 1. We drop the one eigenvalue closest to 1 and report the largest
//! remaining modulus. A static network is analysed over a nominal period of 1 s.

use crate::design::Design;
use crate::linalg::{eigenvalues, expm, kron, EigenError};
use crate::scenario::{Graph, Network};
use faer::Mat;

/// One Floquet (monodromy) result.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// Spectral radius of the monodromy over one period (excluding the consensus mode
    /// for the estimator).
    pub spectral_radius: f64,
    /// The period, seconds.
    pub period: f64,
    /// Implied exponential convergence rate `−ln ρ / T`, 1/s (negative if diverging).
    pub rate_per_second: f64,
}

impl Floquet {
    fn new(spectral_radius: f64, period: f64) -> Self {
        Self {
            spectral_radius,
            period,
            rate_per_second: -spectral_radius.ln() / period,
        }
    }

    /// Whether the error dynamics contract over a period (`ρ < 1`).
    pub fn converges(&self) -> bool {
        self.spectral_radius < 1.0
    }
}

/// A directed agent–agent link whose reverse is missing or has another weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectedLink {
    /// Subgraph index (0-based).
    pub subgraph: usize,
    /// Sending agent.
    pub from: usize,
    /// Receiving agent.
    pub to: usize,
}

/// Everything certified about the network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkReport {
    /// Agents (1-based) not reachable from the leader in the union (Assumption 1).
    pub unreachable_agents: Vec<usize>,
    /// Agent–agent links that are not undirected (Assumption 2).
    pub directed_links: Vec<DirectedLink>,
    /// Connected components of the agents-only union (Assumption 2 needs exactly one).
    pub agent_components: Vec<Vec<usize>>,
    /// Observer error monodromy (per axis, N(m+1) states).
    pub observer: Floquet,
    /// Estimator disagreement monodromy (per axis, N states, consensus mode excluded).
    pub estimator: Floquet,
}

impl NetworkReport {
    /// Assumption 1 holds.
    pub fn assumption_1(&self) -> bool {
        self.unreachable_agents.is_empty()
    }

    /// Assumption 2 holds.
    pub fn assumption_2(&self) -> bool {
        self.directed_links.is_empty() && self.agent_components.len() == 1
    }

    /// The agents' union components as text, e.g. `{1, 2} {3, 4}`.
    pub fn agent_components_text(&self) -> String {
        self.agent_components
            .iter()
            .map(|c| {
                let members: Vec<String> = c.iter().map(usize::to_string).collect();
                format!("{{{}}}", members.join(", "))
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Agents not reachable from node 0 along directed edges of `g`.
pub fn unreachable_from_leader(g: &Graph) -> Vec<usize> {
    let mut seen = vec![false; g.agents + 1];
    seen[0] = true;
    let mut stack = vec![0usize];
    while let Some(u) = stack.pop() {
        for e in g.edges.iter().filter(|e| e.from == u) {
            if !seen[e.to] {
                seen[e.to] = true;
                stack.push(e.to);
            }
        }
    }
    (1..=g.agents).filter(|&i| !seen[i]).collect()
}

/// Agent–agent links of `g` without an equal-weight reverse link.
pub fn directed_links(subgraph: usize, g: &Graph) -> Vec<DirectedLink> {
    let adj = g.adjacency();
    let mut out = Vec::new();
    for i in 1..=g.agents {
        for j in 1..=g.agents {
            if i != j && adj[(i, j)] != 0.0 && adj[(i, j)] != adj[(j, i)] {
                out.push(DirectedLink {
                    subgraph,
                    from: j,
                    to: i,
                });
            }
        }
    }
    out
}

/// Connected components (1-based agents, sorted) of the agents-only part of `g`,
/// links taken without direction.
pub fn agent_components(g: &Graph) -> Vec<Vec<usize>> {
    let n = g.agents;
    let mut parent: Vec<usize> = (0..=n).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        let mut y = x;
        while p[y] != r {
            let next = p[y];
            p[y] = r;
            y = next;
        }
        r
    }
    for e in g.edges.iter().filter(|e| e.from != 0) {
        let (a, b) = (find(&mut parent, e.from), find(&mut parent, e.to));
        parent[a.max(b)] = a.min(b);
    }
    let mut comps: Vec<Vec<usize>> = Vec::new();
    let mut root_index = vec![usize::MAX; n + 1];
    for i in 1..=n {
        let r = find(&mut parent, i);
        if root_index[r] == usize::MAX {
            root_index[r] = comps.len();
            comps.push(Vec::new());
        }
        comps[root_index[r]].push(i);
    }
    comps
}

/// The dwell per subgraph and the subgraphs of one period.
fn schedule(network: &Network) -> (Vec<&Graph>, f64) {
    match network {
        Network::Static(g) => (vec![g], 1.0),
        Network::Switching { subgraphs, dwell } => (subgraphs.iter().collect(), *dwell),
    }
}

/// `∏_k e^{M_k τ}` (later subgraphs on the left).
fn monodromy(blocks: &[Mat<f64>], dwell: f64) -> Mat<f64> {
    let size = blocks.first().map_or(0, Mat::nrows);
    let mut phi = Mat::<f64>::identity(size, size);
    for m in blocks {
        let step = expm((m * dwell).as_ref());
        phi = &step * &phi;
    }
    phi
}

/// Observer error monodromy radius (per axis).
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration fails.
pub fn observer_floquet(design: &Design, network: &Network) -> Result<Floquet, EigenError> {
    let (graphs, dwell) = schedule(network);
    let n_agents = design.agents.len();
    let xi = &design.exosystem.xi;
    let pi = &design.exosystem.pi;
    let coupling = &(&design.chi * pi.transpose()) * pi; // χ π^T π
    let blocks: Vec<Mat<f64>> = graphs
        .iter()
        .map(|g| {
            let (_, h) = g.laplacian_and_leader_matrix();
            kron(
                Mat::<f64>::identity(n_agents, n_agents).as_ref(),
                xi.as_ref(),
            ) - kron(h.as_ref(), coupling.as_ref()) * design.observer_mu
        })
        .collect();
    let phi = monodromy(&blocks, dwell);
    let rho = eigenvalues(phi.as_ref())?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    Ok(Floquet::new(rho, dwell * graphs.len() as f64))
}

/// Estimator disagreement monodromy radius (per axis, consensus mode excluded).
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration fails.
pub fn estimator_floquet(design: &Design, network: &Network) -> Result<Floquet, EigenError> {
    let (graphs, dwell) = schedule(network);
    let blocks: Vec<Mat<f64>> = graphs
        .iter()
        .map(|g| g.laplacian_and_leader_matrix().0 * (-design.estimator_mu))
        .collect();
    let psi = monodromy(&blocks, dwell);
    let mut ev = eigenvalues(psi.as_ref())?;
    if let Some(k) = (0..ev.len()).min_by(|&a, &b| {
        let da = (ev[a] - crate::linalg::Complex::new(1.0, 0.0)).norm();
        let db = (ev[b] - crate::linalg::Complex::new(1.0, 0.0)).norm();
        da.total_cmp(&db)
    }) {
        ev.remove(k);
    }
    let rho = ev.iter().map(|z| z.norm()).fold(0.0, f64::max);
    Ok(Floquet::new(rho, dwell * graphs.len() as f64))
}

/// Checks Assumptions 1 and 2 and computes both Floquet radii.
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn certify_network(design: &Design, network: &Network) -> Result<NetworkReport, EigenError> {
    let union = network.union();
    Ok(NetworkReport {
        unreachable_agents: unreachable_from_leader(&union),
        directed_links: network
            .subgraphs()
            .iter()
            .enumerate()
            .flat_map(|(k, g)| directed_links(k, g))
            .collect(),
        agent_components: agent_components(&union),
        observer: observer_floquet(design, network)?,
        estimator: estimator_floquet(design, network)?,
    })
}
