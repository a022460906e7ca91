//! The switching schedule σ(t) as the simulator sees it: which subgraph is active at a
//! sample or an instant, where the switches are, and each subgraph's incoming links in
//! a flat, allocation-free form.
//!
//! **Switch instants are hit exactly.** For a switching network with dwell τ and
//! sample time h, when τ/h is an integer (within 1e-9, as in every shipped scenario) the
//! active subgraph at sample k is `(k div (τ/h)) mod K`, computed in integers: no
//! floating-point drift (`0.3 / 0.1 = 2.9999999999999996` would otherwise put sample
//! 300 in the wrong dwell). Otherwise the subgraph active at `t_k` is
//! `floor(t_k/τ + 1e-9) mod K`. In the sampled-data simulation the graph only matters at
//! the sample instants (messages are exchanged then), so a switch between samples takes
//! effect at the next sample; the continuous-time reference splits its integration step
//! at every switch instant ([`Schedule::next_switch_in`]).
//!
//! [`random_periodic_network`] draws a random jointly connected schedule (random dwell
//! times, random link drops) expressed as an ordinary periodic [`Network`], so that its
//! Floquet certificate can be computed by `coreg_certify`.

use crate::rng::Rng;
use coreg_design::scenario::{Edge, Graph, Network};

/// Relative tolerance of the integer dwell test and of switch-instant comparisons.
const SWITCH_TOLERANCE: f64 = Network::DWELL_TOLERANCE;

/// One subgraph's incoming links per agent, in flat arrays (no allocation to read).
#[derive(Debug, Clone, PartialEq)]
pub struct CompiledGraph {
    agents: usize,
    /// `starts[i]..starts[i+1]` indexes the links into agent `i + 1`.
    starts: Vec<usize>,
    /// Sending node of each link (0 = leader, j = agent j).
    sources: Vec<usize>,
    /// Weight `a_ij` of each link (repeated links merged by adding weights).
    weights: Vec<f64>,
}

impl CompiledGraph {
    /// Compiles `graph`; edges into node 0 or out of range are ignored (the scenario
    /// validator never produces them).
    pub fn new(graph: &Graph) -> Self {
        let n = graph.agents;
        let mut per_agent: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for e in &graph.edges {
            if e.to == 0 || e.to > n || e.from > n || e.from == e.to {
                continue;
            }
            let list = &mut per_agent[e.to - 1];
            match list.iter_mut().find(|(j, _)| *j == e.from) {
                Some((_, w)) => *w += e.weight,
                None => list.push((e.from, e.weight)),
            }
        }
        let mut starts = Vec::with_capacity(n + 1);
        let (mut sources, mut weights) = (Vec::new(), Vec::new());
        starts.push(0);
        for mut list in per_agent {
            list.sort_by_key(|&(j, _)| j);
            for (j, w) in list {
                sources.push(j);
                weights.push(w);
            }
            starts.push(sources.len());
        }
        Self {
            agents: n,
            starts,
            sources,
            weights,
        }
    }

    /// Number of agents N.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// The links into agent `agent` (1-based) as `(sources, weights)`; empty if out of range.
    pub fn incoming(&self, agent: usize) -> (&[usize], &[f64]) {
        if agent == 0 || agent > self.agents {
            return (&[], &[]);
        }
        let (a, b) = (self.starts[agent - 1], self.starts[agent]);
        (&self.sources[a..b], &self.weights[a..b])
    }

    /// The largest number of incoming links of any agent.
    pub fn max_in_degree(&self) -> usize {
        self.starts
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0)
    }

    /// Total number of directed links.
    pub fn link_count(&self) -> usize {
        self.sources.len()
    }
}

/// The compiled schedule of a [`Network`] for one sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    graphs: Vec<CompiledGraph>,
    /// Dwell τ of a switching network, `None` for a static one.
    dwell: Option<f64>,
    /// `τ/h` when it is an integer.
    dwell_samples: Option<usize>,
    sample_time: f64,
}

