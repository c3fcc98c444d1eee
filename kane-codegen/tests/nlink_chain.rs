//! The n-link planar chain from Kane's method against an independent
//! recursive Newton-Euler / articulated-body reference.

mod support;

use kane_codegen::eval::{Values, eval_many};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::time::Instant;
use support::nlink::{Chain, chain};
use support::planar_rnea::{self as rnea, Params};

const PARAMS: Params = Params {
    m: 1.3,
    l: 0.7,
    g: 9.81,
};
const STATES: usize = 20;
const TOL: f64 = 1e-10;

/// A 64-bit LCG (Knuth's MMIX constants), top 53 bits as a uniform in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

fn values(c: &Chain, q: &[f64], u: &[f64]) -> Values {
    let mut v = Values::new()
        .with(c.m, PARAMS.m)
        .with(c.l, PARAMS.l)
        .with(c.g, PARAMS.g);
    for (&s, &x) in c.q.iter().zip(q) {
        v.set(s, x);
    }
    for (&s, &x) in c.u.iter().zip(u) {
        v.set(s, x);
    }
    v
}

/// `‖a - b‖∞ / ‖b‖∞`.
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let diff = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let scale = b.iter().map(|y| y.abs()).fold(0.0, f64::max);
    if scale == 0.0 { diff } else { diff / scale }
}

/// Engine kinetic and potential energy at a state.
fn engine_energy(c: &Chain, q: &[f64], u: &[f64]) -> (f64, f64) {
    let e = eval_many(&[c.eq.kinetic_energy, c.eq.potential_energy], &values(c, q, u)).expect("energy evaluates");
    (e[0], e[1])
}

fn shifted(x: &[f64], dx: &[f64], h: f64) -> Vec<f64> {
    x.iter().zip(dx).map(|(a, b)| a + h * b).collect()
}

#[derive(Default)]
struct Worst {
    mass: f64,
    forcing: f64,
    udot: f64,
    udot_aba: f64,
    energy: f64,
    de_dt: f64,
    gravity_power: f64,
}

fn check_chain(n: usize, seed: u64) {
    let t0 = Instant::now();
    let c = chain(n);
    let derive = t0.elapsed();
    assert_eq!(c.eq.speeds.len(), n);
    assert_eq!(c.eq.coordinates.len(), n);
    assert!(c.eq.constraints.is_empty());
    let mut rng = Lcg(seed);
    let mut worst = Worst::default();
    let t1 = Instant::now();
    for state in 0..STATES {
        let q: Vec<f64> = (0..n).map(|_| rng.uniform(-PI, PI)).collect();
        let u: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let ctx = format!("n = {n}, state {state}, q = {q:?}, u = {u:?}");
        let ev = c.eq.evaluate(&values(&c, &q, &u)).expect("equations evaluate");

        // Mass matrix: symmetric positive definite and equal to the reference.
        let m_ref = rnea::mass_matrix(&PARAMS, &q);
        let m = &ev.mass_matrix;
        assert_eq!(m.shape(), (n, n));
        for i in 0..n {
            for j in 0..i {
                assert_eq!(m[(i, j)], m[(j, i)], "M not symmetric at ({i}, {j}); {ctx}");
            }
        }
        assert!(m.clone().cholesky().is_some(), "M not positive definite; {ctx}");
        let min_eig = m.clone().symmetric_eigen().eigenvalues.min();
        assert!(min_eig > 0.0, "M has eigenvalue {min_eig}; {ctx}");
        let e = rel_err(m.as_slice(), m_ref.as_slice());
        worst.mass = worst.mass.max(e);
        assert!(
            e < TOL,
            "M differs from RNEA by {e:e}\nengine {m}\nreference {m_ref}; {ctx}"
        );

        // Forcing is minus the RNEA bias.
        let f_ref = -rnea::bias(&PARAMS, &q, &u);
        let e = rel_err(ev.forcing.as_slice(), f_ref.as_slice());
        worst.forcing = worst.forcing.max(e);
        assert!(
            e < TOL,
            "forcing differs from -bias by {e:e}\nengine {}\nreference {f_ref}; {ctx}",
            ev.forcing
        );

        // Accelerations: the engine against RNEA + LU and against the ABA.
        let ud_ref = rnea::forward_dynamics(&PARAMS, &q, &u);
        let ud_aba = rnea::articulated_body(&PARAMS, &q, &u);
        let e = rel_err(ev.udot.as_slice(), ud_ref.as_slice());
        worst.udot = worst.udot.max(e);
        assert!(
            e < TOL,
            "udot differs from RNEA by {e:e}\nengine {}\nreference {ud_ref}; {ctx}",
            ev.udot
        );
        let e = rel_err(ud_aba.as_slice(), ud_ref.as_slice());
        worst.udot_aba = worst.udot_aba.max(e);
        assert!(e < TOL, "ABA differs from RNEA by {e:e}; {ctx}");

        // Energy: values equal to the reference's.
        let (t, v) = engine_energy(&c, &q, &u);
        let (t_ref, v_ref) = rnea::energy(&PARAMS, &q, &u);
        let e = rel_err(&[t, v], &[t_ref, v_ref]);
        worst.energy = worst.energy.max(e);
        assert!(
            e < TOL,
            "energy ({t}, {v}) differs from reference ({t_ref}, {v_ref}); {ctx}"
        );

        // Conservation: d/dt (T + V) along (q' = u, u' = udot) is zero, by a
        // central difference of the engine's energy. The scale is the power
        // exchanged between T and V, so the check is relative to it.
        let h = 1e-5;
        let ud = ev.udot.as_slice();
        let energy_at = |s: f64| {
            let (t, v) = engine_energy(&c, &shifted(&q, &u, s), &shifted(&u, ud, s));
            t + v
        };
        let de_dt = (energy_at(h) - energy_at(-h)) / (2.0 * h);
        let power = rnea::gravity_power(&PARAMS, &q, &u);
        let scale = power.abs() + t + v.abs();
        worst.de_dt = worst.de_dt.max(de_dt.abs() / scale);
        assert!(de_dt.abs() < 1e-7 * scale, "dE/dt = {de_dt:e} (power {power}); {ctx}");

        // The power of gravity is -dV/dt (V of the engine, moving with q' = u).
        let v_at = |s: f64| engine_energy(&c, &shifted(&q, &u, s), &u).1;
        let dv_dt = (v_at(h) - v_at(-h)) / (2.0 * h);
        let e = (power + dv_dt).abs() / (power.abs() + v.abs());
        worst.gravity_power = worst.gravity_power.max(e);
        assert!(e < 1e-7, "gravity power {power} but -dV/dt = {}; {ctx}", -dv_dt);
    }
    eprintln!(
        "n = {n:2}: derive {:.3?}, {STATES} states {:.3?}; worst relative errors: M {:.1e}, f {:.1e}, udot {:.1e} \
         (ABA {:.1e}), energy {:.1e}, dE/dt {:.1e}, gravity power {:.1e}",
        derive,
        t1.elapsed(),
        worst.mass,
        worst.forcing,
        worst.udot,
        worst.udot_aba,
        worst.energy,
        worst.de_dt,
        worst.gravity_power
    );
}

