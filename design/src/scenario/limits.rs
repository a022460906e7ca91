//! The supported ranges of every numeric scenario input, as named constants, and the
//! short number format ([`short`]) every message about them uses.
//!
//! A value outside its range is reported by the validator as out of range, with the
//! range, instead of surfacing later as a misleading numerical failure (an overflowing
//! exponential reported as "not controllable", an absurd horizon as an allocation abort).
//! The derivation of each limit is on its constant; the README's "Supported input ranges"
//! table lists the same ranges by field.

/// Largest agent count N. Guards the per-agent allocations (controllers, traces) and the
/// N(N+1) possible links of a subgraph against absurd input.
pub const MAX_AGENTS: i64 = 10_000;

/// Largest position dimension n. Physical agents move in n ≤ 3; 100 keeps the augmented
/// plant n(m+3) ≤ 2 700 states, whose dense design matrices stay below 60 MB each.
pub const MAX_DIMENSION: i64 = 100;

/// Largest path order m (coefficients a_0..a_m). The observer Riccati equation (10) of
/// the exosystem (a chain of m+1 integrators) has a solution whose entries grow like
/// binomial coefficients: measured on a 2-core VM (n = 1), its relative residual is
/// 7e-17 at m = 20, 2e-16 at m = 24, 7e-12 at m = 30 and the solver fails from m = 32
/// (residual 3e-5, then "not stabilizable"). 24 keeps five orders of magnitude of
/// margin; pole placement is supported up to m = 12 at least (above that the placement
/// may report that it misses the tolerance, which is a design verdict).
pub const MAX_PATH_ORDER: usize = 24;

/// Largest |γ1|, |γ2|, |γ3| and |Δγ| (1/s², 1/s, input gain). The placed poles' relative
/// error grows like |γ|·ε·κ: measured 2e-8 at |γ1| = 1e6 and 2.5e-6 at 1e8, beyond the
/// default pole tolerance 1e-6. 1e6 keeps a factor of 50 below that tolerance.
pub const MAX_MODEL_PARAMETER: f64 = 1e6;

/// Smallest |γ°3| (the input gain): below this the agent is numerically uncontrollable
/// relative to [`MAX_MODEL_PARAMETER`] (the gain K scales like 1/γ3, 1e12 at the limits).
pub const MIN_INPUT_GAIN: f64 = 1e-6;

/// Largest |λ| of a requested pole (1/s): measured relative placement error 1.3e-8 at
/// |λ| = 1e6 and 6e-7 at 1e8 (the default tolerance is 1e-6).
pub const MAX_POLE_MAGNITUDE: f64 = 1e6;

/// Largest |entry| of a given gain K: a gain entry k multiplies states of size ≤ 1e6
/// ([`MAX_STATE_MAGNITUDE`]); 1e12 keeps u below 1e18, far from overflow in every product
/// the certification forms (squares stay below 1e36).
pub const MAX_GAIN_ENTRY: f64 = 1e12;

/// Largest |entry| of an LQR weight Q or R. Only the ratios of the weights matter to the
/// gain; 1e12 keeps the Hamiltonian's entries (|Q| and |B R⁻¹ Bᵀ|) within 1e12 of the
/// plant's, the range the sign-function solver is measured on (CAREX examples up to
/// ‖H‖ ≈ 1e12).
pub const MAX_WEIGHT: f64 = 1e12;

/// Largest box scale s the LMI synthesis may be asked to cover (`control.lmi.scale`):
/// the certificate's own scale searches stop there too.
pub const MAX_BOX_SCALE: f64 = 1e6;

/// Largest observer / estimator gain μ, μ' and link weight a_ij (1/s, dimensionless).
/// The observer and estimator matrices −μ H_σ are stable, so a large μ costs accuracy
/// (stiffness of e^{−μ H h}), not overflow; the bound matches [`MAX_MODEL_PARAMETER`], the
/// scale beyond which the design's relative errors exceed the default pole tolerance.
pub const MAX_GAIN: f64 = 1e6;

/// Smallest controller sample time h, seconds: 1 µs. The discrete law's exact ZOH
/// polynomials carry h^k/k! for k ≤ m+2 = 26, h^26 = 1e-156 is still a normal f64.
pub const MIN_SAMPLE_TIME: f64 = 1e-6;

