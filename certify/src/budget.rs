//! Resource budget of a certification: memory and work estimated from the sizes alone,
//! checked before anything large is allocated.
//!
//! Every part of the certificate works on dense matrices whose sizes follow from the
//! position dimension n, the path order m, the number of agents N and the network's
//! components. [`estimate`] turns those sizes into bytes and floating-point operations
//! per part ([`PartEstimate`]); [`check`] refuses a certification whose part would need
//! more than [`MEMORY_LIMIT_BYTES`] or [`WORK_LIMIT_FLOPS`] with a
//! [`BudgetExceeded`] that names the part, the figure and the limit, instead of letting
//! the allocator abort or the run go on for hours. The swarm check, a necessary check
//! that is simply skipped when too large, has its own guard ([`swarm_fits`]): it becomes
//! a NOT CERTIFIED verdict, not an error.
//!
//! The estimates are upper bounds of the largest simultaneous allocation (bytes) and
//! of the arithmetic (flops, counted as multiply-adds × 2) of each part; the unit tests
//! compare them with the sizes the code actually allocates.

use coreg_design::design::Design;
use coreg_design::scenario::{Graph, Network};
use std::fmt;

/// Largest memory one part of a certification may need: 2 GiB.
pub const MEMORY_LIMIT_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// Largest work one part of a certification may need: 2e12 flops (a few minutes on one
/// core of the 2-core build machine, which runs dense kernels at ≈ 10 GFLOP/s).
pub const WORK_LIMIT_FLOPS: f64 = 2e12;

/// Newton steps budgeted for one barrier LMI solve (the solver's own cap is 400; the
/// shipped scenarios need 20–60).
const NEWTON_STEPS_PER_SOLVE: f64 = 60.0;
/// LMI solves budgeted for α* and s* (bisections to 1e-3 and 1e-2).
const LMI_SOLVES: f64 = 20.0;
/// Eigenvalue problems of the vertex and s_H searches: 8 vertices × (64 grid points +
/// ≈ 20 bisection steps + the certificates' checks).
const VERTEX_EIGENPROBLEMS: f64 = 8.0 * 100.0;
/// Flops of a dense n×n eigenvalue problem (Hessenberg + QR iterations), per n³.
const EIG_FLOPS_PER_CUBE: f64 = 25.0;
/// Flops of a dense n×n matrix exponential (scaling and squaring, ≈ 20 products), per n³.
const EXPM_FLOPS_PER_CUBE: f64 = 40.0;
/// Times the network and swarm parts are evaluated at most: once at h, then in the
/// sample-time searches of `deployed` (a switching network: 4 refutation + 16
/// certification candidates; a static one: h_max and up to 40 bisection steps).
const SAMPLE_TIME_EVALUATIONS: f64 = 42.0;
/// Live dense matrices of the largest size in the swarm check (step matrix, power
/// accumulator and base, period product, deflated copy, eigenvalue workspace).
const SWARM_LIVE_MATRICES: f64 = 6.0;

/// Bytes of an `r × c` matrix of f64.
fn matrix_bytes(r: usize, c: usize) -> f64 {
    8.0 * r as f64 * c as f64
}

/// A part of the certification, as its budget names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetPart {
    /// Vertex spectra and the s_H search (dense eigenvalues of the k×k loop).
    VertexSpectra,
    /// The continuous-time common-Lyapunov LMI (dense barrier, Hessian of k(k+1)/2).
    ContinuousLmi,
    /// The sampled-data loop's exact discrete map at ≥ 10⁴ points of W.
    SampledLoop,
    /// Observer and estimator monodromies (dense blocks per subgraph component).
    Network,
    /// The whole swarm's interconnected monodromy (necessary check).
    Swarm,
}

impl BudgetPart {
    /// The part in words.
    pub fn as_str(self) -> &'static str {
        match self {
            BudgetPart::VertexSpectra => "vertex spectra over W",
            BudgetPart::ContinuousLmi => "continuous-time common-Lyapunov LMI",
            BudgetPart::SampledLoop => "sampled-data loop (exact discrete map over W)",
            BudgetPart::Network => "observer and estimator monodromies",
            BudgetPart::Swarm => "swarm interconnection check",
        }
    }

    /// What lowers this part's cost.
    fn advice(self) -> &'static str {
        match self {
            BudgetPart::VertexSpectra | BudgetPart::ContinuousLmi | BudgetPart::SampledLoop => {
                "lower the dimension n or the path order m (the loop has n(m+3) states)"
            }
            BudgetPart::Network => {
                "split the network into smaller connected subgraphs or use fewer agents"
            }
            BudgetPart::Swarm => "use fewer agents or lower n (the swarm has N(4n + nm) states)",
        }
    }
}

