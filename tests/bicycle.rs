//! The Whipple bicycle against the benchmark of Meijaard, Papadopoulos,
//! Ruina and Schwab (2007): Table 2's eigenvalues, the weave and capsize
//! speeds, and their linearized equations at any speed.

// The published digits are kept exactly as printed, even past f64's precision.
#![allow(clippy::excessive_precision)]

mod common;
#[path = "support/meijaard.rs"]
mod meijaard;

use common::{close, lin, model};
use kane::codegen::model::Built;

const STATES: &[&str] = &["lean", "steer", "lean_rate", "steer_rate"];

/// Eigenvalues of the lean-steer system at speed `v`, sorted by (re, im).
fn eigenvalues(b: &Built, v: f64) -> Vec<(f64, f64)> {
    let l = lin(b, &[("v", v)], Some(STATES));
    let mut e: Vec<(f64, f64)> = l
        .eigenvalues()
        .expect("eigenvalues")
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    e.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    e
}

/// Table 2: v, then the four eigenvalues as (re, im).
fn table2() -> Vec<(f64, [(f64, f64); 4])> {
    let weave = |v: f64, re: f64, im: f64, capsize: f64, castor: f64| {
        let mut e = [(re, -im), (re, im), (capsize, 0.0), (castor, 0.0)];
        e.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        (v, e)
    };
    vec![
        (
            0.0,
            [
                (-5.53094371765393, 0.0),
                (-3.13164324790656, 0.0),
                (3.13164324790656, 0.0),
                (5.53094371765393, 0.0),
            ],
        ),
        weave(
            1.0,
            3.52696170990070,
            0.80774027519930,
            -3.13423125066578,
            -7.11008014637442,
        ),
        weave(
            2.0,
            2.68234517512745,
            1.68066296590675,
            -3.07158645641514,
            -8.67387984831735,
        ),
        weave(
            3.0,
            1.70675605663975,
            2.31582447384325,
            -2.63366137253667,
            -10.35101467245920,
        ),
        weave(
            4.0,
            0.41325331521125,
            3.07910818603206,
            -1.42944427361326,
            -12.15861426576447,
        ),
        weave(
            5.0,
            -0.77534188219585,
            4.46486771378823,
            -0.32286642900409,
            -14.07838969279822,
        ),
        weave(
            6.0,
            -1.52644486584142,
            5.87673060598709,
            -0.00406690076970,
            -16.08537123098030,
        ),
        weave(
            7.0,
            -2.13875644258362,
            7.19525913329805,
            0.10268170574766,
            -18.15788466125262,
        ),
        weave(
            8.0,
            -2.69348683581097,
            8.46037971396931,
            0.14327879765713,
            -20.27940894394569,
        ),
        weave(
            9.0,
            -3.21675402252485,
            9.69377351531791,
            0.15790184030917,
            -22.43788559040858,
        ),
        weave(
            10.0,
            -3.72016840437287,
            10.90681139476287,
            0.16105338653172,
            -24.62459635017404,
        ),
    ]
}

#[test]
fn table_2_eigenvalues() {
    let b = model("whipple_bicycle");
    for (v, expected) in table2() {
        let got = eigenvalues(&b, v);
        for (g, e) in got.iter().zip(&expected) {
            close(g.0, e.0, 1e-11, &format!("v = {v}: real part"));
            close(g.1, e.1, 1e-11, &format!("v = {v}: imaginary part"));
        }
    }
}

#[test]
fn linearized_equations_at_other_speeds() {
    let b = model("whipple_bicycle");
    let p = meijaard::Params::benchmark();
    let mats = meijaard::matrices(&p);
    for v in [0.37, 2.5, 4.29, 6.5, 12.0, 25.0] {
        let l = lin(&b, &[("v", v)], Some(STATES));
        let a_ref = meijaard::state_matrix(&mats, p.g, v);
        let scale = 1.0 + v * v;
        assert!(
            (&l.a - a_ref).amax() < 1e-11 * scale,
            "v = {v}: A differs by {:e}",
            (&l.a - a_ref).amax()
        );
        for (g, e) in eigenvalues(&b, v).iter().zip(meijaard::eigenvalues(&p, v)) {
            close(g.0, e.0, 1e-11 * scale, &format!("v = {v}: real part"));
            close(g.1, e.1, 1e-11 * scale, &format!("v = {v}: imaginary part"));
        }
    }
}

/// The root of `f` in `[lo, hi]` by bisection, to 1e-13.
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let flo = f(lo);
    assert!(flo * f(hi) < 0.0, "no sign change");
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn weave_and_capsize_speeds() {
    let b = model("whipple_bicycle");
    let weave = |v: f64| {
        eigenvalues(&b, v)
            .iter()
            .filter(|e| e.1.abs() > 1e-6)
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let capsize = |v: f64| {
        eigenvalues(&b, v)
            .iter()
            .filter(|e| e.1 == 0.0)
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    close(bisect(4.0, 5.0, weave), 4.29238253634111, 1e-9, "weave speed");
    close(bisect(5.5, 6.5, capsize), 6.02426201538837, 1e-9, "capsize speed");
}
