//! Per-subgraph transition matrices of the observer and estimator errors, block-diagonal
//! over the subgraph's components, and their product over one period (parent docs).

use super::sparse::{dense_power_tracked, Csr, Tracked};
use super::Part;
use coreg_design::design::Design;
use coreg_design::discrete::{estimator_step_gain, observer_step_injection, transition_matrices};
use coreg_design::linalg::expm;
use coreg_design::scenario::Graph;
use faer::Mat;

/// How one subgraph's dwell is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Law {
    /// The continuous-time error dynamics over `duration` seconds (reference, h → 0).
    Continuous {
        /// Seconds the subgraph is active.
        duration: f64,
    },
    /// `steps` samples of the discrete law at step `h`.
    Discrete {
        /// Sample time, seconds.
        h: f64,
        /// Samples per dwell.
        steps: usize,
    },
}

/// One agent's incoming links in one subgraph (0-based agents, duplicates merged,
/// self-loops ignored as in `Graph::laplacian_and_leader_matrix`).
#[derive(Debug, Clone, Default)]
struct Incoming {
    leader: f64,
    links: Vec<(usize, f64)>,
}

impl Incoming {
    fn agent_degree(&self) -> f64 {
        self.links.iter().map(|l| l.1).sum()
    }
}

fn incoming(g: &Graph) -> Vec<Incoming> {
    let mut inc = vec![Incoming::default(); g.agents];
    for e in &g.edges {
        if e.to == 0 || e.to > g.agents || e.from > g.agents || e.from == e.to {
            continue;
        }
        let me = &mut inc[e.to - 1];
        if e.from == 0 {
            me.leader += e.weight;
        } else if let Some(l) = me.links.iter_mut().find(|l| l.0 == e.from - 1) {
            l.1 += e.weight;
        } else {
            me.links.push((e.from - 1, e.weight));
        }
    }
    inc
}

/// Components of the agent–agent links of one subgraph (direction ignored; the leader
/// is an input, not a node), 0-based and sorted.
fn components(inc: &[Incoming]) -> Vec<Vec<usize>> {
    let n = inc.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for (i, a) in inc.iter().enumerate() {
        for &(j, _) in &a.links {
            let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
            parent[ri.max(rj)] = ri.min(rj);
        }
    }
    let mut index = vec![usize::MAX; n];
    let mut comps: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let r = find(&mut parent, i);
        if index[r] == usize::MAX {
            index[r] = comps.len();
            comps.push(Vec::new());
        }
        comps[index[r]].push(i);
    }
    comps
}

/// The constants the observer blocks need (per axis).
struct ObserverConstants {
    /// `ℓ = χ πᵀ`.
    ell: Vec<f64>,
    mu: f64,
    /// ξ.
    xi: Mat<f64>,
}

/// Observer block of component `comp` (states `k` per agent), with its error bound.
fn observer_block(
    c: &ObserverConstants,
    inc: &[Incoming],
    comp: &[usize],
    local: &[usize],
    law: Law,
) -> (Mat<f64>, f64) {
    let k = c.ell.len();
    let size = comp.len() * k;
    match law {
        Law::Discrete { h, steps } => {
            let (e, _) = transition_matrices(k - 1, h);
            let mut s = Mat::zeros(size, size);
            for (a, &i) in comp.iter().enumerate() {
                let d = inc[i].leader + inc[i].agent_degree();
                let q = observer_step_injection(&c.ell, c.mu, d, h);
                for r in 0..k {
                    for col in 0..k {
                        s[(a * k + r, a * k + col)] = e[r][col];
                    }
                    s[(a * k + r, a * k)] -= d * q[r];
                    for &(j, w) in &inc[i].links {
                        s[(a * k + r, local[j] * k)] += w * q[r];
                    }
                }
            }
            dense_power_tracked(&s, steps)
        }
        Law::Continuous { duration } => {
            let mut m = Mat::zeros(size, size);
            for (a, &i) in comp.iter().enumerate() {
                let d = inc[i].leader + inc[i].agent_degree();
                for r in 0..k {
                    for col in 0..k {
                        m[(a * k + r, a * k + col)] = c.xi[(r, col)] * duration;
                    }
                    m[(a * k + r, a * k)] -= c.mu * d * c.ell[r] * duration;
                    for &(j, w) in &inc[i].links {
                        m[(a * k + r, local[j] * k)] += c.mu * w * c.ell[r] * duration;
                    }
                }
            }
            (expm(m.as_ref()), 0.0)
        }
    }
}

