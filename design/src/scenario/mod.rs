//! Scenario files: the validated description of a swarm-tracking problem.
//!
//! A scenario (TOML, format documented in the repository README) names the agents and
//! their uncertain second-order models (docs/model.md §M1), the polynomial path (§2), the formation
//! offsets, the switching network (§3), the observer and estimator gains μ, μ' (§4a–b),
//! the requested closed-loop poles or an explicit gain (§4c), the controller sample time,
//! and optionally simulation settings.
//!
//! [`Scenario::from_toml_str`] parses and validates in one go. Validation never stops at
//! the first problem: [`ScenarioError::Invalid`] carries every [`Problem`] found, each
//! with the dotted field path (`agents.nominal.g3`, `network.subgraphs[2].edges[0].to`)
//! and the reason. The structural problems (a table expected and an array found, a
//! string where a number belongs, an unknown key) are found by reading the TOML value
//! tree strictly (with `coreg_input::Problems`) and land in the same list as the semantic ones
//! (out of the supported ranges of [`limits`], inconsistent lengths, duplicate links).
//! No input makes it panic.

mod gain_methods;
pub mod limits;
mod raw;
mod validate;

use crate::internal_model::AgentParameters;
use crate::linalg::Complex;
use faer::Mat;

pub use limits::short;
pub use validate::run_size;

pub use coreg_input::Problem;

/// Why a scenario could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is longer than [`limits::MAX_SCENARIO_BYTES`] (refused before parsing).
    #[error(
        "scenario text exceeds the supported maximum of {} bytes (8 MiB): got at least {bytes} \
         bytes",
        limits::MAX_SCENARIO_BYTES
    )]
    TooLarge {
        /// The length of the text, bytes.
        bytes: usize,
    },
    /// The text is not TOML (a syntax error). Wrong types and unknown keys are
    /// [`ScenarioError::Invalid`] problems, all listed at once.
    #[error("scenario is not valid TOML: {message}")]
    Parse {
        /// The TOML parser's message, with line and column.
        message: String,
    },
    /// The scenario parsed but some fields are wrong; every problem is listed.
    #[error("scenario has {} problem(s):\n{}", problems.len(), list(problems))]
    Invalid {
        /// Every problem found, in file order.
        problems: Vec<Problem>,
    },
}