#[test]
fn chain_1_link() {
    check_chain(1, 1);
}

#[test]
fn chain_2_links() {
    check_chain(2, 2);
}

#[test]
fn chain_3_links() {
    check_chain(3, 3);
}

#[test]
fn chain_4_links() {
    check_chain(4, 4);
}

#[test]
fn chain_8_links() {
    check_chain(8, 8);
}

#[test]
fn chain_16_links() {
    check_chain(16, 16);
}

/// The goal of issue 20: the 8-link chain's `M` and `f` in at most 600
/// operations after common-subexpression elimination (SymPy's CSE'd code
/// takes 767 to 797).
#[test]
fn chain_8_links_mass_matrix_and_forcing_within_600_operations() {
    let c = chain(8);
    let mut outputs: Vec<_> = c.eq.mass_matrix.iter().flatten().copied().collect();
    outputs.extend(&c.eq.forcing);
    let ops = kane_codegen::cse::Program::new(&outputs).op_count();
    assert!(ops <= 600, "{ops} operations");
}

/// The reference itself against closed forms: one rod is a compound
/// pendulum, two rods the textbook double compound pendulum.
#[test]
fn reference_matches_closed_forms() {
    let Params { m, l, g } = PARAMS;
    let (q, u) = (0.4, -1.1);
    let mm = rnea::mass_matrix(&PARAMS, &[q]);
    assert!((mm[(0, 0)] - m * l * l / 3.0).abs() < 1e-14);
    let b = rnea::bias(&PARAMS, &[q], &[u]);
    assert!((b[0] - m * g * l / 2.0 * q.sin()).abs() < 1e-13);

    // Double rod with relative angles: M11 = I + m l²/4 + I + m(l² + l²/4 + l² c2),
    // M12 = I + m(l²/4 + l²/2 c2), M22 = I + m l²/4.
    let (q1, q2): (f64, f64) = (0.3, -0.8);
    let (u1, u2) = (0.7, 1.9);
    let i = PARAMS.inertia();
    let c2 = q2.cos();
    let s2 = q2.sin();
    let expected = DMatrix::from_row_slice(
        2,
        2,
        &[
            2.0 * i + m * l * l * (1.5 + c2),
            i + m * l * l * (0.25 + 0.5 * c2),
            i + m * l * l * (0.25 + 0.5 * c2),
            i + m * l * l / 4.0,
        ],
    );
    let got = rnea::mass_matrix(&PARAMS, &[q1, q2]);
    assert!((got - &expected).abs().max() < 1e-13);
    // Bias: Coriolis/centrifugal from the Christoffel symbols of M (only
    // ∂M/∂q2 ≠ 0, with h = m l² s2 / 2) plus gravity.
    let h = m * l * l * s2 / 2.0;
    let th1 = q1;
    let th2 = q1 + q2;
    let grav = [
        m * g * l * (1.5 * th1.sin() + 0.5 * th2.sin()),
        m * g * l * 0.5 * th2.sin(),
    ];
    let expected_bias = DVector::from_vec(vec![-h * (2.0 * u1 * u2 + u2 * u2) + grav[0], h * u1 * u1 + grav[1]]);
    let got = rnea::bias(&PARAMS, &[q1, q2], &[u1, u2]);
    assert!((got - expected_bias).abs().max() < 1e-12);
}
