//! What every SDP solve of the certificate reports and how it is configured: the typed
//! solver status [`SdpStatus`] (Clarabel's termination statuses plus the dense barrier
//! method's three outcomes and the two ways a solve can fail to start) and
//! [`SolverOptions`] (which method decides the common-Lyapunov LMI, and an optional
//! [`SolverTrace`] that receives progress lines). The library never prints and reads no
//! environment: a caller that wants solver progress passes a trace.

use coreg_lapack::clarabel::algebra::CscMatrix;
use coreg_lapack::clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::fmt;
use std::sync::Arc;

/// Clarabel's termination status, as a type (plus the two ways a solve can fail to
/// start).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdpStatus {
    /// Solved to full accuracy.
    Solved,
    /// Solved to reduced accuracy.
    AlmostSolved,
    /// Proved primal infeasible: no certificate of this form exists.
    PrimalInfeasible,
    /// Primal infeasible to reduced accuracy.
    AlmostPrimalInfeasible,
    /// Dual infeasible (unbounded objective; should not happen here).
    DualInfeasible,
    /// Dual infeasible to reduced accuracy.
    AlmostDualInfeasible,
    /// Iteration limit.
    MaxIterations,
    /// Time limit.
    MaxTime,
    /// Numerical error.
    NumericalError,
    /// No progress.
    InsufficientProgress,
    /// Stopped by a callback.
    CallbackTerminated,
    /// The solver did not run.
    Unsolved,
    /// Clarabel rejected the settings or the problem data.
    SetupFailed,
    /// Non-finite or inconsistent data (e.g. h ≤ 0, α < 0, NaN in a matrix).
    InvalidData,
    /// The dense barrier method (`sampled::barrier`) found a strictly feasible point.
    BarrierFeasible,
    /// The barrier's duality bound shows the maximal margin is below ε (within its
    /// normalising bounds): used to steer searches, never to certify.
    BarrierInfeasible,
    /// The barrier method decided nothing within its iteration cap.
    BarrierUndecided,
}

impl SdpStatus {
    pub(crate) fn from_clarabel(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Unsolved => Self::Unsolved,
            SolverStatus::Solved => Self::Solved,
            SolverStatus::PrimalInfeasible => Self::PrimalInfeasible,
            SolverStatus::DualInfeasible => Self::DualInfeasible,
            SolverStatus::AlmostSolved => Self::AlmostSolved,
            SolverStatus::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            SolverStatus::MaxIterations => Self::MaxIterations,
            SolverStatus::MaxTime => Self::MaxTime,
            SolverStatus::NumericalError => Self::NumericalError,
            SolverStatus::InsufficientProgress => Self::InsufficientProgress,
            SolverStatus::CallbackTerminated => Self::CallbackTerminated,
        }
    }

    /// Whether the status proves infeasibility (full or reduced accuracy).
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            Self::PrimalInfeasible | Self::AlmostPrimalInfeasible | Self::BarrierInfeasible
        )
    }

    /// Whether the solver claims a solution (full or reduced accuracy).
    pub fn is_solved(self) -> bool {
        matches!(
            self,
            Self::Solved | Self::AlmostSolved | Self::BarrierFeasible
        )
    }

    /// How bad a status is when combining the solves of independent blocks
    /// (larger is worse; infeasibility dominates).
    pub(crate) fn severity(self) -> u8 {
        match self {
            Self::Solved => 0,
            Self::AlmostSolved => 1,
            Self::BarrierFeasible => 1,
            Self::PrimalInfeasible | Self::AlmostPrimalInfeasible | Self::BarrierInfeasible => 3,
            _ => 2,
        }
    }
}

impl SdpStatus {
    /// How a certificate with this status was found, in words (for the report).
    pub fn found_by(self) -> &'static str {
        match self {
            Self::BarrierFeasible => "found by the dense barrier (interior-point) method",
            Self::Solved => "found by Clarabel, solved to full accuracy",
            Self::AlmostSolved => "found by Clarabel, solved to reduced accuracy",
            _ => "found by the SDP solver",
        }
    }
}