fn list(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  - {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A closed interval `[lo, hi]` with `lo ≤ hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The uncertainty box W: one interval per parameter deviation `(Δγ1, Δγ2, Δγ3)`,
/// each containing 0 (docs/model.md §M1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertaintyBox {
    /// Interval of Δγ1.
    pub g1: Interval,
    /// Interval of Δγ2.
    pub g2: Interval,
    /// Interval of Δγ3.
    pub g3: Interval,
}

impl UncertaintyBox {
    /// The intervals as an array `[Δγ1, Δγ2, Δγ3]`.
    pub fn intervals(&self) -> [Interval; 3] {
        [self.g1, self.g2, self.g3]
    }

    /// The box scaled about the nominal point (w = 0) by `s ≥ 0`.
    pub fn scaled(&self, s: f64) -> Self {
        let sc = |i: Interval| Interval {
            lo: i.lo * s,
            hi: i.hi * s,
        };
        Self {
            g1: sc(self.g1),
            g2: sc(self.g2),
            g3: sc(self.g3),
        }
    }

    /// The 2^3 vertices; vertex `k` takes `hi` in parameter `j` iff bit `j` of `k` is set.
    pub fn vertices(&self) -> [[f64; 3]; 8] {
        let iv = self.intervals();
        std::array::from_fn(|k| {
            std::array::from_fn(|j| if k >> j & 1 == 1 { iv[j].hi } else { iv[j].lo })
        })
    }

    /// Whether `w` lies in the box (inclusive).
    pub fn contains(&self, w: [f64; 3]) -> bool {
        self.intervals()
            .iter()
            .zip(w)
            .all(|(i, x)| i.lo <= x && x <= i.hi)
    }
}

/// One agent's model: nominal parameters γ° and uncertainty box W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentSpec {
    /// Nominal `(γ°1, γ°2, γ°3)`, `γ°3 ≠ 0`.
    pub nominal: AgentParameters,
    /// Uncertainty box W of `(Δγ1, Δγ2, Δγ3)`.
    pub uncertainty: UncertaintyBox,
}

/// A directed, weighted link: agent `to` receives from node `from` (`a_{to,from} = weight`).
/// Node 0 is the leader; agents are 1..=N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Sending node (0 = leader).
    pub from: usize,
    /// Receiving agent (never 0).
    pub to: usize,
    /// Link weight `a_ij > 0`.
    pub weight: f64,
}

/// One communication graph over nodes 0..=N (undirected links stored as two edges).
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    /// Number of agents N (the graph has N+1 nodes).
    pub agents: usize,
    /// Directed edges; an undirected agent–agent link appears in both directions.
    pub edges: Vec<Edge>,
}

impl Graph {
    /// The (N+1)×(N+1) weighted adjacency `a_ij` (row i receives from column j).
    pub fn adjacency(&self) -> Mat<f64> {
        let mut a = Mat::zeros(self.agents + 1, self.agents + 1);
        for e in &self.edges {
            a[(e.to, e.from)] += e.weight;
        }
        a
    }

    /// `L_σ` (Laplacian of the agents-only subgraph, N×N) and `H_σ = L_σ + diag(a_i0)`.
    pub fn laplacian_and_leader_matrix(&self) -> (Mat<f64>, Mat<f64>) {
        let adj = self.adjacency();
        let n = self.agents;
        let mut l = Mat::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    l[(i, j)] = -adj[(i + 1, j + 1)];
                    l[(i, i)] += adj[(i + 1, j + 1)];
                }
            }
        }
        let mut h = l.clone();
        for i in 0..n {
            h[(i, i)] += adj[(i + 1, 0)];
        }
        (l, h)
    }

    /// The union of several graphs over the same nodes (weights of repeated links added).
    pub fn union<'a>(agents: usize, graphs: impl IntoIterator<Item = &'a Graph>) -> Graph {
        Graph {
            agents,
            edges: graphs
                .into_iter()
                .flat_map(|g| g.edges.iter().copied())
                .collect(),
        }
    }
}

/// The communication network (docs/model.md §M3).
#[derive(Debug, Clone, PartialEq)]
pub enum Network {
    /// One fixed graph.
    Static(Graph),
    /// Subgraphs active in turn for `dwell` seconds each, repeating periodically.
    Switching {
        /// The subgraphs in switching order.
        subgraphs: Vec<Graph>,
        /// Dwell time of each subgraph, seconds (> 0).
        dwell: f64,
    },
}

impl Network {
    /// The subgraphs in order (one for a static network).
    pub fn subgraphs(&self) -> &[Graph] {
        match self {
            Network::Static(g) => std::slice::from_ref(g),
            Network::Switching { subgraphs, .. } => subgraphs,
        }
    }

    /// The heaviest link weight of any subgraph (0 without links). A validated graph lists
    /// each ordered link once, so this is the largest entry of any subgraph's adjacency.
    pub fn heaviest_link(&self) -> f64 {
        self.subgraphs()
            .iter()
            .flat_map(|g| g.edges.iter().map(|e| e.weight))
            .fold(0.0, f64::max)
    }

    /// The union of all subgraphs.
    pub fn union(&self) -> Graph {
        let agents = self.subgraphs().first().map_or(0, |g| g.agents);
        Graph::union(agents, self.subgraphs())
    }

    /// The schedule period `T = dwell × subgraphs` (s): the window over which a
    /// switching network's error envelopes are taken. A static network has no period of
    /// its own; it gets 1 s, a window that removes no ripple but smooths sampling.
    pub fn period(&self) -> f64 {
        match self {
            Network::Static(_) => 1.0,
            Network::Switching { subgraphs, dwell } => dwell * subgraphs.len() as f64,
        }
    }

    /// Relative tolerance of [`Network::samples_per_dwell`]'s whole-number test.
    pub const DWELL_TOLERANCE: f64 = 1e-9;

    /// `dwell / sample_time` when it is a whole number ≥ 1 (to within a relative
    /// [`Network::DWELL_TOLERANCE`], so `0.3 / 0.1 = 2.9999999999999996` counts as 3),
    /// else `None`; `None` for a static network. With it the subgraph active at sample k
    /// is `(k div samples) mod K`, in integers, hitting every switch instant exactly.
    pub fn samples_per_dwell(&self, sample_time: f64) -> Option<usize> {
        let Network::Switching { dwell, .. } = self else {
            return None;
        };
        let ratio = dwell / sample_time;
        let whole = ratio.round();
        let fits = ratio.is_finite()
            && whole >= 1.0
            && whole < usize::MAX as f64
            && (ratio - whole).abs() <= Self::DWELL_TOLERANCE * ratio.max(1.0);
        fits.then_some(whole as usize)
    }

    /// Index of the subgraph active at time `t ≥ 0` (always 0 for a static network).
    pub fn active_index(&self, t: f64) -> usize {
        match self {
            Network::Static(_) => 0,
            Network::Switching { subgraphs, dwell } => {
                let k = (t / dwell).floor().max(0.0) as usize;
                k % subgraphs.len().max(1)
            }
        }
    }
}

/// How the feedback gain K is obtained (docs/model.md §M6).
#[derive(Debug, Clone, PartialEq)]
pub enum GainDesign {
    /// Robust MIMO eigenstructure assignment (Kautsky–Nichols–Van Dooren) of the poles.
    Robust {
        /// Requested closed-loop poles, closed under conjugation.
        poles: Vec<Complex>,
    },
    /// Per-axis single-input placement: the poles are dealt to the n axes.
    PerAxis {
        /// Requested closed-loop poles, closed under conjugation.
        poles: Vec<Complex>,
    },
    /// A gain designed elsewhere, to be checked and certified as given.
    Given {
        /// K, n × (2n + n(m+1)).
        gain: Mat<f64>,
    },
    /// `[control.lqr]`: the linear-quadratic regulator of the nominal augmented plant,
    /// `K = −R⁻¹B̄°ᵀX` with X the stabilizing solution of
    /// `Ā°ᵀX + XĀ° − XB̄°R⁻¹B̄°ᵀX + Q = 0` (docs/model.md §M6).
    Lqr {
        /// State weight Q, k × k with k = n(m+3): symmetric, Q ⪰ 0.
        q: Mat<f64>,
        /// Input weight R, n × n: symmetric, R ≻ 0.
        r: Mat<f64>,
    },
    /// `[control.lmi]`: robust state feedback synthesized by LMIs over the vertices of
    /// the uncertainty box (solved by `coreg-certify`'s synthesis; the design crate alone
    /// refuses it with [`crate::design::DesignError::Synthesis`]).
    Lmi(LmiSynthesisSpec),
}

/// What the LMI synthesis optimizes (`control.lmi.objective`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LmiObjective {
    /// `"scale"`: the largest box scale s such that one quadratic Lyapunov function
    /// proves decay rate ≥ `decay_rate` at every vertex of s·W.
    LargestBox {
        /// The required decay rate α ≥ 0, 1/s.
        decay_rate: f64,
    },
    /// `"rate"`: the largest decay rate α proved over the box `scale`·W.
    FastestDecay {
        /// The box scale s > 0 (1 = the scenario's W).
        scale: f64,
    },
}

/// A disk `|λ − center| < radius` of the complex plane the closed-loop poles must lie in
/// (an LMI region, Chilali & Gahinet 1996), `control.lmi.pole_disk`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleDisk {
    /// Centre on the real axis (< 0), 1/s.
    pub center: f64,
    /// Radius (> 0), 1/s.
    pub radius: f64,
}

/// `control.lmi.max_input`: `‖u(t)‖₂ ≤ bound` for all t ≥ 0, every w in the box and
/// every initial augmented error `‖x̄(0)‖₂ ≤ initial_error` of the agent's loop
/// `x̄' = (Ā(w) + B̄(w)K) x̄` (docs/model.md §M6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputBound {
    /// The largest admissible ‖u‖₂ (> 0), in the unit of the input.
    pub bound: f64,
    /// The radius of the ball of initial augmented errors (> 0).
    pub initial_error: f64,
}

/// `[control.lmi]`: the objective and constraints of the LMI gain synthesis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmiSynthesisSpec {
    /// What is maximized.
    pub objective: LmiObjective,
    /// `max_gain_norm`: a bound κ on ‖K‖₂ (enforced as `[κ²I Z; Zᵀ Y] ⪰ 0` with `Y ⪰ I`).
    pub max_gain_norm: Option<f64>,
    /// `max_input`: a bound on the input for every initial error in a ball, proved by an
    /// invariant ellipsoid of the synthesis's Lyapunov function.
    pub max_input: Option<InputBound>,
    /// `pole_disk`: a disk every vertex closed loop's poles must lie in.
    pub pole_disk: Option<PoleDisk>,
    /// `max_damping_angle`, radians in (0, π/2): the poles lie in the sector
    /// `|arg(−λ)| ≤ θ` (damping ratio ≥ cos θ).
    pub max_damping_angle: Option<f64>,
}

