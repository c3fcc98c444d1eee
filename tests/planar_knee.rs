//! The planar knee: contact geometry from host functions, a muscle input,
//! and contact forces as multipliers that balance gravity and the muscle in
//! a static pose.

mod common;

// The generated-code half of the condyles is used by tests/generated.rs.
#[allow(dead_code)]
#[path = "support/condyles.rs"]
mod condyles;

use common::{close, model, set};
use condyles::{Condyle, Host};
use kane::codegen::eval::{Values, WithHost};
use kane::codegen::model::Built;

fn constant(b: &Built, v: &Values, name: &str) -> f64 {
    let s = b.constants.iter().find(|c| c.name() == name).expect("a constant");
    v.0[s]
}

#[test]
fn contact_forces_balance_gravity_and_the_muscle_in_a_static_pose() {
    let b = model("planar_knee");
    let (x0, y0, phi): (f64, f64, f64) = (0.004, -0.031, 0.3);
    // Condyles placed so that both tibial contact points touch at this pose.
    let defaults = b.bind(&[]).expect("defaults");
    let (am, al) = (
        constant(&b, &defaults, "a_medial"),
        constant(&b, &defaults, "a_lateral"),
    );
    let (c, s) = (phi.cos(), phi.sin());
    let m_pt = [x0 + am * c, y0 + am * s];
    let l_pt = [x0 - al * c, y0 - al * s];
    let condyle = |p: [f64; 2], r: f64, rate: f64| {
        let n = [(rate * phi).sin(), -(rate * phi).cos()];
        Condyle {
            centre: [p[0] - r * n[0], p[1] - r * n[1]],
            r,
            rate,
        }
    };
    let host = Host {
        medial: condyle(m_pt, 0.022, 1.0),
        lateral: condyle(l_pt, 0.030, 0.7),
    };
    let at = |force: f64| {
        let pairs = set(&[("x", x0), ("y", y0), ("flexion", phi), ("F_quad", force)]);
        let (values, _) = b.state(&pairs, &host).expect("a consistent pose");
        let ev = b
            .equations
            .evaluate(&WithHost {
                values: &values,
                host: &host,
            })
            .expect("evaluates");
        (values, ev)
    };
    // The state solver keeps the pose: the constraints hold there already.
    let (v0, ev0) = at(0.0);
    close(common::value(&v0, "x"), x0, 1e-14, "x");
    close(common::value(&v0, "y"), y0, 1e-14, "y");
    // The quadriceps force that holds the pose: flexion_rate' is linear in it.
    let k = b
        .equations
        .speeds
        .iter()
        .position(|u| u.name() == "flexion_rate")
        .expect("a speed");
    let (_, ev1) = at(100.0);
    let hold = -100.0 * ev0.udot[k] / (ev1.udot[k] - ev0.udot[k]);
    assert!(hold > 0.0, "the quadriceps pulls: {hold}");
    let (values, ev) = at(hold);
    assert!(ev.udot.amax() < 1e-9, "static: {:?}", ev.udot);

    let lambda = |name: &str| {
        let i = b
            .equations
            .constraints
            .iter()
            .position(|c| c.multiplier == name)
            .expect("a multiplier");
        ev.multipliers[i]
    };
    let (lm, ll) = (lambda("medial_contact"), lambda("lateral_contact"));
    assert!(lm > 0.0 && ll > 0.0, "both condyles in compression: {lm}, {ll}");
    let nm = [host.medial.normal(0, 0, phi), host.medial.normal(1, 0, phi)];
    let nl = [host.lateral.normal(0, 0, phi), host.lateral.normal(1, 0, phi)];
    let get = |n: &str| constant(&b, &values, n);
    let (m, g) = (get("m_tibia"), get("g"));
    let at_tibia = |ax: f64, ay: f64| [x0 + ax * c - ay * s, y0 + ax * s + ay * c];
    let tub = at_tibia(get("tub_x"), -get("tub_y"));
    let com = at_tibia(0.0, -get("com"));
    let quad = [get("quad_x"), get("quad_y")];
    let d = [quad[0] - tub[0], quad[1] - tub[1]];
    let len = d[0].hypot(d[1]);
    let muscle = [hold * d[0] / len, hold * d[1] / len];
    let forces = [
        (m_pt, [lm * nm[0], lm * nm[1]]),
        (l_pt, [ll * nl[0], ll * nl[1]]),
        (tub, muscle),
        (com, [0.0, -m * g]),
    ];
    let sum = |i: usize| forces.iter().map(|(_, f)| f[i]).sum::<f64>();
    let moment: f64 = forces
        .iter()
        .map(|(p, f)| (p[0] - x0) * f[1] - (p[1] - y0) * f[0])
        .sum();
    let scale = m * g;
    close(sum(0) / scale, 0.0, 1e-12, "horizontal balance");
    close(sum(1) / scale, 0.0, 1e-12, "vertical balance");
    close(moment / scale, 0.0, 1e-12, "moment balance");
}
