//! Tests of the design pipeline: identities on the paper case (χ, L, placed poles) and
//! on random settings of n and m for both placement strategies, the given-gain path, and
//! the documented JSON keys.

use super::*;
use crate::linalg::{eigenvalues, sort_complex};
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

#[test]
fn random_settings_place_the_requested_poles_with_both_strategies() {
    let mut state = 0x5eed_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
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
            let closed = &a.augmented_a + &a.augmented_b * &a.gain;
            let cond = a.eigenvector_condition.unwrap_or(1e8).max(1.0);
            let tol = (100.0 * k as f64 * f64::EPSILON * cond * closed.norm_l2()).max(1e-9);
            assert!(
                err <= tol,
                "case {case} n={n} m={m} {strategy}: pole error {err}"
            );
        }
    }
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
    // A destabilizing given gain is reported, not refused.
    let bad = text.replace(&format!("{:?}", k[(0, 0)]), "500.0");
    let bad = design(&Scenario::from_toml_str(&bad).unwrap()).unwrap();
    assert!(bad.agents[0].nominal_spectral_abscissa() > 0.0);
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
fn json_has_the_documented_keys() {
    let d = design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
    let j = d.to_json();
    for key in [
        "chi",
        "observer_gain",
        "internal_model",
        "augmented_plant",
        "gain",
        "requested_poles",
        "achieved_poles",
        "riccati_residual",
        "agents",
    ] {
        assert!(!j[key].is_null(), "missing {key}");
    }
    assert_eq!(j["gain"]["K"].as_array().unwrap().len(), 3);
    assert_eq!(j["gain"]["K1"][0].as_array().unwrap().len(), 6);
    assert_eq!(j["augmented_plant"]["A"].as_array().unwrap().len(), 12);
    assert_eq!(j["internal_model"]["G2"].as_array().unwrap().len(), 2);
    assert_eq!(j["achieved_poles"][0].as_array().unwrap().len(), 2);
}
