//! `ke()`, `pe()`, `momentum()` and `angular_momentum(P)` in the gallery's
//! outputs, through the generated code integrated by the runtime: the
//! total energy of the double and the spherical pendulum is constant, the
//! angular momentum about an axis no torque acts about is constant, the
//! free body's linear momentum changes at the rate of its weight, and the
//! kinetic energy is the one written out by hand.

#[macro_use]
#[path = "support/generated.rs"]
mod generated_modules;

generated!(double_pendulum);
generated!(spherical_pendulum);
generated!(free_body);

use kane_runtime::Simulation;
use kane_runtime::integrate::{Dopri5, Tolerance};

fn tight() -> Dopri5 {
    Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-10))
}

#[test]
fn the_double_pendulum_keeps_ke_plus_pe_and_ke_is_the_hand_formula() {
    use double_pendulum as g;
    let p = g::Params {
        m1: 1.3,
        m2: 0.6,
        l1: 0.8,
        l2: 1.1,
        ..Default::default()
    };
    let outputs = |x: &[f64; g::NX]| {
        let (q, u) = g::split(x);
        g::outputs(&p, &(), 0.0, &q, &u, &[0.0; g::NU], &[])
    };
    let (kt, kv) = (g::output::T, g::output::V);
    // The bobs' velocities, each rod turning at its absolute rate.
    let hand = |x: &[f64; g::NX]| {
        let [q1, q2, u1, u2] = *x;
        let v2 = [
            p.l1 * u1 * q1.cos() + p.l2 * u2 * q2.cos(),
            p.l1 * u1 * q1.sin() + p.l2 * u2 * q2.sin(),
        ];
        0.5 * p.m1 * (p.l1 * u1).powi(2) + 0.5 * p.m2 * (v2[0] * v2[0] + v2[1] * v2[1])
    };
    let height = |x: &[f64; g::NX]| {
        let [q1, q2, ..] = *x;
        -p.g * (p.m1 * p.l1 * q1.cos() + p.m2 * (p.l1 * q1.cos() + p.l2 * q2.cos()))
    };
    let x0 = [1.2, -0.5, 0.0, 0.8];
    let o0 = outputs(&x0);
    let e0 = o0[kt] + o0[kv];
    let (mut drift, mut worst_hand, mut swing) = (0.0f64, 0.0f64, 0.0f64);
    let model = g::Model { params: &p, host: &() };
    Simulation::until(10.0)
        .sample_every(0.01)
        .run(&model, &mut tight(), 0.0, x0, [], |s| {
            let o = outputs(&s.x);
            drift = drift.max(((o[kt] + o[kv] - e0) / e0).abs());
            worst_hand = worst_hand.max((o[kt] - hand(&s.x)).abs().max((o[kv] - height(&s.x)).abs()));
            swing = swing.max((o[kt] - o0[kt]).abs());
        })
        .expect("integrates");
    assert!(drift < 1e-8, "relative drift of ke + pe {drift:e}");
    assert!(
        worst_hand < 1e-12,
        "ke and pe against the hand formulas: {worst_hand:e}"
    );
    // Energy moves between the two: the test would see a wrong `pe()`.
    assert!(swing > 1.0, "ke changed by only {swing}");
}

#[test]
fn the_spherical_pendulum_keeps_its_energy_and_vertical_angular_momentum() {
    use spherical_pendulum as g;
    let p = g::Params::default();
    let outputs = |x: &[f64; g::NX]| {
        let (q, u) = g::split(x);
        g::outputs(&p, &(), 0.0, &q, &u, &[0.0; g::NU], &[])
    };
    let (kt, kv, kh) = (g::output::T, g::output::V, g::output::H);
    let x0 = [0.6, 0.3, 0.4, 1.5];
    let o0 = outputs(&x0);
    let (e0, hz0) = (o0[kt] + o0[kv], o0[kh + 2]);
    assert!(hz0.abs() > 0.1, "the pendulum turns about the vertical: {hz0}");
    let (mut drift, mut hz_drift, mut hx_range) = (0.0f64, 0.0f64, (f64::MAX, f64::MIN));
    let model = g::Model { params: &p, host: &() };
    Simulation::until(10.0)
        .sample_every(0.01)
        .run(&model, &mut tight(), 0.0, x0, [], |s| {
            let o = outputs(&s.x);
            drift = drift.max(((o[kt] + o[kv] - e0) / e0).abs());
            hz_drift = hz_drift.max((o[kh + 2] - hz0).abs());
            hx_range = (hx_range.0.min(o[kh]), hx_range.1.max(o[kh]));
        })
        .expect("integrates");
    assert!(drift < 1e-8, "relative drift of ke + pe {drift:e}");
    assert!(
        hz_drift < 1e-8 * hz0.abs(),
        "vertical angular momentum drift {hz_drift:e}"
    );
    // Gravity's torque about No is horizontal: those components change.
    assert!(hx_range.1 - hx_range.0 > 0.1, "H.x ranged over {hx_range:?}");
}