/// Memory and work of one part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartEstimate {
    /// Which part.
    pub part: BudgetPart,
    /// Largest simultaneous allocation, bytes.
    pub bytes: f64,
    /// Floating-point operations of the whole part.
    pub flops: f64,
}

/// Why a certification was refused before it started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BudgetExceeded {
    /// The estimate that does not fit.
    pub estimate: PartEstimate,
    /// Whether memory (else work) is what exceeds its limit.
    pub memory: bool,
}

/// `1.5 GB`, `60 GB`, `512 MB`, … (decimal units, two significant digits).
pub fn bytes_in_words(bytes: f64) -> String {
    let units = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")];
    for (scale, unit) in units {
        if bytes >= scale {
            return format!("{} {unit}", short(bytes / scale));
        }
    }
    format!("{} B", short(bytes))
}

/// A number with two significant digits in short form (`4.5`, `60`, `1.2e3`).
fn short(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x >= 1000.0 {
        format!("{x:.1e}")
    } else if x >= 10.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.1}")
    }
}

impl fmt::Display for BudgetExceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.estimate;
        if self.memory {
            write!(
                f,
                "the {} would need {} of memory (limit {}); {}",
                e.part.as_str(),
                bytes_in_words(e.bytes),
                bytes_in_words(MEMORY_LIMIT_BYTES),
                e.part.advice()
            )
        } else {
            write!(
                f,
                "the {} would need {:.1e} floating-point operations (limit {:.0e}); {}",
                e.part.as_str(),
                e.flops,
                WORK_LIMIT_FLOPS,
                e.part.advice()
            )
        }
    }
}

impl std::error::Error for BudgetExceeded {}

impl PartEstimate {
    /// `Err` if this part exceeds a limit (memory first).
    pub fn fits(self) -> Result<(), BudgetExceeded> {
        if self.bytes.is_nan() || self.bytes > MEMORY_LIMIT_BYTES {
            Err(BudgetExceeded {
                estimate: self,
                memory: true,
            })
        } else if self.flops.is_nan() || self.flops > WORK_LIMIT_FLOPS {
            Err(BudgetExceeded {
                estimate: self,
                memory: false,
            })
        } else {
            Ok(())
        }
    }
}

/// The sizes a certification's cost follows from.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifySizes {
    /// Position dimension n.
    pub dimension: usize,
    /// Path order m.
    pub order: usize,
    /// Number of agents N.
    pub agents: usize,
    /// Distinct agent designs (each gets its own LMI and sampled-loop certificate).
    pub distinct_designs: usize,
    /// Per subgraph: the sizes (agents) of its agent–agent components.
    pub subgraph_components: Vec<Vec<usize>>,
    /// Sizes of the components of the union (the period product stays inside them).
    pub union_components: Vec<usize>,
    /// Points of W of the sampled loop's necessary check (vertices included; the
    /// sampled-data LMI itself is bounded by `SampledOptions::max_lmi_states`).
    pub sampled_points: usize,
    /// Points of the swarm check.
    pub swarm_points: usize,
}

/// Component sizes of the agent–agent links of `g` (direction ignored).
fn component_sizes(g: &Graph) -> Vec<usize> {
    super::network::agent_components(g)
        .iter()
        .map(Vec::len)
        .collect()
}

impl CertifySizes {
    /// The sizes of certifying `design` on `network` with the sampled-loop and swarm
    /// options `sampled` and `swarm`.
    pub fn of(
        design: &Design,
        network: &Network,
        sampled: &super::sampled::SampledOptions,
        swarm: &super::swarm::SwarmOptions,
    ) -> Self {
        Self {
            dimension: design.dimension,
            order: design.order,
            agents: design.agents.len(),
            distinct_designs: super::design_groups(design).len(),
            subgraph_components: network.subgraphs().iter().map(component_sizes).collect(),
            union_components: component_sizes(&network.union()),
            sampled_points: sampled.samples + 8,
            swarm_points: swarm.points.max(1),
        }
    }

