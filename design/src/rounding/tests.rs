//! Tests of the control-rounding figure against closed forms of `γ_k`, `‖|K|‖` and
//! `‖T‖_∞` (first-order loop; the peak of a lightly damped second-order loop).

use super::*;

const U32: f64 = 5.960464477539063e-8; // 2^-24

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn a_first_order_loop_has_the_closed_form_figure() {
    // ẋ = u, u = −c x: T(s) = 1/(s + c), peak 1/c at ω = 0; |K| = c; k = 1, so
    // F = γ_1 = u/(1 − u).
    for c in [0.5, 3.0, 1e4] {
        let r = control_rounding(
            mat(&[&[0.0]]).as_ref(),
            mat(&[&[1.0]]).as_ref(),
            mat(&[&[-c]]).as_ref(),
            U32,
        )
        .expect("a Hurwitz loop");
        assert_eq!(r.products_per_row, 1);
        assert_eq!(r.gamma, U32 / (1.0 - U32));
        assert!((r.abs_gain_norm - c).abs() <= 4.0 * f64::EPSILON * c);
        assert!((r.peak_disturbance_gain * c - 1.0).abs() <= 1e-12, "{r:?}");
        assert_eq!(r.peak_frequency, 0.0);
        assert!((r.figure / r.gamma - 1.0).abs() <= 1e-12);
    }
}

/// `σ_max((iω − A_cl)⁻¹ B)` of the position–velocity loop `ẍ = u`,
/// `u = −ω₀² x − 2ζω₀ ẋ`, in closed form: the response to u is `(1, iω)/p(iω)`,
/// `p(s) = s² + 2ζω₀ s + ω₀²`, a vector of norm `√(1 + ω²)/|p(iω)|`.
fn oscillator_gain(omega0: f64, zeta: f64, omega: f64) -> f64 {
    let re = omega0 * omega0 - omega * omega;
    let im = 2.0 * zeta * omega0 * omega;
    (1.0 + omega * omega).sqrt() / (re * re + im * im).sqrt()
}

#[test]
fn a_lightly_damped_loop_peaks_at_its_resonance() {
    for (omega0, zeta) in [(2.0, 0.05), (10.0, 0.01), (0.3, 0.2)] {
        let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let k = mat(&[&[-omega0 * omega0, -2.0 * zeta * omega0]]);
        let r = control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), U32).expect("Hurwitz");
        // The reference in closed form: with x = ω², a = ω₀², b = 4ζ²ω₀², the squared
        // gain (1 + x)/((a − x)² + b x) has derivative zero where
        // x² + 2x − ((a + 1)² − 1 − b) = 0, i.e. x* = √((a + 1)² − b) − 1; the supremum
        // is there (x* > 0) or at ω = 0.
        let (a, b) = (omega0 * omega0, 4.0 * zeta * zeta * omega0 * omega0);
        let x_star = ((a + 1.0) * (a + 1.0) - b).sqrt() - 1.0;
        let mut reference = oscillator_gain(omega0, zeta, 0.0);
        if x_star > 0.0 {
            reference = reference.max(oscillator_gain(omega0, zeta, x_star.sqrt()));
        }
        let relative = (r.peak_disturbance_gain - reference).abs() / reference;
        assert!(
            relative <= 1e-9,
            "ω₀ {omega0}, ζ {zeta}: {r:?} vs {reference}"
        );
        // The estimate is the function's value at the frequency it reports, so never
        // above the supremum (beyond rounding).
        let at_peak = oscillator_gain(omega0, zeta, r.peak_frequency);
        assert!(
            (r.peak_disturbance_gain / at_peak - 1.0).abs() <= 1e-12,
            "{r:?}"
        );
        assert!(r.peak_disturbance_gain <= reference * (1.0 + 1e-12));
        let abs_norm = (omega0.powi(4) + 4.0 * zeta * zeta * omega0 * omega0).sqrt();
        assert!((r.abs_gain_norm - abs_norm).abs() <= 1e-12 * abs_norm);
        assert_eq!(r.gamma, 2.0 * U32 / (1.0 - 2.0 * U32));
        let figure = r.gamma * r.abs_gain_norm * r.peak_disturbance_gain;
        assert_eq!(r.figure, figure);
    }
}

