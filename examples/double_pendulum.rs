//! Derives and prints the equations of motion of a double pendulum of two
//! uniform rods, then evaluates them at one state.
//!
//! Run with `cargo run --release --example double_pendulum`.

use kane::codegen::cse::Program;
use kane::codegen::eval::Values;
use kane::codegen::mech::{Dyadic, KanesMethod, RigidBody, System, Vector, rotation::unit_axis};
use kane::codegen::{Error, Expr, SymKind, Symbol};

fn main() -> Result<(), Error> {
    let sym = |name: &str, kind| {
        let s = Symbol::new(name, kind);
        (s, Expr::sym(s))
    };
    let (ms, m) = sym("m", SymKind::Constant);
    let (ls, l) = sym("l", SymKind::Constant);
    let (gs, g) = sym("g", SymKind::Constant);
    let (q1, q1e) = sym("q1", SymKind::Coordinate);
    let (q2, q2e) = sym("q2", SymKind::Coordinate);
    let (u1, u1e) = sym("u1", SymKind::Speed);
    let (u2, u2e) = sym("u2", SymKind::Speed);

    let mut sys = System::default();
    sys.set_rate(q1, u1e);
    sys.set_rate(q2, u2e);
    let n = sys.newtonian();
    // Link 1 from the downward vertical; link 2 relative to link 1.
    let a = sys.frame_simple("A", n, unit_axis(2), q1e);
    let b = sys.frame_simple("B", a, unit_axis(2), q2e);
    let ga = sys.point("Ao", sys.origin(), Vector::basis(a, 1, -l / 2));
    let joint = sys.point("P", sys.origin(), Vector::basis(a, 1, -l));
    let gb = sys.point("Bo", joint, Vector::basis(b, 1, -l / 2));
    let i = m * l.powi(2) / 12;
    let rod = |name: &str, frame, mass_center| RigidBody {
        name: name.into(),
        frame,
        mass_center,
        mass: m,
        inertia: Dyadic::inertia(frame, [i, Expr::zero(), i], [Expr::zero(); 3]),
    };
    let mut km = KanesMethod::new(&sys, &[q1, q2], &[u1, u2]);
    km.body(rod("A", a, ga))
        .body(rod("B", b, gb))
        .gravity(Vector::basis(n, 1, -g));
    let eq = km.equations()?;
    println!("{eq}");

    let program = Program::new(&eq.outputs());
    println!(
        "operations after common-subexpression elimination: {}",
        program.op_count()
    );

    let state = Values::new()
        .with(ms, 1.0)
        .with(ls, 1.0)
        .with(gs, 9.81)
        .with(q1, 0.5)
        .with(q2, -0.3)
        .with(u1, 0.0)
        .with(u2, 0.0);
    let ev = eq.evaluate(&state)?;
    println!(
        "at q = (0.5, -0.3) rad, at rest: u' = ({:.6}, {:.6}) rad/s^2",
        ev.udot[0], ev.udot[1]
    );
    Ok(())
}
