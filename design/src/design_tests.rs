//! Tests of the design pipeline: identities on the paper case (χ, L, placed poles) and
//! on random settings of n and m for both placement strategies, the given-gain path, and
//! the documented JSON keys.

use super::*;
use crate::linalg::{eigenvalues, sort_complex};
use crate::place::worst_pole_match;
use crate::scenario::Scenario;

const PAPER: &str = include_str!("../../specs/paper.toml");

/// Largest relative distance between two spectra (matched after sorting).
fn spectrum_error(mut want: Vec<Complex>, mut got: Vec<Complex>) -> f64 {
    sort_complex(&mut want);
    sort_complex(&mut got);
    assert_eq!(want.len(), got.len());
    want.iter()
        .zip(&got)
        .map(|(w, g)| (w - g).norm() / w.norm().max(1.0))
        .fold(0.0, f64::max)
}

fn independent_closed_loop_poles(a: &AgentDesign) -> Vec<Complex> {
    let m = &a.augmented_a + &a.augmented_b * &a.gain;
    eigenvalues(m.as_ref()).unwrap()
}

#[test]
fn paper_chi_and_observer_gain() {
    let d = design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
    let r3 = 3f64.sqrt();
    let want = [[r3, 1.0], [1.0, r3]];
    for (i, row) in want.iter().enumerate() {
        for (j, &w) in row.iter().enumerate() {
            assert!((d.chi[(i, j)] - w).abs() <= 1e-12);
        }
    }
    assert!(d.riccati_residual <= 1e-12);
    // L = I_3 ⊗ (χ π^T): axis blocks hold (√3, 1).
    assert_eq!((d.observer_gain.nrows(), d.observer_gain.ncols()), (6, 3));
    for axis in 0..3 {
        assert!((d.observer_gain[(2 * axis, axis)] - r3).abs() <= 1e-12);
        assert!((d.observer_gain[(2 * axis + 1, axis)] - 1.0).abs() <= 1e-12);
    }
}

#[test]
fn paper_poles_are_placed_by_both_strategies() {
    for strategy in ["robust", "per-axis"] {
        let text = PAPER.replace(
            "placement = \"robust\"",
            &format!("placement = \"{strategy}\""),
        );
        let d = design(&Scenario::from_toml_str(&text).unwrap()).unwrap();
        for a in &d.agents {
            let err = spectrum_error(
                a.requested_poles.clone().unwrap(),
                independent_closed_loop_poles(a),
            );
            assert!(err <= 1e-9, "{strategy}: relative pole error {err}");
            assert_eq!(
                (a.state_gain().ncols(), a.compensator_gain().ncols()),
                (6, 6)
            );
        }
    }
}

