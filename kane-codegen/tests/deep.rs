//! Expressions and kinematic chains far deeper than any call stack: every
//! pass (differentiation, substitution, CSE, evaluation, printing, the
//! frames' kinematics) walks them with explicit stacks, on a thread with a
//! 2 MiB stack.

use kane_codegen::cse::Program;
use kane_codegen::diff::{TimeDerivative, diff};
use kane_codegen::eval::{Values, eval_many};
use kane_codegen::mech::{System, Vector};
use kane_codegen::subs::subs;
use kane_codegen::{Expr, SymKind, Symbol};

const DEPTH: usize = 100_000;

/// Frames and points in the chain.
const N: usize = 20_000;

fn on_a_small_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no overflow, no panic");
}

#[test]
fn differentiation_substitution_cse_and_evaluation_of_a_deep_expression() {
    on_a_small_stack(|| {
        let xs = Symbol::new("x", SymKind::Coordinate);
        let (x, y) = (Expr::sym(xs), Expr::sym(Symbol::new("y", SymKind::Free)));
        // e_k = sin(e_{k-1}) / 2 + x: depth DEPTH, and e' = e'_{k-1} cos(e_{k-1}) / 2 + 1.
        let e = (0..DEPTH).fold(x, |acc, _| acc.sin() / 2 + x);
        let de = diff(e, xs);
        let mut td = TimeDerivative::new();
        td.set_rate(xs, Expr::int(3));
        let dt = td.dt(e).expect("a rate for x");
        let swapped = subs(e, &[(x, y)]);
        let prog = Program::new(&[e, de, dt, swapped]);
        let values = Values::new().with(xs, 0.3).with(y.as_symbol().expect("a symbol"), 0.3);
        let v = eval_many(&[e, de, dt, swapped], &values).expect("evaluates");
        let p = prog.eval(&values).expect("runs");
        // The same recurrences in f64.
        let (mut val, mut der) = (0.3f64, 1.0f64);
        for _ in 0..DEPTH {
            der = der * val.cos() / 2.0 + 1.0;
            val = val.sin() / 2.0 + 0.3;
        }
        for (got, want) in [(v[0], val), (v[1], der), (v[2], 3.0 * der), (v[3], val)] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!(p, v, "the program and the interpreter agree exactly");
        let printed = e.to_string();
        assert_eq!(printed.matches("sin(").count(), DEPTH, "printed whole");
        assert!(
            printed.starts_with("x + sin(x + sin(") && printed.ends_with(")/2"),
            "{}",
            &printed[..40]
        );
    });
}

#[test]
fn a_chain_of_frames_and_points_far_longer_than_the_stack() {
    on_a_small_stack(|| {
        let q = Symbol::new("q", SymKind::Coordinate);
        let u = Symbol::new("u", SymKind::Speed);
        let mut sys = System::default();
        sys.set_rate(q, Expr::sym(u));
        let (mut frame, mut point) = (sys.newtonian(), sys.origin());
        let z = [Expr::zero(), Expr::zero(), Expr::one()];
        for k in 0..N {
            frame = sys.frame_simple(&format!("A{k}"), frame, z, Expr::sym(q) / N as i64);
            let r = Vector::new(frame, [Expr::rational(1, N as i64), Expr::zero(), Expr::zero()]);
            point = sys.point(&format!("P{k}"), point, r);
        }
        // Frame k turns by (k + 1) q / N in N, so the last at u, and segment
        // k, of length 1/N along its frame's x, moves at (k + 1) u / N².
        let w = sys.express(&sys.omega(frame).expect("omega"), frame);
        let values = Values::new().with(q, 0.7).with(u, 2.0);
        let wz = eval_many(&[w[2]], &values).expect("evaluates")[0];
        assert!((wz - 2.0).abs() < 1e-9, "{wz}");
        let v = sys.express(&sys.velocity(point).expect("velocity"), sys.newtonian());
        let got = eval_many(&v, &values).expect("evaluates");
        let n = N as f64;
        let (mut vx, mut vy) = (0.0, 0.0);
        for k in 1..=N {
            let (s, c) = (k as f64 * 0.7 / n).sin_cos();
            let rate = k as f64 * 2.0 / n / n;
            (vx, vy) = (vx - rate * s, vy + rate * c);
        }
        assert!(
            (got[0] - vx).abs() < 1e-9 && (got[1] - vy).abs() < 1e-9,
            "{got:?} vs ({vx}, {vy})"
        );
    });
}