    /// States of one agent loop, `k = n(m+3)`.
    pub fn loop_states(&self) -> usize {
        self.dimension * (self.order + 3)
    }

    /// States of the whole swarm, `N(3n + n(m+1))`.
    pub fn swarm_states(&self) -> usize {
        self.agents * self.dimension * (self.order + 4)
    }
}

/// Per part, the memory and work of certifying a design of these sizes.
pub fn estimate(sizes: &CertifySizes) -> Vec<PartEstimate> {
    let k = sizes.loop_states();
    let kf = k as f64;
    let designs = sizes.distinct_designs.max(1) as f64;
    // Barrier LMI (barrier.rs): two k²×k² kernel tables, two k²×(3·8+2) tables, the
    // Hessian of the unknowns, and the 10 cone matrices; per Newton step the tables
    // (2 k⁴ (3·8+2) flops) and the Hessian's Cholesky (d³/3).
    let (entries, d) = super::barrier::work_sizes(k);
    let lmi_bytes = 2.0 * matrix_bytes(entries, entries)
        + 2.0 * matrix_bytes(k * k, 26)
        + matrix_bytes(k * k, 8)
        + matrix_bytes(d, d)
        + 20.0 * matrix_bytes(k, k);
    let lmi_step = 2.0 * kf.powi(4) * 26.0 + (d as f64).powi(3) / 3.0;
    let lmi = PartEstimate {
        part: BudgetPart::ContinuousLmi,
        bytes: lmi_bytes,
        flops: designs * LMI_SOLVES * NEWTON_STEPS_PER_SOLVE * lmi_step,
    };
    let vertex = PartEstimate {
        part: BudgetPart::VertexSpectra,
        bytes: 16.0 * matrix_bytes(k, k),
        flops: designs * VERTEX_EIGENPROBLEMS * EIG_FLOPS_PER_CUBE * kf.powi(3),
    };
    // Sampled loop: per point a 2k×2k block exponential and a k×k eigenvalue problem;
    // the LMI side (when attempted) is bounded by `max_lmi_states`.
    let per_point = EXPM_FLOPS_PER_CUBE * (2.0 * kf).powi(3) + EIG_FLOPS_PER_CUBE * kf.powi(3);
    let sampled = PartEstimate {
        part: BudgetPart::SampledLoop,
        bytes: 8.0 * matrix_bytes(2 * k, 2 * k),
        flops: designs * sizes.sampled_points as f64 * per_point,
    };
    // Network: per subgraph and component c a dense block of c(m+1) (observer) or c
    // (estimator) states, exponentiated or powered (≈ 6 live copies, 6 · 8 B an entry);
    // the period product is sparse inside the union's components (value + index per
    // entry, three live products: 3 · 16 B an entry), evaluated once at h, once in
    // continuous time and in the scans. Every dwell block lies inside one component of
    // the union, so the products' 48 B per entry of the union's blocks cover the blocks'
    // copies too.
    let per_agent = sizes.order + 1;
    let product_entries: f64 = sizes
        .union_components
        .iter()
        .map(|&c| ((c * per_agent) as f64).powi(2))
        .sum();
    let block_flops: f64 = sizes
        .subgraph_components
        .iter()
        .flatten()
        .map(|&c| EXPM_FLOPS_PER_CUBE * (((c * per_agent) as f64).powi(3) + (c as f64).powi(3)))
        .sum();
    // The assumption checks read each subgraph's dense (N+1)×(N+1) adjacency.
    let adjacency = matrix_bytes(sizes.agents + 1, sizes.agents + 1);
    let network = PartEstimate {
        part: BudgetPart::Network,
        bytes: (3.0 * 16.0 * product_entries).max(adjacency),
        flops: (SAMPLE_TIME_EVALUATIONS + 1.0) * block_flops,
    };
    let swarm = swarm_estimate(sizes);
    vec![vertex, lmi, sampled, network, swarm]
}

/// Memory and work of the swarm check (`swarm::check_swarm`) at all its evaluations:
/// per point and subgraph a dense step matrix of the whole swarm raised to the samples
/// per dwell (≈ 2 log2(q) products, budgeted as 20), the period product and one dense
/// eigenvalue problem.
pub fn swarm_estimate(sizes: &CertifySizes) -> PartEstimate {
    let s = sizes.swarm_states();
    let sf = s as f64;
    let graphs = sizes.subgraph_components.len().max(1) as f64;
    let per_point = graphs * 21.0 * 2.0 * sf.powi(3) + EIG_FLOPS_PER_CUBE * sf.powi(3);
    PartEstimate {
        part: BudgetPart::Swarm,
        bytes: SWARM_LIVE_MATRICES * matrix_bytes(s, s),
        flops: SAMPLE_TIME_EVALUATIONS * sizes.swarm_points as f64 * per_point,
    }
}