#[test]
fn cancelling_gains_count_with_their_magnitudes() {
    // K = [3, ±3] with B = 0 (the loop is ẋ = −x): |K| is the same for both signs, norm 3√2.
    let a = mat(&[&[-1.0, 0.0], &[0.0, -1.0]]);
    let b = mat(&[&[0.0], &[0.0]]);
    let plus = control_rounding(a.as_ref(), b.as_ref(), mat(&[&[3.0, 3.0]]).as_ref(), U32)
        .expect("Hurwitz");
    let minus = control_rounding(a.as_ref(), b.as_ref(), mat(&[&[3.0, -3.0]]).as_ref(), U32)
        .expect("Hurwitz");
    assert_eq!(plus.abs_gain_norm, minus.abs_gain_norm);
    assert!((plus.abs_gain_norm - 3.0 * 2f64.sqrt()).abs() <= 1e-14);
    // B = 0: nothing the control does reaches the state.
    assert_eq!(plus.peak_disturbance_gain, 0.0);
    assert_eq!(plus.figure, 0.0);
}

#[test]
fn unstable_loops_bad_roundoffs_and_shapes_are_refused() {
    let a = mat(&[&[0.0]]);
    let b = mat(&[&[1.0]]);
    assert!(matches!(
        control_rounding(a.as_ref(), b.as_ref(), mat(&[&[1.0]]).as_ref(), U32),
        Err(RoundingError::NotHurwitz(x)) if x == 1.0
    ));
    // A pole on the axis is not Hurwitz either.
    assert!(matches!(
        control_rounding(a.as_ref(), b.as_ref(), mat(&[&[0.0]]).as_ref(), U32),
        Err(RoundingError::NotHurwitz(_))
    ));
    for u in [0.0, -1e-8, 1.0, f64::NAN] {
        assert!(matches!(
            control_rounding(a.as_ref(), b.as_ref(), mat(&[&[-1.0]]).as_ref(), u),
            Err(RoundingError::UnitRoundoff { products: 1, .. })
        ));
    }
    assert!(matches!(
        control_rounding(a.as_ref(), b.as_ref(), mat(&[&[f64::NAN]]).as_ref(), U32),
        Err(RoundingError::NonFinite("the gain"))
    ));
    // Each shape condition on its own: a not square, b or the gain of the wrong size.
    let a2 = mat(&[&[-1.0, 0.0], &[0.0, -1.0]]);
    let b2 = mat(&[&[1.0], &[0.0]]);
    let k2 = mat(&[&[-1.0, 0.0]]);
    control_rounding(a2.as_ref(), b2.as_ref(), k2.as_ref(), U32).expect("consistent");
    let wide = mat(&[&[-1.0, 0.0, 0.0], &[0.0, -1.0, 0.0]]);
    let b3 = mat(&[&[1.0], &[0.0], &[0.0]]);
    let k_two_rows = mat(&[&[-1.0, 0.0], &[0.0, -1.0]]);
    for (a, b, k) in [
        (&wide, &b2, &k2),
        (&a2, &b3, &k2),
        (&a2, &b2, &k_two_rows),
        (&a2, &b2, &mat(&[&[-1.0, 0.0, 0.0]])),
    ] {
        assert!(
            matches!(
                control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), U32),
                Err(RoundingError::Shape(_))
            ),
            "{a:?} {b:?} {k:?}"
        );
    }
    // Non-finite entries of a and b are named too.
    let nan_a = mat(&[&[f64::NAN]]);
    assert!(matches!(
        control_rounding(nan_a.as_ref(), b.as_ref(), mat(&[&[-1.0]]).as_ref(), U32),
        Err(RoundingError::NonFinite("a"))
    ));
    let inf_b = mat(&[&[f64::INFINITY]]);
    assert!(matches!(
        control_rounding(a.as_ref(), inf_b.as_ref(), mat(&[&[-1.0]]).as_ref(), U32),
        Err(RoundingError::NonFinite("b"))
    ));
    // A unit roundoff just below 1/k is accepted, at 1/k refused.
    let half = 0.5 - f64::EPSILON;
    assert!(control_rounding(a2.as_ref(), b2.as_ref(), k2.as_ref(), half).is_ok());
    assert!(matches!(
        control_rounding(a2.as_ref(), b2.as_ref(), k2.as_ref(), 0.5),
        Err(RoundingError::UnitRoundoff { products: 2, .. })
    ));
}

