//! Host jets: the generated code calls each external function once per
//! distinct argument list and reads every derivative it needs from the
//! returned jet. The bead on a host surface (`tests/fixtures/
//! surface_bead.kane`) with an analytic surface and force law: the jets
//! against central differences, the generated equations against the
//! interpreter asking for one partial derivative at a time, the
//! acceleration-level constraint against a second difference of the
//! position constraint, and the host calls each generated function makes.

mod common;

use kane::codegen::eval::{Env, Values, WithHost, eval_many};
use kane::codegen::model::{Built, build};
use kane::codegen::{ExtFn, Symbol};
use std::cell::RefCell;
use std::path::Path;

#[allow(dead_code)]
mod surface_bead {
    include!(concat!(env!("OUT_DIR"), "/surface_bead.rs"));
}

use surface_bead as g;

/// `height(a, b) = A sin(p a) cos(q b) + C a b²` and
/// `push(s, v) = (-κ s - δ v, s v, v² sin s)`, with exact derivatives;
/// every call is recorded with its arguments.
#[derive(Default)]
struct Analytic {
    calls: RefCell<Vec<(&'static str, Vec<f64>)>>,
}

const A: f64 = 0.3;
const P: f64 = 1.7;
const Q: f64 = 0.9;
const C: f64 = 0.25;
const KAPPA: f64 = 2.0;
const DELTA: f64 = 0.4;

/// The value, gradient and Hessian of `height` at `(a, b)`.
fn height(a: f64, b: f64) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let (s, c) = ((P * a).sin(), (P * a).cos());
    let (sb, cb) = ((Q * b).sin(), (Q * b).cos());
    let v = A * s * cb + C * a * b * b;
    let d = [A * P * c * cb + C * b * b, -A * Q * s * sb + 2.0 * C * a * b];
    let dab = -A * P * Q * c * sb + 2.0 * C * b;
    let h = [[-A * P * P * s * cb, dab], [dab, -A * Q * Q * s * cb + 2.0 * C * a]];
    (v, d, h)
}

/// The value of `push` at `(s, v)`.
fn push(s: f64, v: f64) -> [f64; 3] {
    [-KAPPA * s - DELTA * v, s * v, v * v * s.sin()]
}

impl Analytic {
    fn record(&self, name: &'static str, args: &[f64]) {
        self.calls.borrow_mut().push((name, args.to_vec()));
    }

    /// The calls since the last `take`.
    fn take(&self) -> Vec<(&'static str, Vec<f64>)> {
        std::mem::take(&mut self.calls.borrow_mut())
    }
}

impl g::Host for Analytic {
    fn height(&self, a: f64, b: f64) -> g::HeightJet {
        self.record("height", &[a, b]);
        let (value, gradient, hessian) = height(a, b);
        g::HeightJet {
            value,
            gradient,
            hessian,
        }
    }

    // The equations use `push` only in the forcing: its jet is the value.
    fn push(&self, s: f64, v: f64) -> g::PushJet {
        self.record("push", &[s, v]);
        g::PushJet { value: push(s, v) }
    }
}

/// The interpreter's host: one partial derivative per call, from the same
/// formulas.
impl Env for Analytic {
    fn symbol(&self, _: Symbol) -> Option<f64> {
        None
    }

    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        let name = f.name();
        if name == "height" {
            let (v, d, h) = height(args[0], args[1]);
            return match *partials {
                [] => Some(v),
                [i] => Some(d[i as usize]),
                [i, j] => Some(h[i as usize][j as usize]),
                _ => None,
            };
        }
        let axis = ["push_x", "push_y", "push_z"].iter().position(|n| *n == name)?;
        partials.is_empty().then(|| push(args[0], args[1])[axis])
    }
}

fn model() -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/surface_bead.kane");
    let checked = kane::dsl::check_file(&path).expect("the model file exists");
    assert!(checked.diagnostics.is_empty(), "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("the model builds")
}

/// The interpreter's values for a state.
fn values(b: &Built, p: &g::Params, q: &[f64; g::NQ], u: &[f64; g::NU], udot: &[f64; g::NU]) -> Values {
    let mut v = Values::new();
    for &c in &b.constants {
        let x = match c.name().as_str() {
            "m" => p.m,
            "g" => p.g,
            "k" => p.k,
            other => panic!("unexpected constant {other}"),
        };
        v.set(c, x);
    }
    let eq = &b.equations;
    for (s, x) in eq.coordinates.iter().zip(q).chain(eq.speeds.iter().zip(u)) {
        v.set(*s, *x);
    }
    for (s, x) in eq.speeds.iter().zip(udot) {
        v.set(s.rate().expect("a rate"), *x);
    }
    v.set(b.time, 0.0);
    v
}

fn states() -> Vec<([f64; g::NQ], [f64; g::NU], [f64; g::NU])> {
    let mut rng = common::Rng(23);
    let mut s = || rng.uniform();
    (0..20)
        .map(|_| {
            (
                std::array::from_fn(|_| s()),
                std::array::from_fn(|_| s()),
                std::array::from_fn(|_| s()),
            )
        })
        .collect()
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1.0),
        "{what}: {got} vs {want}"
    );
}