/// Scenario text for dimension n, order m, with the given poles and strategy.
fn scenario_text(n: usize, m: usize, gammas: [f64; 3], poles: &[f64], strategy: &str) -> String {
    let vec = |f: &dyn Fn(usize) -> f64| {
        format!(
            "[{}]",
            (0..n)
                .map(|a| format!("{:?}", f(a)))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let coefficients: Vec<String> = (0..=m)
        .map(|k| vec(&|a| (k + a) as f64 * 0.5 - 1.0))
        .collect();
    let offsets: Vec<String> = (0..2).map(|i| vec(&|a| (i * n + a) as f64)).collect();
    format!(
        "name = \"random\"\n[agents]\ncount = 2\ndimension = {n}\n\
         nominal = {{ g1 = {:?}, g2 = {:?}, g3 = {:?} }}\n\
         uncertainty = {{ g1 = [-0.1, 0.1], g2 = [-0.1, 0.1], g3 = [-0.1, 0.1] }}\n\
         [path]\ncoefficients = [{}]\n[formation]\noffsets = [{}]\n\
         [network]\nedges = [{{ from = 0, to = 1 }}, {{ between = [1, 2] }}]\n\
         [observer]\nmu = 5.0\n[estimator]\nmu = 5.0\n\
         [control]\nplacement = \"{strategy}\"\npoles = [{}]\nsample_time = 0.01\n",
        gammas[0],
        gammas[1],
        gammas[2],
        coefficients.join(", "),
        offsets.join(", "),
        poles
            .iter()
            .map(|p| format!("{p:?}"))
            .collect::<Vec<_>>()
            .join(", "),
    )
}

/// `cond₂` of the unit-column eigenvector matrix of `m`, from faer's eigendecomposition
/// and SVD (independent of placement's own Hessenberg back-substitution).
fn independent_eigenvector_condition(m: &Mat<f64>) -> f64 {
    let eig = m.eigen().expect("eigendecomposition");
    let u = eig.U();
    let x = Mat::<faer::c64>::from_fn(u.nrows(), u.ncols(), |i, j| {
        let norm = (0..u.nrows())
            .map(|r| u[(r, j)].norm().powi(2))
            .sum::<f64>()
            .sqrt();
        u[(i, j)] / norm
    });
    let s = x.singular_values().expect("singular values");
    let (max, min) = s.iter().fold((0.0f64, f64::INFINITY), |(hi, lo), &v| {
        (hi.max(v), lo.min(v))
    });
    max / min
}

#[test]
fn random_settings_place_the_requested_poles_with_both_strategies() {
    let mut state = 0x5eed_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut checked = 0;
    for case in 0..24 {
        let n = 1 + (next() * 6.0) as usize % 6;
        let m = (next() * 7.0) as usize % 7;
        let k = n * (m + 3);
        let gammas = [next() * 6.0 - 3.0, next() * 6.0 - 3.0, 0.5 + next() * 4.0];
        // Distinct real poles in [-8, -1]: well-posed for both strategies.
        let poles: Vec<f64> = (0..k)
            .map(|j| -1.0 - 7.0 * (j as f64 + next() * 0.5) / k as f64)
            .collect();
        for strategy in ["robust", "per-axis"] {
            let text = scenario_text(n, m, gammas, &poles, strategy);
            let s = Scenario::from_toml_str(&text).unwrap();
            let d =
                design(&s).unwrap_or_else(|e| panic!("case {case} n={n} m={m} {strategy}: {e}"));
            let a = &d.agents[0];
            let err = spectrum_error(
                poles.iter().map(|&p| Complex::new(p, 0.0)).collect(),
                independent_closed_loop_poles(a),
            );
            // Bauer–Fike: a backward-stable eigensolver perturbs M by ~ c·k·ε‖M‖, which moves
            // the poles by up to cond(X) times that. Integrator chains of length m+1 make
            // cond(X) large for large m, so the tolerance scales with it (floor 1e-9).
            // Bauer–Fike: a backward-stable eigensolver perturbs M by ~ c·k·ε‖M‖, which
            // moves the poles by up to cond(X) times that, X the unit-column eigenvector
            // matrix of the matrix it is given — the original-coordinate M, whose cond is
            // computed here independently (faer's eigendecomposition and SVD, not
            // placement's own figure). Integrator chains of length m+1 make cond(X) large
            // for large m, so the tolerance scales with it (floor 1e-9).
            let closed = &a.augmented_a + &a.augmented_b * &a.gain;
            let cond = independent_eigenvector_condition(&closed);
            let norm = closed.norm_l2();
            let tol = (100.0 * k as f64 * f64::EPSILON * cond * norm).max(1e-9);
            // The reported figure is cond of the unit-column eigenvectors of the loop in
            // placement's coordinates: for per-axis placement, the worst axis block of a
            // permutation of M (eigenvectors of M are the blocks' padded with zeros, so
            // cond(X) = max σ_max / min σ_min ∈ [worst axis, √k_axis · worst axis], unit
            // columns giving 1 ≤ σ_max ≤ √k_axis); for robust placement, M itself. Both
            // figures come from computed eigenvectors, each off by an angle ≲ κ·c·k·ε‖M‖ /
            // gap (κ ≤ cond the eigenvalue condition, gap the smallest pole separation),
            // which moves σ_min by ≲ √k times that and the figure by the relative amount
            // δ = √k·k·ε‖M‖·cond²/gap·100. Where δ < 1/2 the two must agree to that; above,
            // eigenvectors are too inaccurate for any figure, and the design may also have
            // been re-made in balanced coordinates (docs of `place`) whose figure the test
            // cannot reproduce.
            let gap = poles
                .iter()
                .enumerate()
                .flat_map(|(i, p)| poles[i + 1..].iter().map(move |q| (p - q).abs()))
                .fold(f64::INFINITY, f64::min);
            let delta = 100.0 * (k as f64).powf(1.5) * f64::EPSILON * norm * cond * cond / gap;
            let reported = a
                .eigenvector_condition
                .expect("distinct poles: placement reports a condition number");
            assert!(
                reported.is_finite() && reported >= 1.0,
                "case {case}: reported eigenvector condition {reported}"
            );
            if delta < 0.5 {
                checked += 1;
                let lower = if strategy == "per-axis" {
                    cond / ((m + 3) as f64).sqrt()
                } else {
                    cond
                };
                assert!(
                    reported >= lower * (1.0 - delta) && reported <= cond * (1.0 + delta),
                    "case {case} n={n} m={m} {strategy}: reported eigenvector condition \
                     {reported:e}, independent {cond:e} (δ = {delta:.1e})"
                );
            }
            assert!(
                err <= tol,
                "case {case} n={n} m={m} {strategy}: pole error {err}"
            );
        }
    }
    // The comparison of the reported figure must have run: the seeded draw has three
    // settings with m = 1 (cond ≈ 4e3, δ ≲ 3e-2), each designed by both strategies. (The
    // worst-case δ grows as cond², so from m = 2 on, cond ≈ 1e5, it guarantees nothing.)
    assert!(
        checked >= 6,
        "reported conditions compared in {checked} designs only"
    );
}

#[test]
fn a_given_gain_is_used_as_is_and_its_spectrum_reported() {
    let d = design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
    let k = &d.agents[0].gain;
    let rows: Vec<String> = (0..k.nrows())
        .map(|i| {
            format!(
                "[{}]",
                (0..k.ncols())
                    .map(|j| format!("{:?}", k[(i, j)]))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let text = PAPER.replace("placement = \"robust\"\n", "").replace(
        "poles = [-5.0, -5.5, -6.0, -6.5, -7.0, -7.5, -8.0, -8.5, -9.0, -9.5, -10.0, -10.5]",
        &format!("gain = [{}]", rows.join(", ")),
    );
    let given = design(&Scenario::from_toml_str(&text).unwrap()).unwrap();
    let a = &given.agents[0];
    assert_eq!(a.gain_source, GainSource::Given);
    assert!(a.requested_poles.is_none());
    assert_eq!(&a.gain, k);
    // Two different eigensolvers (placement's and faer's) on a matrix whose eigenvector
    // condition is ~1e5: agreement to ~cond·ε.
    let err = spectrum_error(d.agents[0].achieved_poles.clone(), a.achieved_poles.clone());
    assert!(err <= 1e-10, "{err}");
    // A destabilizing given gain is refused (finding 9.1; before, it designed "successfully"
    // and only certification said FAIL). K[0,0] acts on p_1 through v_1' = 5 p_1 + 8 u_1 + …:
    // K[0,0] = 500 adds 4000 p_1 to v_1', so (p_1, v_1) alone has the char. polynomial
    // s² + a s − (4005 + …) with a negative constant term, hence a positive real root.
    let bad = text.replace(&format!("{:?}", k[(0, 0)]), "500.0");
    let err = design(&Scenario::from_toml_str(&bad).unwrap()).unwrap_err();
    match &err {
        DesignError::GivenGainNotHurwitz {
            agent, worst_pole, ..
        } => {
            assert_eq!(*agent, 1);
            assert!(worst_pole.re > 0.0, "{err}");
        }
        other => panic!("expected GivenGainNotHurwitz, got {other}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("control.gain") && msg.contains("Hurwitz"),
        "{msg}"
    );
}

/// The paper scenario with path order `m` (the path gets `m + 1` coefficient rows, the
/// sweep of the notes) and the `n(m+3)` distinct poles −5, −5.5, −6, … .
fn paper_with_order(m: usize, strategy: &str) -> String {
    let rows: Vec<String> = (0..=m)
        .map(|j| format!("[{}.0, {}.0, 1.0]", j + 1, 2 * j + 1))
        .collect();
    let poles: Vec<String> = (0..3 * (m + 3))
        .map(|i| format!("{:?}", -5.0 - 0.5 * i as f64))
        .collect();
    PAPER
        .replace(
            "coefficients = [[-10.0, 5.0, 0.0], [2.0, 4.0, 1.0]]",
            &format!("coefficients = [{}]", rows.join(", ")),
        )
        .replace(
            "poles = [-5.0, -5.5, -6.0, -6.5, -7.0, -7.5, -8.0, -8.5, -9.0, -9.5, -10.0, -10.5]",
            &format!("poles = [{}]", poles.join(", ")),
        )
        .replace(
            "placement = \"robust\"",
            &format!("placement = \"{strategy}\""),
        )
}

#[test]
fn paper_sweep_robust_meets_the_default_tolerance_up_to_order_6() {
    // Finding 9.1: before the balanced re-design the robust method's relative pole error
    // was 1.7 at m = 6 (and ≥ 1e-6 from m = 3 on), with design exiting 0. Every design that
    // now succeeds has passed the check against control.pole_tolerance = 1e-6; the
    // independent recomputation below (faer's eigensolver on the balanced loop, through
    // `closed_loop_poles`) confirms it on the shipped original-coordinate gain.
    for m in 1..=6 {
        let sc = Scenario::from_toml_str(&paper_with_order(m, "robust")).unwrap();
        assert_eq!(sc.control.pole_tolerance, 1e-6);
        let d = design(&sc).unwrap_or_else(|e| panic!("m = {m}: {e}"));
        for a in &d.agents {
            let achieved = crate::place::closed_loop_poles(
                a.augmented_a.as_ref(),
                a.augmented_b.as_ref(),
                a.gain.as_ref(),
            )
            .unwrap();
            let w = worst_pole_match(a.requested_poles.as_ref().unwrap(), &achieved).unwrap();
            assert!(w.relative_error <= 1e-6, "m = {m}: {}", w.relative_error);
        }
    }
}

#[test]
fn out_of_reach_orders_are_typed_errors_never_unstable_successes() {
    // Robust from m = 10 and per-axis from m = 9 (the sweep of the notes) miss 1e-6 in f64;
    // before the fix all of these "succeeded", robust at m = 10 with an unstable loop
    // (abscissa +0.87) and per-axis at m = 12 too (abscissa +538).
    for (m, strategy) in [
        (10, "robust"),
        (11, "robust"),
        (9, "per-axis"),
        (12, "per-axis"),
    ] {
        let sc = Scenario::from_toml_str(&paper_with_order(m, strategy)).unwrap();
        match design(&sc) {
            Ok(d) => panic!(
                "m = {m} {strategy}: designed with abscissa {}",
                d.agents[0].nominal_spectral_abscissa()
            ),
            Err(DesignError::PolesMissed {
                relative_error,
                tolerance,
                method,
                ..
            }) => {
                assert!(relative_error > tolerance, "{m} {strategy}");
                assert_eq!(method, strategy);
            }
            // Robust placement may also break down outright (no independent eigenvector
            // left), which is equally a refusal.
            Err(DesignError::Placement { agent: 1, .. }) => {}
            Err(e) => panic!("m = {m} {strategy}: unexpected error {e}"),
        }
    }
}

#[test]
fn a_pole_at_minus_1e308_is_refused() {
    // Finding 9.1: a pole at −1e308 designed "successfully". The scenario reader now
    // refuses it as out of range; design itself must refuse it too (a Scenario can be
    // built in code): the gain overflows or misses the pole.
    let text = PAPER.replace("-10.5]", "-1e308]");
    let refused = Scenario::from_toml_str(&text).expect_err("out of range");
    assert!(
        refused.to_string().contains("control.poles[11]"),
        "{refused}"
    );
    for strategy in ["robust", "per-axis"] {
        let mut sc = Scenario::from_toml_str(PAPER).unwrap();
        let mut poles = match &sc.control.gain_design {
            crate::scenario::GainDesign::Robust { poles } => poles.clone(),
            other => panic!("paper places poles: {other:?}"),
        };
        poles[11] = crate::linalg::Complex::new(-1e308, 0.0);
        sc.control.gain_design = if strategy == "robust" {
            crate::scenario::GainDesign::Robust { poles }
        } else {
            crate::scenario::GainDesign::PerAxis { poles }
        };
        let err = design(&sc).expect_err(strategy);
        assert!(
            matches!(
                err,
                DesignError::Placement { agent: 1, .. } | DesignError::PolesMissed { agent: 1, .. }
            ),
            "{strategy}: {err}"
        );
    }
}

#[test]
fn a_missed_pole_names_the_pole_the_tolerance_and_the_remedies() {
    // The m = 6 per-axis design places its poles to ~1e-8 (notes' sweep table): within the
    // default 1e-6 but not within 1e-10, so asking for 1e-10 must turn it into PolesMissed.
    let text = paper_with_order(6, "per-axis").replace(
        "sample_time = 0.001",
        "sample_time = 0.001\npole_tolerance = 1e-10",
    );
    let sc = Scenario::from_toml_str(&text).unwrap();
    assert_eq!(sc.control.pole_tolerance, 1e-10);
    let err = design(&sc).unwrap_err();
    let DesignError::PolesMissed {
        agent,
        requested,
        achieved,
        relative_error,
        gain_norm,
        ..
    } = &err
    else {
        panic!("expected PolesMissed, got {err}");
    };
    assert_eq!(*agent, 1);
    assert!(*relative_error > 1e-10 && *relative_error < 1e-6, "{err}");
    let recomputed = (achieved - requested).norm() / requested.norm();
    assert!((recomputed - relative_error).abs() <= 1e-12 * relative_error.max(1.0));
    assert!(*gain_norm > 0.0);
    let msg = err.to_string();
    for needle in [
        "agent 1",
        "per-axis",
        "control.pole_tolerance = 1.000e-10",
        "cond(X)",
        "‖K‖₂",
        "slower",
    ] {
        assert!(msg.contains(needle), "{needle:?} missing in: {msg}");
    }
}

#[test]
fn per_axis_split_that_is_impossible_is_a_typed_error() {
    // n = 2, m = 0: two axes of 3 states; three conjugate pairs leave no real pole for the
    // odd-sized axes, so the poles cannot be dealt. Robust placement handles the same set.
    let pairs = "[{ re = -1.0, im = 1.0 }, { re = -1.0, im = -1.0 }, { re = -2.0, im = 1.0 }, \
                 { re = -2.0, im = -1.0 }, { re = -3.0, im = 1.0 }, { re = -3.0, im = -1.0 }]";
    let poles = [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0];
    let with_pairs = |strategy| {
        scenario_text(2, 0, [1.0, 1.0, 1.0], &poles, strategy).replace(
            "poles = [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]",
            &format!("poles = {pairs}"),
        )
    };
    let err = design(&Scenario::from_toml_str(&with_pairs("per-axis")).unwrap()).unwrap_err();
    assert!(
        matches!(err, DesignError::Placement { agent: 1, .. }),
        "{err}"
    );
    let d = design(&Scenario::from_toml_str(&with_pairs("robust")).unwrap()).unwrap();
    assert!(d.agents[0].nominal_spectral_abscissa() < -0.99);
}

#[test]
fn shipped_scenarios_design_within_the_default_tolerance() {
    for (name, text) in [
        ("paper", PAPER),
        ("comparative", include_str!("../../specs/comparative.toml")),
        ("n3m6", include_str!("../../specs/n3m6.toml")),
        ("n6m4", include_str!("../../specs/n6m4.toml")),
        ("n2m3", include_str!("../../codegen/scenarios/n2m3.toml")),
    ] {
        let sc = Scenario::from_toml_str(text).unwrap();
        let d = design(&sc).unwrap_or_else(|e| panic!("{name}: {e}"));
        for a in &d.agents {
            let err = a.max_relative_pole_error.unwrap();
            println!("{name} agent {}: relative pole error {err:.2e}", a.agent);
            assert!(err <= sc.control.pole_tolerance, "{name}: {err}");
            assert!(a.nominal_spectral_abscissa() < 0.0);
        }
    }
}

#[test]
#[ignore = "prints example DesignError messages for the notes; run with --ignored --nocapture"]
fn print_error_messages() {
    let cases = [
        paper_with_order(10, "robust"),
        paper_with_order(12, "per-axis"),
        paper_with_order(11, "robust"),
        PAPER.replace("-10.5]", "-1e308]"),
        PAPER
            .replace("-10.5]", "-1e308]")
            .replace("\"robust\"", "\"per-axis\""),
    ];
    for text in cases {
        match design(&Scenario::from_toml_str(&text).unwrap()) {
            Ok(_) => println!("OK"),
            Err(e) => println!("{e}\n"),
        }
    }
}

#[test]
fn every_agent_model_of_a_heterogeneous_scenario_is_checked() {
    // The paper's per-axis gain, given to four agents of which the fourth has γ₃ = −8:
    // for that agent each axis loop is (A_axis + (−b) K_a). A_axis has a zero column (z₀
    // feeds nothing), so its characteristic polynomial has constant term 0, and the
    // constant term of det(sI − A_axis − b k) is affine in k: flipping b flips it, from
    // Π|λ| > 0 (all placed poles real and negative) to −Π|λ| < 0, so the monic polynomial
    // has a positive real root. Agents 1–3 are fine; design must name agent 4.
    let per_axis = PAPER.replace("placement = \"robust\"", "placement = \"per-axis\"");
    let d = design(&Scenario::from_toml_str(&per_axis).unwrap()).unwrap();
    let k = &d.agents[0].gain;
    let rows: Vec<String> = (0..k.nrows())
        .map(|i| {
            let row: Vec<String> = (0..k.ncols()).map(|j| format!("{:?}", k[(i, j)])).collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let text = PAPER
        .replace("placement = \"robust\"\n", "")
        .replace(
            "poles = [-5.0, -5.5, -6.0, -6.5, -7.0, -7.5, -8.0, -8.5, -9.0, -9.5, -10.0, -10.5]",
            &format!("gain = [{}]", rows.join(", ")),
        )
        .replace(
            "nominal = { g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
            "nominal = [{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }, { g1 = 5.0, g2 = -10.0, g3 = 8.0 }, \
             { g1 = 5.0, g2 = -10.0, g3 = 8.0 }, { g1 = 5.0, g2 = -10.0, g3 = -8.0 }]",
        );
    let sc = Scenario::from_toml_str(&text).unwrap();
    let err = design(&sc).unwrap_err();
    assert!(
        matches!(err, DesignError::GivenGainNotHurwitz { agent: 4, worst_pole, .. } if worst_pole.re > 0.0),
        "{err}"
    );
    // Without the fourth model the same gain designs.
    let homogeneous = text.replace("g3 = -8.0", "g3 = 8.0");
    assert!(design(&Scenario::from_toml_str(&homogeneous).unwrap()).is_ok());
}

#[test]
fn the_fresh_setting_family_of_the_codegen_tests_still_designs() {
    // tests/codegen/fresh.rs draws n ∈ 1..5, m ∈ 0..5 with per-axis poles
    // −2 − 0.5⌊k/n⌋ − 0.01 (k mod n) (near-repeats across axes) and both paper-like models;
    // the new pole-accuracy check must accept the whole family with both methods.
    for n in 1..5 {
        for m in 0..5 {
            let poles: Vec<f64> = (0..n * (m + 3))
                .map(|k| -2.0 - 0.5 * (k / n) as f64 - 0.01 * (k % n) as f64)
                .collect();
            for gammas in [[5.0, -10.0, 8.0], [2.0, -4.0, 5.0]] {
                for strategy in ["per-axis", "robust"] {
                    let text = scenario_text(n, m, gammas, &poles, strategy);
                    let sc = Scenario::from_toml_str(&text).unwrap();
                    if let Err(e) = design(&sc) {
                        panic!("n = {n}, m = {m}, {gammas:?}, {strategy}: {e}");
                    }
                }
            }
        }
    }
}

/// The acceptance check on an agent design whose achieved poles are set by hand: one
/// requested pole p moved to p·(1 + δ) misses by exactly δ relative (computed with a
/// rounding error of a few ε: p·(1+δ) and the difference each round once, relative to
/// |p|), so δ just below the tolerance passes and δ just above it is refused, naming the
/// pole and the figure.
#[test]
fn a_pole_moved_by_a_known_relative_error_is_accepted_or_refused_by_the_tolerance() {
    let d = design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
    let base = d.agents[0].clone();
    let requested = base
        .requested_poles
        .clone()
        .expect("the paper places poles");
    let tolerance = 1e-6;
    // δ·|p| stays below half the 0.5 spacing of the paper's poles (−5, −5.5, …), so the
    // moved pole is still matched to its own requested pole.
    for (delta, accepted) in [(5e-7, true), (2e-6, false), (1e-3, false)] {
        let mut agent = base.clone();
        agent.achieved_poles = requested.clone();
        let k = requested.len() / 2;
        agent.achieved_poles[k] = requested[k] * (1.0 + delta);
        match check_agent_design(&agent, tolerance) {
            Ok(()) => assert!(accepted, "δ = {delta} was accepted"),
            Err(DesignError::PolesMissed {
                agent: who,
                requested: r,
                achieved: a,
                relative_error,
                tolerance: t,
                spectral_abscissa,
                ..
            }) => {
                assert!(!accepted, "δ = {delta} was refused");
                assert_eq!((who, t), (1, tolerance));
                assert!(
                    (relative_error - delta).abs() <= 4.0 * f64::EPSILON,
                    "δ = {delta}: reported {relative_error}"
                );
                assert_eq!(r, requested[k]);
                assert_eq!(a, requested[k] * (1.0 + delta));
                assert!(spectral_abscissa < 0.0);
            }
            Err(other) => panic!("δ = {delta}: {other}"),
        }
    }
    // Exactly the requested poles but one of them (as achieved) in the right half plane:
    // refused although the match error is tiny, because the loop is not Hurwitz.
    let mut agent = base.clone();
    agent.requested_poles = Some(vec![Complex::new(1e-3, 0.0); requested.len()]);
    agent.achieved_poles = vec![Complex::new(1e-3, 0.0); requested.len()];
    match check_agent_design(&agent, tolerance) {
        Err(DesignError::PolesMissed {
            relative_error,
            spectral_abscissa,
            ..
        }) => {
            assert_eq!(relative_error, 0.0);
            assert_eq!(spectral_abscissa, 1e-3);
        }
        other => panic!("{other:?}"),
    }
    // A given gain (no requested poles): only the Hurwitz test applies.
    let mut agent = base;
    agent.requested_poles = None;
    agent.achieved_poles = requested.clone();
    assert!(check_agent_design(&agent, tolerance).is_ok());
    let worst = Complex::new(2e-3, 0.5);
    agent.achieved_poles[0] = worst;
    match check_agent_design(&agent, tolerance) {
        Err(DesignError::GivenGainNotHurwitz {
            agent: who,
            worst_pole,
            gain_norm,
        }) => {
            assert_eq!((who, worst_pole), (1, worst));
            assert!(gain_norm > 0.0 && gain_norm.is_finite());
        }
        other => panic!("{other:?}"),
    }
}