impl Schedule {
    /// Compiles `network` for controller sample time `sample_time` (> 0).
    pub fn new(network: &Network, sample_time: f64) -> Self {
        let graphs: Vec<CompiledGraph> =
            network.subgraphs().iter().map(CompiledGraph::new).collect();
        let dwell = match network {
            Network::Static(_) => None,
            Network::Switching { dwell, .. } => Some(*dwell),
        };
        let dwell_samples = network.samples_per_dwell(sample_time);
        Self {
            graphs,
            dwell,
            dwell_samples,
            sample_time,
        }
    }

    /// Whether the dwell is a whole number of samples (always true for a static network).
    pub fn is_commensurate(&self) -> bool {
        self.dwell.is_none() || self.dwell_samples.is_some()
    }

    /// Number of subgraphs.
    pub fn len(&self) -> usize {
        self.graphs.len()
    }

    /// Whether the schedule has no subgraph (never true for a validated scenario).
    pub fn is_empty(&self) -> bool {
        self.graphs.is_empty()
    }

    /// Subgraph `index` (panics if out of range: indices come from this schedule).
    pub fn graph(&self, index: usize) -> &CompiledGraph {
        &self.graphs[index]
    }

    /// The largest in-degree over all subgraphs.
    pub fn max_in_degree(&self) -> usize {
        self.graphs
            .iter()
            .map(CompiledGraph::max_in_degree)
            .max()
            .unwrap_or(0)
    }

    /// Index of the subgraph active at sample `k` (time `k h`).
    pub fn index_at_sample(&self, k: usize) -> usize {
        let count = self.graphs.len().max(1);
        match (self.dwell, self.dwell_samples) {
            (None, _) => 0,
            (Some(_), Some(ds)) => (k / ds) % count,
            (Some(_), None) => self.index_at_time(k as f64 * self.sample_time),
        }
    }

    /// Index of the subgraph active at time `t ≥ 0` (a switch instant belongs to the
    /// subgraph that starts there).
    pub fn index_at_time(&self, t: f64) -> usize {
        let count = self.graphs.len().max(1);
        match self.dwell {
            None => 0,
            Some(d) => ((t / d + SWITCH_TOLERANCE).floor().max(0.0) as usize) % count,
        }
    }

    /// The first switch instant strictly inside `(t0, t1)` (beyond a relative tolerance
    /// of both ends), if any.
    pub fn next_switch_in(&self, t0: f64, t1: f64) -> Option<f64> {
        let d = self.dwell?;
        if self.graphs.len() <= 1 {
            return None;
        }
        let tol = SWITCH_TOLERANCE * d;
        let s = ((t0 + tol) / d).floor() + 1.0;
        let ts = s * d;
        (ts > t0 + tol && ts < t1 - tol).then_some(ts)
    }
}

/// Options of [`random_periodic_network`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomScheduleOptions {
    /// Base dwell τ_b; every random dwell is a multiple `k τ_b`.
    pub base_dwell: f64,
    /// Largest multiple k (each dwell uniform in `1..=max_multiple` base dwells).
    pub max_multiple: usize,
    /// Probability that a link of a subgraph is dropped for that dwell.
    pub drop_probability: f64,
    /// Passes over the base subgraphs per period (random order in each pass).
    pub rounds: usize,
}

/// Key of a link for drop decisions: undirected agent–agent links drop as a pair
/// (keeping Assumption 2's symmetry), leader links individually.
fn link_key(e: &Edge) -> (usize, usize) {
    if e.from == 0 {
        (0, e.to)
    } else {
        (e.from.min(e.to), e.from.max(e.to))
    }
}