/// `[control]`: gain design and the controller's sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlSpec {
    /// Where K comes from.
    pub gain_design: GainDesign,
    /// Controller sample time, seconds (> 0).
    pub sample_time: f64,
    /// `control.pole_tolerance`: the largest accepted relative error of a placed pole,
    /// `|λ_achieved − λ_requested| / |λ_requested|` (matched pole by pole). Default
    /// [`ControlSpec::DEFAULT_POLE_TOLERANCE`]; a design whose achieved poles miss it is an
    /// error, never a success.
    pub pole_tolerance: f64,
    /// `[control.limits]`: plausibility bounds compiled into the generated controller.
    pub limits: ControllerLimits,
}

impl ControlSpec {
    /// 1e-6: the default relative pole-placement tolerance.
    pub const DEFAULT_POLE_TOLERANCE: f64 = 1e-6;
}

/// `[control.limits]`: optional plausibility bounds on what the deployed controller
/// accepts and emits. `None` leaves the generated default (documented in codegen).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControllerLimits {
    /// `max_link_weight`: the largest link weight a_ij a controller accepts (> 0).
    pub max_link_weight: Option<f64>,
    /// `max_path_magnitude`: the largest |component| of the leader's path sample (> 0).
    pub max_path_magnitude: Option<f64>,
    /// `input_saturation`: |u| component bound applied to the control output (> 0).
    pub input_saturation: Option<f64>,
}

