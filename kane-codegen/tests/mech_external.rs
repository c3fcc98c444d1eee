//! Constraints through external functions: a bead on a wire whose shape the
//! host supplies, and a pendulum whose angle is prescribed in time.
// Index loops over parallel arrays of symbols and values read best here.
#![allow(clippy::needless_range_loop)]

mod common;

use common::models::{Pendulum, PlanarPoint};
use common::{Rng, close};
use kane_codegen::eval::{Env, Values};
use kane_codegen::expr::build::ext;
use kane_codegen::{Expr, ExtFn, SymKind, Symbol};

/// Symbol values plus one host function `f` of one argument, given with its
/// first two derivatives.
struct Host<'a> {
    values: &'a Values,
    f: ExtFn,
    derivs: [&'a dyn Fn(f64) -> f64; 3],
}

impl Env for Host<'_> {
    fn symbol(&self, s: Symbol) -> Option<f64> {
        self.values.symbol(s)
    }
    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        (f == self.f && partials.len() < 3).then(|| self.derivs[partials.len()](args[0]))
    }
}

#[test]
fn bead_on_a_host_supplied_wire() {
    let point = PlanarPoint::new();
    let (ms, gs, [x, y], [ux, uy]) = (point.m, point.g, point.q, point.u);
    let (xe, ye) = (Expr::sym(x), Expr::sym(y));
    let wire = ExtFn::new("wire", 1).unwrap();
    let mut km = point.kane();
    km.configuration_constraint("wire_force", ye - ext(wire, &[], &[xe]).unwrap());
    let eq = km.equations().unwrap();
    let a = 0.7;
    let (h, dh, ddh) = (
        move |x: f64| a * x * x,
        move |x: f64| 2.0 * a * x,
        move |_: f64| 2.0 * a,
    );
    let mut rng = Rng(21);
    for _ in 0..20 {
        let (vx, vux) = (rng.next(), 2.0 * rng.next());
        let values = Values::new()
            .with(ms, 1.7)
            .with(gs, 9.81)
            .with(x, vx)
            .with(y, h(vx))
            .with(ux, vux)
            .with(uy, dh(vx) * vux);
        let host = Host {
            values: &values,
            f: wire,
            derivs: [&h, &dh, &ddh],
        };
        let ev = eq.evaluate(&host).unwrap();
        // Motion along y = a x²: (1 + 4a²x²) x'' + 4a² x x'² + 2 a g x = 0.
        let xdd = -(4.0 * a * a * vx * vux * vux + 2.0 * a * 9.81 * vx) / (1.0 + 4.0 * a * a * vx * vx);
        close(ev.udot[0], xdd, 1e-12, "x''");
        close(ev.udot[1], 2.0 * a * (vux * vux + vx * xdd), 1e-12, "y''");
        close(ev.multipliers[0], 1.7 * (ev.udot[1] + 9.81), 1e-12, "wire force");
    }
}

#[test]
fn prescribed_angle_multiplier_is_the_driving_torque() {
    let pendulum = Pendulum::new();
    let (ms, ls, gs, q, u) = (pendulum.m, pendulum.l, pendulum.g, pendulum.q, pendulum.u);
    let t = Symbol::new("t", SymKind::Time);
    let motion = ExtFn::new("motion", 1).unwrap();
    let mut km = pendulum.kane();
    km.prescribe("drive", q, ext(motion, &[], &[Expr::sym(t)]).unwrap());
    let eq = km.equations().unwrap();
    let (amp, w) = (0.4, 3.0);
    let (f, df, ddf) = (
        move |t: f64| amp * (w * t).sin(),
        move |t: f64| amp * w * (w * t).cos(),
        move |t: f64| -amp * w * w * (w * t).sin(),
    );
    for k in 0..10 {
        let vt = 0.37 * k as f64;
        let values = Values::new()
            .with(ms, 1.2)
            .with(ls, 0.9)
            .with(gs, 9.81)
            .with(t, vt)
            .with(q, f(vt))
            .with(u, df(vt));
        let host = Host {
            values: &values,
            f: motion,
            derivs: [&f, &df, &ddf],
        };
        let ev = eq.evaluate(&host).unwrap();
        close(ev.udot[0], ddf(vt), 1e-12, "prescribed acceleration");
        let torque = 1.2 * 0.81 * ddf(vt) + 1.2 * 9.81 * 0.9 * f(vt).sin();
        close(ev.multipliers[0], torque, 1e-12, "driving torque");
    }
}