/// Estimator block of component `comp`, with its error bound.
fn estimator_block(
    mu: f64,
    inc: &[Incoming],
    comp: &[usize],
    local: &[usize],
    law: Law,
) -> (Mat<f64>, f64) {
    let size = comp.len();
    match law {
        Law::Discrete { h, steps } => {
            let mut s = Mat::zeros(size, size);
            for (a, &i) in comp.iter().enumerate() {
                let d = inc[i].agent_degree();
                let g = estimator_step_gain(mu, d, h);
                s[(a, a)] = 1.0 - g * d;
                for &(j, w) in &inc[i].links {
                    s[(a, local[j])] += g * w;
                }
            }
            dense_power_tracked(&s, steps)
        }
        Law::Continuous { duration } => {
            let mut m = Mat::zeros(size, size);
            for (a, &i) in comp.iter().enumerate() {
                m[(a, a)] = -mu * inc[i].agent_degree() * duration;
                for &(j, w) in &inc[i].links {
                    m[(a, local[j])] += mu * w * duration;
                }
            }
            (expm(m.as_ref()), 0.0)
        }
    }
}

/// The transition of `part` over one dwell of `g` under `law`: a sparse matrix,
/// block-diagonal over the components of `g`, with its error bound (the largest block
/// bound: the ∞-norm of a block-diagonal matrix is the largest block norm).
pub(crate) fn dwell_transition(design: &Design, g: &Graph, part: Part, law: Law) -> Tracked {
    let inc = incoming(g);
    let comps = components(&inc);
    let mut local = vec![0usize; inc.len()];
    for comp in &comps {
        for (a, &i) in comp.iter().enumerate() {
            local[i] = a;
        }
    }
    let per_agent = match part {
        Part::Observer => design.order + 1,
        Part::Estimator => 1,
    };
    let constants = ObserverConstants {
        ell: (0..=design.order).map(|r| design.chi[(r, 0)]).collect(),
        mu: design.observer_mu,
        xi: design.exosystem.xi.clone(),
    };
    let mut err = 0.0f64;
    let blocks: Vec<(Vec<usize>, Mat<f64>)> = comps
        .iter()
        .map(|comp| {
            let (b, e) = match part {
                Part::Observer => observer_block(&constants, &inc, comp, &local, law),
                Part::Estimator => estimator_block(design.estimator_mu, &inc, comp, &local, law),
            };
            err = err.max(e);
            let idx = comp
                .iter()
                .flat_map(|&i| (0..per_agent).map(move |r| i * per_agent + r))
                .collect();
            (idx, b)
        })
        .collect();
    Tracked {
        m: Csr::from_blocks(inc.len() * per_agent, &blocks),
        err,
    }
}

/// `Φ = T_K ⋯ T_1` over the subgraphs of one period (later subgraphs on the left), each
/// `T_k` the [`dwell_transition`] of subgraph k.
pub(crate) fn period_monodromy(
    design: &Design,
    graphs: &[&Graph],
    part: Part,
    law: Law,
) -> Tracked {
    let mut phi: Option<Tracked> = None;
    for g in graphs {
        let t = dwell_transition(design, g, part, law);
        phi = Some(match phi {
            None => t,
            Some(p) => t.mul(&p),
        });
    }
    phi.unwrap_or_else(|| Tracked {
        m: Csr::from_blocks(0, &[]),
        err: 0.0,
    })
}