/// Largest controller sample time h, seconds. No digital controller of a second-order
/// swarm samples slower; the rate check [`MAX_RATE_TIME_PRODUCT`] bounds h further for
/// fast models.
pub const MAX_SAMPLE_TIME: f64 = 10.0;

/// Largest ρ·h, where ρ bounds the fastest rate of the loop: the row-sum norm
/// 1 + |γ1| + |γ2| of the agent matrix over the box W (≥ its spectral radius) and the
/// largest requested |pole|. The exact discrete maps form e^{A h}: with ρh ≤ 100 their
/// entries stay below e^100 ≈ 3e43 and their products and squares (e^200 ≈ 7e86) far from
/// the f64 overflow at e^709. (The paper scenario has ρh ≈ 0.02.)
pub const MAX_RATE_TIME_PRODUCT: f64 = 100.0;

/// Smallest switching dwell Tc, seconds (the same 1 µs as [`MIN_SAMPLE_TIME`]).
pub const MIN_DWELL: f64 = 1e-6;

/// Largest switching dwell Tc, seconds. The network certification forms e^{A_σ Tc};
/// measured on the paper scenario: Tc = 1e3 and 1e6 still give verdicts, an unbounded Tc
/// (1e308) overflows Tc·‖A‖ and fails as a non-converging eigenvalue iteration. 1e4 s
/// (nearly three hours) is far beyond any switching network.
pub const MAX_DWELL: f64 = 1e4;

/// Largest simulated horizon, seconds (about 28 hours of swarm time).
pub const MAX_HORIZON: f64 = 1e5;

/// Largest number of controller samples in a run, horizon / h: 3 300 times the paper's
/// 30 s run at h = 1 ms (3e4 samples). It bounds the controller work of a run; the memory
/// of its trace is the simulator's budget (the recorded rows, `record_interval`).
pub const MAX_SAMPLES: f64 = 1e8;

/// Largest RK4 plant steps per controller sample. The plant model is smooth between
/// samples; 1000 steps make the RK4 error (∝ step⁴) 1e-12 times that of one step.
pub const MAX_PLANT_STEPS_PER_SAMPLE: i64 = 1_000;

/// Largest total number of RK4 plant steps of a run, samples × plant steps per sample:
/// ten plant steps per sample at the largest sample count. It bounds the plant work of a
/// run however it is split (the finding: 1e5 steps per sample on the paper run, 3e9 steps,
/// never finished).
pub const MAX_PLANT_STEPS: f64 = 1e9;

/// Largest |component| of a path coefficient, formation offset, initial position or
/// velocity and controller initial value (true parameter deviations use
/// [`MAX_MODEL_PARAMETER`]). With t ≤
/// [`MAX_HORIZON`] and m ≤ [`MAX_PATH_ORDER`], |a_k t^k| ≤ 1e6·1e120 stays finite.
pub const MAX_STATE_MAGNITUDE: f64 = 1e6;

/// Largest noise amplitude n_V, n_P (same units as the states).
pub const MAX_NOISE: f64 = 1e6;

/// Largest required minimum convergence rate (1/s): no placed pole can be faster than
/// [`MAX_POLE_MAGNITUDE`].
pub const MAX_MINIMUM_RATE: f64 = 1e6;

/// Largest number of subgraphs of a switching network (the certification forms one
/// monodromy factor per subgraph).
pub const MAX_SUBGRAPHS: usize = 10_000;

/// At most this many problems are listed (the input reader's limit).
pub use coreg_input::MAX_PROBLEMS;

/// Largest scenario text accepted, in bytes (8 MiB). Reading a TOML tree costs about 90
/// bytes of memory per byte of text (measured: 16 MiB of edges → 1.2–1.5 GB resident), so
/// this keeps the parse under ~0.8 GB; a 10,000-agent scenario with every per-agent vector
/// and tens of ring subgraphs is well below it.
pub const MAX_SCENARIO_BYTES: usize = 8 * 1024 * 1024;

/// A number in short form for messages (`0.1`, `1e308`, `NaN`).
pub use coreg_input::short;
