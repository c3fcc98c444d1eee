//! The ligament force law: closed forms, C¹ joins, damping and preload rules.

use approx::assert_relative_eq;
use knee_models::tissue::LigamentLaw;
use proptest::prelude::*;

fn law() -> LigamentLaw {
    LigamentLaw {
        stiffness: 60_000.0,
        slack_length: 0.05,
        toe_strain: 0.03,
        damping: 0.0,
        preload: 0.0,
        ramp_strain: 0.0,
    }
}

fn at_strain(l: &LigamentLaw, e: f64) -> f64 {
    l.slack_length * (1.0 + e)
}

#[test]
fn slack_carries_nothing() {
    let l = law();
    for e in [-0.2, -0.01, 0.0] {
        assert_eq!(l.spring(at_strain(&l, e)), 0.0);
        assert_eq!(l.force(at_strain(&l, e), 0.3).force, 0.0);
    }
}

#[test]
fn toe_and_linear_regions_match_their_closed_forms() {
    let l = law();
    let (k, l0, e1) = (l.stiffness, l.slack_length, l.toe_strain);
    for e in [0.005, 0.03, 0.059] {
        let len = at_strain(&l, e);
        assert_relative_eq!(
            l.spring(len),
            k * (len - l0).powi(2) / (4.0 * e1 * l0),
            max_relative = 1e-12
        );
        // In strain, with the stiffness per unit strain k L0: k L0 ε² / (4 ε1), the Blankevoort–Huiskes toe.
        assert_relative_eq!(l.spring(len), k * l0 * e * e / (4.0 * e1), max_relative = 1e-9);
    }
    for e in [0.07, 0.1, 0.3] {
        let len = at_strain(&l, e);
        assert_relative_eq!(l.spring(len), k * (len - (1.0 + e1) * l0), max_relative = 1e-12);
    }
    // The seed's printed toe, k/2 (L − L0), agrees only at ε = 2 ε1.
    let len = at_strain(&l, 2.0 * e1);
    assert_relative_eq!(l.spring(len), k / 2.0 * (len - l0), max_relative = 1e-12);
}

#[test]
fn linear_region_slope_is_k() {
    let l = law();
    let h = 1e-7;
    for e in [0.08, 0.15] {
        let len = at_strain(&l, e);
        let fd = (l.spring(len + h) - l.spring(len - h)) / (2.0 * h);
        assert_relative_eq!(fd, l.stiffness, max_relative = 1e-6);
        assert_eq!(l.spring_slope(len), l.stiffness);
    }
}