/// `[certification]`: what the certificate requires beyond stability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertificationSpec {
    /// The slowest convergence rate (1/s) that counts as converging: a convergence claim
    /// passes only if its certified rate is at least this. Default
    /// [`CertificationSpec::DEFAULT_MINIMUM_RATE`].
    pub minimum_rate: f64,
}

impl CertificationSpec {
    /// 0.01 1/s: an error that shrinks by less than e in 100 s is not useful convergence.
    pub const DEFAULT_MINIMUM_RATE: f64 = 0.01;
}

impl Default for CertificationSpec {
    fn default() -> Self {
        Self {
            minimum_rate: Self::DEFAULT_MINIMUM_RATE,
        }
    }
}

/// `[simulation]`: settings of the closed-loop simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationSpec {
    /// Simulated time, seconds.
    pub horizon: f64,
    /// Plant integration steps per controller sample (≥ 1).
    pub plant_steps_per_sample: usize,
    /// Seed of every random draw (controller initial states, noise).
    pub seed: u64,
    /// `p_i(0)`, N vectors of length n.
    pub initial_positions: Vec<Vec<f64>>,
    /// `v_i(0)`, N vectors of length n.
    pub initial_velocities: Vec<Vec<f64>>,
    /// Controller states η_i(0), ζ_i(0), z_i(0) are drawn uniformly from `[lo, hi]`.
    pub controller_initial_range: (f64, f64),
    /// The true `Δγ_i` of each simulated agent.
    pub true_uncertainty: Vec<[f64; 3]>,
    /// Velocity measurement noise amplitude n_V (entries uniform in [−n_V, n_V]).
    pub velocity_noise: f64,
    /// Relative-position noise amplitude n_P of the estimator (docs/model.md §M10).
    pub relative_position_noise: f64,
}

/// A validated scenario. Every invariant listed on the fields holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Scenario name (used for generated crate names and provenance).
    pub name: String,
    /// Free-text description.
    pub description: String,
    /// Position dimension n ≥ 1.
    pub dimension: usize,
    /// The N ≥ 1 agents.
    pub agents: Vec<AgentSpec>,
    /// Path coefficients `a_0, …, a_m`, each of length n (at least one).
    pub path: Vec<Vec<f64>>,
    /// Formation offsets `r_fi`, N vectors of length n.
    pub offsets: Vec<Vec<f64>>,
    /// The communication network.
    pub network: Network,
    /// Observer gain μ > 0 (eq. 12).
    pub observer_mu: f64,
    /// Pseudo-position estimator gain μ' > 0 (eq. 15).
    pub estimator_mu: f64,
    /// Gain design and sample time.
    pub control: ControlSpec,
    /// Simulation settings, if given.
    pub simulation: Option<SimulationSpec>,
    /// Certification requirements (defaults when the table is absent).
    pub certification: CertificationSpec,
}

impl Scenario {
    /// Parses and validates a scenario from TOML text.
    ///
    /// # Errors
    /// [`ScenarioError::TooLarge`] above [`limits::MAX_SCENARIO_BYTES`];
    /// [`ScenarioError::Parse`] for text that is not TOML; [`ScenarioError::Invalid`]
    /// listing every problem: wrong value types, unknown keys, values out of the
    /// supported ranges ([`limits`]), inconsistencies.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        if text.len() > limits::MAX_SCENARIO_BYTES {
            return Err(ScenarioError::TooLarge { bytes: text.len() });
        }
        let root: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ScenarioError::Parse {
                    message: e.to_string(),
                })?;
        let mut problems = coreg_input::Problems::new();
        let raw = raw::read(&mut problems, &root);
        validate::validate(raw, problems)
    }

    /// Path order m.
    pub fn order(&self) -> usize {
        self.path.len() - 1
    }

    /// Number of agents N.
    pub fn agent_count(&self) -> usize {
        self.agents.len()
    }

    /// Size of the augmented plant, `2n + n(m+1) = n(m+3)`.
    pub fn augmented_size(&self) -> usize {
        self.dimension * (self.order() + 3)
    }
}

#[cfg(test)]
mod tests;
