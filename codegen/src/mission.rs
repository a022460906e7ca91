//! What a firmware needs from the scenario besides the control law, as the generated
//! code records it: the leader's path polynomial (for the agent that acts as or relays
//! the leader) and the switching schedule (the dwell, the subgraphs, which node every
//! agent hears in each). Selection and copying only, as the rest of codegen; the one
//! derived figure, the samples per dwell, is the scenario's own
//! ([`Network::samples_per_dwell`]).

use coreg_design::scenario::{Network, Scenario};

/// One directed link: in subgraph `subgraph`, agent `to` hears node `from` (0 is the
/// leader) with link weight `weight`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Index of the subgraph (0-based, in switching order).
    pub subgraph: usize,
    /// The sending node (0 = leader, j = agent j).
    pub from: usize,
    /// The receiving agent (1-based).
    pub to: usize,
    /// The link weight `a_ij > 0`.
    pub weight: f64,
}

/// The scenario's path and schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// `a_0, …, a_m` of `r_0(t) = Σ_k a_k t^k`, each of length n.
    pub path: Vec<Vec<f64>>,
    /// How long each subgraph is active (s); `None` for a static network.
    pub dwell: Option<f64>,
    /// `dwell / sample_time` when it is a whole number.
    pub samples_per_dwell: Option<usize>,
    /// Number of subgraphs (1 for a static network).
    pub subgraph_count: usize,
    /// Every link, by subgraph, then receiving agent, then sender.
    pub links: Vec<Link>,
}

impl Mission {
    /// The path and schedule of `scenario` at its controller sample time.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        let network = &scenario.network;
        let mut links: Vec<Link> = network
            .subgraphs()
            .iter()
            .enumerate()
            .flat_map(|(subgraph, graph)| {
                graph.edges.iter().map(move |e| Link {
                    subgraph,
                    from: e.from,
                    to: e.to,
                    weight: e.weight,
                })
            })
            .collect();
        links.sort_by_key(|l| (l.subgraph, l.to, l.from));
        Self {
            path: scenario.path.clone(),
            dwell: match network {
                Network::Static(_) => None,
                Network::Switching { dwell, .. } => Some(*dwell),
            },
            samples_per_dwell: network.samples_per_dwell(scenario.control.sample_time),
            subgraph_count: network.subgraphs().len(),
            links,
        }
    }

    /// A placeholder for tables made without a scenario: a path at rest at the origin
    /// (m + 1 zero coefficients of n entries) and one static graph without links.
    pub fn at_rest(dimension: usize, order: usize) -> Self {
        Self {
            path: vec![vec![0.0; dimension]; order + 1],
            dwell: None,
            samples_per_dwell: None,
            subgraph_count: 1,
            links: Vec::new(),
        }
    }
}
