//! The trade-off of LMI synthesis: how much uncertainty and how fast a decay a gain
//! bound buys (the Pareto front of certified box scale s*, decay rate α* and ‖K‖₂).
//!
//! For gain bounds `κ_0 < κ_1 < … < κ_{N−1}` (geometric, from just above the smallest
//! bound at which the nominal plant can be given the requested decay, up to
//! [`TradeoffOptions::bound_range`] times it, or far enough to pass
//! [`TradeoffOptions::cover_gain_norm`]) each point holds two syntheses of the
//! module docs of [`super`]: the largest box s*(κ) at the decay rate α_req, and the
//! fastest decay α*(κ) over the box `scale`·W. Both are nondecreasing in κ (a larger
//! bound relaxes one constraint), so each search starts from the previous point's
//! verified result and steps up from it (doubling steps, then a bisection), and every point is Pareto-optimal for its pair of objectives up to
//! the bisection tolerance. Each figure is verified in f64 as the synthesis's are, and
//! the gain norm reported is the synthesized gain's own ‖K‖₂ (at most κ). The two sweeps
//! (s* and α*) run on two threads.

use super::{fastest_decay, largest_box, LmiSynthesizer, Reached, Start, SynthesisOptions};
use coreg_design::design::{AgentDesign, Design};
use coreg_design::gain_synthesis::{SynthesisFailure, SynthesisProblem};
use coreg_design::scenario::{LmiObjective, LmiSynthesisSpec};
use faer::Mat;

/// What a front is computed for.
#[derive(Debug, Clone)]
pub struct TradeoffOptions {
    /// Number of gain bounds (≥ 2).
    pub points: usize,
    /// α_req, the decay rate of the s* front, 1/s.
    pub decay_rate: f64,
    /// The box scale of the α* front (1 = W).
    pub scale: f64,
    /// The largest bound is this many times the smallest.
    pub bound_range: f64,
    /// If set, the largest bound is at least 3 times this (the synthesized gains stay well
    /// below their bounds), so the front reaches a given design's ‖K‖₂ on the plot.
    pub cover_gain_norm: Option<f64>,
    /// The searches' settings.
    pub search: SynthesisOptions,
}

impl Default for TradeoffOptions {
    fn default() -> Self {
        Self {
            points: 20,
            decay_rate: 0.1,
            scale: 1.0,
            bound_range: 1e3,
            cover_gain_norm: None,
            // A plotted front needs less than a design's 10⁻³; every figure is verified
            // whatever the tolerance.
            search: SynthesisOptions {
                relative_tolerance: 3e-3,
                ..SynthesisOptions::default()
            },
        }
    }
}

/// One gain bound's syntheses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontPoint {
    /// κ, the bound on ‖K‖₂.
    pub gain_bound: f64,
    /// s*(κ) at α_req and its gain's ‖K‖₂ (`None`: infeasible at this bound).
    pub largest_box: Option<(f64, f64)>,
    /// α*(κ) over `scale`·W and its gain's ‖K‖₂ (`None`: infeasible at this bound).
    pub fastest_decay: Option<(f64, f64)>,
}

/// The synthesized gains of one point, for figures computed on top of the front (such
/// as the sampled-data h_max of `coreg tradeoff --h-max`).
#[derive(Debug, Clone, PartialEq)]
pub struct PointGains {
    /// The gain of [`FrontPoint::largest_box`].
    pub largest_box: Option<Mat<f64>>,
    /// The gain of [`FrontPoint::fastest_decay`].
    pub fastest_decay: Option<Mat<f64>>,
}

/// The front of one agent design.
#[derive(Debug, Clone, PartialEq)]
pub struct Front {
    /// The agent (first of its design).
    pub agent: usize,
    /// α_req of the s* front.
    pub decay_rate: f64,
    /// The box scale of the α* front.
    pub scale: f64,
    /// The smallest ‖K‖₂ that gives the nominal plant decay α_req (the first bound is
    /// just above it).
    pub smallest_gain_norm: f64,
    /// The points, by increasing bound.
    pub points: Vec<FrontPoint>,
    /// Their gains, in the same order.
    pub gains: Vec<PointGains>,
    /// SDPs solved.
    pub solves: usize,
}

/// The synthesis problem of one agent design of `design` under `spec`.
pub fn problem_for<'a>(
    design: &'a Design,
    agent: &'a AgentDesign,
    spec: &'a LmiSynthesisSpec,
) -> SynthesisProblem<'a> {
    SynthesisProblem {
        agent: agent.agent,
        dimension: design.dimension,
        order: design.order,
        nominal: agent.nominal,
        uncertainty: agent.uncertainty,
        internal_model: &design.internal_model,
        augmented_a: &agent.augmented_a,
        augmented_b: &agent.augmented_b,
        spec,
    }
}