#[test]
fn force_and_slope_are_continuous_at_both_joins() {
    let l = law();
    let (k, l0, e1) = (l.stiffness, l.slack_length, l.toe_strain);
    let toe = |len: f64| k * (len - l0).powi(2) / (4.0 * e1 * l0);
    let toe_slope = |len: f64| k * (len - l0) / (2.0 * e1 * l0);
    let linear = |len: f64| k * (len - (1.0 + e1) * l0);
    // At ε = 0 the toe meets the slack branch (0, slope 0); at 2 ε1 it meets the line (value and slope k).
    assert_eq!(toe(l0), 0.0);
    assert_eq!(toe_slope(l0), 0.0);
    let j = at_strain(&l, 2.0 * e1);
    assert_relative_eq!(toe(j), linear(j), max_relative = 1e-12);
    assert_relative_eq!(toe_slope(j), k, max_relative = 1e-12);
    // And the implemented law: one-sided difference quotients agree across each join.
    for join in [l0, j] {
        for h in [1e-6, 1e-7] {
            let below = (l.spring(join) - l.spring(join - h)) / h;
            let above = (l.spring(join + h) - l.spring(join)) / h;
            // Each quotient is off the slope by at most half the curvature k/(2 ε1 L0) times h.
            let tol = k / (2.0 * e1 * l0) * h;
            assert!((below - l.spring_slope(join)).abs() <= tol, "{join} {h}: {below}");
            assert!((above - l.spring_slope(join)).abs() <= tol, "{join} {h}: {above}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn slope_is_the_derivative_and_force_never_decreases(e in -0.1f64..0.3) {
        let l = law();
        let len = at_strain(&l, e);
        let h = 1e-8;
        let fd = (l.spring(len + h) - l.spring(len - h)) / (2.0 * h);
        // The slope is continuous, so a central difference straddling a join is still close.
        prop_assert!((fd - l.spring_slope(len)).abs() < 1e-3 * l.stiffness, "{} vs {}", fd, l.spring_slope(len));
        prop_assert!(l.spring(len + 1e-4) >= l.spring(len));
    }
}

#[test]
fn damping_acts_only_in_tension_with_the_sign_of_the_rate() {
    let l = LigamentLaw {
        damping: 200.0,
        ..law()
    };
    let taut = at_strain(&l, 0.08);
    let lengthening = l.force(taut, 0.01);
    assert_relative_eq!(lengthening.damping, 2.0, max_relative = 1e-12);
    assert_relative_eq!(lengthening.force, l.spring(taut) + 2.0, max_relative = 1e-12);
    let shortening = l.force(taut, -0.01);
    assert_relative_eq!(shortening.damping, -2.0, max_relative = 1e-12);
    assert_relative_eq!(shortening.force, l.spring(taut) - 2.0, max_relative = 1e-12);
    // Slack: no damping whichever way it moves.
    for rate in [-1.0, 1.0] {
        let slack = l.force(at_strain(&l, -0.01), rate);
        assert_eq!(slack.damping, 0.0);
        assert_eq!(slack.force, 0.0);
    }
    // Fast shortening of a barely taut element would push; the tension stops at 0.
    let f = l.force(at_strain(&l, 0.001), -100.0);
    assert!(f.damping < 0.0 && f.force == 0.0);
}

#[test]
fn preload_is_added_only_while_taut() {
    let l = LigamentLaw { preload: 25.0, ..law() };
    assert_eq!(l.force(at_strain(&l, -0.001), 0.0).force, 0.0);
    assert_eq!(l.force(at_strain(&l, 0.0), 0.0).force, 0.0);
    let e = 0.001;
    assert_relative_eq!(
        l.force(at_strain(&l, e), 0.0).force,
        25.0 + l.spring(at_strain(&l, e)),
        max_relative = 1e-12
    );
}

#[test]
fn preload_and_damping_ramp_in_smoothly() {
    let l = LigamentLaw {
        preload: 25.0,
        damping: 100.0,
        ramp_strain: 0.01,
        ..law()
    };
    assert_eq!(l.taut_weight(0.0), 0.0);
    assert_eq!(l.taut_weight(0.01), 1.0);
    assert_relative_eq!(l.taut_weight(0.005), 0.5, epsilon = 1e-12);
    assert_relative_eq!(l.force(at_strain(&l, 0.02), 0.0).preload, 25.0, epsilon = 1e-12);
    // C¹: the weight's slope vanishes at both ends of the ramp.
    let h = 1e-9;
    assert!(((l.taut_weight(h) - l.taut_weight(0.0)) / h).abs() < 1e-3);
    assert!(((l.taut_weight(0.01) - l.taut_weight(0.01 - h)) / h).abs() < 1e-3);
}

#[test]
fn slack_length_from_reference_strain() {
    let l_ref = 0.0573;
    for e in [-0.112, 0.0, 0.06] {
        let l0 = LigamentLaw::slack_from_reference(l_ref, e);
        assert_relative_eq!(l0, l_ref / (1.0 + e), max_relative = 1e-15);
        let l = LigamentLaw {
            slack_length: l0,
            ..law()
        };
        assert_relative_eq!(l.force(l_ref, 0.0).strain, e, epsilon = 1e-12);
    }
    // knee-data §4.2, LCL: L_ext 0.0573 m at ε_ref 0.060 gives L0 0.0541 m.
    assert_relative_eq!(LigamentLaw::slack_from_reference(0.0573, 0.060), 0.0541, epsilon = 1e-4);
}
