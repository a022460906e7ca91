//! Tests of the LQR gain: an analytic case, python-control's `lqr` on the paper's
//! augmented plant, the scenario's `[control.lqr]` end to end, and refused weights.

use super::*;
use crate::design::{design, DesignError, GainSource};
use crate::scenario::{Scenario, ScenarioError};

const PAPER: &str = include_str!("../../specs/paper.toml");

/// Entrywise `|got − want| ≤ tol·max(1, |want|)`.
fn assert_close(got: &Mat<f64>, want: &Mat<f64>, tol: f64) {
    assert_eq!((got.nrows(), got.ncols()), (want.nrows(), want.ncols()));
    for i in 0..want.nrows() {
        for j in 0..want.ncols() {
            let (g, w) = (got[(i, j)], want[(i, j)]);
            assert!(
                (g - w).abs() <= tol * w.abs().max(1.0),
                "entry ({i}, {j}): got {g}, want {w}"
            );
        }
    }
}

/// The double integrator `ẍ = u` with Q = I, R = 1: X = [√3 1; 1 √3] solves the CARE by
/// hand, so K = −R⁻¹BᵀX = −[1, √3].
#[test]
fn the_double_integrator_has_the_textbook_gain() {
    let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let q = Mat::<f64>::identity(2, 2);
    let r = Mat::<f64>::identity(1, 1);
    let k = lqr_gain(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    let want = Mat::from_fn(1, 2, |_, j| if j == 0 { -1.0 } else { -3f64.sqrt() });
    // The solver's backward error is ~1e-15 relative; the gain of this well-conditioned
    // CARE (closed-loop poles −(√3 ± i)/2) inherits it within a factor ~10.
    assert_close(&k, &want, 1e-13);
}

/// The paper's augmented plant of one axis (γ° = (5, −10, 8), m = 1, order
/// (ζ, v, z1, z2)) embedded in the n = 3 plant as the design builds it.
fn paper_plant() -> (Mat<f64>, Mat<f64>) {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    let model = crate::internal_model::InternalModel::new(3, 1);
    crate::internal_model::augmented_plant(3, 1, s.agents[0].nominal, &model)
}

/// One axis's row of python-control's `lqr` (0.10.2, scipy 1.17) on the paper plant,
/// for the state order (ζ, v, z1, z2) of that axis; the n = 3 gain is that row on each
/// axis (the plant is three identical decoupled axes). python-control returns −K.
fn python_control_row(row: [f64; 4]) -> Mat<f64> {
    Mat::from_fn(3, 12, |i, j| {
        let axis_col = |c: usize| match c {
            0 => i,
            1 => 3 + i,
            2 => 6 + 2 * i,
            _ => 7 + 2 * i,
        };
        (0..4).find(|&c| axis_col(c) == j).map_or(0.0, |c| -row[c])
    })
}

#[test]
fn the_paper_plant_gain_matches_python_control_lqr() {
    let (a, b) = paper_plant();
    // Q = I₁₂, R = I₃.
    let k = lqr_gain(
        a.as_ref(),
        b.as_ref(),
        Mat::<f64>::identity(12, 12).as_ref(),
        Mat::<f64>::identity(3, 3).as_ref(),
    )
    .unwrap();
    let want = python_control_row([
        4.050983458555348,
        0.6408320561696745,
        0.9999999999999999,
        2.8021361346499027,
    ]);
    assert_close(&k, &want, 1e-10);
    // Q = diag(100·I₃ on ζ, I₃ on v, (50, 5) on each axis's z), R = 0.01·I₃.
    let q_axis_z = [50.0, 5.0];
    let q = Mat::from_fn(12, 12, |i, j| match (i == j, i) {
        (false, _) => 0.0,
        (true, 0..=2) => 100.0,
        (true, 3..=5) => 1.0,
        (true, z) => q_axis_z[(z - 6) % 2],
    });
    let r = 0.01 * Mat::<f64>::identity(3, 3);
    let k = lqr_gain(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).unwrap();
    let want = python_control_row([
        114.29135759611293,
        10.157687732359324,
        70.71067811865528,
        128.74335108966707,
    ]);
    assert_close(&k, &want, 1e-10);
    // Independent of both solvers: the integrator state z1 is fed by ζ alone, so its gain
    // is √(q_z1 / r) exactly (the scalar CARE of that mode): √(50 / 0.01) = 70.71….
    assert!((k[(0, 6)].abs() - (50.0f64 / 0.01).sqrt()).abs() < 1e-9);
}

fn paper_lqr(lqr_table: &str) -> Result<Scenario, ScenarioError> {
    let start = PAPER.find("[control]").unwrap();
    let end = start + PAPER[start..].find("\n[simulation]").unwrap();
    let text = format!(
        "{}[control]\nsample_time = 0.001\n\n[control.lqr]\n{lqr_table}\n{}",
        &PAPER[..start],
        &PAPER[end..]
    );
    Scenario::from_toml_str(&text)
}

#[test]
fn a_scenario_with_lqr_weights_designs_the_lqr_gain() {
    let s = paper_lqr("q = [1,1,1, 1,1,1, 1,1,1,1,1,1]\nr = [[1,0,0],[0,1,0],[0,0,1]]").unwrap();
    let d = design(&s).unwrap();
    for a in &d.agents {
        assert_eq!(a.gain_source, GainSource::Lqr);
        assert!(a.requested_poles.is_none() && a.synthesis.is_none());
        assert!(a.nominal_spectral_abscissa() < 0.0);
    }
    let want = python_control_row([
        4.050983458555348,
        0.6408320561696745,
        0.9999999999999999,
        2.8021361346499027,
    ]);
    assert_close(&d.agents[0].gain, &want, 1e-10);
    // python-control's closed-loop spectrum: the slowest pole −0.55419510246902 ± 0.64045i.
    let slowest = d.agents[0].nominal_spectral_abscissa();
    assert!((slowest - -0.5541951024690177).abs() < 1e-9, "{slowest}");
}

fn problems(text: Result<Scenario, ScenarioError>) -> Vec<(String, String)> {
    match text {
        Err(ScenarioError::Invalid { problems }) => {
            problems.into_iter().map(|p| (p.field, p.reason)).collect()
        }
        other => panic!("expected problems, got {other:?}"),
    }
}

#[test]
fn bad_weights_are_refused_with_their_field_paths() {
    let diag12 = "q = [1,1,1, 1,1,1, 1,1,1,1,1,1]";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            "q = [1, 1]\nr = [1, 1, 1]".to_string(),
            "control.lqr.q",
            "12 entries",
        ),
        (
            format!("{diag12}\nr = [1, 1]"),
            "control.lqr.r",
            "n = 3 entries",
        ),
        (
            format!("{diag12}\nr = [1, 0, 1]"),
            "control.lqr.r[1]",
            "> 0 (R ≻ 0)",
        ),
        (
            "q = [1,1,1, 1,1,-1, 1,1,1,1,1,1]\nr = [1, 1, 1]".to_string(),
            "control.lqr.q[5]",
            "≥ 0 (Q ⪰ 0)",
        ),
        (
            format!("{diag12}\nr = [[1,0.5,0],[0,1,0],[0,0,1]]"),
            "control.lqr.r[0][1]",
            "symmetric",
        ),
        (
            // Symmetric, unit diagonal, but eigenvalues 1 ± 2: indefinite.
            format!("{diag12}\nr = [[1,2,0],[2,1,0],[0,0,1]]"),
            "control.lqr.r",
            "positive definite",
        ),
        (
            format!("{diag12}\nr = [[1,1,0],[1,1,0],[0,0,1]]"),
            "control.lqr.r",
            "positive definite",
        ),
        (
            format!("{diag12}\nr = [1, 1e13, 1]"),
            "control.lqr.r[1]",
            "out of range",
        ),
        (
            format!("{diag12}\nr = [[1,0,0],[0,1,0]]"),
            "control.lqr.r",
            "3 rows",
        ),
        (
            format!("{diag12}\nr = [[1,0,0],[0,1],[0,0,1]]"),
            "control.lqr.r[1]",
            "3 entries",
        ),
        (diag12.to_string(), "control.lqr.r", "required"),
        (
            format!("{diag12}\nr = \"identity\""),
            "control.lqr.r",
            "array",
        ),
    ];
    for (table, field, reason) in cases {
        let ps = problems(paper_lqr(&table));
        assert!(
            ps.iter().any(|(f, r)| f == field && r.contains(reason)),
            "{table:?}: expected `{field}: …{reason}…` in {ps:#?}"
        );
    }
}

#[test]
fn lqr_beside_another_gain_source_is_refused() {
    let text = PAPER.replace(
        "sample_time = 0.001\n",
        "sample_time = 0.001\n\n[control.lqr]\nq = [1,1,1,1,1,1,1,1,1,1,1,1]\nr = [1,1,1]\n",
    );
    let ps = problems(Scenario::from_toml_str(&text));
    assert!(
        ps.iter()
            .any(|(f, r)| f == "control" && r.contains("`poles` and `[control.lqr]`")),
        "{ps:#?}"
    );
}

/// Q = 0 leaves the marginally stable internal-model integrators unobserved: the
/// Hamiltonian has eigenvalues on the imaginary axis and no stabilizing X exists.
#[test]
fn weights_that_hide_an_unstable_mode_are_a_typed_design_error() {
    let s = paper_lqr("q = [0,0,0, 0,0,0, 0,0,0,0,0,0]\nr = [1, 1, 1]").unwrap();
    match design(&s) {
        Err(DesignError::Lqr { agent: 1, source }) => {
            let text = DesignError::Lqr { agent: 1, source }.to_string();
            assert!(text.contains("detectability"), "{text}");
        }
        other => panic!("expected an LQR error, got {other:?}"),
    }
}