/// The front of the agent design `agent` of `design`.
///
/// # Errors
/// [`SynthesisFailure::Infeasible`] if even the nominal plant admits no gain with decay
/// α_req; [`SynthesisFailure::Failed`] for fewer than 2 points or a range ≤ 1.
pub fn tradeoff(
    design: &Design,
    agent: &AgentDesign,
    options: &TradeoffOptions,
) -> Result<Front, SynthesisFailure> {
    let valid = |x: f64| x.is_finite() && x > 0.0;
    let usable = options.points >= 2
        && valid(options.bound_range)
        && options.bound_range > 1.0
        && options.decay_rate.is_finite()
        && options.decay_rate >= 0.0
        && valid(options.scale);
    if !usable {
        return Err(SynthesisFailure::Failed {
            reason: format!(
                "a front needs ≥ 2 points, a bound range > 1, a decay rate ≥ 0 and a positive \
                 scale (got {} points, range {}, α {}, scale {})",
                options.points, options.bound_range, options.decay_rate, options.scale
            ),
        });
    }
    let search = &options.search;
    let mut solves = 0;
    let free = LmiSynthesisSpec {
        objective: LmiObjective::LargestBox {
            decay_rate: options.decay_rate,
        },
        max_gain_norm: None,
        max_input: None,
        pole_disk: None,
        max_damping_angle: None,
    };
    // The least gain norm at the nominal plant: the synthesis minimizes the bound t.
    let nominal = {
        let problem = problem_for(design, agent, &free);
        let mut at_zero = search.clone();
        at_zero.max_scale = 0.0;
        largest_box(&problem, options.decay_rate, None, &at_zero, &mut solves)?
    };
    let smallest = nominal.verified.gain_norm;
    let range = options
        .cover_gain_norm
        .filter(|c| c.is_finite())
        .map_or(options.bound_range, |c| {
            options.bound_range.max(3.0 * c / (1.01 * smallest))
        });
    let ratio = range.powf(1.0 / (options.points - 1) as f64);
    let bounds: Vec<f64> = (0..options.points)
        .map(|i| 1.01 * smallest * ratio.powi(i as i32))
        .collect();
    // The two sweeps are independent: one thread each (the searches within a sweep are
    // sequential, each starting from the previous bound's result).
    // Each search also gets a guess of its answer ([`Guesses`]), which `approach` probes
    // either side of before any wider search.
    let sweep = |boxes: bool| {
        let mut solves = 0;
        let mut last: Option<Reached> = None;
        let mut guesses = Guesses::default();
        let mut out = Vec::with_capacity(bounds.len());
        for &gain_bound in &bounds {
            let spec = LmiSynthesisSpec {
                max_gain_norm: Some(gain_bound),
                ..free
            };
            let problem = problem_for(design, agent, &spec);
            let guess = last.as_ref().and_then(|r| guesses.next(r.value));
            let start = last.take().map(|reached| Start { guess, reached });
            let reached = if boxes {
                largest_box(&problem, options.decay_rate, start, search, &mut solves)
            } else {
                fastest_decay(&problem, options.scale, start, search, &mut solves)
            };
            if let (Some(g), Ok(r)) = (guess, &reached) {
                guesses.record(g, r.value);
            }
            out.push(
                reached
                    .as_ref()
                    .ok()
                    .map(|r| ((r.value, r.verified.gain_norm), r.verified.gain.clone())),
            );
            last = reached.ok();
        }
        (out, solves)
    };
    let ((box_points, box_solves), (rate_points, rate_solves)) = std::thread::scope(|scope| {
        let rates = scope.spawn(|| sweep(false));
        let boxes = sweep(true);
        // A panic in the other thread is a bug; it is passed on, not hidden.
        let rates = rates
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (boxes, rates)
    });
    solves += box_solves + rate_solves;
    let (points, gains) = bounds
        .iter()
        .zip(box_points.into_iter().zip(rate_points))
        .map(|(&gain_bound, (largest_box, fastest_decay))| {
            let figures = FrontPoint {
                gain_bound,
                largest_box: largest_box.as_ref().map(|(f, _)| *f),
                fastest_decay: fastest_decay.as_ref().map(|(f, _)| *f),
            };
            let gains = PointGains {
                largest_box: largest_box.map(|(_, k)| k),
                fastest_decay: fastest_decay.map(|(_, k)| k),
            };
            (figures, gains)
        })
        .unzip();
    Ok(Front {
        agent: agent.agent,
        decay_rate: options.decay_rate,
        scale: options.scale,
        smallest_gain_norm: smallest,
        points,
        gains,
        solves,
    })
}

/// The guesses of a sweep: the geometric extrapolation `v₂²/v₁` of the two previous
/// values (the bounds are geometric, and α*(κ) grows roughly like a power of κ), times
/// the ratio of answer to guess at the last guessed point (the curves bend smoothly, so
/// the ratio changes slowly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Guesses {
    /// The value before the latest.
    before: Option<f64>,
    /// The product of answer/guess over the guessed points.
    correction: f64,
}

impl Default for Guesses {
    fn default() -> Self {
        Self {
            before: None,
            correction: 1.0,
        }
    }
}

impl Guesses {
    /// The guess for the point after the one whose value is `latest` (and remembers it).
    pub(super) fn next(&mut self, latest: f64) -> Option<f64> {
        let guess = extrapolated(self.before, latest).map(|g| g * self.correction);
        self.before = Some(latest);
        guess
    }

    /// Corrects later guesses by the answer `actual` to `guess`.
    pub(super) fn record(&mut self, guess: f64, actual: f64) {
        self.correction *= actual / guess;
    }
}

/// `v₂²/v₁` for the values `v₁` (older) and `v₂` of two consecutive front points, when
/// both are positive and the value grew.
pub(super) fn extrapolated(older: Option<f64>, latest: f64) -> Option<f64> {
    older
        .filter(|&v1| v1 > 0.0 && latest > v1)
        .map(|v1| latest * (latest / v1))
}

impl LmiSynthesizer {
    /// The front of every distinct agent design of `design` (agents with the same model
    /// share one).
    ///
    /// # Errors
    /// As [`tradeoff`].
    pub fn fronts(
        design: &Design,
        options: &TradeoffOptions,
    ) -> Result<Vec<Front>, SynthesisFailure> {
        let mut seen: Vec<&AgentDesign> = Vec::new();
        let mut fronts = Vec::new();
        for a in &design.agents {
            if seen
                .iter()
                .any(|s| s.nominal == a.nominal && s.uncertainty == a.uncertainty)
            {
                continue;
            }
            seen.push(a);
            fronts.push(tradeoff(design, a, options)?);
        }
        Ok(fronts)
    }
}
