//! Unit tests of the solver status type, the trace and the Clarabel call: every
//! Clarabel status maps to its namesake, the predicates and severities are the
//! documented ones for every variant, and `solve_with_clarabel` reports a solved, an
//! infeasible and a refused problem (one-variable LPs whose answers are exact).

use super::*;
use std::sync::Mutex;

/// Every variant, in declaration order.
const ALL: [SdpStatus; 17] = [
    SdpStatus::Solved,
    SdpStatus::AlmostSolved,
    SdpStatus::PrimalInfeasible,
    SdpStatus::AlmostPrimalInfeasible,
    SdpStatus::DualInfeasible,
    SdpStatus::AlmostDualInfeasible,
    SdpStatus::MaxIterations,
    SdpStatus::MaxTime,
    SdpStatus::NumericalError,
    SdpStatus::InsufficientProgress,
    SdpStatus::CallbackTerminated,
    SdpStatus::Unsolved,
    SdpStatus::SetupFailed,
    SdpStatus::InvalidData,
    SdpStatus::BarrierFeasible,
    SdpStatus::BarrierInfeasible,
    SdpStatus::BarrierUndecided,
];

#[test]
fn every_clarabel_status_maps_to_its_namesake() {
    let pairs = [
        (SolverStatus::Unsolved, SdpStatus::Unsolved),
        (SolverStatus::Solved, SdpStatus::Solved),
        (SolverStatus::PrimalInfeasible, SdpStatus::PrimalInfeasible),
        (SolverStatus::DualInfeasible, SdpStatus::DualInfeasible),
        (SolverStatus::AlmostSolved, SdpStatus::AlmostSolved),
        (
            SolverStatus::AlmostPrimalInfeasible,
            SdpStatus::AlmostPrimalInfeasible,
        ),
        (
            SolverStatus::AlmostDualInfeasible,
            SdpStatus::AlmostDualInfeasible,
        ),
        (SolverStatus::MaxIterations, SdpStatus::MaxIterations),
        (SolverStatus::MaxTime, SdpStatus::MaxTime),
        (SolverStatus::NumericalError, SdpStatus::NumericalError),
        (
            SolverStatus::InsufficientProgress,
            SdpStatus::InsufficientProgress,
        ),
        (
            SolverStatus::CallbackTerminated,
            SdpStatus::CallbackTerminated,
        ),
    ];
    for (clarabel, ours) in pairs {
        assert_eq!(SdpStatus::from_clarabel(clarabel), ours);
        assert_eq!(format!("{clarabel:?}"), format!("{ours:?}"));
    }
}

/// The predicates and the severity order, variant by variant: solutions 0–1,
/// failures to decide 2, infeasibility 3 (it dominates a combination of blocks).
#[test]
fn predicates_and_severities_are_the_documented_ones() {
    use SdpStatus::*;
    for s in ALL {
        let infeasible = matches!(
            s,
            PrimalInfeasible | AlmostPrimalInfeasible | BarrierInfeasible
        );
        let solved = matches!(s, Solved | AlmostSolved | BarrierFeasible);
        assert_eq!(s.is_infeasible(), infeasible, "{s:?}");
        assert_eq!(s.is_solved(), solved, "{s:?}");
        let severity = match s {
            Solved => 0,
            AlmostSolved | BarrierFeasible => 1,
            _ if infeasible => 3,
            _ => 2,
        };
        assert_eq!(s.severity(), severity, "{s:?}");
    }
    assert_eq!(
        BarrierFeasible.found_by(),
        "found by the dense barrier (interior-point) method"
    );
    assert_eq!(
        Solved.found_by(),
        "found by Clarabel, solved to full accuracy"
    );
    assert_eq!(
        AlmostSolved.found_by(),
        "found by Clarabel, solved to reduced accuracy"
    );
    assert_eq!(MaxIterations.found_by(), "found by the SDP solver");
}

/// A trace shares its sink with its clones (equal), not with another trace; `emit`
/// builds and sends the line only when a trace is set.
#[test]
fn a_trace_receives_lines_only_when_set() {
    let (trace, lines) = collecting_trace();
    assert_eq!(trace, trace.clone());
    assert_ne!(trace, SolverTrace::new(|_| {}));
    assert_eq!(format!("{trace:?}"), "SolverTrace(..)");
    SolverTrace::emit(Some(&trace), || "one".to_owned());
    SolverTrace::emit(None, || panic!("no line is built without a trace"));
    SolverTrace::emit(Some(&trace.clone()), || "two".to_owned());
    assert_eq!(*lines.lock().unwrap(), ["one", "two"]);
}

/// `min x` subject to `x ≥ lower` (row `−x + s = −lower`, s ≥ 0), optionally with
/// `x ≤ upper` (row `x + s = upper`).
fn one_variable_lp(lower: f64, upper: Option<f64>) -> (CscMatrix<f64>, Vec<f64>, Vec<f64>) {
    let (rows, nz, b) = match upper {
        None => (vec![0], vec![-1.0], vec![-lower]),
        Some(u) => (vec![0, 1], vec![-1.0, 1.0], vec![-lower, u]),
    };
    let m = b.len();
    (CscMatrix::new(m, 1, vec![0, m], rows, nz), vec![1.0], b)
}

/// A trace that keeps every line it receives, and the lines (shared by the crate's tests).
pub(crate) fn collecting_trace() -> (SolverTrace, Arc<Mutex<Vec<String>>>) {
    let lines = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = Arc::clone(&lines);
    (
        SolverTrace::new(move |l| sink.lock().expect("lock").push(l.to_owned())),
        lines,
    )
}

#[test]
fn clarabel_reports_solved_infeasible_and_refused_problems() {
    let p = CscMatrix::<f64>::zeros((1, 1));
    let (trace, lines) = collecting_trace();
    let (a, q, b) = one_variable_lp(1.5, None);
    let cones = [SupportedConeT::NonnegativeConeT(1)];
    let (status, x) = solve_with_clarabel(
        (&p, &q, &a, &b),
        &cones,
        1,
        || "lp".to_owned(),
        Some(&trace),
    );
    assert_eq!(status, SdpStatus::Solved);
    assert_eq!(x.len(), 1);
    assert!((x[0] - 1.5).abs() <= 1e-7, "x = {x:?}");
    let line = lines.lock().unwrap().pop().expect("one line per solve");
    assert!(line.starts_with("clarabel: lp: Solved after "), "{line}");
    let (_, x) = solve_with_clarabel((&p, &q, &a, &b), &cones, 0, || "lp".to_owned(), None);
    assert!(x.is_empty(), "keep = 0 keeps nothing");

    let (a, q, b) = one_variable_lp(1.0, Some(0.0));
    let cones = [SupportedConeT::NonnegativeConeT(2)];
    let (status, _) = solve_with_clarabel((&p, &q, &a, &b), &cones, 1, || "lp".to_owned(), None);
    assert!(status.is_infeasible(), "{status:?}");

    // Cones that do not add up to the rows of A: refused, with the reason traced.
    let (a, q, b) = one_variable_lp(1.0, None);
    let cones = [SupportedConeT::NonnegativeConeT(2)];
    let (status, x) = solve_with_clarabel(
        (&p, &q, &a, &b),
        &cones,
        1,
        || "lp".to_owned(),
        Some(&trace),
    );
    assert_eq!(status, SdpStatus::SetupFailed);
    assert!(x.is_empty());
    let line = lines.lock().unwrap().pop().expect("a line says why");
    assert!(line.starts_with("clarabel: setup refused: "), "{line}");
}