/// A random, jointly connected, periodic schedule built from `subgraphs`.
///
/// One period is `rounds` passes over the base subgraphs, each pass in a random order;
/// each visit keeps the subgraph for a random whole number of base dwells and drops each
/// of its links (undirected pairs together) with probability `drop_probability`. In the
/// last pass, a link that has not been kept at least once in the period is forced on,
/// so the period's union equals the base union: if the base schedule satisfies
/// Assumptions 1 and 2, so does this one, over every window of two periods. The result
/// is a [`Network::Switching`] with dwell `base_dwell` in which a visit of k base dwells
/// is the same subgraph repeated k times.
pub fn random_periodic_network(
    subgraphs: &[Graph],
    options: &RandomScheduleOptions,
    rng: &mut Rng,
) -> Network {
    let agents = subgraphs.first().map_or(0, |g| g.agents);
    let mut kept: Vec<(usize, usize)> = Vec::new();
    let mut out: Vec<Graph> = Vec::new();
    let rounds = options.rounds.max(1);
    for round in 0..rounds {
        let mut order: Vec<usize> = (0..subgraphs.len()).collect();
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        for &g in &order {
            let mut dropped: Vec<(usize, usize)> = Vec::new();
            let mut decided: Vec<(usize, usize)> = Vec::new();
            for e in &subgraphs[g].edges {
                let key = link_key(e);
                if decided.contains(&key) {
                    continue;
                }
                decided.push(key);
                let must_keep = round + 1 == rounds && !kept.contains(&key);
                if !must_keep && rng.chance(options.drop_probability) {
                    dropped.push(key);
                } else if !kept.contains(&key) {
                    kept.push(key);
                }
            }
            let graph = Graph {
                agents,
                edges: subgraphs[g]
                    .edges
                    .iter()
                    .copied()
                    .filter(|e| !dropped.contains(&link_key(e)))
                    .collect(),
            };
            let multiple = 1 + rng.below(options.max_multiple.max(1));
            for _ in 0..multiple {
                out.push(graph.clone());
            }
        }
    }
    Network::Switching {
        subgraphs: out,
        dwell: options.base_dwell,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(from: usize, to: usize) -> Edge {
        Edge {
            from,
            to,
            weight: 1.0,
        }
    }

    fn paper_subgraphs() -> Vec<Graph> {
        let g = |edges: Vec<Edge>| Graph { agents: 4, edges };
        vec![
            g(vec![edge(0, 1)]),
            g(vec![edge(1, 2), edge(2, 1)]),
            g(vec![edge(2, 3), edge(3, 2)]),
            g(vec![edge(3, 4), edge(4, 3)]),
            g(vec![edge(0, 3)]),
            g(vec![edge(1, 4), edge(4, 1)]),
        ]
    }

    #[test]
    fn integer_dwell_hits_switches_exactly() {
        let net = Network::Switching {
            subgraphs: paper_subgraphs(),
            dwell: 0.3,
        };
        let s = Schedule::new(&net, 1e-3);
        assert!(s.is_commensurate());
        assert_eq!(s.index_at_sample(299), 0);
        assert_eq!(s.index_at_sample(300), 1);
        assert_eq!(s.index_at_sample(1800), 0);
        assert_eq!(s.index_at_time(0.3), 1);
        assert_eq!(s.next_switch_in(0.25, 0.35), Some(0.3));
        assert_eq!(s.next_switch_in(0.3, 0.35), None);
    }

    #[test]
    fn compiled_graph_merges_and_lists_incoming_links() {
        let g = Graph {
            agents: 3,
            edges: vec![edge(2, 1), edge(0, 1), edge(2, 1), edge(1, 3)],
        };
        let c = CompiledGraph::new(&g);
        assert_eq!(c.incoming(1), (&[0usize, 2][..], &[1.0, 2.0][..]));
        assert_eq!(c.incoming(2), (&[][..], &[][..]));
        assert_eq!(c.incoming(3).0, &[1]);
        assert_eq!(c.max_in_degree(), 2);
    }

    #[test]
    fn random_schedule_keeps_the_union() {
        let base = paper_subgraphs();
        let opts = RandomScheduleOptions {
            base_dwell: 0.05,
            max_multiple: 4,
            drop_probability: 0.5,
            rounds: 3,
        };
        for seed in 0..20 {
            let net = random_periodic_network(&base, &opts, &mut Rng::new(seed));
            let union = CompiledGraph::new(&net.union());
            let base_union = CompiledGraph::new(&Graph::union(4, &base));
            for i in 1..=4 {
                assert_eq!(union.incoming(i).0, base_union.incoming(i).0, "seed {seed}");
            }
        }
    }
}