#[test]
fn the_free_body_keeps_its_angular_momentum_and_its_momentum_grows_with_its_weight() {
    use free_body as g;
    let p = g::Params::default();
    let outputs = |x: &[f64; g::NX]| {
        let (q, u) = g::split(x);
        g::outputs(&p, &(), 0.0, &q, &u, &[0.0; g::NU], &[])
    };
    use g::output::{H, H_G, H_origin, T, V, p as pm};
    let (hg, h, ho, kt, kv) = (H_G, H, H_origin, T, V);
    // Body-frame speeds: v1..v3 of the mass centre, w1..w3 of the body.
    let hand = |x: &[f64; g::NX]| {
        let (v, w) = (&x[6..9], &x[9..12]);
        0.5 * p.m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            + 0.5 * (p.I1 * w[0] * w[0] + p.I2 * w[1] * w[1] + p.I3 * w[2] * w[2])
    };
    let x0 = [0.1, -0.2, 0.3, 0.2, 1.1, 1.4, 0.4, 0.2, 0.3, 0.8, -0.5, 1.2];
    let o0 = outputs(&x0);
    let e0 = o0[kt] + o0[kv];
    let mut worst = [0.0f64; 5];
    let model = g::Model { params: &p, host: &() };
    Simulation::until(5.0)
        .sample_every(0.01)
        .run(&model, &mut tight(), 0.0, x0, [], |s| {
            let o = outputs(&s.x);
            let (q, _) = g::split(&s.x);
            let position = [q[0], q[1], q[2]];
            let mut w = [0.0f64; 5];
            for a in 0..3 {
                // About the mass centre, as written by hand, and constant.
                w[0] = w[0].max((o[h + a] - o[hg + a]).abs().max((o[h + a] - o0[h + a]).abs()));
                // The weight -m g N.z changes only the vertical momentum, at its rate.
                let rate = if a == 2 { -p.m * p.g } else { 0.0 };
                w[1] = w[1].max((o[pm + a] - (o0[pm + a] + rate * s.t)).abs());
            }
            // About No, H_G plus the mass centre's moment r × p, which the
            // weight's moment about No changes.
            let (r, m) = (position, [o[pm], o[pm + 1], o[pm + 2]]);
            let moment = [
                r[1] * m[2] - r[2] * m[1],
                r[2] * m[0] - r[0] * m[2],
                r[0] * m[1] - r[1] * m[0],
            ];
            for a in 0..3 {
                w[2] = w[2].max((o[ho + a] - (o[h + a] + moment[a])).abs());
            }
            w[3] = ((o[kt] + o[kv] - e0) / e0).abs();
            w[4] = ((o[kt] - hand(&s.x)) / o[kt]).abs();
            for (a, b) in worst.iter_mut().zip(w) {
                *a = a.max(b);
            }
        })
        .expect("integrates");
    assert!(worst[0] < 1e-8, "angular momentum about G: {:e}", worst[0]);
    assert!(worst[1] < 1e-8, "momentum against p0 - m g t: {:e}", worst[1]);
    assert!(worst[2] < 1e-12, "angular momentum about No: {:e}", worst[2]);
    assert!(worst[3] < 1e-8, "relative drift of ke + pe: {:e}", worst[3]);
    assert!(
        worst[4] < 1e-12,
        "ke against the hand formula, relative: {:e}",
        worst[4]
    );
}