#[test]
fn loops_beyond_the_work_limit_are_refused_by_size() {
    let k = MAX_STATES + 1;
    let a = Mat::<f64>::from_fn(k, k, |i, j| if i == j { -1.0 } else { 0.0 });
    let b = Mat::<f64>::zeros(k, 1);
    let gain = Mat::<f64>::zeros(1, k);
    assert_eq!(
        control_rounding(a.as_ref(), b.as_ref(), gain.as_ref(), U32),
        Err(RoundingError::TooLarge {
            states: k,
            limit: MAX_STATES
        })
    );
}

#[test]
fn the_figure_scales_with_the_unit_roundoff_and_the_gain() {
    // The same loop in f64 and f32: F scales with γ_k alone.
    let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
    let b = mat(&[&[0.0], &[1.0]]);
    let k = mat(&[&[-4.0, -1.0]]);
    let single = control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), U32).expect("Hurwitz");
    let double =
        control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), f64::EPSILON / 2.0).expect("Hurwitz");
    assert_eq!(single.peak_disturbance_gain, double.peak_disturbance_gain);
    let ratio = single.figure / double.figure;
    let expected = single.gamma / double.gamma;
    assert!((ratio / expected - 1.0).abs() <= 1e-12);
}

/// The figure of two decoupled position–velocity loops `ẍ_r = u_r`, one input each,
/// `u_r = −ω_r² x_r − 2ζ_r ω_r ẋ_r`.
fn two_oscillators(w1: f64, z1: f64, w2: f64, z2: f64) -> ControlRounding {
    let a = mat(&[
        &[0.0, 1.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 0.0],
        &[0.0, 0.0, 0.0, 1.0],
        &[0.0, 0.0, 0.0, 0.0],
    ]);
    let b = mat(&[&[0.0, 0.0], &[1.0, 0.0], &[0.0, 0.0], &[0.0, 1.0]]);
    let k = mat(&[
        &[-w1 * w1, -2.0 * z1 * w1, 0.0, 0.0],
        &[0.0, 0.0, -w2 * w2, -2.0 * z2 * w2],
    ]);
    control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), U32).expect("Hurwitz")
}

#[test]
fn the_higher_of_two_resonances_is_found_even_when_it_is_narrow() {
    // Two decoupled oscillators, one input each: a broad resonance at ω = 1 (ζ = 0.2)
    // and a narrow, higher one at ω = 20 (ζ = 0.002), 1/25 of a grid step wide.
    let (w1, z1, w2, z2) = (1.0, 0.2, 20.0, 0.002);
    let r = two_oscillators(w1, z1, w2, z2);
    // T(iω) is block diagonal with orthogonal columns (1, iω)/p_r(iω), so
    // σ_max = √(1 + ω²) max_r 1/|p_r(iω)|, p_r(s) = s² + 2ζ_r ω_r s + ω_r².
    let gain = |omega: f64| {
        let inv = |w: f64, z: f64| {
            let (re, im) = (w * w - omega * omega, 2.0 * z * w * omega);
            1.0 / (re * re + im * im).sqrt()
        };
        (1.0 + omega * omega).sqrt() * inv(w1, z1).max(inv(w2, z2))
    };
    // The reference: a scan of 2·10⁵ points within ±1 % of each resonance.
    let mut reference: f64 = 0.0;
    for w in [w1, w2] {
        for i in 0..100_000 {
            let omega = w * (0.99 + 0.02 * i as f64 / 99_999.0);
            reference = reference.max(gain(omega));
        }
    }
    assert!((r.peak_frequency / w2 - 1.0).abs() < 1e-3, "{r:?}");
    assert!(
        r.peak_disturbance_gain >= reference * (1.0 - 1e-6),
        "{r:?} vs {reference}"
    );
    let at_peak = gain(r.peak_frequency);
    assert!(
        (r.peak_disturbance_gain / at_peak - 1.0).abs() <= 1e-12,
        "{r:?}"
    );
}