#[test]
fn the_analytic_jet_is_the_functions_derivatives() {
    let step = 1e-5;
    for (q, _, _) in states() {
        let (a, b) = (q[0], q[1]);
        let (_, d, h) = height(a, b);
        let at = |i: usize, e: f64| if i == 0 { height(a + e, b) } else { height(a, b + e) };
        for i in 0..2 {
            let (hi, lo) = (at(i, step), at(i, -step));
            close("∂height", d[i], (hi.0 - lo.0) / (2.0 * step), 1e-8);
            for (j, row) in h.iter().enumerate() {
                close("∂²height", row[i], (hi.1[j] - lo.1[j]) / (2.0 * step), 1e-8);
            }
        }
    }
}

#[test]
fn the_equations_read_from_jets_what_the_interpreter_asks_partial_by_partial() {
    let b = model();
    let eq = &b.equations;
    let (p, host) = (g::Params::default(), Analytic::default());
    for (q, u, udot) in states() {
        let values = values(&b, &p, &q, &u, &udot);
        let env = WithHost {
            values: &values,
            host: &host,
        };
        let interpret = |es: &[kane::codegen::Expr]| eval_many(es, &env).expect("evaluates");
        let agree = |what: &str, got: &[f64], want: &[f64]| {
            assert_eq!(got.len(), want.len(), "{what}");
            for (g, w) in got.iter().zip(want) {
                close(what, *g, *w, 1e-12);
            }
        };
        let (m, f) = g::mass_forcing(&p, &host, 0.0, &q, &u, &[]);
        let m_ref: Vec<_> = eq.mass_matrix.iter().flatten().copied().collect();
        agree("M", m.transpose().as_slice(), &interpret(&m_ref));
        agree("f", f.as_slice(), &interpret(&eq.forcing));
        let (a, bias, c) = g::constraints(&p, &host, 0.0, &q, &u, &[]);
        let a_ref: Vec<_> = eq.constraint_matrix.iter().flatten().copied().collect();
        agree("A", a.transpose().as_slice(), &interpret(&a_ref));
        agree("b", bias.as_slice(), &interpret(&eq.constraint_bias));
        agree("c", c.as_slice(), &interpret(&eq.constraint_rhs));
        let outs: Vec<_> = b.outputs.iter().flat_map(|o| o.values.iter().copied()).collect();
        agree(
            "outputs",
            &g::outputs(&p, &host, 0.0, &q, &u, &udot, &[]),
            &interpret(&outs),
        );
        let lift = height(q[0], q[1]).0 + height(q[1], q[0]).0;
        close("lift", g::outputs(&p, &host, 0.0, &q, &u, &udot, &[])[0], lift, 1e-15);
    }
}

#[test]
fn the_constraint_rows_are_the_position_constraints_derivatives() {
    let (p, host) = (g::Params::default(), Analytic::default());
    let step = 1e-4;
    for (q, u, _) in states() {
        let gap = |e: f64| g::position_constraints(&p, &host, 0.0, &std::array::from_fn(|i| q[i] + e * u[i])).0[0];
        let (a, c) = g::acceleration_constraints(&p, &host, 0.0, &q, &u, &[]);
        // Along q + u τ the rates are constant, so g'' = -c.
        let second = (gap(step) - 2.0 * gap(0.0) + gap(-step)) / (step * step);
        close("c", c[0], -second, 1e-6);
        let first = (gap(step) - gap(-step)) / (2.0 * step);
        let rate: f64 = (0..g::NU).map(|j| a[(0, j)] * u[j]).sum();
        close("A u", rate, first, 1e-7);
    }
}

#[test]
fn each_function_calls_the_host_once_per_distinct_argument_list() {
    let (p, host) = (g::Params::default(), Analytic::default());
    let (q, u, udot) = states()[0];
    let (x, y, ux) = (q[0], q[1], u[0]);
    let sorted = |mut calls: Vec<(&'static str, Vec<f64>)>| {
        calls.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        calls
    };
    let at_xy = ("height", vec![x, y]);
    let at_yx = ("height", vec![y, x]);
    let pushed = ("push", vec![x, ux]);

    g::mass_forcing(&p, &host, 0.0, &q, &u, &[]);
    let mut want = vec![at_yx.clone(), pushed.clone()];
    assert_eq!(sorted(host.take()), sorted(want.clone()), "mass_forcing");
    // The value, the gradient and three Hessian entries: one call.
    g::acceleration_constraints(&p, &host, 0.0, &q, &u, &[]);
    assert_eq!(host.take(), vec![at_xy.clone()], "acceleration_constraints");
    g::constraints(&p, &host, 0.0, &q, &u, &[]);
    assert_eq!(host.take(), vec![at_xy.clone()], "constraints");
    g::position_constraints(&p, &host, 0.0, &q);
    assert_eq!(host.take(), vec![at_xy.clone()], "position_constraints");
    g::outputs(&p, &host, 0.0, &q, &u, &udot, &[]);
    assert_eq!(
        sorted(host.take()),
        sorted(vec![at_xy.clone(), at_yx.clone()]),
        "outputs"
    );

    // The state's derivative: the kinematics call nothing, the forcing
    // two, the acceleration-level constraint one.
    let state: [f64; g::NX] = std::array::from_fn(|i| if i < g::NQ { q[i] } else { u[i - g::NQ] });
    g::rhs(&p, &host, 0.0, &state, &[]).expect("solves");
    want.push(at_xy);
    assert_eq!(sorted(host.take()), sorted(want), "rhs");
}