/// Whether the swarm check fits the budget (else it is skipped: NOT CERTIFIED).
///
/// # Errors
/// [`BudgetExceeded`] naming the swarm's memory or work.
pub fn swarm_fits(sizes: &CertifySizes) -> Result<(), BudgetExceeded> {
    swarm_estimate(sizes).fits()
}

/// Checks every part except the swarm (which [`swarm_fits`] guards separately).
///
/// # Errors
/// The first [`BudgetExceeded`] in the order of [`estimate`].
pub fn check(sizes: &CertifySizes) -> Result<(), BudgetExceeded> {
    estimate(sizes)
        .into_iter()
        .filter(|e| e.part != BudgetPart::Swarm)
        .try_for_each(PartEstimate::fits)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sizes(n: usize, m: usize, agents: usize, component: usize) -> CertifySizes {
        CertifySizes {
            dimension: n,
            order: m,
            agents,
            distinct_designs: 1,
            subgraph_components: vec![vec![component]],
            union_components: vec![agents],
            sampled_points: 10_008,
            swarm_points: 64,
        }
    }

    #[test]
    fn paper_sizes_fit() {
        let s = sizes(3, 1, 4, 2);
        check(&s).expect("paper fits");
        swarm_fits(&s).expect("paper swarm fits");
    }

    #[test]
    fn n40_lmi_is_refused_on_memory_with_the_figure() {
        // k = 160: the barrier's two k²×k² tables alone are 2 · 25600² · 8 B = 10.5 GB
        // (the 5.2 GB allocation of issue 9 is one of them).
        let e = check(&sizes(40, 1, 4, 2)).expect_err("too large");
        assert_eq!(e.estimate.part, BudgetPart::ContinuousLmi);
        assert!(e.memory);
        let text = e.to_string();
        assert!(
            text.contains("GB") && text.contains("limit 2.1 GB"),
            "{text}"
        );
    }

    #[test]
    fn n1000_is_refused_before_any_part_runs() {
        let e = check(&sizes(1000, 1, 4, 2)).expect_err("too large");
        assert_eq!(e.estimate.part, BudgetPart::VertexSpectra);
    }

    #[test]
    fn ten_thousand_agents_on_one_component_are_refused_by_the_network() {
        // One component of 10⁴ agents: observer block 2·10⁴ states, 3.2 GB each.
        let e = check(&sizes(1, 1, 10_000, 10_000)).expect_err("too large");
        assert_eq!(e.estimate.part, BudgetPart::Network);
        assert!(swarm_fits(&sizes(1, 1, 10_000, 10_000)).is_err());
    }

    #[test]
    fn lmi_estimate_covers_the_barrier_tables() {
        // The barrier's kernel tables are `k·k × k·k` (HessianWork::resize with
        // entries = k²) and its Hessian is `nvar × nvar`, nvar = k(k+1)/2 + 1.
        let s = sizes(3, 1, 4, 2);
        let k = s.loop_states();
        let (entries, nvar) = super::super::barrier::work_sizes(k);
        let actual = 2.0 * matrix_bytes(entries, entries) + matrix_bytes(nvar, nvar);
        let lmi = estimate(&s)[1];
        assert_eq!(lmi.part, BudgetPart::ContinuousLmi);
        assert!(lmi.bytes >= actual, "{} < {actual}", lmi.bytes);
        // …and by no more than the small tables and cone matrices it also counts.
        assert!(lmi.bytes <= 1.5 * actual, "{} vs {actual}", lmi.bytes);
    }

    #[test]
    fn many_small_components_are_refused_on_the_adjacency() {
        // 2e4 agents in pairs: blocks are tiny, but the dense adjacency of a subgraph
        // is (2e4 + 1)² · 8 B = 3.2 GB.
        let mut s = sizes(1, 1, 20_000, 2);
        s.union_components = vec![2; 10_000];
        let e = check(&s).expect_err("too large");
        assert_eq!(e.estimate.part, BudgetPart::Network);
        assert!(e.memory);
    }

    #[test]
    fn swarm_estimate_covers_the_monodromy_size() {
        let s = sizes(3, 1, 4, 2);
        // The swarm monodromy is N(3n + n(m+1)) square (swarm::swarm_step_matrix).
        assert_eq!(s.swarm_states(), 4 * (9 + 6));
        let e = swarm_estimate(&s);
        assert_eq!(e.bytes, SWARM_LIVE_MATRICES * matrix_bytes(60, 60));
    }

    #[test]
    fn certify_refuses_an_n40_design_instead_of_aborting() {
        // Issue 9: n = 40 panicked on a 5.2 GB allocation in the barrier LMI.
        let n = 40;
        let row = |v: f64| format!("[{}]", vec![format!("{v:.1}"); n].join(", "));
        let poles: Vec<String> = (0..n)
            .flat_map(|_| ["-5.0", "-5.5", "-6.0", "-6.5"])
            .map(String::from)
            .collect();
        let text = format!(
            "name = \"n40\"\n[agents]\ncount = 2\ndimension = {n}\n\
             nominal = {{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }}\n\
             uncertainty = {{ g1 = [-1.0, 1.0], g2 = [-2.0, 2.0], g3 = [-1.0, 1.0] }}\n\
             [path]\ncoefficients = [{}, {}]\n[formation]\noffsets = [{}, {}]\n\
             [network]\nedges = [{{ from = 0, to = 1 }}, {{ between = [1, 2] }}]\n\
             [observer]\nmu = 10.0\n[estimator]\nmu = 10.0\n\
             [control]\nplacement = \"per-axis\"\npoles = [{}]\nsample_time = 0.001\n",
            row(0.0),
            row(1.0),
            row(0.0),
            row(1.0),
            poles.join(", ")
        );
        let scenario = coreg_design::scenario::Scenario::from_toml_str(&text).expect("scenario");
        let design = coreg_design::design::design(&scenario).expect("design");
        let e = super::super::certify(
            &design,
            &scenario.network,
            &super::super::CertifyOptions::default(),
        )
        .expect_err("refused");
        let super::super::CertifyError::Budget(b) = e else {
            panic!("expected a budget refusal, got {e}")
        };
        assert_eq!(b.estimate.part, BudgetPart::ContinuousLmi);
    }

    #[test]
    fn byte_counts_read_in_short_form() {
        assert_eq!(bytes_in_words(5.24288e9), "5.2 GB");
        assert_eq!(bytes_in_words(6.0e10), "60 GB");
        assert_eq!(bytes_in_words(512.0), "512 B");
    }

    #[test]
    fn the_paper_estimates_are_the_documented_formulas() {
        // n = 3, m = 1: k = n(m + 3) = 12 loop states, one design, one subgraph whose
        // largest component has 2 agents, the union one component of 4, 10 008 points of
        // W for the sampled loop and 64 for the swarm. Every figure below is the formula
        // its part documents, evaluated by hand.
        let s = sizes(3, 1, 4, 2);
        assert_eq!(s.loop_states(), 12);
        let e = estimate(&s);
        let parts: Vec<BudgetPart> = e.iter().map(|p| p.part).collect();
        use BudgetPart::*;
        assert_eq!(
            parts,
            [VertexSpectra, ContinuousLmi, SampledLoop, Network, Swarm]
        );
        let k = 12.0_f64;
        // Vertex spectra: 16 live k × k matrices; 8 vertices × 100 eigenproblems × 25 k³.
        assert_eq!(e[0].bytes, 16.0 * 8.0 * k * k);
        assert_eq!(e[0].flops, 800.0 * 25.0 * k.powi(3));
        // LMI: k² = 144 kernel entries, d = k(k+1)/2 + 1 = 79 unknowns; two 144² tables,
        // two 144 × 26, one 144 × 8, the 79² Hessian, 20 k × k cone matrices; per Newton
        // step 2 k⁴ · 26 + d³/3, for 20 solves × 60 steps.
        assert_eq!(
            e[1].bytes,
            8.0 * (2.0 * 144.0 * 144.0 + 2.0 * 144.0 * 26.0 + 144.0 * 8.0 + 79.0 * 79.0)
                + 20.0 * 8.0 * k * k
        );
        assert_eq!(
            e[1].flops,
            20.0 * 60.0 * (2.0 * k.powi(4) * 26.0 + 79.0_f64.powi(3) / 3.0)
        );
        // Sampled loop: 8 live 2k × 2k matrices; per point a 2k × 2k exponential (40 per
        // cube) and a k × k eigenproblem (25 per cube).
        assert_eq!(e[2].bytes, 8.0 * 8.0 * (2.0 * k) * (2.0 * k));
        assert_eq!(
            e[2].flops,
            10_008.0 * (40.0 * (2.0 * k).powi(3) + 25.0 * k.powi(3))
        );
        // Network: m + 1 = 2 observer states per agent; the union's product (4 · 2)²
        // entries, three live at 16 B each: 3 072 B (the largest block's six copies,
        // 6 · 8 · 4² = 768 B, are within it); the adjacency 5² · 8 = 200 B. Work: 43
        // evaluations of the exponentials of the 4 × 4 observer and 2 × 2 estimator
        // blocks, 40 per cube.
        assert_eq!(e[3].bytes, 3.0 * 16.0 * 64.0);
        assert_eq!(
            e[3].flops,
            43.0 * 40.0 * (4.0_f64.powi(3) + 2.0_f64.powi(3))
        );
        // Swarm: N(4n + nm) = 60 states, six live 60² matrices; per point and subgraph
        // 21 products of 2 · 60³, and one eigenproblem, for 42 evaluations of 64 points.
        assert_eq!(e[4], swarm_estimate(&s));
        assert_eq!(e[4].bytes, 6.0 * 8.0 * 3600.0);
        assert_eq!(
            e[4].flops,
            42.0 * 64.0 * (21.0 * 2.0 * 60.0_f64.powi(3) + 25.0 * 60.0_f64.powi(3))
        );
        // Two designs double every per-design figure, and two subgraphs the swarm's
        // products.
        let mut two = s.clone();
        two.distinct_designs = 2;
        two.subgraph_components = vec![vec![2], vec![1, 1]];
        let e2 = estimate(&two);
        for i in 0..3 {
            assert_eq!(e2[i].flops, 2.0 * e[i].flops, "{:?}", e2[i].part);
        }
        assert_eq!(
            e2[4].flops,
            42.0 * 64.0 * (2.0 * 21.0 * 2.0 * 60.0_f64.powi(3) + 25.0 * 60.0_f64.powi(3))
        );
        // The second subgraph's two 1-agent components add their blocks' work.
        assert_eq!(
            e2[3].flops,
            43.0 * 40.0 * (4.0_f64.powi(3) + 8.0 + 2.0 * (8.0 + 1.0))
        );
    }

    #[test]
    fn the_adjacency_bounds_the_network_memory_of_isolated_agents() {
        // 100 agents, no agent links: 100 one-agent components of 2 observer states, a
        // product of 100 · 2² = 400 entries (19 200 B), below the dense adjacency of
        // 101² · 8 = 81 608 B.
        let mut s = sizes(1, 1, 100, 1);
        s.union_components = vec![1; 100];
        assert_eq!(estimate(&s)[3].bytes, 81_608.0);
    }

    #[test]
    fn a_part_fits_up_to_its_limits_and_not_past_them_or_at_nan() {
        let at = |bytes: f64, flops: f64| PartEstimate {
            part: BudgetPart::SampledLoop,
            bytes,
            flops,
        };
        assert!(at(MEMORY_LIMIT_BYTES, WORK_LIMIT_FLOPS).fits().is_ok());
        for (bytes, flops, memory) in [
            (MEMORY_LIMIT_BYTES * (1.0 + f64::EPSILON), 0.0, true),
            (f64::NAN, 0.0, true),
            (f64::NAN, f64::NAN, true),
            (0.0, WORK_LIMIT_FLOPS * (1.0 + f64::EPSILON), false),
            (0.0, f64::NAN, false),
        ] {
            let e = at(bytes, flops).fits().expect_err("over a limit");
            assert_eq!(e.memory, memory, "{bytes} B, {flops} flops");
        }
        // The work refusal names the part, its figure, the limit and what lowers it.
        let text = at(0.0, 3.5e13).fits().expect_err("over").to_string();
        assert_eq!(
            text,
            "the sampled-data loop (exact discrete map over W) would need 3.5e13 \
             floating-point operations (limit 2e12); lower the dimension n or the path \
             order m (the loop has n(m+3) states)"
        );
        let net = PartEstimate {
            part: BudgetPart::Network,
            bytes: 3.2e9,
            flops: 0.0,
        };
        assert_eq!(
            net.fits().expect_err("over").to_string(),
            "the observer and estimator monodromies would need 3.2 GB of memory (limit \
             2.1 GB); split the network into smaller connected subgraphs or use fewer agents"
        );
        let swarm = PartEstimate {
            part: BudgetPart::Swarm,
            bytes: 0.0,
            flops: 1e15,
        };
        assert!(swarm.fits().expect_err("over").to_string().contains(
            "swarm interconnection check would need 1.0e15 floating-point operations (limit \
             2e12); use fewer agents or lower n (the swarm has N(4n + nm) states)"
        ));
        assert_eq!(BudgetPart::VertexSpectra.as_str(), "vertex spectra over W");
        assert_eq!(
            BudgetPart::ContinuousLmi.as_str(),
            "continuous-time common-Lyapunov LMI"
        );
    }

    #[test]
    fn the_check_skips_only_the_swarm() {
        // A swarm far over its limits does not refuse the certification (it becomes a NOT
        // CERTIFIED verdict through `swarm_fits`); every other part does.
        let mut s = sizes(3, 1, 4, 2);
        s.swarm_points = usize::MAX / 2;
        assert!(check(&s).is_ok());
        assert!(swarm_fits(&s).is_err());
        s.sampled_points = usize::MAX / 2;
        let e = check(&s).expect_err("the sampled loop is over");
        assert_eq!(e.estimate.part, BudgetPart::SampledLoop);
        assert!(!e.memory);
    }

    #[test]
    fn sizes_of_the_paper_design() {
        let (design, network) = crate::tests::design_and_network(crate::tests::PAPER);
        let sampled = super::super::sampled::SampledOptions {
            samples: 100,
            ..Default::default()
        };
        let swarm = super::super::swarm::SwarmOptions {
            points: 0,
            ..Default::default()
        };
        let s = CertifySizes::of(&design, &network, &sampled, &swarm);
        assert_eq!((s.dimension, s.order, s.agents), (3, 1, 4));
        // Four identical agents: one design.
        assert_eq!(s.distinct_designs, 1);
        // The paper's six subgraphs (docs/model.md §M11): G1 0 → 1 leaves every agent
        // alone; G2 1 — 2, G3 2 — 3, G4 3 — 4, G6 1 — 4 each join two; G5 0 → 3 none.
        assert_eq!(
            s.subgraph_components,
            vec![
                vec![1, 1, 1, 1],
                vec![2, 1, 1],
                vec![1, 2, 1],
                vec![1, 1, 2],
                vec![1, 1, 1, 1],
                vec![2, 1, 1],
            ]
        );
        assert_eq!(s.union_components, vec![4]);
        // The vertices are checked besides the sampled points; at least one swarm point.
        assert_eq!((s.sampled_points, s.swarm_points), (108, 1));
        // An agent that differs from the others in its nominal parameters, its box or its
        // gain alone is a design of its own.
        let differing: [fn(&mut coreg_design::design::AgentDesign); 3] = [
            |a| a.nominal.g1 += 1.0,
            |a| a.uncertainty.g2.hi += 1.0,
            |a| a.gain[(0, 0)] *= 2.0,
        ];
        for (i, change) in differing.iter().enumerate() {
            let mut d = design.clone();
            change(&mut d.agents[2]);
            let s = CertifySizes::of(&d, &network, &sampled, &swarm);
            assert_eq!(s.distinct_designs, 2, "change {i}");
        }
    }

    #[test]
    fn short_forms_switch_at_ten_and_a_thousand() {
        assert_eq!(short(9.96), "10.0");
        assert_eq!(short(9.94), "9.9");
        assert_eq!(short(10.0), "10");
        assert_eq!(short(999.0), "999");
        assert_eq!(short(1000.0), "1.0e3");
        assert_eq!(short(f64::INFINITY), "inf");
        assert_eq!(bytes_in_words(999.0), "999 B");
        assert_eq!(bytes_in_words(1000.0), "1.0 kB");
        assert_eq!(bytes_in_words(1e6), "1.0 MB");
        assert_eq!(bytes_in_words(2.5e12), "2.5 TB");
        assert_eq!(bytes_in_words(4.2e15), "4.2e3 TB");
    }
}