#[test]
fn a_peak_between_two_decades_of_real_poles_is_found_by_the_grid() {
    // ẍ = u with the position scaled by ε (x₁ = ε·position), u = −(100/ε) x₁ − 101 ẋ:
    // real poles at −1 and −100, and T(s) = (ε, s)/((s + 1)(s + 100)). With ε = 0.7 the
    // response is band-pass: its peak, at ω ≈ 8.4, is almost a decade from either pole
    // frequency (the only other candidates), beyond the refinement's reach of them, so
    // only the logarithmic grid finds it; and it is off the grid's centre, which any
    // symmetric grid would hold. The loop is also run with time scaled by σ = 10⁻⁴
    // (a, b → σa, σb): T_σ(iω) = T(iω/σ), the same peak at σω*, with the poles at 10⁻⁴
    // and 10⁻², where the grid's ends are negative decades.
    let eps = 0.7;
    let gain = |omega: f64| {
        let (re, im) = (100.0 - omega * omega, 101.0 * omega);
        (eps * eps + omega * omega).sqrt() / (re * re + im * im).sqrt()
    };
    // Closed form: with x = ω², c = ε², a = 100, b = 101², the squared gain
    // (c + x)/((a − x)² + b x) has derivative zero where x² + 2cx − (a² + 2ac − bc) = 0,
    // i.e. x* = √((a + c)² − bc) − c.
    let (ca, cb, cc) = (100.0_f64, 101.0_f64 * 101.0, eps * eps);
    let omega_star = (((ca + cc) * (ca + cc) - cb * cc).sqrt() - cc).sqrt();
    let reference = gain(omega_star);
    // The candidates other than the grid give at most the gain at ω = 1, 0.87 of the peak.
    assert!(gain(0.0).max(gain(1.0)).max(gain(100.0)) < 0.9 * reference);
    for sigma in [1.0, 1e-4] {
        let a = mat(&[&[0.0, sigma * eps], &[0.0, 0.0]]);
        let b = mat(&[&[0.0], &[sigma]]);
        let k = mat(&[&[-100.0 / eps, -101.0]]);
        let r = control_rounding(a.as_ref(), b.as_ref(), k.as_ref(), U32).expect("Hurwitz");
        assert!(
            (r.peak_disturbance_gain / reference - 1.0).abs() <= 1e-9,
            "σ = {sigma}: {r:?} vs {reference}"
        );
        assert!(
            (r.peak_frequency / (sigma * omega_star) - 1.0).abs() <= 1e-3,
            "σ = {sigma}: {r:?}"
        );
    }
}

#[test]
fn an_empty_loop_is_refused_as_a_shape() {
    let empty = Mat::<f64>::zeros(0, 0);
    let b = Mat::<f64>::zeros(0, 1);
    let k = Mat::<f64>::zeros(1, 0);
    assert!(matches!(
        control_rounding(empty.as_ref(), b.as_ref(), k.as_ref(), U32),
        Err(RoundingError::Shape(m)) if m.contains("k ≥ 1")
    ));
}

#[test]
fn the_refinement_stays_on_the_peak_it_starts_from() {
    // Two decoupled oscillators a factor 3 apart: a broad resonance at ω = 1 (ζ = 0.3)
    // and a higher, sharper one at ω = 3 (ζ = 0.05). The refinement searches within one
    // grid step of the best candidate; a window as wide as a decade would hold both
    // peaks, and a golden-section search there need not converge to the higher one.
    let (w1, z1, w2, z2) = (1.0, 0.3, 3.0, 0.05);
    let r = two_oscillators(w1, z1, w2, z2);
    // σ_max(T(iω)) = max_r oscillator_gain(ω_r, ζ_r, ω) (orthogonal columns); the
    // second mode's closed-form peak (as in the lightly damped test) is the supremum.
    let (ca, cb) = (w2 * w2, 4.0 * z2 * z2 * w2 * w2);
    let omega_star = (((ca + 1.0) * (ca + 1.0) - cb).sqrt() - 1.0).sqrt();
    let reference = oscillator_gain(w2, z2, omega_star);
    let first_peak = (0..20_000)
        .map(|i| oscillator_gain(w1, z1, 2.0 * i as f64 / 20_000.0))
        .fold(0.0, f64::max);
    assert!(first_peak < 0.8 * reference && oscillator_gain(w1, z1, omega_star) < reference);
    assert!(
        (r.peak_disturbance_gain / reference - 1.0).abs() <= 1e-9,
        "{r:?} vs {reference}"
    );
    assert!((r.peak_frequency / omega_star - 1.0).abs() <= 1e-3, "{r:?}");
}
