//! Simple and compound pendulum against their textbook equations.

mod common;

use common::models::Pendulum;

use kane_codegen::eval::{Values, eval};
use kane_codegen::mech::{Dyadic, KanesMethod, RigidBody, System, Vector};
use kane_codegen::{Expr, SymKind, Symbol};

fn sym(name: &str, kind: SymKind) -> (Symbol, Expr) {
    let s = Symbol::new(name, kind);
    (s, Expr::sym(s))
}

#[test]
fn simple_pendulum_matches_ml2_theta_ddot() {
    let pendulum = Pendulum::new();
    let (q, u) = (pendulum.q, pendulum.u);
    let (m, l, g, qe) = (
        Expr::sym(pendulum.m),
        Expr::sym(pendulum.l),
        Expr::sym(pendulum.g),
        Expr::sym(q),
    );
    let eq = pendulum.kane().equations().unwrap();
    assert_eq!(eq.mass_matrix[0][0], m * l.powi(2));
    assert_eq!(eq.forcing[0], -(g * l * m * qe.sin()));
    let vals = Values::new()
        .with(Symbol::new("m", SymKind::Constant), 2.0)
        .with(Symbol::new("l", SymKind::Constant), 0.5)
        .with(Symbol::new("g", SymKind::Constant), 9.81)
        .with(q, 0.3)
        .with(u, 1.2);
    let ev = eq.evaluate(&vals).unwrap();
    assert!((ev.udot[0] + 9.81 / 0.5 * 0.3f64.sin()).abs() < 1e-12);
    // Energy: T + V = m l² u²/2 - m g l cos q.
    let e = eval(eq.kinetic_energy + eq.potential_energy, &vals).unwrap();
    assert!((e - (2.0 * 0.25 * 1.44 / 2.0 - 2.0 * 9.81 * 0.5 * 0.3f64.cos())).abs() < 1e-12);
}

#[test]
fn compound_pendulum_uses_rotational_inertia() {
    let (_, m) = sym("m", SymKind::Constant);
    let (_, l) = sym("l", SymKind::Constant);
    let (q, qe) = sym("q", SymKind::Coordinate);
    let (u, ue) = sym("u", SymKind::Speed);
    let mut sys = System::default();
    sys.set_rate(q, ue);
    let n = sys.newtonian();
    let a = sys.frame_simple("A", n, [Expr::zero(), Expr::zero(), Expr::one()], qe);
    let g0 = sys.point("G", sys.origin(), Vector::basis(a, 1, -l / 2));
    let i = m * l.powi(2) / 12;
    let mut km = KanesMethod::new(&sys, &[q], &[u]);
    km.body(RigidBody {
        name: "A".into(),
        frame: a,
        mass_center: g0,
        mass: m,
        inertia: Dyadic::inertia(a, [i, i, i], [Expr::zero(); 3]),
    });
    let eq = km.equations().unwrap();
    assert_eq!(eq.mass_matrix[0][0], m * l.powi(2) / 3);
}