/// Which method decides a common-Lyapunov LMI (`lmi`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LmiBackend {
    /// The dense barrier method first (O(k⁴) per vertex, fast for the sizes coreg
    /// certifies); Clarabel decides only when the barrier finds no certificate, so a
    /// reported infeasibility is always Clarabel's.
    #[default]
    BarrierThenClarabel,
    /// Clarabel alone (the barrier is skipped): slower, for cross-checking the barrier.
    ClarabelOnly,
}

/// A sink for solver progress lines: barrier Newton steps and each Clarabel solve's
/// status, iterations and time. Cloning shares the sink.
#[derive(Clone)]
pub struct SolverTrace(Arc<dyn Fn(&str) + Send + Sync>);

impl SolverTrace {
    /// A trace that hands every line to `sink` (e.g. `|l| eprintln!("{l}")` in a CLI).
    pub fn new(sink: impl Fn(&str) + Send + Sync + 'static) -> Self {
        Self(Arc::new(sink))
    }

    /// Sends the line `line()` builds (built only when a trace is set).
    pub(crate) fn emit(trace: Option<&Self>, line: impl FnOnce() -> String) {
        if let Some(t) = trace {
            (t.0)(&line());
        }
    }
}

impl fmt::Debug for SolverTrace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("SolverTrace(..)")
    }
}

impl PartialEq for SolverTrace {
    /// Two traces are equal when they share one sink.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// How the certificate's SDPs are solved. Clarabel's KKT system is always solved with
/// `qdldl`, the only direct method this build compiles in (clarabel's `faer-sparse`
/// feature measured no faster here and would add a second faer version to the build).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolverOptions {
    /// Which method decides the common-Lyapunov LMI.
    pub lmi_backend: LmiBackend,
    /// Where progress lines go (`None`: nowhere).
    pub trace: Option<SolverTrace>,
}

/// Solves `min ½xᵀPx + qᵀx` s.t. `Ax + s = b`, `s ∈ cones` with the certificate's Clarabel
/// settings (silent, at most 200 iterations, the QDLDL direct solver) and sends one trace
/// line, `clarabel: {label}: {status} after {n} iterations, {t} s`. Returns the status and
/// the first `keep` entries of the primal solution; [`SdpStatus::SetupFailed`] and no
/// entries (with a trace line saying why) if Clarabel refuses the settings or the data.
pub(crate) fn solve_with_clarabel(
    problem: (&CscMatrix<f64>, &[f64], &CscMatrix<f64>, &[f64]),
    cones: &[SupportedConeT<f64>],
    keep: usize,
    label: impl FnOnce() -> String,
    trace: Option<&SolverTrace>,
) -> (SdpStatus, Vec<f64>) {
    let (p, q, a, b) = problem;
    let settings = match DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .direct_solve_method("qdldl".into())
        .build()
    {
        Ok(s) => s,
        Err(e) => {
            SolverTrace::emit(trace, || format!("clarabel: settings refused: {e}"));
            return (SdpStatus::SetupFailed, Vec::new());
        }
    };
    let mut solver = match DefaultSolver::new(p, q, a, b, cones, settings) {
        Ok(s) => s,
        Err(e) => {
            SolverTrace::emit(trace, || format!("clarabel: setup refused: {e}"));
            return (SdpStatus::SetupFailed, Vec::new());
        }
    };
    solver.solve();
    let status = SdpStatus::from_clarabel(solver.solution.status);
    SolverTrace::emit(trace, || {
        format!(
            "clarabel: {}: {status:?} after {} iterations, {:.3e} s",
            label(),
            solver.solution.iterations,
            solver.solution.solve_time
        )
    });
    (status, solver.solution.x[..keep].to_vec())
}

#[cfg(test)]
pub(crate) mod tests;
